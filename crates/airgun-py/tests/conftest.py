"""Shared helpers: the command-line binary the package is checked against."""

import json
import os
import pathlib
import subprocess

import pytest

REPO = pathlib.Path(__file__).resolve().parents[3]


def cli_path() -> pathlib.Path:
    """The `airgun` binary: $AIRGUN_CLI, else target/release/airgun of the
    workspace (build it with `cargo build --release -p airgun-cli`)."""
    p = pathlib.Path(os.environ.get("AIRGUN_CLI", REPO / "target" / "release" / "airgun"))
    if not p.exists():
        raise RuntimeError(f"{p} not found: run `cargo build --release -p airgun-cli` first")
    return p


def run_cli(*args: str, ok: bool = True) -> subprocess.CompletedProcess:
    r = subprocess.run([str(cli_path()), *args], capture_output=True, text=True, cwd=REPO)
    if ok and r.returncode != 0:
        raise AssertionError(f"airgun {' '.join(args)} failed: {r.stderr}")
    return r


def cli_json(*args: str) -> dict:
    return json.loads(run_cli("shot", "--json", *args).stdout)


@pytest.fixture
def repo() -> pathlib.Path:
    return REPO
