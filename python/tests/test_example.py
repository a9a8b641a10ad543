"""The training-loop example of docs/python.md runs (so that the documented loop cannot rot)."""

import subprocess
import sys

from conftest import EXAMPLES, REPO, run_cli


def test_train_loop_example_runs(tmp_path):
    run_cli("generate", EXAMPLES, "--format", "internvl", "-o", tmp_path / "ivl", "--num-shards", "2")
    r = subprocess.run([sys.executable, str(REPO / "python" / "examples" / "train_loop.py"), "--shards",
                        str(tmp_path / "ivl"), "--scenes", str(EXAMPLES), "--rft-steps", "1"],
                       capture_output=True, text=True)
    assert r.returncode == 0, r.stderr
    assert "SFT epoch 0: " in r.stdout and "RFT step 0: mean reward" in r.stdout
