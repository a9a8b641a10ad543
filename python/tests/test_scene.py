"""Scenes: loading native files, directories and Bench2Drive clips; bad input as DiagnosticError carrying
the CLI's diagnostics (never a crash of the interpreter)."""

import json
import shutil

import numpy as np
import pytest

import cfgen
from conftest import B2D, BAD, EXAMPLES, run_cli


def test_load_native_scene():
    s = cfgen.Scene.load(EXAMPLES / "red_light.json")
    assert s.id == "red_light" and s.source == "native" and s.file.endswith("red_light.json")
    assert s.ego_pose == (0.0, 0.0, 0.0) and s.ego_speed_mps == 8.0
    assert len(s.lane_ids) > 0 and len(s.agent_ids) > 0
    again = cfgen.Scene.from_json(s.to_json(), "copy.json")
    assert again.to_json() == s.to_json()


def test_load_scenes_expands_like_the_cli(tmp_path):
    sub = tmp_path / "b" / "c"
    sub.mkdir(parents=True)
    shutil.copy(EXAMPLES / "red_light.json", sub / "z.json")
    shutil.copy(EXAMPLES / "blocked_lane.json", tmp_path / "a.json")
    (tmp_path / "notes.txt").write_text("not a scene")
    scenes = cfgen.load_scenes([tmp_path, EXAMPLES / "intersection_turn.json"], jobs=2)
    assert [s.id for s in scenes] == ["blocked_lane", "red_light", "intersection_turn"]


@pytest.mark.parametrize("bad", sorted(p.name for p in BAD.glob("*.json")))
def test_bad_scene_raises_the_cli_diagnostics(bad):
    f = BAD / bad
    cli = run_cli("validate", f, check=False)
    assert cli.returncode == 1
    with pytest.raises(cfgen.DiagnosticError) as e:
        cfgen.Scene.load(f)
    assert isinstance(e.value, ValueError)
    lines = str(e.value).splitlines()
    assert lines and all(line in cli.stderr + cli.stdout for line in lines)
    d = e.value.diagnostics[0]
    assert d.file == str(f) and d.severity == "error" and str(d) == lines[0]


def test_syntax_error_has_line_and_column():
    with pytest.raises(cfgen.DiagnosticError) as e:
        cfgen.Scene.from_json('{"format": "cfgen.scene",\n  "version": 1,\n  oops}', "mine.json")
    d = e.value.diagnostics[0]
    assert d.file == "mine.json" and d.line == 3 and d.column > 0
    assert str(e.value).startswith("mine.json:3:")


def test_load_scenes_reports_every_bad_file_and_returns_nothing(tmp_path):
    for name in ("wrong_type.json", "unknown_key.json"):
        shutil.copy(BAD / name, tmp_path / name)
    shutil.copy(EXAMPLES / "red_light.json", tmp_path / "good.json")
    with pytest.raises(cfgen.DiagnosticError) as e:
        cfgen.load_scenes(tmp_path)
    files = {d.file for d in e.value.diagnostics}
    assert files == {str(tmp_path / "wrong_type.json"), str(tmp_path / "unknown_key.json")}
    with pytest.raises(cfgen.DiagnosticError, match="no such file or directory"):
        cfgen.load_scenes(tmp_path / "missing")


def test_bench2drive_clip_with_map():
    scenes = cfgen.load_bench2drive([B2D / "Synthetic_Town99_Route7_Weather3"], maps=B2D / "Town99.xodr")
    assert len(scenes) == 5
    assert len(scenes[0].lane_ids) > 0  # the cropped town map
    assert scenes[0].sensors and scenes[0].sensors[0]["channel"] == "rgb_front"
    # the same as `cfgen convert` writes
    every = cfgen.load_bench2drive(B2D / "Synthetic_Town99_Route7_Weather3", maps=[B2D / "Town99.xodr"], every=5)
    assert [s.id for s in every] == [scenes[0].id]


def test_bench2drive_bad_frames(tmp_path):
    clip = B2D / "Bad_Town99_Route8_Weather1"
    cli = run_cli("convert", "--bench2drive", clip, "--map", B2D / "Town99.xodr", "-o", tmp_path / "out",
                  check=False)
    with pytest.raises(cfgen.DiagnosticError) as e:
        cfgen.load_bench2drive(clip, maps=B2D / "Town99.xodr")
    assert e.value.diagnostics and all(str(clip) in d.file for d in e.value.diagnostics)
    assert all(str(d) in cli.stderr for d in e.value.diagnostics)
    kept = cfgen.load_bench2drive(clip, maps=B2D / "Town99.xodr", skip_invalid=True, allow_partial=True)
    assert all(isinstance(s, cfgen.Scene) for s in kept)
    with pytest.raises(cfgen.DiagnosticError, match="not a Bench2Drive clip"):
        cfgen.load_bench2drive(tmp_path)
    with pytest.raises(cfgen.DiagnosticError):
        cfgen.load_bench2drive(B2D / "Synthetic_Town99_Route7_Weather3", maps=tmp_path / "nope.xodr")


def test_never_crashes_on_odd_arguments():
    s = cfgen.Scene.load(EXAMPLES / "red_light.json")
    with pytest.raises((TypeError, ValueError)):
        s.check("not an array", np.zeros((1, 8)))
    with pytest.raises((TypeError, ValueError)):
        s.check(np.zeros((1, 8, 2)), np.zeros((1, 8)), target_lane=[1])
    with pytest.raises(cfgen.DiagnosticError):
        cfgen.Scene.from_json("", "empty.json")
    with pytest.raises(cfgen.DiagnosticError):
        cfgen.Thresholds.from_json(json.dumps({"no_such_rule": {}}), "t.json")
