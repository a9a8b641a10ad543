# Type stubs of the cfgen package (docs/python.md). The compiled part is cfgen._cfgen; everything public
# is re-exported here.
import os
from dataclasses import dataclass
from typing import Any, Dict, Iterable, List, Optional, Sequence, Tuple, Union

import numpy as np
import numpy.typing as npt

__version__: str
TOOL_VERSION: str

PASS: int
FAIL: int
NOT_APPLICABLE: int
ERROR: int
VERDICT_NAMES: Tuple[str, str, str, str]

_Path = Union[str, os.PathLike[str]]
_ThresholdsArg = Union[None, "Thresholds", _Path]
_Array = npt.ArrayLike

class Diagnostic:
    """One problem in an input, as the CLI prints it (file:line:col: /pointer: message)."""
    def __init__(self, file: str = ..., line: int = ..., column: int = ..., field: str = ..., message: str = ...,
                 severity: str = ...) -> None: ...
    @property
    def severity(self) -> str: ...
    @property
    def file(self) -> str: ...
    @property
    def line(self) -> int: ...
    @property
    def column(self) -> int: ...
    @property
    def field(self) -> str: ...
    @property
    def message(self) -> str: ...

class DiagnosticError(ValueError):
    """Bad input; str(e) is every diagnostic, one per line, as the CLI prints them."""
    diagnostics: List[Diagnostic]

class Thresholds:
    """Rule thresholds (schemas/thresholds.schema.json); Thresholds() is the paper's values."""
    def __init__(self) -> None: ...
    @staticmethod
    def load(path: _Path) -> Thresholds: ...
    @staticmethod
    def from_json(text: str, name: str = ...) -> Thresholds: ...
    def to_json(self) -> str: ...
    @property
    def digest(self) -> str: ...
    @property
    def file(self) -> str: ...

class InstructionClass:
    """One canonical class of the 30-class library (Table 2)."""
    number: int
    id: str
    text: str
    group: str
    maneuver: str
    modulation: str
    condition: str
    side_from_scene: bool
    executable_class: bool
    iac: Dict[str, Any]
    rationale: str

@dataclass(frozen=True)
class CheckResult:
    """Result of Scene.check for N candidates and R rules (columns in `rules` order)."""
    rules: List[str]
    executable: np.ndarray  # (N,) bool
    verdict: np.ndarray  # (N, R) int8: PASS / FAIL / NOT_APPLICABLE / ERROR / WARN
    measured: np.ndarray  # (N, R) float64
    threshold: np.ndarray  # (N, R) float64
    first_violation_s: np.ndarray  # (N, R) float64, NaN = not violated
    earliest_violation_s: np.ndarray  # (N,) float64, NaN = none
    thresholds_digest: str
    check_seconds: float
    jobs: int
    tracking_lateral_error_m: Optional[np.ndarray]  # (N,) float64 with check(track=True), else None
    tracking_longitudinal_error_m: Optional[np.ndarray]  # (N,) float64 with check(track=True), else None
    def __len__(self) -> int: ...
    def failed(self, i: int) -> List[str]: ...
    def column(self, rule: str) -> int: ...

class Scene:
    """One decision time of one ego (a cfgen.scene document)."""
    @staticmethod
    def load(path: _Path) -> Scene: ...
    @staticmethod
    def from_json(text: str, name: str = ...) -> Scene: ...
    @property
    def id(self) -> str: ...
    @property
    def source(self) -> str: ...
    @property
    def file(self) -> str: ...
    @property
    def t0_us(self) -> int: ...
    @property
    def ego_pose(self) -> Tuple[float, float, float]: ...
    @property
    def ego_speed_mps(self) -> float: ...
    @property
    def lane_ids(self) -> List[str]: ...
    @property
    def agent_ids(self) -> List[str]: ...
    @property
    def sensors(self) -> List[Dict[str, Any]]: ...
    def to_json(self) -> str: ...
    def check(self, paths: _Array, speeds: _Array, yaws: Optional[_Array] = None, thresholds: _ThresholdsArg = None,
              target_lane: Union[None, str, Sequence[Optional[str]]] = None,
              rules: Union[None, str, Sequence[str]] = None, jobs: int = 1, track: bool = False) -> CheckResult: ...
    def rule_names(self, thresholds: _ThresholdsArg = None, rules: Union[None, str, Sequence[str]] = None) -> List[str]: ...
    def checked_trajectory(self, path: _Array, speed: _Array, yaw: Optional[_Array] = None) -> Dict[str, Any]: ...
    def generate(self, classes: Optional[Sequence[Union[str, int]]] = None, all_classes: bool = False,
                 include_reference: bool = True, thresholds: _ThresholdsArg = None,
                 as_json: bool = False) -> List[Any]: ...
    def class_executability(self, thresholds: _ThresholdsArg = None) -> Dict[str, bool]: ...

