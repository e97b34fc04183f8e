"""pytest set-up for the bindings: run by CTest (python.pytest) with PYTHONPATH=build/python."""
import os
import pathlib

import pytest

SOURCE_DIR = pathlib.Path(os.environ.get("FULCRUM_SOURCE_DIR", pathlib.Path(__file__).resolve().parents[2]))


@pytest.fixture
def source_dir():
    return SOURCE_DIR


@pytest.fixture(scope="session")
def build_dir():
    d = os.environ.get("FULCRUM_BUILD_DIR")
    if not d:
        pytest.skip("FULCRUM_BUILD_DIR not set (run through CTest: python.pytest)")
    return pathlib.Path(d)


def example(build_dir, name):
    """A C++ example program of the build, or a skip saying why not."""
    exe = build_dir / "examples" / name
    if not exe.exists():
        pytest.skip(f"{exe} not built (FULCRUM_BUILD_EXAMPLES=OFF)")
    return exe
