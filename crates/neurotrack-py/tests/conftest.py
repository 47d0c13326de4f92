"""Shared fixtures: the CLI binary the package is compared against."""

import os
import pathlib
import subprocess

import pytest

REPO = pathlib.Path(__file__).resolve().parents[3]


@pytest.fixture(scope="session")
def cli() -> pathlib.Path:
    """The release binary `neurotrack` of this checkout (NEUROTRACK_CLI overrides the path)."""
    path = pathlib.Path(os.environ.get("NEUROTRACK_CLI", REPO / "target" / "release" / "neurotrack"))
    if not path.exists():
        pytest.fail(f"{path} does not exist: build it with `cargo build --release` (or set NEUROTRACK_CLI)")
    return path


def run_cli(cli: pathlib.Path, *args: str, cwd=None) -> subprocess.CompletedProcess:
    """Run the CLI, capturing its output as text."""
    return subprocess.run([str(cli), *args], capture_output=True, text=True, cwd=cwd)


def pytest_configure(config):
    """The paper preset's accepted sigmoid poles warn on every dnn-ism run: not noise for the
    tests, which check the warnings where they mean to (`pytest.warns` still sees them)."""
    config.addinivalue_line("filterwarnings", "ignore::neurotrack.NeurotrackWarning")
