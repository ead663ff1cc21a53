"""Type stubs of the compiled module limp_py._native (crates/py)."""

import os
from collections.abc import Mapping, Sequence
from typing import Any, Literal, Protocol, final

import numpy as np
import numpy.typing as npt

__version__: str

_PathLike = str | os.PathLike[str]
_FormulaLike = Formula | str

class _LabelSimilarity(Protocol):
    """What grounding calls: ``limp_py.embedding.SentenceEmbedder`` is one."""

    def similarity(self, a: str, b: str, /) -> float: ...

class _Embedder(Protocol):
    """What the LLM translator's example retrieval calls (``plan`` with
    ``translator="llm"`` needs both methods)."""

    def embed(self, texts: list[str], /) -> npt.ArrayLike: ...

class LimpError(Exception):
    """Base class of every error limp raises."""

class LtlSyntaxError(LimpError):
    """A CRD-LTL formula or referent descriptor does not parse."""

    span: tuple[int, int]
    source: str

class TaskError(LimpError):
    """The formula is not a task."""

    part: str
    reason: str

class SceneError(LimpError):
    """A scene cannot be read, written or validated."""

class SceneIoError(SceneError):
    path: str

class SceneSpecError(SceneError):
    field: str
    line: int
    column: int

class InvalidSceneError(SceneError):
    errors: list[tuple[str, str | None, str]]

class UrdfError(SceneError):
    path: str

class SceneMcapError(SceneError): ...

class GroundingError(LimpError):
    crd: str

class UnknownLabelError(GroundingError):
    name: str
    descriptor: str
    closest: list[str]

class NoMatchError(GroundingError):
    descriptor: str
    closest: list[str]

class ConfigError(LimpError):
    field: str

class TranslationError(LimpError):
    span: tuple[int, int] | None
    instruction: str

class LlmError(TranslationError): ...

class PlanError(LimpError): ...

class InfeasibleError(PlanError):
    subgoal: str
    reason: str

class PlanJsonError(PlanError):
    line: int
    column: int

class PerceptionError(LimpError): ...

@final
class Formula:
    """A parsed CRD-LTL formula; ``str()`` is the canonical form."""

    def __new__(cls, text: str) -> Formula: ...
    def english(self) -> str: ...
    def atoms(self) -> list[str]: ...
    def referents(self) -> list[str]: ...
    def is_co_safe(self) -> bool: ...
    def co_safety_violation(self) -> str | None: ...
    def to_nnf(self) -> Formula: ...
    def __eq__(self, other: object, /) -> bool: ...
    def __ne__(self, other: object, /) -> bool: ...
    def __hash__(self) -> int: ...

def parse_formula(text: str) -> Formula: ...
def equivalent(a: _FormulaLike, b: _FormulaLike) -> bool: ...

@final
class Automaton:
    """An automaton of a formula: task (deterministic), buchi (TGBA) or ba."""

    @staticmethod
    def from_formula(
        formula: _FormulaLike, kind: Literal["task", "buchi", "ba"] = "task"
    ) -> Automaton: ...
    @property
    def kind(self) -> str: ...
    @property
    def states(self) -> list[int]: ...
    @property
    def initial(self) -> int: ...
    @property
    def atoms(self) -> list[str]: ...
    @property
    def formula(self) -> str: ...
    @property
    def violated(self) -> int | None: ...
    @property
    def done(self) -> int | None: ...
    def is_accepting(self, state: int) -> bool: ...
    def step(self, state: int, true_atoms: Sequence[str]) -> int: ...
    def accepting_paths(self, limit: int = 10) -> list[list[int]]: ...
    def to_hoa(self) -> str: ...
    def to_dot(self) -> str: ...
    def to_json(self) -> str: ...
    def __len__(self) -> int: ...

@final
class Scene:
    """A validated scene with its derived maps."""

    @staticmethod
    def from_spec(spec: dict[str, Any] | str | os.PathLike[str]) -> Scene: ...
    @staticmethod
    def from_mcap(path: _PathLike) -> Scene: ...
    @staticmethod
    def from_arrays(
        points: npt.NDArray[np.float64],
        objects: Sequence[Mapping[str, object]] | Mapping[str, object],
        robot_start: Sequence[float],
        *,
        name: str = "scene",
        bounds: tuple[Sequence[float], Sequence[float]] | None = None,
        resolution: float = 0.05,
        robot_yaw: float = 0.0,
        robot_radius: float = 0.35,
        robot_height: float = 0.9,
        frame: str = "map",
        description: str | None = None,
    ) -> Scene: ...
    def to_mcap(self, path: _PathLike) -> None: ...
    def to_spec(self) -> dict[str, Any]: ...
    @property
    def name(self) -> str: ...
    @property
    def frame(self) -> str: ...
    @property
    def description(self) -> str | None: ...
    @property
    def resolution(self) -> float: ...
    @property
    def bounds(self) -> tuple[list[float], list[float]]: ...
    @property
    def robot_start(self) -> list[float]: ...
    @property
    def robot_yaw(self) -> float: ...
    @property
    def robot_radius(self) -> float: ...
    @property
    def objects(self) -> list[dict[str, Any]]: ...

def ground(
    scene: Scene,
    crd: str,
    *,
    frame: Literal["viewer", "map"] = "viewer",
    thresholds: dict[str, float] | None = None,
    embedder: _LabelSimilarity | None = None,
    similarity_threshold: float | None = None,
) -> list[str]: ...
def ground_explained(
    scene: Scene,
    crd: str,
    *,
    frame: Literal["viewer", "map"] = "viewer",
    thresholds: dict[str, float] | None = None,
    embedder: _LabelSimilarity | None = None,
    similarity_threshold: float | None = None,
) -> dict[str, Any]: ...

