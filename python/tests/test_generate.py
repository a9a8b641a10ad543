"""Scene.generate / cfgen.generate against `cfgen generate` on the same build, byte for byte."""

import json

import cfgen
from conftest import B2D, EXAMPLES, cli_jsonl


def test_scene_generate_equals_cli(example_files, tmp_path):
    for f in example_files:
        scene = cfgen.Scene.load(f)
        out = tmp_path / "one.jsonl"
        assert scene.generate(as_json=True) == cli_jsonl("generate", f, "-o", out)
        assert scene.generate() == [json.loads(l) for l in out.read_text().splitlines()]


def test_options_equal_cli_flags(tmp_path):
    f = str(EXAMPLES / "lane_change_traffic.json")
    scene = cfgen.Scene.load(f)
    out = tmp_path / "o.jsonl"
    assert scene.generate(all_classes=True, as_json=True) == cli_jsonl("generate", f, "--all-classes", "-o", out)
    assert scene.generate(classes=["stop", 2], as_json=True) == \
        cli_jsonl("generate", f, "--classes", "stop", "2", "-o", out)
    assert scene.generate(include_reference=False, as_json=True) == \
        cli_jsonl("generate", f, "--no-reference", "-o", out)
    th = tmp_path / "th.json"
    th.write_text(json.dumps({"ttc": {"min_ttc_s": 2.5}}))
    assert scene.generate(thresholds=th, as_json=True) == cli_jsonl("generate", f, "--thresholds", th, "-o", out)


def test_many_scenes_any_jobs_equal_cli(example_files, tmp_path):
    scenes = cfgen.load_scenes(EXAMPLES)
    assert [s.file for s in scenes] == example_files
    want = cli_jsonl("generate", EXAMPLES, "-o", tmp_path / "all.jsonl")
    for jobs in (1, 2, 5):
        assert cfgen.generate(scenes, jobs=jobs, as_json=True) == want


def test_bench2drive_generate_equals_cli(tmp_path):
    clip, town = B2D / "Synthetic_Town99_Route7_Weather3", B2D / "Town99.xodr"
    scenes = cfgen.load_bench2drive(clip, maps=[town])
    assert len(scenes) == 5 and all(s.source == "bench2drive" for s in scenes)
    want = cli_jsonl("generate", "--bench2drive", clip, "--map", town, "-o", tmp_path / "b2d.jsonl")
    assert cfgen.generate(scenes, as_json=True, jobs=2) == want


def test_unknown_class_is_a_diagnostic():
    scene = cfgen.Scene.load(EXAMPLES / "red_light.json")
    try:
        scene.generate(classes=["fly"])
    except cfgen.DiagnosticError as e:
        assert "unknown class 'fly'" in str(e)
    else:
        raise AssertionError("no DiagnosticError")
