"""Reading cfgen's learner shards without PyTorch (docs/export.md, docs/python.md): the shard manifests,
their verification, InternVL JSONL / LLaVA JSON / canonical JSONL records and WebDataset tars (read with
the standard library's ``tarfile``), and the split of the files over ranks and workers. ``cfgen.torch``
builds its dataset on this module."""

from __future__ import annotations

import hashlib
import io
import json
import os
import random
import re
import tarfile
from dataclasses import dataclass, field
from typing import Iterator, List, Optional, Sequence

_MANIFEST = re.compile(r"^(?P<name>.+)-(?P<index>\d{5})\.manifest\.json$")
# manifest file kind -> reader; "image" files (preprocessed tiles) are referenced by records, not read here.
_DATA_KINDS = {"annotation": "internvl", "tar": "tar", "llava": "llava", "tuples": "jsonl"}
_SKIPPED_KINDS = {"image"}


class ShardError(ValueError):
    """A dataset directory or shard file cannot be used; the message names the file (and line)."""


@dataclass(frozen=True)
class ShardFile:
    """One data file of a shard: ``kind`` is internvl | tar | llava | jsonl; ``records`` the manifest's
    record count (-1 when there is no manifest)."""

    path: str
    kind: str
    shard_index: int
    bytes: int = -1
    sha256: str = ""
    records: int = -1


@dataclass
class Dataset:
    """The shards of one dataset directory (or a list of files)."""

    files: List[ShardFile] = field(default_factory=list)
    tuples: int = -1  # total tuples from the manifests, -1 when unknown
    export_format: str = ""


def _kind_of_path(path: str) -> str:
    if path.endswith(".tar"):
        return "tar"
    if path.endswith(".jsonl"):
        return "internvl"
    if path.endswith(".json"):
        return "llava"
    raise ShardError(f"{path}: not a shard file (.jsonl, .json or .tar)")


def _read_manifest(path: str) -> dict:
    try:
        with open(path, "rb") as f:
            m = json.loads(f.read())
    except (OSError, ValueError) as e:
        raise ShardError(f"{path}: unreadable shard manifest: {e}") from None
    if not isinstance(m, dict) or m.get("format") != "cfgen.export.shard":
        raise ShardError(f"{path}: /format: not a cfgen.export.shard manifest")
    for key in ("shard_index", "num_shards", "files", "export_format", "counts"):
        if key not in m:
            raise ShardError(f"{path}: /{key}: missing")
    return m


def _verify_file(root: str, f: dict, manifest: str, verify: str) -> None:
    path = os.path.join(root, f["path"])
    try:
        size = os.path.getsize(path)
    except OSError:
        raise ShardError(f"{path}: missing (listed in {manifest}); resubmit shard with `cfgen shards verify`") from None
    if size != f["bytes"]:
        raise ShardError(f"{path}: size {size} bytes, manifest {manifest} says {f['bytes']}")
    if verify == "sha256":
        h = hashlib.sha256()
        with open(path, "rb") as fh:
            for block in iter(lambda: fh.read(1 << 20), b""):
                h.update(block)
        if h.hexdigest() != f["sha256"]:
            raise ShardError(f"{path}: sha256 differs from {manifest}")


