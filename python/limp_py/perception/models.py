"""The learned half of perception: open-vocabulary detectors and a promptable segmenter.

- :class:`Detector` is what the pipeline asks for boxes: ``detect(frame, queries)``.
  :class:`OwlViTDetector` and :class:`Owlv2Detector` wrap the Hugging Face OWL-ViT and
  OWLv2 models; each box is assigned the one query it scores best on, boxes are in the
  original image's pixels and clipped to it, and duplicates are suppressed per query.
- :class:`SamSegmenter` turns each detection's box into a mask with SAM (a
  :class:`~limp_py.perception.segment.Segmenter`; the model-free one is
  :class:`~limp_py.perception.segment.BoxSegmenter`).
- :func:`load_pretrained` loads a model and its processor offline unless asked to
  download, and turns every failure into a :class:`ModelError` that says how to
  provide a local copy.

torch, torchvision and transformers (``pip install 'limp-py[perception]'``) are imported
only when a model is built, so this module imports without them.
"""

from __future__ import annotations

import os
from collections.abc import Sequence
from typing import TYPE_CHECKING, Any, ClassVar, Protocol, TypeVar, runtime_checkable

from limp_py.perception.frame import Detection, Frame, Mask, ModelError

if TYPE_CHECKING:
    from types import ModuleType

__all__ = [
    "Detector",
    "OwlViTDetector",
    "Owlv2Detector",
    "SamSegmenter",
    "load_pretrained",
]

M = TypeVar("M")
P = TypeVar("P")


@runtime_checkable
class Detector(Protocol):
    """Finds the objects that text queries name in a frame's RGB image."""

    def detect(self, frame: Frame, queries: Sequence[str]) -> list[Detection]:
        """Every detection of any of ``queries``, best score first; each detection's
        ``query`` is one of ``queries``."""
        ...


def _require() -> tuple[ModuleType, ModuleType, ModuleType]:
    """torch, torchvision and transformers, or a :class:`ModelError` saying how to get them."""
    try:
        import torch
        import torchvision  # type: ignore[import-untyped]
        import transformers
    except ImportError as err:
        raise ModelError(
            f"the perception models need torch, torchvision and transformers ({err}); "
            "install them with pip install 'limp-py[perception]'"
        ) from err
    return torch, torchvision, transformers


def _looks_like_path(model: str | os.PathLike[str], name: str) -> bool:
    """Whether ``model`` names a local folder rather than a Hub id (``name`` or
    ``owner/name``)."""
    return (
        isinstance(model, os.PathLike)
        or name.startswith((os.sep, "."))
        or name.count("/") > 1
    )


def _reason(err: BaseException) -> str:
    """The first line of an exception's message, for a one-line error."""
    text = str(err).strip().splitlines()
    return text[0] if text else type(err).__name__


def _load_error(
    what: str, model: str | os.PathLike[str], name: str, hub_id: str, allow_download: bool,
    err: BaseException,
) -> ModelError:
    if os.path.isdir(name):
        return ModelError(
            f"{what} model folder '{name}' does not hold a usable {what} model "
            f"({_reason(err)}); pass a folder with its config.json, weights and processor "
            f"files, e.g. one made with `hf download {hub_id} --local-dir DIR`"
        )
    if os.path.exists(name):
        return ModelError(
            f"{what} model '{name}' is a file, not a model folder; pass the folder that holds "
            "its config.json, weights and processor files"
        )
    if _looks_like_path(model, name):
        return ModelError(
            f"{what} model folder '{name}' does not exist; download the model once with "
            f"`hf download {hub_id} --local-dir {name}` and pass that folder"
        )
    if allow_download:
        return ModelError(
            f"{what} model '{name}' could not be loaded from the Hugging Face Hub or its "
            f"cache ({_reason(err)}); check the id and the network, or download it with "
            f"`hf download {name} --local-dir DIR` and pass DIR as the model (--model DIR)"
        )
    return ModelError(
        f"{what} model '{name}' is not available offline: download it once with "
        f"`hf download {name} --local-dir DIR` (or pass allow_download=True) and pass DIR "
        "as the model (--model DIR)"
    )


