"""Shared fixtures: the bundled sessions, the CLI, a scratch folder.

ctest sets PYTHONPATH to the built module and AUTOSCULPT_CLI / AUTOSCULPT_SOURCE_DIR;
run by hand: PYTHONPATH=build/python AUTOSCULPT_CLI=build/bin/autosculpt /usr/bin/python3 -m pytest python/tests
"""
import os
import pathlib

import pytest

SOURCE_DIR = pathlib.Path(os.environ.get("AUTOSCULPT_SOURCE_DIR", pathlib.Path(__file__).resolve().parents[2]))
SESSIONS = SOURCE_DIR / "examples" / "sessions"


@pytest.fixture
def demo_path():
    return SESSIONS / "demo.autosculpt.json"


@pytest.fixture
def tadpole_path():
    return SESSIONS / "tadpole.autosculpt.json"


@pytest.fixture
def cli():
    path = os.environ.get("AUTOSCULPT_CLI", str(SOURCE_DIR / "build" / "bin" / "autosculpt"))
    if not os.path.exists(path):
        pytest.skip("the autosculpt CLI is not built")
    return path