def open_dataset(source, name: Optional[str] = None, verify: Optional[str] = "size") -> Dataset:
    """A dataset directory (its shard manifests, every shard 0..N-1 required) or an explicit list of shard
    data files (no manifest, kind from the extension). ``verify``: 'size' (every listed file has the
    manifest's size), 'sha256' (and its hash), or None."""
    if verify not in (None, "size", "sha256"):
        raise ValueError("verify must be None, 'size' or 'sha256'")
    if not isinstance(source, (str, os.PathLike)):
        files = [ShardFile(os.fspath(p), _kind_of_path(os.fspath(p)), i) for i, p in enumerate(source)]
        return Dataset(files=files)
    root = os.fspath(source)
    if os.path.isfile(root):
        return Dataset(files=[ShardFile(root, _kind_of_path(root), 0)])
    if not os.path.isdir(root):
        raise ShardError(f"{root}: no such file or directory")
    manifests = {}
    for fn in sorted(os.listdir(root)):
        m = _MANIFEST.match(fn)
        if m and (name is None or m.group("name") == name):
            manifests.setdefault(m.group("name"), []).append(fn)
    if not manifests:
        raise ShardError(f"{root}: no shard manifests (*-NNNNN.manifest.json); write the shards with cfgen export "
                         "or cfgen generate --format")
    if len(manifests) > 1:
        raise ShardError(f"{root}: several datasets ({', '.join(sorted(manifests))}); pass name=")
    ds = Dataset(tuples=0)
    num_shards, seen = None, []
    for fn in manifests[next(iter(manifests))]:
        mpath = os.path.join(root, fn)
        m = _read_manifest(mpath)
        if num_shards is None:
            num_shards, ds.export_format = m["num_shards"], m["export_format"]
        elif m["num_shards"] != num_shards or m["export_format"] != ds.export_format:
            raise ShardError(f"{mpath}: /num_shards: shards of different layouts in one directory")
        seen.append(m["shard_index"])
        ds.tuples += int(m["counts"]["tuples"])
        for f in m["files"]:
            kind = _DATA_KINDS.get(f["kind"])
            if kind is None:
                if f["kind"] in _SKIPPED_KINDS:
                    continue
                raise ShardError(f"{mpath}: /files: unknown file kind '{f['kind']}' ({f['path']})")
            if verify:
                _verify_file(root, f, mpath, verify)
            ds.files.append(ShardFile(os.path.join(root, f["path"]), kind, m["shard_index"], f["bytes"],
                                      f["sha256"], f["records"]))
    missing = sorted(set(range(num_shards)) - set(seen))
    if missing:
        raise ShardError(f"{root}: shards {missing} of {num_shards} have no manifest (not written or unfinished); "
                         "`cfgen shards verify` names the array tasks to resubmit")
    ds.files.sort(key=lambda f: (f.shard_index, f.path))
    return ds


# ---- records -> samples -------------------------------------------------------------------------------------


def _chat_sample(rec: dict, where: str, images: Optional[list] = None) -> dict:
    try:
        conv = rec["conversations"]
        img = rec.get("image", [])
        return {
            "id": rec["id"],
            "scene_id": rec["scene_id"],
            "class_id": rec["class_id"],
            "origin": rec["origin"],
            "prompt": conv[0]["value"],
            "instruction": conv[1]["value"],
            "images": images if images is not None else ([img] if isinstance(img, str) else list(img)),
            "path": rec["path"],
            "speed": rec["speed"],
            "executable": rec["executable"],
        }
    except (KeyError, IndexError, TypeError) as e:
        raise ShardError(f"{where}: not a cfgen InternVL record (missing {e})") from None


def _tuple_sample(t: dict, where: str) -> dict:
    try:
        return {
            "id": t["tuple_id"],
            "scene_id": t["scene_id"],
            "class_id": t["instruction"]["class_id"],
            "origin": t["origin"],
            "prompt": t["prompt"],
            "instruction": t["instruction"]["text"],
            "images": [s["path"] for s in t.get("sensors", [])],
            "path": t["path"],
            "speed": t["speed"],
            "executable": t["executable"],
        }
    except (KeyError, TypeError) as e:
        raise ShardError(f"{where}: not a cfgen tuple (missing {e})") from None


def _json_line(line: bytes, where: str):
    try:
        return json.loads(line)
    except ValueError as e:
        raise ShardError(f"{where}: {e}") from None


def _read_jsonl(f: ShardFile, make) -> Iterator[dict]:
    with open(f.path, "rb") as fh:
        for n, line in enumerate(fh, 1):
            if line.strip():
                where = f"{f.path}:{n}"
                yield make(_json_line(line, where), where)


def _read_llava(f: ShardFile) -> Iterator[dict]:
    with open(f.path, "rb") as fh:
        recs = _json_line(fh.read(), f.path)
    for i, r in enumerate(recs):
        yield _chat_sample(r, f"{f.path}: /{i}")


def _tar_groups(path: str) -> Iterator[tuple]:
    """(key, {extension: bytes}) per WebDataset sample: consecutive members sharing the key (the name up to
    the first dot)."""
    key, group = None, {}
    try:
        with tarfile.open(path, mode="r|") as tf:
            for m in tf:
                if not m.isfile():
                    continue
                k, _, ext = m.name.partition(".")
                if k != key and group:
                    yield key, group
                    group = {}
                key = k
                group[ext] = tf.extractfile(m).read()
    except tarfile.TarError as e:
        raise ShardError(f"{path}: not a readable tar: {e}") from None
    if group:
        yield key, group


