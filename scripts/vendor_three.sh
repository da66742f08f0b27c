#!/usr/bin/env bash
# Rebuilds harness/assets/vendor/three/three-replay.min.js: the parts of three.js (npm
# package `three`, version pinned in package.json and package-lock.json there) that the replay
# pages use, with OrbitControls, bundled by esbuild into one classic script that sets
# window.THREE. A classic script, not an ES module, because module scripts do not load from
# file:// and the report must open from disk. The output and three.js's LICENSE are committed;
# run this only to change the version (then commit the new bundle).
#
#   bash scripts/vendor_three.sh
set -euo pipefail
dir="$(cd "$(dirname "$0")/../harness/assets/vendor/three" && pwd)"
work="$(mktemp -d)"
trap 'rm -rf "$work"' EXIT
cp "$dir/package.json" "$dir/package-lock.json" "$dir/entry.js" "$work/"
(cd "$work" && npm ci --silent --no-audit --no-fund)
"$work/node_modules/.bin/esbuild" "$work/entry.js" --bundle --minify --format=iife --target=es2020 \
  --legal-comments=none --outfile="$dir/three-replay.min.js"
cp "$work/node_modules/three/LICENSE" "$dir/LICENSE"
echo "three $(node -p "require('$work/node_modules/three/package.json').version") bundled into $dir/three-replay.min.js"
