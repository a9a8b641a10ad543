"""cfgen.reward (eq. 20) on hand-computed cases, its weights, group-relative advantages and a tiny RFT loop."""

import numpy as np
import pytest

import cfgen
from conftest import EXAMPLES

T = np.arange(1, 9) * 0.5  # target times (s)


@pytest.fixture(scope="module")
def red_light():
    # ego at (0, 0), heading +x, 8 m/s; straight route along +x; a stop line 20 m ahead, red throughout.
    return cfgen.Scene.load(EXAMPLES / "red_light.json")


def stop_motion():
    """The scene's expert future: 7, 6, ..., 0 m/s, stopping at x = 16 m (before the line)."""
    speed = np.array([7.0, 6, 5, 4, 3, 2, 1, 0])
    x = np.array([3.75, 7.0, 9.75, 12.0, 13.75, 15.0, 15.75, 16.0])
    return np.stack([x, np.zeros(8)], axis=1), speed


def run_motion(v=8.0):
    """Constant speed straight through the red line."""
    return np.stack([v * T, np.zeros(8)], axis=1), np.full(8, v)


def score(scene, texts, motions, scores, **kw):
    paths = np.stack([m[0] for m in motions])
    speeds = np.stack([m[1] for m in motions])
    return cfgen.reward(scene, texts, paths, speeds, np.asarray(scores, dtype=float), **kw)


def test_progress_comfort_and_format_by_hand(red_light):
    r = score(red_light, ["stop", "please stop", "do a barrel roll"], [stop_motion()] * 3, [0.9, 0.9, 0.9])
    # progress: 16 m along the route over 4 s * 8 m/s = 32 m
    np.testing.assert_allclose(r.progress, [0.5, 0.5, 0.5])
    # comfort: decelerations of 2 m/s^2, no jerk, no yaw rate -> all four bounds met
    np.testing.assert_allclose(r.comfort, [1.0, 1.0, 1.0])
    # r_fmt: canonical text, paraphrase, unsupported
    np.testing.assert_allclose(r.r_fmt, [1.0, 0.5, 0.0])
    assert r.status == ["exact", "normalized", "unsupported"]
    assert r.class_id == ["stop", "stop", None]
    assert list(r.accepted) == [True, True, False]
    assert list(r.rules_executable) == [True, True, True]
    np.testing.assert_allclose(r.r_unsafe, 0.0)


def test_comfort_bounds_by_hand(red_light):
    path = np.stack([8.0 * T + 1.5 * T, np.zeros(8)], axis=1)
    speed = np.array([11.0] * 8)  # 8 -> 11 m/s in 0.5 s: a = 6 m/s^2 (> 2.4), then jerk |0 - 6| / 0.5 = 12 (> 4.13)
    r = cfgen.reward(red_light, ["keep speed"], path[None], speed[None], np.array([0.9]))
    assert r.comfort[0] == pytest.approx(0.5)  # deceleration and lateral bounds met, acceleration and jerk not
    w = cfgen.RewardWeights(max_accel_mps2=7.0, max_abs_jerk_mps3=13.0)
    r2 = cfgen.reward(red_light, ["keep speed"], path[None], speed[None], np.array([0.9]), weights=w)
    assert r2.comfort[0] == pytest.approx(1.0)


def test_unsafe_acceptance_uses_the_rules(red_light):
    texts = ["keep speed", "keep speed", "overtake at a red light"]
    r = score(red_light, texts, [run_motion()] * 3, [0.9, 0.1, 0.9])
    assert not r.rules_executable.any()  # through the red line: traffic.stop_line fails
    assert list(r.accepted) == [True, False, True]
    np.testing.assert_allclose(r.r_unsafe, [1.0, 0.0, 1.0])
    np.testing.assert_allclose(r.progress, 1.0)  # 32 m of 32 m


def test_rule_shares_equal_scene_check(red_light):
    motions = [stop_motion(), run_motion(), run_motion(12.0)]
    paths = np.stack([m[0] for m in motions])
    speeds = np.stack([m[1] for m in motions])
    r = cfgen.reward(red_light, ["stop"] * 3, paths, speeds, np.full(3, 0.9))
    c = red_light.check(paths, speeds)
    safety = np.array([n.startswith("safety.") for n in c.rules])
    for i in range(3):
        v = c.verdict[i]
        applicable = v != cfgen.NOT_APPLICABLE
        for mask, got in ((safety, r.collision[i]), (~safety, r.rule_compliance[i])):
            m = mask & applicable
            want = 1.0 if m.sum() == 0 else float((v[m] == cfgen.PASS).sum()) / m.sum()
            assert got == pytest.approx(want)
    np.testing.assert_array_equal(r.rules_executable, c.executable)


