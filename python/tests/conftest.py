"""Shared helpers: the project's `subsume` binary, built by cargo, for comparisons with the CLI."""

import os
import pathlib
import shutil
import subprocess

import pytest

REPOSITORY = pathlib.Path(__file__).resolve().parents[2]


@pytest.fixture(scope="session")
def subsume_binary() -> str:
    """The `subsume` command line of this checkout (`SUBSUME_BINARY`, or built with cargo)."""
    given = os.environ.get("SUBSUME_BINARY")
    if given:
        return given
    if shutil.which("cargo") is None:
        pytest.skip("cargo is not available to build the command line")
    subprocess.run(["cargo", "build", "--quiet", "--locked"], cwd=REPOSITORY, check=True)
    return str(REPOSITORY / "target" / "debug" / "subsume")
