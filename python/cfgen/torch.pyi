# Type stubs of cfgen.torch (docs/python.md).
import os
from typing import Any, Dict, Iterator, List, Optional, Sequence, Union

from torch.utils.data import IterableDataset

class ShardError(ValueError): ...

class ShardDataset(IterableDataset[Dict[str, Any]]):
    files: List[str]
    shuffle: bool
    seed: int
    shuffle_buffer: int
    rank: int
    world_size: int
    split: str
    decode_images: bool
    image_root: Optional[str]
    epoch: int
    def __init__(self, source: Union[str, os.PathLike[str], Sequence[str]], name: Optional[str] = None,
                 verify: Optional[str] = "size", shuffle: bool = False, seed: int = 0, shuffle_buffer: int = 1000,
                 rank: Optional[int] = None, world_size: Optional[int] = None, split: str = "auto",
                 decode_images: bool = False, image_root: Optional[str] = None) -> None: ...
    def set_epoch(self, epoch: int) -> None: ...
    def __len__(self) -> int: ...
    def __iter__(self) -> Iterator[Dict[str, Any]]: ...

def collate(samples: List[Dict[str, Any]]) -> Dict[str, Any]: ...
