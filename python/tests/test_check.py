"""Scene.check: equality with `cfgen check` and with the verdicts `cfgen generate` records, determinism
across `jobs`, and bad input as DiagnosticError."""

import json
import math

import numpy as np
import pytest

import cfgen
from conftest import EXAMPLES, run_cli, write_trajectory

T = np.arange(1, 9) * 0.5
VERDICT = {"pass": cfgen.PASS, "fail": cfgen.FAIL, "not_applicable": cfgen.NOT_APPLICABLE, "warn": cfgen.WARN}


def candidates(v0, n, seed):
    rng = np.random.default_rng(seed)
    v = np.clip(v0 + rng.normal(0, 3, (n, 1)) * T / 4, 0, None)
    paths = np.zeros((n, 8, 2))
    paths[:, :, 0] = np.cumsum(v * 0.5, axis=1)
    paths[:, :, 1] = rng.uniform(-4, 4, (n, 1)) * np.minimum(T / 3, 1) ** 2
    return paths, np.broadcast_to(v, (n, 8)).copy()


def cli_check(scene_file, traj, tmp_path, target_lane=None):
    tf = tmp_path / "traj.json"
    write_trajectory(tf, traj)
    args = ["check", scene_file, "--trajectory", tf, "--json"]
    if target_lane:
        args += ["--target-lane", target_lane]
    return json.loads(run_cli(*args).stdout)


def assert_row_equals_cli(res, i, cli):
    assert res.rules == [r["rule"] for r in cli["results"]]
    assert bool(res.executable[i]) == cli["executable"]
    for j, r in enumerate(cli["results"]):
        want = cfgen.ERROR if r["internal_error"] else VERDICT[r["verdict"]]
        assert res.verdict[i, j] == want, r["rule"]
        measured = math.inf if r["measured"] is None else r["measured"]
        assert res.measured[i, j] == measured, r["rule"]
        assert res.threshold[i, j] == r["threshold"], r["rule"]
        fv = r["first_violation_us"]
        if fv is None:
            assert math.isnan(res.first_violation_s[i, j])
        else:
            assert res.first_violation_s[i, j] == fv * 1e-6


@pytest.mark.parametrize("name", ["red_light", "lane_change_traffic", "pedestrian_crosswalk"])
def test_equals_cfgen_check(name, tmp_path):
    f = str(EXAMPLES / f"{name}.json")
    scene = cfgen.Scene.load(f)
    paths, speeds = candidates(scene.ego_speed_mps, 6, seed=len(name))
    res = scene.check(paths, speeds)
    assert res.verdict.shape == (6, len(res.rules)) and res.executable.dtype == bool
    for i in range(6):
        traj = scene.checked_trajectory(paths[i], speeds[i])
        assert_row_equals_cli(res, i, cli_check(f, traj, tmp_path))


def test_equals_cfgen_check_with_target_lane_and_yaws(tmp_path):
    f = str(EXAMPLES / "lane_change_traffic.json")
    scene = cfgen.Scene.load(f)
    paths, speeds = candidates(scene.ego_speed_mps, 3, seed=5)
    yaws = np.tile(np.linspace(0.0, 0.2, 8), (3, 1))
    lane = scene.lane_ids[0]
    res = scene.check(paths, speeds, yaws=yaws, target_lane=[lane, None, lane])
    for i, tl in enumerate([lane, None, lane]):
        traj = scene.checked_trajectory(paths[i], speeds[i], yaws[i])
        assert_row_equals_cli(res, i, cli_check(f, traj, tmp_path, tl))


def test_reproduces_the_verdicts_generate_records(example_files):
    """Checking each tuple's recorded candidate gives the rule results recorded in the tuple."""
    for f in example_files:
        scene = cfgen.Scene.load(f)
        for t in scene.generate(all_classes=True):
            c = t["candidate"]
            res = scene.check(np.array([c["path"]]), np.array([c["speed"]]), yaws=np.array([c["yaw"]]),
                              target_lane=c.get("target_lane_id"))
            assert res.rules == [r["rule"] for r in t["rules"]]
            for j, r in enumerate(t["rules"]):
                assert res.verdict[0, j] == (cfgen.ERROR if r["internal_error"] else VERDICT[r["verdict"]])
                assert res.measured[0, j] == (math.inf if r["measured"] is None else r["measured"])
            if t["origin"] == "counterfactual":
                assert bool(res.executable[0]) == t["executable"]


def test_identical_for_any_jobs():
    scene = cfgen.Scene.load(EXAMPLES / "multi_lane_leader.json")
    paths, speeds = candidates(scene.ego_speed_mps, 101, seed=1)
    base = scene.check(paths, speeds, jobs=1)
    assert 0 < base.executable.sum() < 101  # a mix of verdicts
    for jobs in (2, 3, 8, 0):
        r = scene.check(paths, speeds, jobs=jobs)
        for k in ("executable", "verdict", "measured", "threshold", "first_violation_s", "earliest_violation_s"):
            np.testing.assert_array_equal(getattr(r, k), getattr(base, k), err_msg=f"{k}, jobs={jobs}")