def _read_tar(f: ShardFile, decode) -> Iterator[dict]:
    for key, group in _tar_groups(f.path):
        where = f"{f.path}: {key}.json"
        if "json" not in group:
            raise ShardError(f"{f.path}: sample {key} has no {key}.json member")
        doc = _json_line(group["json"], where)
        for i, rec in enumerate(doc.get("tuples", [])):
            images = None
            if decode is not None:
                names = rec.get("image", [])
                names = [names] if isinstance(names, str) else names
                images = [decode(group[n], f"{where} /tuples/{i}/image") if n in group else n for n in names]
            yield _chat_sample(rec, f"{where} /tuples/{i}", images)


def read_file(f: ShardFile, decode_member=None) -> Iterator[dict]:
    """Samples (dicts of plain Python values) of one shard file, in file order. ``decode_member(bytes,
    where)``, when given, replaces embedded WebDataset frames by its result."""
    if f.kind == "internvl":
        return _read_jsonl(f, _chat_sample)
    if f.kind == "jsonl":
        return _read_jsonl(f, _tuple_sample)
    if f.kind == "llava":
        return _read_llava(f)
    if f.kind == "tar":
        return _read_tar(f, decode_member)
    raise ShardError(f"{f.path}: unknown shard kind {f.kind}")


# ---- split over ranks and workers -------------------------------------------------------------------------


def epoch_files(files: Sequence[ShardFile], shuffle: bool, seed: int, epoch: int) -> List[ShardFile]:
    """The files in epoch order: shard order, or (shuffle) a permutation drawn from (seed, epoch) that is
    the same in every rank and worker."""
    out = list(files)
    if shuffle:
        random.Random(f"cfgen:{seed}:{epoch}").shuffle(out)
    return out


@dataclass(frozen=True)
class Split:
    """What one (rank, worker) reads: files[slot::total] in 'shard' mode; in 'sample' mode every file and
    the samples whose running index i has i % total == slot."""

    slot: int
    total: int
    mode: str  # "shard" | "sample"


def make_split(num_files: int, rank: int, world_size: int, worker: int, num_workers: int, split: str) -> Split:
    if not (0 <= rank < world_size) or not (0 <= worker < num_workers):
        raise ValueError(f"rank {rank}/{world_size} or worker {worker}/{num_workers} out of range")
    total = world_size * num_workers
    mode = split
    if split == "auto":
        mode = "shard" if num_files >= total else "sample"
    if mode not in ("shard", "sample"):
        raise ValueError("split must be 'auto', 'shard' or 'sample'")
    return Split(slot=rank * num_workers + worker, total=total, mode=mode)


def iter_split(files: Sequence[ShardFile], s: Split, decode_member=None) -> Iterator[dict]:
    """Every sample of this slot, exactly once; the union over all slots is every sample of ``files``."""
    if s.mode == "shard":
        for f in files[s.slot::s.total]:
            yield from read_file(f, decode_member)
        return
    i = 0
    for f in files:
        for smp in read_file(f, decode_member):
            if i % s.total == s.slot:
                yield smp
            i += 1


def shuffled(samples: Iterator[dict], buffer: int, rng: random.Random) -> Iterator[dict]:
    """Buffered shuffle (WebDataset's): fill ``buffer`` samples, then emit a random one per new sample."""
    if buffer <= 1:
        yield from samples
        return
    buf = []
    for smp in samples:
        if len(buf) < buffer:
            buf.append(smp)
            continue
        j = rng.randrange(buffer)
        yield buf[j]
        buf[j] = smp
    rng.shuffle(buf)
    yield from buf


def decode_image(data: bytes, where: str):
    """PNG/JPEG bytes -> an RGB PIL image (needs Debian's python3-pil)."""
    try:
        from PIL import Image
    except ImportError:  # pragma: no cover - install-deps installs python3-pil
        raise ShardError("decode_images needs Pillow (Debian python3-pil)") from None
    try:
        img = Image.open(io.BytesIO(data))
        return img.convert("RGB")
    except Exception as e:  # noqa: BLE001 - PIL raises many types
        raise ShardError(f"{where}: cannot decode image: {e}") from None
