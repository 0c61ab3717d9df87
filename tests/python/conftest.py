"""The pytest suite of the rlsf Python module, run by ctest (tests/CMakeLists.txt: python_*) with
PYTHONPATH at the built module, RLSF_BINARY the rlsf CLI and RLSF_SOURCE_DIR the checkout."""

import os
import pathlib

import pytest

SOURCE_DIR = pathlib.Path(os.environ.get("RLSF_SOURCE_DIR",
                                         pathlib.Path(__file__).resolve().parents[2]))
BINARY = pathlib.Path(os.environ.get("RLSF_BINARY", SOURCE_DIR / "build" / "rlsf"))


@pytest.fixture
def source_dir():
    return SOURCE_DIR


@pytest.fixture
def rlsf_binary():
    assert BINARY.exists(), f"the rlsf CLI is not at {BINARY} (set RLSF_BINARY)"
    return BINARY
