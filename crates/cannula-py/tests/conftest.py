"""Shared fixtures: the command-line binary the Python results are compared with."""
import os
import pathlib
import shutil

import pytest

REPO = pathlib.Path(__file__).resolve().parents[3]


def _binary():
    if os.environ.get("CANNULA_BIN"):
        return pathlib.Path(os.environ["CANNULA_BIN"])
    target = pathlib.Path(os.environ.get("CARGO_TARGET_DIR", REPO / "target"))
    for p in (target / "release" / "cannula", shutil.which("cannula")):
        if p and pathlib.Path(p).is_file():
            return pathlib.Path(p)
    return None


@pytest.fixture(scope="session")
def cli():
    """The `cannula` binary (CANNULA_BIN, else $CARGO_TARGET_DIR/release/cannula)."""
    b = _binary()
    if b is None:
        pytest.skip("no cannula binary: build it with `cargo build --release` or set CANNULA_BIN")
    return str(b)


@pytest.fixture(scope="session")
def repo():
    return REPO
