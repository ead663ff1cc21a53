"""limp: verifiably follow natural-language instructions with a mobile manipulator.

English -> CRD-LTL formula -> task automaton -> grounded referents in a 3D scene ->
TPSMs + FMT* paths -> a verified plan. The compiled core lives in
:mod:`limp_py._native`; this package re-exports it.

>>> import limp_py
>>> f = limp_py.parse_formula("F(near[red_sofa] & F pick[mug])")
>>> str(f)
'F(near[red_sofa] & F pick[mug])'
>>> f.is_co_safe()
True

Every error is a subclass of :class:`LimpError`; syntax errors carry ``.span`` (a
``(start, end)`` byte range) and ``.source``.

Robot execution: :func:`execute` carries a plan out under the runtime monitor on a
:class:`SimExecutor` (the physics simulator) or any :class:`Executor`, the protocol the
monitor drives (see :mod:`limp_py.executor`); :mod:`limp_py.spot` (``pip install 'limp-py[spot]'``) drives a
Boston Dynamics Spot. Faults raise :class:`ExecutionFault`.

Sentence embeddings (:mod:`limp_py.embedding`, ``pip install 'limp-py[embedding]'``):
``embedder=SentenceEmbedder()`` on :func:`ground`, :func:`plan`, :func:`verify` and
:func:`translate` matches labels by similarity and picks the LLM's in-context examples.
"""

from limp_py._native import (
    Automaton,
    ConfigError,
    Formula,
    GroundingError,
    InfeasibleError,
    InvalidSceneError,
    LimpError,
    LlmError,
    LtlSyntaxError,
    NoMatchError,
    Plan,
    PlanError,
    PlanJsonError,
    Scene,
    SceneError,
    SceneIoError,
    SceneMcapError,
    SceneSpecError,
    TaskError,
    TranslationError,
    UnknownLabelError,
    UrdfError,
    __version__,
    Execution,
    SimExecutor,
    equivalent,
    execute,
    ground,
    ground_explained,
    parse_formula,
    plan,
    translate,
    verify,
    verify_reason,
)
from limp_py.executor import (
    ARRIVED,
    DONE,
    MOVING,
    Blocked,
    ExecutionFault,
    Executor,
    Failed,
    Observation,
    Sighting,
)

__all__ = [
    "ARRIVED",
    "DONE",
    "MOVING",
    "Automaton",
    "Blocked",
    "ConfigError",
    "ExecutionFault",
    "Executor",
    "Failed",
    "Formula",
    "GroundingError",
    "InfeasibleError",
    "InvalidSceneError",
    "LimpError",
    "LlmError",
    "LtlSyntaxError",
    "NoMatchError",
    "Observation",
    "Plan",
    "PlanError",
    "PlanJsonError",
    "Scene",
    "SceneError",
    "SceneIoError",
    "SceneMcapError",
    "SceneSpecError",
    "Sighting",
    "TaskError",
    "TranslationError",
    "UnknownLabelError",
    "UrdfError",
    "__version__",
    "Execution",
    "SimExecutor",
    "equivalent",
    "execute",
    "ground",
    "ground_explained",
    "parse_formula",
    "plan",
    "translate",
    "verify",
    "verify_reason",
]
