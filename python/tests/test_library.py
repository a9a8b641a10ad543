"""cfgen.library / cfgen.normalize against `cfgen library --json` / `cfgen normalize --json`."""

import json

import cfgen
import pytest

from conftest import run_cli

TEXTS = ["follow the route", "Please slow down.", "switch to the left lane", "turn left or turn right",
         "do a barrel roll", "", "merge right with deceleration", "change lanes to the left and yield",
         "Stop and wait", "overtake at a red light"]


def test_library_matches_cli():
    cli = json.loads(run_cli("library", "--json").stdout)
    classes = cli["classes"] if isinstance(cli, dict) else cli
    lib = cfgen.library()
    assert len(lib) == len(classes) == 30
    for c, d in zip(lib, classes):
        assert (c.number, c.id, c.text, c.group) == (d["number"], d["id"], d["text"], d["group"])


def test_find_class_by_id_number_and_text():
    c = cfgen.find_class("stop")
    assert c is not None and c.text == "stop"
    assert cfgen.find_class(c.number).id == "stop"
    assert cfgen.find_class("stop").iac["speed"] == "stopping_waiting"
    assert cfgen.find_class("no_such_class") is None
    assert cfgen.find_class(31) is None
    assert sum(not c.executable_class for c in cfgen.library()) == 6


def test_normalize_matches_cli():
    cli = json.loads(run_cli("normalize", "--json", *TEXTS).stdout)
    results = cli["results"] if isinstance(cli, dict) else cli
    ours = cfgen.normalize(TEXTS)
    assert len(results) == len(ours) == len(TEXTS)
    for r, n in zip(results, ours):
        assert n.status == r["status"]
        assert n.class_id == r.get("class_id")
        assert n.normalized_text == r.get("normalized_text", n.normalized_text)


def test_normalize_single_text_and_statuses():
    assert cfgen.normalize("follow the route").status == "exact"
    n = cfgen.normalize("switch to the left lane")
    assert n.status == "normalized" and n.is_matched and n.class_id == "change_to_the_left_lane"
    a = cfgen.normalize("turn left or turn right")
    assert a.status == "ambiguous" and not a.is_matched and len(a.candidates) >= 2
    assert cfgen.normalize("do a barrel roll").status == "unsupported"


def test_normalize_rejects_non_strings():
    with pytest.raises(TypeError):
        cfgen.normalize([1, 2])