def load_scenes(inputs: Union[_Path, Iterable[_Path]], jobs: int = 0) -> List[Scene]: ...
def load_bench2drive(clips: Union[_Path, Sequence[_Path]], maps: Union[None, _Path, Sequence[_Path]] = None,
                     routes: Optional[_Path] = None, every: int = 1, map_radius_m: float = 60.0,
                     allow_partial: bool = False, strict: bool = False, skip_invalid: bool = False,
                     map_cache: Optional[_Path] = None) -> List[Scene]: ...
def generate(scenes: Sequence[Scene], classes: Optional[Sequence[Union[str, int]]] = None, all_classes: bool = False,
             include_reference: bool = True, thresholds: _ThresholdsArg = None, as_json: bool = False,
             jobs: int = 0) -> List[Any]: ...

def library() -> List[InstructionClass]: ...
def find_class(key: Union[str, int]) -> Optional[InstructionClass]: ...

@dataclass(frozen=True)
class NormalizeResult:
    status: str
    class_id: Optional[str]
    class_no: Optional[int]
    canonical_text: Optional[str]
    side: Optional[str]
    candidates: List[str]
    normalized_text: str
    rule: str
    explanation: str
    @property
    def is_matched(self) -> bool: ...

def normalize(text: Union[str, Sequence[str]]) -> Any: ...

class RewardWeights:
    """Every weight and bound of cfgen.reward; RewardWeights(name=value, ...)."""
    w_progress: float
    w_collision: float
    w_comfort: float
    w_rules: float
    eta_align: float
    eta_fmt: float
    eta_unsafe: float
    fmt_exact: float
    fmt_normalized: float
    progress_min_speed_mps: float
    max_accel_mps2: float
    max_decel_mps2: float
    max_abs_jerk_mps3: float
    max_lateral_accel_mps2: float
    collision_prefixes: List[str]
    lateral_from_route: bool
    delta_y: float
    delta_u: float
    v_stop: float
    gamma: float
    def __init__(self, **fields: Any) -> None: ...
    def validate(self) -> None: ...

@dataclass(frozen=True)
class RewardResult:
    total: np.ndarray
    r_drive: np.ndarray
    r_align: np.ndarray
    r_fmt: np.ndarray
    r_unsafe: np.ndarray
    progress: np.ndarray
    collision: np.ndarray
    comfort: np.ndarray
    rule_compliance: np.ndarray
    accepted: np.ndarray
    rules_executable: np.ndarray
    maneuver_agree: np.ndarray
    speed_agree: np.ndarray
    executability_agree: np.ndarray
    status: List[str]
    class_id: List[Optional[str]]
    advantages: Optional[np.ndarray] = ...

def reward(scene: Scene, texts: Sequence[str], paths: _Array, speeds: _Array, exec_scores: _Array,
           weights: Union[None, RewardWeights, Dict[str, Any]] = None, yaws: Optional[_Array] = None,
           thresholds: _ThresholdsArg = None, target_lane: Union[None, str, Sequence[Optional[str]]] = None,
           group_size: Optional[int] = None, eps_std: float = 1e-6, jobs: int = 1) -> RewardResult: ...
def group_advantages(rewards: _Array, group_size: Optional[int] = None, eps_std: float = 1e-6) -> np.ndarray: ...
