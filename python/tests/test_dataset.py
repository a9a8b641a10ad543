"""cfgen.torch.ShardDataset over shards written by `cfgen generate --format internvl|webdataset` (and
`cfgen export`): a real DataLoader(num_workers=2) epoch sees every tuple id exactly once; ranks, shuffle,
manifest verification, decoded frames, collate."""

import collections
import json
import shutil
from pathlib import Path

import numpy as np
import pytest
import torch
from torch.utils.data import DataLoader

from cfgen.torch import ShardDataset, ShardError, collate
from conftest import EXAMPLES, REPO, run_cli


@pytest.fixture(scope="module")
def shards(tmp_path_factory):
    root = tmp_path_factory.mktemp("shards")
    run_cli("generate", EXAMPLES, "-o", root / "all.jsonl")
    tuples = [json.loads(l) for l in (root / "all.jsonl").read_text().splitlines()]
    for fmt in ("internvl", "webdataset"):
        run_cli("generate", EXAMPLES, "--format", fmt, "-o", root / fmt, "--num-shards", "3")
    return root, {t["tuple_id"]: t for t in tuples}


def epoch_ids(ds, workers=2, batch_size=4):
    ids = []
    for batch in DataLoader(ds, batch_size=batch_size, num_workers=workers, collate_fn=collate):
        assert batch["path"].shape[1:] == (8, 2) and batch["path"].dtype == torch.float32
        assert batch["speed"].shape[1:] == (8,) and batch["executable"].dtype == torch.bool
        ids.extend(batch["id"])
    return ids


@pytest.mark.parametrize("fmt", ["internvl", "webdataset"])
def test_dataloader_epoch_sees_every_tuple_once(shards, fmt):
    root, tuples = shards
    ds = ShardDataset(root / fmt)
    assert len(ds) == len(tuples)
    ids = epoch_ids(ds, workers=2)
    assert sorted(ids) == sorted(tuples) and len(ids) == len(set(ids))


@pytest.mark.parametrize("fmt", ["internvl", "webdataset"])
def test_samples_carry_the_tuple(shards, fmt):
    root, tuples = shards
    for s in ShardDataset(root / fmt):
        t = tuples[s["id"]]
        assert s["instruction"] == t["instruction"]["text"] and s["class_id"] == t["instruction"]["class_id"]
        assert s["prompt"].endswith(t["prompt"]) and s["scene_id"] == t["scene_id"]
        np.testing.assert_array_equal(s["path"].numpy(), np.array(t["path"], dtype=np.float32))
        np.testing.assert_array_equal(s["speed"].numpy(), np.array(t["speed"], dtype=np.float32))
        assert bool(s["executable"]) == t["executable"]


@pytest.mark.parametrize("split", ["shard", "sample", "auto"])
def test_ranks_and_workers_read_every_sample_once(shards, split):
    root, tuples = shards
    seen = collections.Counter()
    for rank in range(2):
        ds = ShardDataset(root / "webdataset", rank=rank, world_size=2, split=split)
        seen.update(epoch_ids(ds, workers=2, batch_size=3))
    assert set(seen) == set(tuples) and set(seen.values()) == {1}


def test_seeded_shuffle(shards):
    root, tuples = shards
    a = [s["id"] for s in ShardDataset(root / "internvl", shuffle=True, seed=7, shuffle_buffer=16)]
    b = [s["id"] for s in ShardDataset(root / "internvl", shuffle=True, seed=7, shuffle_buffer=16)]
    plain = [s["id"] for s in ShardDataset(root / "internvl")]
    assert a == b and sorted(a) == sorted(plain) and a != plain
    ds = ShardDataset(root / "internvl", shuffle=True, seed=7, shuffle_buffer=16)
    ds.set_epoch(1)
    c = [s["id"] for s in ds]
    assert sorted(c) == sorted(plain) and c != a
    # shuffled epochs with workers still see every tuple exactly once
    ds.set_epoch(2)
    ids = epoch_ids(ds, workers=2)
    assert sorted(ids) == sorted(tuples)


def test_manifest_verification(shards, tmp_path):
    root, _ = shards
    copy = tmp_path / "wds"
    shutil.copytree(root / "webdataset", copy)
    tar = sorted(copy.glob("*.tar"))[0]
    with open(tar, "ab") as f:
        f.write(b"\0" * 512)
    with pytest.raises(ShardError, match=tar.name):
        ShardDataset(copy)
    ShardDataset(copy, verify=None)  # explicitly unverified
    (copy / "cfgen-00001.manifest.json").unlink()
    with pytest.raises(ShardError, match=r"shards \[1\] of 3"):
        ShardDataset(copy, verify=None)
    with pytest.raises(ShardError, match="no shard manifests"):
        ShardDataset(tmp_path)


def test_plain_files_and_bad_records(shards, tmp_path):
    root, tuples = shards
    files = sorted(str(p) for p in (root / "internvl").glob("cfgen-*.jsonl"))
    assert sorted(s["id"] for s in ShardDataset(files)) == sorted(tuples)
    bad = tmp_path / "bad.jsonl"
    bad.write_text(Path(files[0]).read_text().splitlines()[0] + "\n{not json\n")
    with pytest.raises(ShardError, match=r"bad.jsonl:2"):
        list(ShardDataset([str(bad)]))


def test_decoded_frames(tmp_path):
    from PIL import Image
    tuples = REPO / "tests" / "data" / "export" / "tuples.jsonl"
    images = tmp_path / "images"
    for line in tuples.read_text().splitlines():
        for s in json.loads(line)["sensors"]:
            p = images / s["path"]
            p.parent.mkdir(parents=True, exist_ok=True)
            if not p.exists():
                Image.new("RGB", (16, 8), (len(s["path"]) % 256, 7, 9)).save(p)
    run_cli("export", tuples, "--format", "webdataset", "--image-root", images, "-o", tmp_path / "wds")
    run_cli("export", tuples, "--format", "internvl", "--image-root", images, "-o", tmp_path / "ivl")
    for ds in (ShardDataset(tmp_path / "wds", decode_images=True),
               ShardDataset(tmp_path / "ivl", decode_images=True, image_root=images)):
        n_with = 0
        for s in ds:
            for img in s["images"]:
                assert isinstance(img, torch.Tensor) and img.shape == (8, 16, 3) and img.dtype == torch.uint8
            n_with += bool(s["images"])
        assert n_with > 0
    with pytest.raises(ShardError, match="image_root"):
        list(ShardDataset(tmp_path / "ivl", decode_images=True))


def test_collate_batches():
    s = {"id": "a", "scene_id": "s", "class_id": "stop", "origin": "reference", "prompt": "p", "instruction": "stop",
         "images": [], "path": torch.zeros(8, 2), "speed": torch.ones(8), "executable": torch.tensor(True)}
    b = collate([s, dict(s, id="b")])
    assert b["id"] == ["a", "b"] and b["path"].shape == (2, 8, 2) and b["executable"].tolist() == [True, True]
    with pytest.raises(ValueError):
        collate([])
