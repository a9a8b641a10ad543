"""cfgen inside the training loop (docs/python.md).

Scenes (``Scene.load``, ``load_scenes``, ``load_bench2drive``), batched rule checks on numpy arrays
(``Scene.check``), Algorithm 1 (``Scene.generate``, ``generate``), the instruction library and its
normalisation (``library``, ``normalize``), the reinforcement-fine-tuning reward of MALT-Drive eq. 20
(``reward``, ``group_advantages``) and, in ``cfgen.torch``, a PyTorch dataset over cfgen's shards.

Bad input raises ``DiagnosticError`` (a ``ValueError``) whose message is exactly what the ``cfgen`` CLI
prints: ``file:line:col: /json/pointer: message``.
"""

from __future__ import annotations

import dataclasses
import os
from typing import Any, Iterable, Optional, Sequence, Union

import numpy as np

from . import _cfgen
from ._cfgen import (  # noqa: F401  (re-exported)
    TOOL_VERSION,
    Diagnostic,
    DiagnosticError,
    InstructionClass,
    RewardWeights,
    Scene,
    Thresholds,
    find_class,
    library,
    load_bench2drive,
)

__version__ = _cfgen.__version__

__all__ = [
    "CheckResult", "Diagnostic", "DiagnosticError", "InstructionClass", "NormalizeResult", "RewardResult",
    "RewardWeights", "Scene", "Thresholds", "TOOL_VERSION", "PASS", "FAIL", "NOT_APPLICABLE", "ERROR", "WARN",
    "find_class", "generate", "group_advantages", "library", "load_bench2drive", "load_scenes", "normalize",
    "reward",
]

#: Verdict codes of ``CheckResult.verdict``.
PASS, FAIL, NOT_APPLICABLE, ERROR, WARN = 0, 1, 2, 3, 4
VERDICT_NAMES = ("pass", "fail", "not_applicable", "error", "warn")

PathLike = Union[str, "os.PathLike[str]"]


# --------------------------------------------------------------------------------------------------------
# Scenes


def _scene_files(inputs: Union[PathLike, Iterable[PathLike]]) -> list:
    """Files as given, directories recursively for ``*.json``, each directory sorted by path (the CLI's
    expansion, so that every run sees the same order). A path that names nothing is a DiagnosticError."""
    if isinstance(inputs, (str, os.PathLike)):
        inputs = [inputs]
    files, missing = [], []
    for item in inputs:
        p = os.fspath(item)
        if os.path.isdir(p):
            found = []
            for root, _dirs, names in os.walk(p):
                found.extend(os.path.join(root, n) for n in names if n.endswith(".json"))
            files.extend(sorted(f for f in found if os.path.isfile(f)))
        elif os.path.isfile(p):
            files.append(p)
        else:
            missing.append(p)
    if missing:
        raise _diagnostic_error([Diagnostic(file=m, message="no such file or directory") for m in missing])
    return files


def _diagnostic_error(diagnostics: list) -> DiagnosticError:
    """A DiagnosticError raised from Python, shaped like the C++ ones."""
    err = DiagnosticError("\n".join(str(d) for d in diagnostics))
    err.diagnostics = list(diagnostics)
    return err


def load_scenes(inputs: Union[PathLike, Iterable[PathLike]], jobs: int = 0) -> list:
    """Reads native scene files: files as given, directories recursively (``*.json``, sorted by path), as
    ``cfgen generate SCENES...`` expands them. Files are parsed on ``jobs`` threads (0 = all cores).
    Raises DiagnosticError with every problem of every invalid file (nothing is returned then)."""
    return _cfgen._read_scene_files(_scene_files(inputs), jobs)


def generate(scenes: Sequence[Scene], classes: Optional[Sequence[Union[str, int]]] = None,
             all_classes: bool = False, include_reference: bool = True, thresholds=None,
             as_json: bool = False, jobs: int = 0) -> list:
    """Algorithm 1 over many scenes on ``jobs`` threads (0 = all cores): the tuples of every scene in
    scene order, equal to ``cfgen generate`` on the same scene files (dicts, or JSONL lines with
    ``as_json=True``)."""
    return _cfgen._generate(list(scenes), classes, all_classes, include_reference, thresholds, as_json, jobs)