def test_rule_names_come_from_the_registry():
    scene = cfgen.Scene.load(EXAMPLES / "red_light.json")
    names = scene.rule_names()
    assert names == sorted(names) and len(names) >= 8
    assert scene.rule_names(rules="safety.") == [n for n in names if n.startswith("safety.")]
    paths, speeds = candidates(8.0, 2, seed=2)
    r = scene.check(paths, speeds, rules=["safety.", "traffic.stop_line"])
    assert r.rules == [n for n in names if n.startswith("safety.") or n == "traffic.stop_line"]
    assert r.failed(0) == [n for n, v in zip(r.rules, r.verdict[0]) if v in (cfgen.FAIL, cfgen.ERROR)]
    first = np.where(np.isnan(r.first_violation_s), np.inf, r.first_violation_s).min(axis=1)
    np.testing.assert_array_equal(np.where(np.isinf(first), np.nan, first), r.earliest_violation_s)


def test_thresholds_change_the_verdict(tmp_path):
    scene = cfgen.Scene.load(EXAMPLES / "red_light.json")
    path = np.stack([8.0 * T, np.zeros(8)], axis=1)[None]
    speed = np.full((1, 8), 8.0)
    default = scene.check(path, speed)
    f = tmp_path / "t.json"
    f.write_text(json.dumps({"clearance": {"min_clearance_m": 0.75}}))
    t = cfgen.Thresholds.load(f)
    assert t.digest != cfgen.Thresholds().digest and t.file == str(f)
    r = scene.check(path, speed, thresholds=f)
    j = r.column("safety.clearance")
    assert r.threshold[0, j] == 0.75 and default.threshold[0, j] == 0.5
    assert r.thresholds_digest == t.digest


def test_bad_input_raises_diagnostics():
    scene = cfgen.Scene.load(EXAMPLES / "red_light.json")
    paths, speeds = candidates(8.0, 4, seed=3)
    bad = paths.copy()
    bad[2, 7, 1] = np.nan
    with pytest.raises(cfgen.DiagnosticError) as e:
        scene.check(bad, speeds)
    assert str(e.value) == "<input>: paths[2][7][1]: not a finite number"
    assert e.value.diagnostics[0].field == "paths[2][7][1]"
    with pytest.raises(cfgen.DiagnosticError, match=r"paths: expected an array of shape \(N, 8, 2\), got shape \(4, 8\)"):
        scene.check(speeds, speeds)
    with pytest.raises(cfgen.DiagnosticError, match=r"speeds: expected an array of shape \(4, 8\)"):
        scene.check(paths, speeds[:3])
    with pytest.raises(cfgen.DiagnosticError, match="no lane 'nope' in scene red_light"):
        scene.check(paths, speeds, target_lane="nope")
    with pytest.raises(cfgen.DiagnosticError, match="--rules"):
        scene.check(paths, speeds, rules=["no.such_rule"])
    with pytest.raises(cfgen.DiagnosticError, match="thresholds"):
        scene.check(paths, speeds, thresholds=str(EXAMPLES / "no_such_thresholds.json"))
    with pytest.raises(TypeError):
        scene.check(paths, speeds, thresholds=42)
    assert scene.check(paths[:0], speeds[:0]).verdict.shape == (0, len(scene.rule_names()))


def test_track_equals_cfgen_check_track_and_blocks_untrackable_motion(tmp_path):
    """check(track=True) checks what the embedded tracker drives, as `cfgen check --track` (verdicts, measured
    values and tracking errors equal), with tracking.blocking = 1; a 2.5 m sideways step within 0.5 s
    cannot be tracked within 0.5 m."""
    f = str(EXAMPLES / "multi_lane_leader.json")
    scene = cfgen.Scene.load(f)
    paths, speeds = candidates(scene.ego_speed_mps, 4, seed=3)
    step = np.stack([scene.ego_speed_mps * T, np.where(T > 1.75, 2.5, 0.0)], axis=1)
    paths = np.concatenate([paths, step[None]])
    speeds = np.concatenate([speeds, np.full((1, 8), scene.ego_speed_mps)])
    yaws = np.zeros((5, 8))
    res = scene.check(paths, speeds, yaws=yaws, track=True)
    plain = scene.check(paths, speeds, yaws=yaws)
    assert plain.tracking_lateral_error_m is None and res.tracking_lateral_error_m.shape == (5,)
    assert res.thresholds_digest != plain.thresholds_digest
    col = res.column("kinematics.tracking")
    assert res.tracking_lateral_error_m[4] > 0.5 and res.verdict[4, col] == cfgen.FAIL and not res.executable[4]
    assert plain.verdict[4, col] == cfgen.WARN  # informative without track
    for i in range(5):
        tf = tmp_path / "traj.json"
        write_trajectory(tf, scene.checked_trajectory(paths[i], speeds[i], yaws[i]))
        cli = json.loads(run_cli("check", f, "--trajectory", tf, "--json", "--track").stdout)
        assert_row_equals_cli(res, i, cli)
        assert res.tracking_lateral_error_m[i] == cli["tracking"]["max_lateral_error_m"]
        assert res.tracking_longitudinal_error_m[i] == cli["tracking"]["max_longitudinal_error_m"]
    again = scene.check(paths, speeds, yaws=yaws, track=True, jobs=2)
    np.testing.assert_array_equal(again.measured, res.measured)
    np.testing.assert_array_equal(again.tracking_lateral_error_m, res.tracking_lateral_error_m)