def load_pretrained(
    model_cls: type[M],
    processor_cls: type[P],
    model: str | os.PathLike[str],
    *,
    what: str,
    hub_id: str,
    allow_download: bool = False,
) -> tuple[M, P]:
    """``model_cls.from_pretrained(model)`` and ``processor_cls.from_pretrained(model)``,
    in eval mode.

    ``model`` is a local folder (as written by ``save_pretrained`` or ``hf download
    --local-dir``) or a Hub id. Only local files are read (the folder, or the Hub cache
    for an id) unless ``allow_download``. Any failure -- a missing folder, a folder that
    is not a model, a model of another architecture, an id not in the cache -- raises
    :class:`ModelError` naming ``what`` and the model and saying how to provide a local
    copy (``hub_id`` is the Hub id suggested for a folder).
    """
    _, _, transformers = _require()
    name = os.path.expanduser(os.fspath(model))
    local_only = not allow_download
    try:
        config = transformers.AutoConfig.from_pretrained(name, local_files_only=local_only)
        expected: Any = getattr(model_cls, "config_class")
        if not isinstance(config, expected):
            raise ModelError(
                f"{what} model '{name}' is a '{config.model_type}' model, not "
                f"'{expected.model_type}' ({what}); pass a {what} model such as '{hub_id}'"
            )
        loaded: Any = getattr(model_cls, "from_pretrained")(
            name, config=config, local_files_only=local_only
        )
        processor: P = getattr(processor_cls, "from_pretrained")(name, local_files_only=local_only)
    except ModelError:
        raise
    except Exception as err:  # from_pretrained raises OSError, ValueError, KeyError, ...
        raise _load_error(what, model, name, hub_id, allow_download, err) from err
    return loaded.eval(), processor


def _to_device(model: M, device: str, what: str) -> M:
    try:
        return getattr(model, "to")(device)  # type: ignore[no-any-return]
    except (RuntimeError, AssertionError, ValueError) as err:
        raise ModelError(f"{what}: cannot run on device {device!r} ({_reason(err)})") from err


class _OwlDetector:
    """OWL-ViT and OWLv2 share everything but their classes: the processor maps boxes
    back to the original image (OWL-ViT stretches the image to a square, OWLv2 pads it
    at the bottom and right, so boxes scale by ``max(W, H)``)."""

    _what: ClassVar[str]
    _model_cls: ClassVar[str]
    _processor_cls: ClassVar[str]
    DEFAULT_MODEL: ClassVar[str]

    def __init__(
        self,
        model: str | os.PathLike[str] | None = None,
        *,
        threshold: float = 0.1,
        device: str = "cpu",
        nms_iou: float | None = 0.5,
        allow_download: bool = False,
    ) -> None:
        """``model``: a local folder or a hub id (default :attr:`DEFAULT_MODEL`)."""
        model = self.DEFAULT_MODEL if model is None else model
        if not 0.0 <= threshold <= 1.0:
            raise ValueError(f"threshold must be in [0, 1], got {threshold}")
        if nms_iou is not None and not 0.0 < nms_iou <= 1.0:
            raise ValueError(f"nms_iou must be in (0, 1] or None, got {nms_iou}")
        self._torch, self._torchvision, transformers = _require()
        loaded, self._processor = load_pretrained(
            getattr(transformers, self._model_cls),
            getattr(transformers, self._processor_cls),
            model,
            what=self._what,
            hub_id=self.DEFAULT_MODEL,
            allow_download=allow_download,
        )
        self._model = _to_device(loaded, device, self._what)
        self.model = os.fspath(model)
        self.threshold = threshold
        self.device = device
        self.nms_iou = nms_iou

    def __repr__(self) -> str:
        return (
            f"{type(self).__name__}({self.model!r}, threshold={self.threshold}, "
            f"device={self.device!r}, nms_iou={self.nms_iou})"
        )

    def detect(self, frame: Frame, queries: Sequence[str]) -> list[Detection]:
        """Every box that scores above ``threshold`` on its best query, in the original
        image's pixels ``[x0, y0, x1, y1]`` clipped to ``[0, W] x [0, H]`` (boxes left
        with no area are dropped), with per-query non-maximum suppression at IoU
        ``nms_iou``; best score first. Raises :class:`FrameError` for a bad frame and
        :class:`ModelError` when the model fails."""
        frame = frame.validate()
        phrases = list(queries)
        if not phrases:
            return []
        torch = self._torch
        height, width = frame.rgb.shape[:2]
        try:
            with torch.inference_mode():
                inputs = self._processor(
                    text=[phrases], images=frame.rgb, return_tensors="pt", truncation=True,
                    input_data_format="channels_last",
                ).to(self.device)
                outputs = self._model(**inputs)
                result = self._processor.post_process_grounded_object_detection(
                    outputs, threshold=self.threshold, target_sizes=[(height, width)]
                )[0]
                boxes = result["boxes"]
                boxes = torch.stack(
                    [
                        boxes[:, 0].clamp(0, width),
                        boxes[:, 1].clamp(0, height),
                        boxes[:, 2].clamp(0, width),
                        boxes[:, 3].clamp(0, height),
                    ],
                    dim=1,
                )
                keep = (boxes[:, 2] > boxes[:, 0]) & (boxes[:, 3] > boxes[:, 1])
                boxes, scores, labels = boxes[keep], result["scores"][keep], result["labels"][keep]
                if self.nms_iou is None:
                    order = torch.sort(scores, descending=True, stable=True).indices
                else:
                    order = self._torchvision.ops.batched_nms(boxes, scores, labels, self.nms_iou)
                rows = boxes[order].cpu().tolist()
                picked = scores[order].cpu().tolist()
                label_ids = labels[order].cpu().tolist()
        except RuntimeError as err:
            raise ModelError(f"{self._what} failed on frame {frame.frame_id}: {_reason(err)}") from err
        return [
            Detection(box_xyxy=(b[0], b[1], b[2], b[3]), score=s, query=phrases[q])
            for b, s, q in zip(rows, picked, label_ids)
        ]


