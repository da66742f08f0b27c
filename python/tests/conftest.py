"""Shared fixtures: the repository's root (tests run from anywhere), the `harness` binary the
package is compared with, and a scratch folder."""

import os
import subprocess
from pathlib import Path

import pytest

ROOT = Path(__file__).resolve().parents[2]


@pytest.fixture(scope="session")
def root():
    """The repository's root; the tests' scenario paths are relative to it."""
    os.chdir(ROOT)
    return ROOT


@pytest.fixture(scope="session")
def harness_bin(root):
    """The CLI built from the same sources (HARNESS_BIN, or target/release/harness)."""
    path = Path(os.environ.get("HARNESS_BIN", root / "target" / "release" / "harness"))
    if not path.exists():
        subprocess.run(["cargo", "build", "--release", "--quiet", "-p", "harness"], cwd=root, check=True)
    return path


def cli(harness_bin, *args, check=True):
    """Runs the CLI; its stdout."""
    done = subprocess.run([str(harness_bin), *map(str, args)], capture_output=True, text=True)
    if check and done.returncode != 0:
        raise AssertionError(f"harness {' '.join(map(str, args))} exited {done.returncode}: {done.stderr}")
    return done
