"""Shared fixtures: the repository, the `spindle` binary built from the same sources
(the reference the bindings must equal to the bit), and a runner for it."""

import json
import os
import subprocess
from pathlib import Path

import pytest

REPO = Path(__file__).resolve().parents[3]
DATA = REPO / "data"


def spindle_bin() -> Path:
    """`$SPINDLE_BIN`, else target/debug/spindle (built by `cargo test --workspace` or
    `cargo build -p spindle-cli`, the profile the wheel is built in)."""
    env = os.environ.get("SPINDLE_BIN")
    return Path(env) if env else REPO / "target" / "debug" / "spindle"


@pytest.fixture(scope="session")
def cli():
    exe = spindle_bin()
    if not exe.is_file():
        pytest.fail(f"{exe}: the spindle binary is missing; run `cargo build -p spindle-cli` or set SPINDLE_BIN")

    def run(*args, check=True, cwd=None):
        p = subprocess.run([str(exe), *map(str, args)], capture_output=True, text=True, cwd=cwd or REPO)
        if check and p.returncode != 0:
            raise AssertionError(f"spindle {' '.join(map(str, args))} failed: {p.stderr}")
        return p

    return run


@pytest.fixture(scope="session")
def cli_json(cli):
    def run(*args):
        return json.loads(cli(*args).stdout)

    return run


def same_message(py_msg: str, cli_msg: str) -> bool:
    """Whether a Python error message is the command line's (which cuts messages over
    400 bytes with "...")."""
    if cli_msg.endswith("...") and len(cli_msg) >= 400:
        return py_msg.startswith(cli_msg[:-3])
    return py_msg == cli_msg


def cli_error(proc) -> str:
    """The message of a failed `spindle` run (its `error: ...` line)."""
    assert proc.returncode != 0, proc.stdout
    lines = [l for l in proc.stderr.splitlines() if l.startswith("error: ")]
    assert lines, proc.stderr
    return lines[-1][len("error: "):]


@pytest.fixture(scope="session")
def outer_run(cli, tmp_path_factory):
    """`spindle simulate` of the outer-race case for 0.02 s: its output directory."""
    out = tmp_path_factory.mktemp("outer") / "run"
    cli("simulate", DATA / "cases" / "outer-1mm.toml", "--duration", "0.02", "--out", out, "--quiet")
    return out