class OwlViTDetector(_OwlDetector):
    """OWL-ViT (``OwlViTForObjectDetection``) as a :class:`Detector`.

    ``model`` is a local folder or a Hub id, loaded offline unless ``allow_download``
    (see :func:`load_pretrained`). ``threshold`` is the score a box must exceed (0.1 is
    LIMP's). ``nms_iou``: OWL predicts one box per image patch and the patches over one
    object predict nearly the same box, so an object gives several boxes above the
    threshold; greedy non-maximum suppression among the boxes of one query, at IoU 0.5
    (the usual detection default), keeps one of them yet keeps two instances of a query
    that merely touch. Suppression is per query so that a box for "mug" never hides one
    for "cup" -- choosing between queries is grounding's job. ``None`` turns it off.
    """

    _what = "OWL-ViT"
    _model_cls = "OwlViTForObjectDetection"
    _processor_cls = "OwlViTProcessor"
    DEFAULT_MODEL = "google/owlvit-base-patch32"


class Owlv2Detector(_OwlDetector):
    """OWLv2 (``Owlv2ForObjectDetection``) as a :class:`Detector`; the arguments are
    :class:`OwlViTDetector`'s. OWLv2 pads the image to a square at the bottom and right
    before resizing it; boxes are mapped back to the original image and clipped, so a box
    in the padding is dropped."""

    _what = "OWLv2"
    _model_cls = "Owlv2ForObjectDetection"
    _processor_cls = "Owlv2Processor"
    DEFAULT_MODEL = "google/owlv2-base-patch16-ensemble"


class SamSegmenter:
    """SAM (``SamModel``) prompted with each detection's box, as a
    :class:`~limp_py.perception.segment.Segmenter`.

    The image is encoded once per frame; each box gives SAM's three candidate masks, of
    which the one with the highest predicted IoU is kept, resized to the frame (``H x W``
    ``bool``). ``model`` is loaded as in :func:`load_pretrained`.
    """

    DEFAULT_MODEL: ClassVar[str] = "facebook/sam-vit-base"

    def __init__(
        self,
        model: str | os.PathLike[str] = DEFAULT_MODEL,
        *,
        device: str = "cpu",
        allow_download: bool = False,
    ) -> None:
        self._torch, _, transformers = _require()
        loaded, self._processor = load_pretrained(
            transformers.SamModel,
            transformers.SamProcessor,
            model,
            what="SAM",
            hub_id=self.DEFAULT_MODEL,
            allow_download=allow_download,
        )
        self._model = _to_device(loaded, device, "SAM")
        self.model = os.fspath(model)
        self.device = device

    def __repr__(self) -> str:
        return f"SamSegmenter({self.model!r}, device={self.device!r})"

    def segment(self, frame: Frame, detections: Sequence[Detection]) -> list[Mask]:
        """One mask per detection, in order. Raises :class:`FrameError` for a bad frame
        and :class:`ModelError` when the model fails."""
        frame = frame.validate()
        dets = list(detections)
        if not dets:
            return []
        torch = self._torch
        boxes = [[[float(c) for c in d.box_xyxy] for d in dets]]
        try:
            with torch.inference_mode():
                inputs = self._processor(
                    images=frame.rgb, input_boxes=boxes, return_tensors="pt",
                    input_data_format="channels_last",
                )
                pixels = inputs["pixel_values"].to(self.device)
                outputs = self._model(
                    pixel_values=pixels,
                    input_boxes=inputs["input_boxes"].to(self.device, pixels.dtype),
                    multimask_output=True,
                )
                best = outputs.iou_scores[0].argmax(dim=-1)
                chosen = outputs.pred_masks[0, torch.arange(len(dets), device=best.device), best]
                masks = self._processor.post_process_masks(
                    [chosen.unsqueeze(1)], inputs["original_sizes"], inputs["reshaped_input_sizes"]
                )[0][:, 0].cpu().numpy()
        except RuntimeError as err:
            raise ModelError(f"SAM failed on frame {frame.frame_id}: {_reason(err)}") from err
        return [Mask(detection=d, mask=m) for d, m in zip(dets, masks)]
