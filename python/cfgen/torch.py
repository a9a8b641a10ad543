"""PyTorch datasets over cfgen's learner shards (docs/python.md, docs/export.md).

``ShardDataset`` is an ``IterableDataset`` over the InternVL JSONL shards, WebDataset tars (read with the
standard library), LLaVA arrays or canonical tuple JSONL that ``cfgen export`` / ``cfgen generate --format``
write. It verifies the shard manifests, splits the files over distributed ranks and DataLoader workers so
that every sample is read exactly once per epoch, optionally shuffles with a seed, and yields one dict per
tuple: ``id``, ``scene_id``, ``class_id``, ``origin``, ``instruction`` (the gpt turn), ``prompt`` (the
human turn, with its ``<image>`` placeholders), ``images`` (paths, or decoded uint8 tensors (H, W, 3) with
``decode_images=True``), ``path`` float32 (8, 2), ``speed`` float32 (8,), ``executable`` bool ().
``collate`` batches them.
"""

from __future__ import annotations

import os
import random
from typing import Iterator, List, Optional, Sequence, Union

import numpy as np
import torch
from torch.utils.data import IterableDataset, get_worker_info

from . import _shards
from ._shards import ShardError  # noqa: F401  (re-exported)

__all__ = ["ShardDataset", "ShardError", "collate"]


def _rank_and_world(rank: Optional[int], world_size: Optional[int]):
    if rank is not None or world_size is not None:
        return int(rank or 0), int(world_size or 1)
    dist = torch.distributed
    if dist.is_available() and dist.is_initialized():
        return dist.get_rank(), dist.get_world_size()
    return int(os.environ.get("RANK", 0)), int(os.environ.get("WORLD_SIZE", 1))


class ShardDataset(IterableDataset):
    """Samples of a cfgen shard directory (or of a list of shard files).

    source: the export directory (its ``*-NNNNN.manifest.json``: every shard 0..N-1 must be present) or
    a list of shard data files. name: the dataset name when the directory holds several. verify:
    'size' (default: every file has its manifest's size), 'sha256' (and its hash) or None.
    shuffle/seed: the file order is a permutation drawn from (seed, epoch), the same on every rank, and the
    samples pass a shuffle buffer of ``shuffle_buffer`` seeded by (seed, epoch, rank, worker); call
    ``set_epoch`` each epoch. rank/world_size: default torch.distributed, else $RANK/$WORLD_SIZE, else 0/1.
    split: 'shard' (each (rank, worker) reads whole files), 'sample' (each reads all files and keeps every
    total-th sample) or 'auto' ('shard' when there are at least as many files as ranks x workers).
    decode_images: decode frames (embedded WebDataset members, or files under image_root for JSONL
    records) to uint8 tensors (H, W, 3); otherwise ``images`` are the recorded paths / member names.
    """

    def __init__(self, source: Union[str, "os.PathLike[str]", Sequence[str]], name: Optional[str] = None,
                 verify: Optional[str] = "size", shuffle: bool = False, seed: int = 0, shuffle_buffer: int = 1000,
                 rank: Optional[int] = None, world_size: Optional[int] = None, split: str = "auto",
                 decode_images: bool = False, image_root: Optional[str] = None):
        super().__init__()
        self._ds = _shards.open_dataset(source, name=name, verify=verify)
        if split not in ("auto", "shard", "sample"):
            raise ValueError("split must be 'auto', 'shard' or 'sample'")
        self.shuffle, self.seed, self.shuffle_buffer = bool(shuffle), int(seed), int(shuffle_buffer)
        self.rank, self.world_size = _rank_and_world(rank, world_size)
        self.split, self.decode_images = split, bool(decode_images)
        self.image_root = None if image_root is None else os.fspath(image_root)
        self.epoch = 0

    @property
    def files(self) -> List[str]:
        """The data files, in shard order."""
        return [f.path for f in self._ds.files]

    def set_epoch(self, epoch: int) -> None:
        """Selects the epoch's shuffle (call before iterating, on every rank)."""
        self.epoch = int(epoch)

    def __len__(self) -> int:
        """Total tuples over every rank (from the manifests); TypeError without manifests."""
        if self._ds.tuples < 0:
            raise TypeError("ShardDataset over plain files has no length (no manifests)")
        return self._ds.tuples

    def _image(self, data: bytes, where: str) -> torch.Tensor:
        return torch.from_numpy(np.array(_shards.decode_image(data, where), dtype=np.uint8))

    def _file_image(self, rel: str, where: str) -> torch.Tensor:
        if self.image_root is None:
            raise ShardError(f"{where}: decode_images=True needs image_root= for JSONL/LLaVA records")
        p = os.path.join(self.image_root, rel)
        try:
            with open(p, "rb") as f:
                return self._image(f.read(), p)
        except OSError:
            raise ShardError(f"{where}: frame {p} does not exist") from None

    def _tensors(self, smp: dict) -> dict:
        smp["path"] = torch.from_numpy(np.array(smp["path"], dtype=np.float32))
        smp["speed"] = torch.from_numpy(np.array(smp["speed"], dtype=np.float32))
        smp["executable"] = torch.tensor(bool(smp["executable"]))
        if self.decode_images:  # embedded tar frames are decoded already; paths are read under image_root
            smp["images"] = [self._file_image(i, smp["id"]) if isinstance(i, str) else i for i in smp["images"]]
        return smp

    def __iter__(self) -> Iterator[dict]:
        info = get_worker_info()
        worker, workers = (info.id, info.num_workers) if info is not None else (0, 1)
        files = _shards.epoch_files(self._ds.files, self.shuffle, self.seed, self.epoch)
        split = _shards.make_split(len(files), self.rank, self.world_size, worker, workers, self.split)
        decode = self._image if self.decode_images else None
        samples = _shards.iter_split(files, split, decode)
        if self.shuffle:
            rng = random.Random(f"cfgen:{self.seed}:{self.epoch}:{split.slot}")
            samples = _shards.shuffled(samples, self.shuffle_buffer, rng)
        for smp in samples:
            yield self._tensors(smp)


def collate(samples: List[dict]) -> dict:
    """A batch: ``path`` (B, 8, 2), ``speed`` (B, 8), ``executable`` (B,) stacked; strings and ``images``
    as lists (images: one list per sample)."""
    if not samples:
        raise ValueError("collate: empty batch")
    out = {k: [s[k] for s in samples] for k in ("id", "scene_id", "class_id", "origin", "prompt", "instruction",
                                                "images")}
    out["path"] = torch.stack([s["path"] for s in samples])
    out["speed"] = torch.stack([s["speed"] for s in samples])
    out["executable"] = torch.stack([s["executable"] for s in samples])
    return out
