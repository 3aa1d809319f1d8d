# pytest fixtures of the Python module's tests (ctest's python.api: tests/CMakeLists.txt sets
# PYTHONPATH to the build's python/ folder and DEMBOND_BINARY to the CLI).
import os
import pathlib
import sys

import pytest

SOURCE = pathlib.Path(__file__).resolve().parents[2]


@pytest.fixture(scope="session")
def cli():
    binary = os.environ.get("DEMBOND_BINARY", str(SOURCE / "build/release/dembond"))
    if not os.path.exists(binary):
        pytest.fail(f"no dembond binary at {binary} (set DEMBOND_BINARY)")
    return binary


@pytest.fixture(scope="session")
def source():
    return SOURCE


@pytest.fixture(scope="session")
def pythonpath():
    import dembond
    return str(pathlib.Path(dembond.__file__).resolve().parents[1])
