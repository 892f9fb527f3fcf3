"""Shared helpers of the erts Python tests (ctest sets PYTHONPATH to the build's python/ folder,
ERTS_BINARY to the built erts executable and ERTS_TESTDATA_DIR to tests/data)."""

import json
import os
import pathlib

import pytest

REPO = pathlib.Path(__file__).resolve().parents[2]


def testdata_dir() -> pathlib.Path:
    return pathlib.Path(os.environ.get("ERTS_TESTDATA_DIR", REPO / "tests" / "data"))


def load_jsonl(name: str) -> list:
    path = testdata_dir() / "gymnasium" / name
    with open(path) as f:
        rows = [json.loads(line) for line in f if line.strip()]
    if not rows:
        raise RuntimeError(f"{path} holds no rollout")
    return rows


@pytest.fixture(scope="session")
def erts_binary() -> str:
    path = os.environ.get("ERTS_BINARY")
    if not path or not os.access(path, os.X_OK):
        pytest.fail("ERTS_BINARY must name the built erts executable (ctest sets it), got "
                    f"{path!r}")
    return path
