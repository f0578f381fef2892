"""Shared fixtures of the Python package's tests.

The tests compare the package with the ``supertwist`` command. They find it in
``$SUPERTWIST_BIN`` (the cli crate's test runner sets it to the binary cargo built) or on
``PATH``; without it they fail, never skip. They run from any directory; paths are made
relative to the repository root, where the CLI is run too.
"""

import os
import shutil
import subprocess
from pathlib import Path

import pytest

REPO = Path(__file__).resolve().parents[2]
DATA = Path(__file__).resolve().parent / "data"


def _cli() -> str:
    exe = os.environ.get("SUPERTWIST_BIN") or shutil.which("supertwist")
    if not exe or not Path(exe).exists():
        pytest.fail(
            "the tests compare with the `supertwist` command: set SUPERTWIST_BIN to it "
            "(cargo build --release -p supertwist; target/release/supertwist) or put it on PATH"
        )
    return exe


@pytest.fixture(scope="session")
def cli():
    """Runs the `supertwist` command in the repository root; returns the CompletedProcess."""
    exe = _cli()

    def run(*args, check=True):
        p = subprocess.run([exe, *map(str, args)], cwd=REPO, capture_output=True, text=True)
        if check and p.returncode != 0:
            raise AssertionError(f"supertwist {' '.join(map(str, args))} exited with "
                                 f"{p.returncode}:\n{p.stdout}\n{p.stderr}")
        return p

    return run


@pytest.fixture(autouse=True)
def in_repo(monkeypatch):
    """Every test runs in the repository root, as the CLI does (same relative paths)."""
    monkeypatch.chdir(REPO)