# --------------------------------------------------------------------------------------------------------
# Batched checks


@dataclasses.dataclass(frozen=True)
class CheckResult:
    """Result of ``Scene.check`` for N candidates and R rules (``rules``, the registry's names in column
    order). ``verdict`` holds PASS / FAIL / NOT_APPLICABLE / ERROR (an internal rule error) / WARN (an informative rule
    beyond its bound: comfort.nuplan unless comfort.blocking);
    ``measured`` is in each rule's unit (+inf for an unbounded TTC); ``first_violation_s`` is NaN where a
    rule was not violated; ``earliest_violation_s`` is the row minimum (NaN: none). ``check_seconds`` is the
    time spent in the C++ checks (GIL released). With ``check(track=True)``, ``tracking_lateral_error_m`` and
    ``tracking_longitudinal_error_m`` (N,) hold each candidate's largest tracking error over its 8 targets
    (m; None otherwise)."""

    rules: list
    executable: np.ndarray
    verdict: np.ndarray
    measured: np.ndarray
    threshold: np.ndarray
    first_violation_s: np.ndarray
    earliest_violation_s: np.ndarray
    thresholds_digest: str
    check_seconds: float
    jobs: int
    tracking_lateral_error_m: Optional[np.ndarray] = None
    tracking_longitudinal_error_m: Optional[np.ndarray] = None

    def __len__(self) -> int:
        return int(self.executable.shape[0])

    def failed(self, i: int) -> list:
        """Names of the rules candidate ``i`` fails (or errors on)."""
        row = self.verdict[i]
        return [name for name, v in zip(self.rules, row) if v in (FAIL, ERROR)]

    def column(self, rule: str) -> int:
        """Column of a rule name (ValueError when the rule was not run)."""
        return self.rules.index(rule)


def _scene_check(self: Scene, paths, speeds, yaws=None, thresholds=None, target_lane=None, rules=None,
                 jobs: int = 1, track: bool = False) -> CheckResult:
    """Checks N candidates against every selected rule of this scene.

    paths: (N, 8, 2) and speeds: (N, 8) -- the paper's targets at 0.5 .. 4.0 s in the ego frame at t0
    (x forward, y left; m, m/s); yaws: None (path tangents, as ``cfgen eval``) or (N, 8) headings in the
    ego frame (rad). Each candidate is checked as the trajectory through the ego at t0 and its 8 targets,
    exactly as ``cfgen check`` checks that trajectory and ``cfgen generate`` checks a tuple.
    thresholds: None (paper), a Thresholds, or a thresholds JSON path. target_lane: None, a lane id for
    every candidate, or one (id or None) per candidate (``--target-lane``). rules: selectors as
    ``cfgen check --rules`` (names or prefixes ending in '.'). jobs: threads (0 = all cores); the GIL is
    released and results are identical for any ``jobs``. track: check each candidate as the embedded
    tracker (kinematic bicycle, LQR/PI; docs/planner.md) drives it, with tracking.blocking = 1, exactly as
    ``cfgen check --track``; the result then carries the tracking errors.
    """
    d = self._check(np.asarray(paths, dtype=np.float64), np.asarray(speeds, dtype=np.float64),
                    None if yaws is None else np.asarray(yaws, dtype=np.float64), thresholds, target_lane,
                    rules, jobs, track)
    return CheckResult(**d)


Scene.check = _scene_check


# --------------------------------------------------------------------------------------------------------
# Library and normalisation


@dataclasses.dataclass(frozen=True)
class NormalizeResult:
    """``cfgen normalize`` for one text. status: 'exact' | 'normalized' | 'ambiguous' | 'unsupported';
    class_id/class_no/canonical_text: the class (None unless matched); side: the side the text stated
    ('left'/'right', side-from-scene classes); candidates: the competing class ids when ambiguous."""

    status: str
    class_id: Optional[str]
    class_no: Optional[int]
    canonical_text: Optional[str]
    side: Optional[str]
    candidates: list
    normalized_text: str
    rule: str
    explanation: str

    @property
    def is_matched(self) -> bool:
        """True for exact/normalized: the instruction may be planned (subject to executability)."""
        return self.class_id is not None