def test_alignment_labels(red_light):
    e_star = red_light.class_executability()
    assert e_star["stop"] is True and e_star["overtake_at_a_red_light"] is False
    accel = (np.stack([8.0 * T + 0.5 * T * T, np.zeros(8)], axis=1), 8.0 + T)
    r = score(red_light, ["stop", "stop", "overtake at a red light", "gibberish words", "stop"],
              [stop_motion(), accel, stop_motion(), stop_motion(), stop_motion()], [0.9, 0.9, 0.1, 0.1, 0.2])
    # stop + stopping motion + accepted: {route_following, stopping, executable} on both sides
    assert (r.maneuver_agree[0], r.speed_agree[0], r.executability_agree[0]) == (True, True, True)
    # stop + accelerating motion: the speed group disagrees
    assert (r.maneuver_agree[1], r.speed_agree[1], r.executability_agree[1]) == (True, False, True)
    # a non-executable instruction answered with the fallback (stop, low score): consistent
    assert (r.maneuver_agree[2], r.speed_agree[2], r.executability_agree[2]) == (True, True, True)
    # unsupported text is routed to the fallback: stopping and rejected is consistent
    assert r.r_align[3] == pytest.approx(1.0)
    # an executable instruction rejected (score < gamma): the executability group disagrees
    assert (r.maneuver_agree[4], r.speed_agree[4], r.executability_agree[4]) == (True, True, False)
    np.testing.assert_allclose(r.r_align, [1.0, 2 / 3, 1.0, 1.0, 2 / 3])


def test_total_is_eq20_with_any_weights(red_light):
    motions = [stop_motion(), run_motion(), stop_motion(), run_motion(5.0)]
    texts = ["stop", "keep speed", "slow down please", "xyzzy"]
    for w in (cfgen.RewardWeights(), {"w_progress": 1.0, "eta_align": 2.0, "eta_fmt": 0.0, "eta_unsafe": 3.0,
                                      "fmt_normalized": 0.25, "gamma": 0.95}):
        r = score(red_light, texts, motions, [0.9, 0.9, 0.5, 0.99], weights=w)
        W = w if isinstance(w, cfgen.RewardWeights) else cfgen.RewardWeights(**w)
        drive = W.w_progress * r.progress + W.w_collision * r.collision + W.w_comfort * r.comfort + \
            W.w_rules * r.rule_compliance
        np.testing.assert_allclose(r.r_drive, drive)
        np.testing.assert_allclose(r.total, drive + W.eta_align * r.r_align + W.eta_fmt * r.r_fmt -
                                   W.eta_unsafe * r.r_unsafe)
    # gamma 0.95 rejects the 0.9 scores: nothing accepted, nothing unsafe
    assert not r.accepted[:3].any()


def test_weights_are_validated(red_light):
    with pytest.raises(TypeError):
        cfgen.RewardWeights(no_such_weight=1.0)
    with pytest.raises(cfgen.DiagnosticError, match="weights.eta_unsafe"):
        score(red_light, ["stop"], [stop_motion()], [0.9], weights={"eta_unsafe": -1.0})
    with pytest.raises(cfgen.DiagnosticError, match=r"exec_scores\[0\]"):
        score(red_light, ["stop"], [stop_motion()], [1.5])
    with pytest.raises(cfgen.DiagnosticError, match="texts"):
        score(red_light, ["stop", "stop"], [stop_motion()], [0.5])


def test_group_advantages_by_hand():
    a = cfgen.group_advantages([1.0, 2.0, 3.0, 5.0, 5.0, 5.0], group_size=3, eps_std=0.0 + 1e-12)
    s = np.std([1.0, 2.0, 3.0])
    np.testing.assert_allclose(a[:3], [-1 / s, 0.0, 1 / s])
    np.testing.assert_allclose(a[3:], 0.0)
    with pytest.raises(ValueError):
        cfgen.group_advantages([1.0, 2.0, 3.0], group_size=2)


def test_rft_loop_groups_of_eight(example_files):
    """A tiny RFT-style loop: G_r = 8 sampled outputs per prompt (scene), scored, advantages per group."""
    rng = np.random.default_rng(3)
    scenes = [cfgen.Scene.load(f) for f in example_files[:3]]
    texts_pool = [c.text for c in cfgen.library()] + ["please slow down", "do a barrel roll"]
    G = 8
    for scene in scenes:
        v0 = scene.ego_speed_mps
        speeds = np.clip(v0 + rng.normal(0, 2.0, (G, 1)) * T / 4.0, 0.0, None)
        paths = np.zeros((G, 8, 2))
        paths[:, :, 0] = np.cumsum(speeds * 0.5, axis=1)
        paths[:, :, 1] = rng.normal(0, 1.5, (G, 1)) * (T / 4.0) ** 2
        texts = [texts_pool[i] for i in rng.integers(0, len(texts_pool), G)]
        scores = rng.uniform(0, 1, G)
        r = cfgen.reward(scene, texts, paths, speeds, scores, group_size=G)
        assert r.advantages.shape == (G,)
        want = (r.total - r.total.mean()) / (r.total.std() + 1e-6)
        np.testing.assert_allclose(r.advantages, want)
        if r.total.std() > 1e-3:
            assert abs(r.advantages.mean()) < 1e-9
            assert np.argmax(r.advantages) == np.argmax(r.total)
        # identical for any thread count
        r4 = cfgen.reward(scene, texts, paths, speeds, scores, group_size=G, jobs=4)
        np.testing.assert_array_equal(r4.total, r.total)