@final
class Plan:
    """A verified task-and-motion plan (the plan JSON of docs/plan-json.md)."""

    @staticmethod
    def from_json(text: str) -> Plan: ...
    def to_json(self) -> str: ...
    @property
    def steps(self) -> list[dict[str, Any]]: ...
    @property
    def paths(self) -> list[npt.NDArray[np.float64]]: ...
    @property
    def verified(self) -> bool: ...
    @property
    def verification_error(self) -> str | None: ...
    @property
    def formula(self) -> str: ...
    @property
    def instruction(self) -> str | None: ...
    @property
    def scene(self) -> str: ...
    @property
    def near_threshold(self) -> float: ...
    @property
    def total_length_m(self) -> float: ...
    @property
    def referents(self) -> list[tuple[str, list[str]]]: ...
    @property
    def automaton_path(self) -> list[int]: ...

def translate(
    instruction: str,
    translator: Literal["offline", "llm"] = "offline",
    *,
    embedder: _Embedder | None = None,
) -> Formula: ...
def plan(
    scene: Scene,
    instruction: str | None = None,
    formula: _FormulaLike | None = None,
    *,
    translator: Literal["offline", "llm"] = "offline",
    near: float = 1.0,
    fmt_samples: int = 2000,
    seed: int = 0,
    frame: Literal["viewer", "map"] = "viewer",
    thresholds: dict[str, float] | None = None,
    embedder: _LabelSimilarity | None = None,
    similarity_threshold: float | None = None,
    strict: bool = False,
) -> Plan: ...
def verify(
    plan: Plan | str,
    scene: Scene,
    *,
    frame: Literal["viewer", "map"] = "viewer",
    thresholds: dict[str, float] | None = None,
    trace_step: float = 0.025,
    embedder: _LabelSimilarity | None = None,
    similarity_threshold: float | None = None,
) -> bool: ...
def verify_reason(
    plan: Plan | str,
    scene: Scene,
    *,
    frame: Literal["viewer", "map"] = "viewer",
    thresholds: dict[str, float] | None = None,
    trace_step: float = 0.025,
    embedder: _LabelSimilarity | None = None,
    similarity_threshold: float | None = None,
) -> str | None: ...

@final
class SimExecutor:
    """The physics simulator as an executor; ``events`` is an events JSON text."""

    def __new__(cls, scene: Scene, events: str | None = None, *, seed: int = 0) -> SimExecutor: ...
    def trace(self) -> dict[str, Any]: ...
    def object_position(self, id: str) -> tuple[float, float, float] | None: ...

@final
class Execution:
    """How carrying a plan out went."""

    @property
    def outcome(self) -> Literal["completed", "infeasible", "gave_up", "fault"]: ...
    @property
    def reason(self) -> str | None: ...
    @property
    def verified(self) -> bool: ...
    @property
    def violation(self) -> str | None: ...
    @property
    def replans(self) -> int: ...
    @property
    def events(self) -> list[dict[str, Any]]: ...
    @property
    def poses(self) -> list[tuple[float, float, float, float]]: ...

def execute(
    plan: Plan,
    scene: Scene,
    executor: object,
    *,
    monitor: bool = True,
    seed: int = 0,
    fmt_samples: int = 2000,
    frame: Literal["viewer", "map"] = "viewer",
    thresholds: dict[str, float] | None = None,
) -> Execution: ...

@final
class PerceptionFusion:
    """Fuses detections (mask + depth + intrinsics + pose) into object instances."""

    def __new__(
        cls,
        *,
        voxel: float | None = None,
        min_overlap: float | None = None,
        max_centroid_distance: float | None = None,
        min_points: int | None = None,
        label_similarity: float | None = None,
        min_containment: float | None = None,
    ) -> PerceptionFusion: ...
    def add(
        self,
        frame: str,
        label: str,
        score: float,
        depth: npt.NDArray[np.float32],
        k: npt.NDArray[np.float64],
        t_map_camera: npt.NDArray[np.float64],
        mask: npt.NDArray[np.bool_],
    ) -> int | None: ...
    def finish(self) -> list[dict[str, Any]]: ...

@final
class EnvironmentMap:
    """The voxel-downsampled cloud of every frame's depth."""

    def __new__(cls, voxel: float) -> EnvironmentMap: ...
    def add_frame(
        self,
        depth: npt.NDArray[np.float32],
        k: npt.NDArray[np.float64],
        t_map_camera: npt.NDArray[np.float64],
        stride: int,
    ) -> None: ...
    def points(self) -> npt.NDArray[np.float64]: ...
    def __len__(self) -> int: ...

def perception_back_project(
    depth: npt.NDArray[np.float32],
    k: npt.NDArray[np.float64],
    t_map_camera: npt.NDArray[np.float64],
    mask: npt.NDArray[np.bool_] | None = None,
    stride: int = 1,
) -> npt.NDArray[np.float64]: ...
def perception_render(
    scene: Scene,
    k: npt.NDArray[np.float64],
    t_map_camera: npt.NDArray[np.float64],
    width: int,
    height: int,
    floor: bool,
) -> tuple[npt.NDArray[np.uint8], npt.NDArray[np.float32], npt.NDArray[np.uint32]]: ...
def perception_look_at(eye: Sequence[float], target: Sequence[float]) -> npt.NDArray[np.float64]: ...
def label_matches(query: str, label: str) -> bool: ...
