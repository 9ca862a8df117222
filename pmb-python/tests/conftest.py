"""Helpers: the repository's Rust `pmb` command (the reference the package must agree with)
and a comparison of JSON values to a relative tolerance."""

from __future__ import annotations

import json
import math
import os
import shutil
import subprocess
from pathlib import Path

import pytest

ROOT = Path(__file__).resolve().parents[2]


def _build_cli() -> Path:
    """`PMB_CLI` if set, else the workspace's debug `pmb` after `cargo build --bin pmb` (a
    no-op right after `cargo test --workspace`; it rebuilds a stale binary)."""
    given = os.environ.get("PMB_CLI")
    if given:
        return Path(given)
    cargo = shutil.which("cargo")
    if cargo is None:
        pytest.exit("the tests compare with the Rust CLI: need cargo on PATH or PMB_CLI", 2)
    manifest = str(ROOT / "Cargo.toml")
    subprocess.run(
        [cargo, "build", "--quiet", "--bin", "pmb", "--manifest-path", manifest], check=True
    )
    meta = subprocess.run(
        [cargo, "metadata", "--format-version", "1", "--no-deps", "--manifest-path", manifest],
        check=True,
        capture_output=True,
        text=True,
    )
    return Path(json.loads(meta.stdout)["target_directory"]) / "debug" / "pmb"


@pytest.fixture(scope="session")
def cli_path() -> Path:
    return _build_cli()


class Cli:
    def __init__(self, path: Path):
        self.path = path

    def run(self, *args: str) -> subprocess.CompletedProcess:
        return subprocess.run([str(self.path), *args], capture_output=True, text=True)

    def json(self, *args: str):
        """The command's JSON on stdout (the value, or the error object) and its exit code."""
        out = self.run(*args, "--json")
        assert out.stdout, f"pmb {args}: no JSON (stderr: {out.stderr})"
        return json.loads(out.stdout), out.returncode

    def ok(self, *args: str):
        value, code = self.json(*args)
        assert code == 0, f"pmb {args}: exit {code}: {value}"
        return value

    def error(self, *args: str) -> dict:
        """The error object of a failing command: kind, message, t_s."""
        value, code = self.json(*args)
        assert code != 0, f"pmb {args} succeeded: {value}"
        return value["error"]


@pytest.fixture(scope="session")
def cli(cli_path: Path) -> Cli:
    return Cli(cli_path)


def assert_close(ours, theirs, rel: float = 1e-12, path: str = "") -> None:
    """Equal JSON values, numbers to `rel` relative (exact zero only to zero)."""
    if isinstance(theirs, dict):
        assert isinstance(ours, dict), f"{path}: {ours!r} is not an object"
        assert sorted(ours) == sorted(theirs), f"{path}: keys {sorted(ours)} != {sorted(theirs)}"
        for k in theirs:
            assert_close(ours[k], theirs[k], rel, f"{path}.{k}")
    elif isinstance(theirs, list):
        assert isinstance(ours, list) and len(ours) == len(theirs), f"{path}: {ours!r}"
        for i, (a, b) in enumerate(zip(ours, theirs)):
            assert_close(a, b, rel, f"{path}[{i}]")
    elif isinstance(theirs, bool) or theirs is None or isinstance(theirs, str):
        assert ours == theirs and type(ours) is type(theirs), f"{path}: {ours!r} != {theirs!r}"
    elif isinstance(theirs, (int, float)):
        assert type(ours) is type(theirs), f"{path}: {type(ours)} != {type(theirs)}"
        assert math.isclose(ours, theirs, rel_tol=rel, abs_tol=0.0), (
            f"{path}: {ours!r} != {theirs!r} (rel {rel})"
        )
    else:
        raise AssertionError(f"{path}: unexpected JSON value {theirs!r}")
