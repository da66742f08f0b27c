#!/usr/bin/env bash
# Headless browser check of a sweep's report: installs Debian's chromium when missing, loads
# index.html from disk (tables, figures, every link resolving) and one 3D replay page (WebGL by
# SwiftShader: no console errors, a canvas that is not blank, a time slider and a method
# selector that change the picture; scripts/check_index.mjs), and saves screenshots of both
# beside index.html.
#
#   scripts/check_index.sh results/ci
set -euo pipefail
out="$(cd "${1:?usage: check_index.sh OUT}" && pwd)"
here="$(cd "$(dirname "$0")" && pwd)"
[ -f "$out/index.html" ] || { echo "no $out/index.html (harness sweep --plot or harness plot first)" >&2; exit 1; }

if ! command -v chromium >/dev/null 2>&1; then
  echo "installing Debian's chromium"
  export DEBIAN_FRONTEND=noninteractive
  if [ "$(id -u)" -eq 0 ]; then apt-get update -qq && apt-get install -y -qq chromium >/dev/null; else sudo apt-get update -qq && sudo apt-get install -y -qq chromium >/dev/null; fi
fi

# playwright-core drives the system chromium (no browser download); kept out of the tree.
tools="${XDG_CACHE_HOME:-$HOME/.cache}/cp-harness-browser-check"
if [ ! -d "$tools/node_modules/playwright-core" ]; then
  mkdir -p "$tools"
  (cd "$tools" && npm install --silent --no-audit --no-fund playwright-core@1 >/dev/null)
fi
NODE_PATH="$tools/node_modules" node "$here/check_index.mjs" "$out/index.html" "$out/index.png" "$out/replay.png"