def normalize(text: Union[str, Sequence[str]]):
    """Normalises free text to a library class (one NormalizeResult), or a list of texts (a list)."""
    if isinstance(text, str):
        return NormalizeResult(**_cfgen._normalize([text])[0])
    return [NormalizeResult(**d) for d in _cfgen._normalize(list(text))]


# --------------------------------------------------------------------------------------------------------
# Reward (eq. 20)


@dataclasses.dataclass(frozen=True)
class RewardResult:
    """Per-sample reward of eq. 20 and its parts (docs/python.md, 'The reward'):
    total = r_drive + eta_align r_align + eta_fmt r_fmt - eta_unsafe r_unsafe, with
    r_drive = w_progress progress + w_collision collision + w_comfort comfort + w_rules rule_compliance.
    accepted: the text is in the library and its score >= gamma; rules_executable: the decoded motion
    passes every rule; *_agree: the three IAC label groups of r_align; status/class_id: the normalisation.
    advantages: group-relative advantages (None unless group_size was given)."""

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
    status: list
    class_id: list
    advantages: Optional[np.ndarray] = None


def _weights(weights) -> RewardWeights:
    if weights is None:
        return RewardWeights()
    if isinstance(weights, RewardWeights):
        return weights
    if isinstance(weights, dict):
        return RewardWeights(**weights)
    raise TypeError("weights must be None, a cfgen.RewardWeights or a dict of its fields")


def reward(scene: Scene, texts: Sequence[str], paths, speeds, exec_scores, weights=None, yaws=None,
           thresholds=None, target_lane=None, group_size: Optional[int] = None, eps_std: float = 1e-6,
           jobs: int = 1) -> RewardResult:
    """Scores a group of sampled outputs o_i = (texts[i], paths[i], speeds[i], exec_scores[i]) of one scene
    with the reward of MALT-Drive eq. 20 (every term and default: docs/python.md).

    paths (N, 8, 2), speeds (N, 8), yaws None or (N, 8): as Scene.check; exec_scores (N,) in [0, 1].
    weights: None (defaults), a RewardWeights or a dict of its fields. group_size: when given, N must be a
    multiple of it and ``advantages`` holds (r_i - mean) / (std + eps_std) per consecutive group
    (group_advantages). The GIL is released; ``jobs`` threads (0 = all cores), identical results."""
    texts = list(texts)
    d = _cfgen._reward(scene, texts, np.asarray(paths, dtype=np.float64), np.asarray(speeds, dtype=np.float64),
                       np.asarray(exec_scores, dtype=np.float64), _weights(weights),
                       None if yaws is None else np.asarray(yaws, dtype=np.float64), thresholds, target_lane,
                       jobs)
    if group_size is not None:
        d["advantages"] = group_advantages(d["total"], group_size, eps_std)
    return RewardResult(**d)


def group_advantages(rewards, group_size: Optional[int] = None, eps_std: float = 1e-6) -> np.ndarray:
    """Group-relative advantages of eq. 20: A_i = (r_i - mean_g) / (std_g + eps_std) over each group of
    ``group_size`` consecutive rewards (None: one group of all). std is the population standard
    deviation (ddof = 0; the paper does not say, docs/python.md). A group of equal rewards gives zeros."""
    r = np.asarray(rewards, dtype=np.float64)
    if r.ndim != 1:
        raise ValueError("rewards must be a 1-D array")
    g = r.shape[0] if group_size is None else int(group_size)
    if g <= 0 or r.shape[0] % g != 0:
        raise ValueError(f"group_size {group_size} does not divide the {r.shape[0]} rewards")
    groups = r.reshape(-1, g)
    mean = groups.mean(axis=1, keepdims=True)
    std = groups.std(axis=1, keepdims=True)
    return ((groups - mean) / (std + eps_std)).reshape(-1)
