"""Fixtures: the repository's assets and the CLI binary the numbers are compared with."""

import os
import shutil
from pathlib import Path

import pytest

REPO = Path(__file__).resolve().parents[3]


@pytest.fixture(scope="session")
def repo() -> Path:
    return REPO


@pytest.fixture(scope="session")
def dynasim_bin() -> str:
    """The `dynasim` CLI: $DYNASIM_BIN, else the cargo target dir's debug build (built by
    `cargo build` before the Python tests run, as .ci/run does)."""
    candidates = []
    if os.environ.get("DYNASIM_BIN"):
        candidates.append(Path(os.environ["DYNASIM_BIN"]))
    target = Path(os.environ.get("CARGO_TARGET_DIR", REPO / "target"))
    candidates += [target / "debug" / "dynasim", target / "release" / "dynasim"]
    for c in candidates:
        if c.is_file() and os.access(c, os.X_OK):
            return str(c)
    found = shutil.which("dynasim")
    if found:
        return found
    pytest.fail(
        "no dynasim CLI to compare with: set DYNASIM_BIN or run `cargo build` first "
        f"(looked at {', '.join(map(str, candidates))})"
    )
