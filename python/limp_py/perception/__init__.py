"""Perception: from RGB-D frames to the scene ``limp plan`` reads (docs/perception.md).

The seed's pipeline, end to end: open-vocabulary boxes for the phrases an instruction
names (OWL-ViT or OWLv2), a mask per box (SAM, or the model-free box cut), depth
back-projection into the map frame, multi-view fusion into one instance per object, and
an environment map from the same frames. Python runs the networks; the geometry runs in
Rust (``limp-perception``).

- :class:`Frame`, :class:`Detection`, :class:`Mask` and the errors
  (:class:`PerceptionError`, :class:`FrameError`, :class:`SourceError`,
  :class:`ModelError`) are in :mod:`~limp_py.perception.frame`.
- :func:`read_frames` reads a Redwood or TUM folder, a ROS 2 bag or a scene MCAP's
  keyframes (:mod:`~limp_py.perception.sources`).
- Detectors: :class:`OwlViTDetector`, :class:`Owlv2Detector` (:mod:`.models`,
  ``pip install 'limp-py[perception]'``) and :class:`OracleDetector` (:mod:`.oracle`,
  for tests: it knows the scene). Segmenters: :class:`SamSegmenter`, :class:`BoxSegmenter`.
- :func:`perceive` runs the pipeline and returns a :class:`Perception`, whose
  ``scene()`` is a :class:`limp_py.Scene`.
- ``limp-perceive`` is the command (:mod:`.cli`).
"""

from limp_py.perception.frame import (
    Detection,
    Frame,
    FrameError,
    Mask,
    ModelError,
    PerceptionError,
    SourceError,
)
from limp_py.perception.models import (
    Detector,
    OwlViTDetector,
    Owlv2Detector,
    SamSegmenter,
    load_pretrained,
)
from limp_py.perception.oracle import (
    OracleDetector,
    camera_intrinsics,
    camera_tour,
    look_at,
    render_frames,
)
from limp_py.perception.pipeline import (
    FusionSettings,
    Instance,
    Perception,
    perceive,
    queries_from_formula,
    queries_from_instruction,
)
from limp_py.perception.segment import BoxSegmenter, Segmenter
from limp_py.perception.sources import read_frames

__all__ = [
    "BoxSegmenter",
    "Detection",
    "Detector",
    "Frame",
    "FrameError",
    "FusionSettings",
    "Instance",
    "Mask",
    "ModelError",
    "OracleDetector",
    "OwlViTDetector",
    "Owlv2Detector",
    "Perception",
    "PerceptionError",
    "SamSegmenter",
    "Segmenter",
    "SourceError",
    "camera_intrinsics",
    "camera_tour",
    "look_at",
    "perceive",
    "queries_from_formula",
    "queries_from_instruction",
    "read_frames",
    "render_frames",
]
