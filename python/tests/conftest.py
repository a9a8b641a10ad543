"""Shared fixtures of the Python package tests: the cfgen CLI of the same build ($CFGEN_CLI, set by ctest)
and the repository ($CF_REPO_DIR). Equality tests compare with the CLI run now, never with stored output."""

import json
import os
import subprocess
from pathlib import Path

import pytest

REPO = Path(os.environ.get("CF_REPO_DIR", Path(__file__).resolve().parents[2]))
EXAMPLES = REPO / "examples" / "scenes"
B2D = REPO / "tests" / "data" / "bench2drive"
BAD = REPO / "tests" / "data" / "bad"


def cli_path() -> str:
    p = os.environ.get("CFGEN_CLI", str(REPO / "build" / "cli" / "cfgen"))
    if not os.path.exists(p):
        pytest.fail(f"the cfgen CLI is not built at {p} (set CFGEN_CLI)")
    return p


def run_cli(*args, check=True) -> subprocess.CompletedProcess:
    r = subprocess.run([cli_path(), *map(str, args)], capture_output=True, text=True)
    if check and r.returncode != 0:
        raise AssertionError(f"cfgen {' '.join(map(str, args))} exited {r.returncode}:\n{r.stderr}")
    return r


def cli_jsonl(*args) -> list:
    """Lines of the JSONL file `cfgen generate ... -o OUT` writes (OUT is the last argument)."""
    run_cli(*args)
    return Path(args[-1]).read_text().splitlines()


@pytest.fixture(scope="session")
def example_files():
    files = sorted(str(p) for p in EXAMPLES.glob("*.json"))
    assert len(files) >= 5
    return files


@pytest.fixture(scope="session")
def cli():
    return run_cli


def write_trajectory(path, traj: dict) -> None:
    """A cfgen.trajectory file (world frame) from Scene.checked_trajectory's dict; repr() of a float reads
    back as the same double, so the CLI checks exactly the same trajectory."""
    doc = {"format": "cfgen.trajectory", "version": 1, "frame": "world",
           "t_us": [int(t) for t in traj["t_us"]],
           "poses": [[float(v) for v in p] for p in traj["poses"]],
           "speed_mps": [float(v) for v in traj["speed_mps"]]}
    Path(path).write_text(json.dumps(doc))
