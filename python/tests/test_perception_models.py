"""The perception models (limp_py/perception/models.py) and the box segmenter
(limp_py/perception/segment.py).

The detectors and SAM run on tiny random-weight models of the real architectures
(OWL-ViT, OWLv2, SAM: hidden size 16-32, 2 layers, 64 x 64 input), saved with their
processors to a temporary folder and loaded through the production constructors with no
network (sockets refuse to connect). In the OWL models whose box head is zeroed, every
patch predicts its prior box -- centred on the patch grid's corner ``(i/4, j/4)``, a
quarter of the model's input wide -- so the boxes in original pixels are known by hand;
their class heads' shift and scale are zeroed too, so a score is the sigmoid of a cosine,
in ``[0.27, 0.73]``.
The model tests skip without the ``perception`` extra; the box segmenter's do not.
"""

from __future__ import annotations

import doctest
import itertools
import json
import socket
import subprocess
import sys
from pathlib import Path
from types import ModuleType
from typing import Any

import numpy as np
import pytest

from limp_py.perception import segment
from limp_py.perception.frame import Detection, Frame, FrameError, ModelError, PerceptionError
from limp_py.perception.models import (
    Detector,
    OwlViTDetector,
    Owlv2Detector,
    SamSegmenter,
)
from limp_py.perception.segment import BoxSegmenter, Segmenter

NEEDS = (
    "torch, torchvision and transformers are not installed; "
    "pip install 'limp-py[perception]' to test the perception models"
)
QUERIES = ["a mug", "red sofa", "the whiteboard in front of the red sofa by the window of the lounge"]


@pytest.fixture(autouse=True)
def no_network(monkeypatch: pytest.MonkeyPatch) -> None:
    """Nothing may download: the Hub is offline and sockets refuse to connect."""

    def refuse(self: socket.socket, address: Any) -> None:
        raise AssertionError(f"a test tried to connect to {address}")

    monkeypatch.setenv("HF_HUB_OFFLINE", "1")
    monkeypatch.setattr(socket.socket, "connect", refuse)


def frame(height: int, width: int, depth: np.ndarray | None = None, seed: int = 0) -> Frame:
    rng = np.random.default_rng(seed)
    return Frame(
        rgb=rng.integers(0, 256, (height, width, 3), dtype=np.uint8),
        depth=np.full((height, width), 2.0, np.float32) if depth is None else depth,
        K=np.array([[500.0, 0, width / 2], [0, 500.0, height / 2], [0, 0, 1]]),
        T_map_camera=np.eye(4),
        timestamp=0.0,
        frame_id="f0",
    )


# --- tiny models ---------------------------------------------------------------------


def tiny_tokenizer(transformers: ModuleType) -> Any:
    """A CLIP tokenizer over bytes alone (no merges), with CLIP's layout: the start and
    end tokens have the highest ids (OWL pools the text at the highest id, and treats a
    query whose first id is 0 as padding)."""
    from tokenizers.pre_tokenizers import ByteLevel

    chars = sorted(ByteLevel.alphabet())
    vocab = {c: i for i, c in enumerate(chars + [c + "</w>" for c in chars])}
    vocab["<|startoftext|>"] = len(vocab)
    vocab["<|endoftext|>"] = len(vocab)
    return transformers.CLIPTokenizer(vocab=vocab, merges=[], model_max_length=16)


def owl_config(config_cls: Any, vocab_size: int) -> Any:
    return config_cls(
        text_config=dict(
            vocab_size=vocab_size, hidden_size=32, intermediate_size=64, num_hidden_layers=2,
            num_attention_heads=2, max_position_embeddings=16, bos_token_id=vocab_size - 2,
            eos_token_id=vocab_size - 1, pad_token_id=vocab_size - 1,
        ),
        vision_config=dict(
            hidden_size=32, intermediate_size=64, num_hidden_layers=2, num_attention_heads=2,
            image_size=64, patch_size=16,
        ),
        projection_dim=32,
    )


@pytest.fixture(scope="session")
def hf() -> ModuleType:
    pytest.importorskip("torch", reason=NEEDS)
    pytest.importorskip("torchvision", reason=NEEDS)
    transformers: ModuleType = pytest.importorskip("transformers", reason=NEEDS)
    return transformers


@pytest.fixture(scope="session")
def models(hf: ModuleType, tmp_path_factory: pytest.TempPathFactory) -> dict[str, Path]:
    """Folders of tiny models: ``owlvit``/``owlv2`` (prior boxes), ``owlvit-wide``/
    ``owlv2-wide`` (boxes 95 % of the input wide, so they overlap and cross the image's
    edges), ``sam``."""
    import torch

    root = tmp_path_factory.mktemp("models")
    tokenizer = tiny_tokenizer(hf)
    kinds = {
        "owlvit": (hf.OwlViTConfig, hf.OwlViTForObjectDetection, hf.OwlViTProcessor,
                   hf.OwlViTImageProcessor(size={"height": 64, "width": 64},
                                           crop_size={"height": 64, "width": 64})),
        "owlv2": (hf.Owlv2Config, hf.Owlv2ForObjectDetection, hf.Owlv2Processor,
                  hf.Owlv2ImageProcessor(size={"height": 64, "width": 64})),
    }
    folders = {}
    for (name, (config_cls, model_cls, processor_cls, images)), wide in itertools.product(
        kinds.items(), (False, True)
    ):
        torch.manual_seed(0)
        model = model_cls(owl_config(config_cls, len(tokenizer))).eval()
        with torch.no_grad():
            for layer in (model.class_head.logit_shift, model.class_head.logit_scale):
                layer.weight.zero_()
                layer.bias.zero_()
            model.box_head.dense2.weight.zero_()
            model.box_head.dense2.bias.copy_(torch.tensor([0.0, 0.0, 4.0, 4.0] if wide else [0.0] * 4))
        folder = root / (f"{name}-wide" if wide else name)
        model.save_pretrained(folder)
        processor_cls(image_processor=images, tokenizer=tokenizer).save_pretrained(folder)
        folders[folder.name] = folder

    torch.manual_seed(0)
    sam = hf.SamModel(hf.SamConfig(
        vision_config=dict(
            hidden_size=32, output_channels=16, num_hidden_layers=2, num_attention_heads=2,
            image_size=64, patch_size=16, window_size=2, global_attn_indexes=[1],
            num_pos_feats=8, mlp_dim=64,
        ),
        prompt_encoder_config=dict(hidden_size=16, image_size=64, patch_size=16, mask_input_channels=4),
        mask_decoder_config=dict(hidden_size=16, mlp_dim=32, num_attention_heads=2, iou_head_hidden_dim=16),
    )).eval()
    folders["sam"] = root / "sam"
    sam.save_pretrained(folders["sam"])
    hf.SamProcessor(image_processor=hf.SamImageProcessor(
        size={"longest_edge": 64}, pad_size={"height": 64, "width": 64},
        mask_size={"longest_edge": 16}, mask_pad_size={"height": 16, "width": 16},
    )).save_pretrained(folders["sam"])
    return folders


DETECTORS = {"owlvit": OwlViTDetector, "owlv2": Owlv2Detector}


def assert_boxes(dets: list[Detection], expected: list[tuple[int, int, int, int]]) -> None:
    """The detections' boxes are ``expected``, in any order, to 0.05 pixels."""
    got = sorted((d.box_xyxy for d in dets), key=lambda box: tuple(round(c) for c in box))
    assert len(got) == len(expected)
    np.testing.assert_allclose(np.array(got), np.array(sorted(expected)), atol=0.05)


# --- detectors -----------------------------------------------------------------------


@pytest.mark.parametrize("kind", ["owlvit", "owlv2"])
def test_detections_are_boxes_in_original_pixels(models: dict[str, Path], kind: str) -> None:
    detector = DETECTORS[kind](models[f"{kind}-wide"], threshold=0.0, nms_iou=None)
    assert isinstance(detector, Detector)
    dets = detector.detect(frame(48, 80), QUERIES)
    assert dets
    for d in dets:
        x0, y0, x1, y1 = d.box_xyxy
        assert 0 <= x0 < x1 <= 80 and 0 <= y0 < y1 <= 48
        assert 0 < d.score <= 1
        assert d.query in QUERIES
    assert [d.score for d in dets] == sorted((d.score for d in dets), reverse=True)
    # The wide boxes cross the image's edges: they were clipped, not dropped.
    assert any(d.box_xyxy[0] == 0 for d in dets) and any(d.box_xyxy[2] == 80 for d in dets)


def test_owlvit_boxes_scale_by_width_and_height(models: dict[str, Path]) -> None:
    # OWL-ViT stretches the 80 x 48 image to 64 x 64: a prior box is (i/4 -+ 1/8) * 80
    # across and (j/4 -+ 1/8) * 48 down, clipped to the image.
    dets = OwlViTDetector(models["owlvit"], threshold=0.0, nms_iou=None).detect(frame(48, 80), QUERIES)
    xs = [(10, 30), (30, 50), (50, 70), (70, 80)]
    ys = [(6, 18), (18, 30), (30, 42), (42, 48)]
    assert_boxes(dets, [(x0, y0, x1, y1) for (x0, x1) in xs for (y0, y1) in ys])


@pytest.mark.parametrize(("height", "width"), [(48, 80), (80, 48)])
def test_owlv2_boxes_undo_the_square_padding(models: dict[str, Path], height: int, width: int) -> None:
    # OWLv2 pads the image at the bottom/right to 80 x 80, so a prior box is
    # (i/4 -+ 1/8) * 80 on both axes; clipped to the image, those in the padding go.
    dets = Owlv2Detector(models["owlv2"], threshold=0.0, nms_iou=None).detect(frame(height, width), QUERIES)
    spans = [(10, 30), (30, 50), (50, 70), (70, 90)]
    expected = [
        (x0, y0, min(x1, width), min(y1, height))
        for (x0, x1) in spans for (y0, y1) in spans if x0 < width and y0 < height
    ]
    assert len(expected) == 8
    assert_boxes(dets, expected)


@pytest.mark.parametrize("kind", ["owlvit", "owlv2"])
def test_threshold_keeps_the_boxes_that_score_above_it(models: dict[str, Path], kind: str) -> None:
    f = frame(48, 80)
    every = DETECTORS[kind](models[kind], threshold=0.0, nms_iou=None).detect(f, QUERIES)
    above = DETECTORS[kind](models[kind], threshold=0.5, nms_iou=None).detect(f, QUERIES)
    assert all(d.score > 0.5 for d in above)
    assert above == [d for d in every if d.score > 0.5]
    assert 0 < len(above) < len(every)


@pytest.mark.parametrize("kind", ["owlvit", "owlv2"])
def test_nms_suppresses_overlaps_within_a_query(models: dict[str, Path], kind: str) -> None:
    f = frame(48, 80)
    every = DETECTORS[kind](models[f"{kind}-wide"], threshold=0.0, nms_iou=None).detect(f, QUERIES)
    kept = DETECTORS[kind](models[f"{kind}-wide"], threshold=0.0, nms_iou=0.5).detect(f, QUERIES)

    def iou(a: Detection, b: Detection) -> float:
        (ax0, ay0, ax1, ay1), (bx0, by0, bx1, by1) = a.box_xyxy, b.box_xyxy
        inter = max(0.0, min(ax1, bx1) - max(ax0, bx0)) * max(0.0, min(ay1, by1) - max(ay0, by0))
        return inter / ((ax1 - ax0) * (ay1 - ay0) + (bx1 - bx0) * (by1 - by0) - inter)

    assert any(iou(a, b) > 0.5 for a, b in itertools.combinations(every, 2) if a.query == b.query)
    assert all(iou(a, b) <= 0.5 for a, b in itertools.combinations(kept, 2) if a.query == b.query)
    assert set(kept) < set(every)
    assert [d.score for d in kept] == sorted((d.score for d in kept), reverse=True)
    # The best box of each query survives.
    assert {d.query for d in kept} == {d.query for d in every}
    assert all(next(d for d in every if d.query == q) in kept for q in {d.query for d in every})


@pytest.mark.parametrize("kind", ["owlvit", "owlv2"])
def test_detection_is_deterministic(models: dict[str, Path], kind: str) -> None:
    f = frame(48, 80)
    first = DETECTORS[kind](models[f"{kind}-wide"])
    second = DETECTORS[kind](models[f"{kind}-wide"], allow_download=True)  # a folder needs no network
    dets = first.detect(f, QUERIES)
    assert dets and dets == first.detect(f, QUERIES) == second.detect(f, QUERIES)
    assert first.detect(f, []) == []


def test_detect_rejects_a_bad_frame(models: dict[str, Path]) -> None:
    f = frame(48, 80)
    bad = Frame(rgb=f.rgb[:, :79], depth=f.depth, K=f.K, T_map_camera=f.T_map_camera,
                timestamp=0.0, frame_id="f7")
    with pytest.raises(FrameError, match="frame f7: depth is 48x80 but rgb is 48x79"):
        OwlViTDetector(models["owlvit"]).detect(bad, QUERIES)


@pytest.mark.parametrize("bad", [dict(threshold=1.5), dict(threshold=-0.1), dict(nms_iou=0.0)])
def test_detector_arguments_are_checked(bad: dict[str, Any]) -> None:
    with pytest.raises(ValueError):
        OwlViTDetector("unused", **bad)


# --- SAM -----------------------------------------------------------------------------


def test_sam_gives_one_full_size_mask_per_detection(models: dict[str, Path], hf: ModuleType) -> None:
    import torch

    f = frame(48, 80)
    dets = [
        Detection((10.0, 5.0, 40.0, 30.0), 0.9, "a mug"),
        Detection((0.0, 0.0, 80.0, 48.0), 0.4, "red sofa"),
    ]
    segmenter = SamSegmenter(models["sam"])
    assert isinstance(segmenter, Segmenter)
    masks = segmenter.segment(f, dets)
    assert [m.detection for m in masks] == dets
    for m in masks:
        assert m.mask.shape == (48, 80) and m.mask.dtype == np.bool_
    again = segmenter.segment(f, dets)
    assert all(np.array_equal(a.mask, b.mask) for a, b in zip(masks, again))
    assert segmenter.segment(f, []) == []

    # Each is the best-scoring of SAM's three masks, run by hand.
    model = hf.SamModel.from_pretrained(models["sam"]).eval()
    processor = hf.SamProcessor.from_pretrained(models["sam"])
    inputs = processor(images=f.rgb, input_boxes=[[list(d.box_xyxy) for d in dets]], return_tensors="pt")
    with torch.inference_mode():
        out = model(pixel_values=inputs["pixel_values"], input_boxes=inputs["input_boxes"].float())
    every = processor.post_process_masks(
        out.pred_masks, inputs["original_sizes"], inputs["reshaped_input_sizes"]
    )[0]
    for i, m in enumerate(masks):
        assert np.array_equal(m.mask, every[i, int(out.iou_scores[0, i].argmax())].numpy())


# --- loading -------------------------------------------------------------------------

CLASSES = [(OwlViTDetector, "OWL-ViT"), (Owlv2Detector, "OWLv2"), (SamSegmenter, "SAM")]


@pytest.mark.parametrize(("cls", "what"), CLASSES)
def test_a_missing_folder_says_how_to_get_one(hf: ModuleType, tmp_path: Path, cls: Any, what: str) -> None:
    missing = tmp_path / "nowhere"
    with pytest.raises(ModelError) as err:
        cls(missing)
    message = str(err.value)
    assert f"{what} model folder '{missing}' does not exist" in message
    assert f"hf download {cls.DEFAULT_MODEL} --local-dir {missing}" in message


@pytest.mark.parametrize(("cls", "what"), CLASSES)
def test_a_hub_id_not_in_the_cache_is_not_downloaded(hf: ModuleType, cls: Any, what: str) -> None:
    with pytest.raises(ModelError) as err:
        cls("limp-test/no-such-model")
    assert str(err.value) == (
        f"{what} model 'limp-test/no-such-model' is not available offline: download it once with "
        "`hf download limp-test/no-such-model --local-dir DIR` (or pass allow_download=True) and "
        "pass DIR as the model (--model DIR)"
    )


@pytest.mark.parametrize(
    "files",
    [
        {},
        {"notes.txt": "hello"},
        {"config.json": "{not json"},
        {"config.json": json.dumps({"model_type": "owlvit"})},
    ],
    ids=["empty", "junk", "bad-json", "no-weights"],
)
def test_a_folder_that_is_not_a_model_is_refused(
    hf: ModuleType, tmp_path: Path, files: dict[str, str]
) -> None:
    for name, text in files.items():
        (tmp_path / name).write_text(text)
    with pytest.raises(ModelError) as err:
        OwlViTDetector(str(tmp_path))
    message = str(err.value)
    assert message.startswith(f"OWL-ViT model folder '{tmp_path}' does not hold a usable OWL-ViT model (")
    assert "hf download google/owlvit-base-patch32 --local-dir DIR" in message


def test_a_model_of_another_architecture_is_refused(models: dict[str, Path]) -> None:
    with pytest.raises(ModelError, match=r"is a 'owlv2' model, not 'owlvit' \(OWL-ViT\)"):
        OwlViTDetector(models["owlv2"])
    with pytest.raises(ModelError, match=r"is a 'owlvit' model, not 'sam' \(SAM\)"):
        SamSegmenter(models["owlvit"])


def test_a_file_is_not_a_model_folder(hf: ModuleType, tmp_path: Path) -> None:
    weights = tmp_path / "model.safetensors"
    weights.write_bytes(b"")
    with pytest.raises(ModelError, match="is a file, not a model folder"):
        SamSegmenter(weights)


def test_without_the_extra_the_models_say_what_to_install(monkeypatch: pytest.MonkeyPatch) -> None:
    monkeypatch.setitem(sys.modules, "torch", None)  # `import torch` now raises ImportError
    for cls in (OwlViTDetector, Owlv2Detector, SamSegmenter):
        with pytest.raises(ModelError, match=r"pip install 'limp-py\[perception\]'"):
            cls()


def test_the_modules_import_without_torch() -> None:
    code = (
        "import sys\n"
        "for name in ('torch', 'torchvision', 'transformers'):\n"
        "    sys.modules[name] = None\n"
        "import limp_py.perception.models, limp_py.perception.segment\n"
    )
    subprocess.run([sys.executable, "-c", code], check=True)


# --- BoxSegmenter --------------------------------------------------------------------


@pytest.fixture
def wall_and_box() -> np.ndarray:
    """60 x 80 depth: a wall at 3 m and a box-shaped object at 1.5 m over rows 20-39 and
    columns 30-59."""
    depth = np.full((60, 80), 3.0, np.float32)
    depth[20:40, 30:60] = 1.5
    return depth


def one_mask(depth: np.ndarray, box: tuple[float, float, float, float], **kwargs: float) -> np.ndarray:
    f = frame(depth.shape[0], depth.shape[1], depth=depth)
    [m] = BoxSegmenter(**kwargs).segment(f, [Detection(box, 0.9, "q")])
    assert m.mask.shape == depth.shape and m.mask.dtype == np.bool_
    return m.mask


def test_box_segmenter_keeps_the_object_and_drops_the_wall(wall_and_box: np.ndarray) -> None:
    # Box columns 25-54, rows 15-44 (30 x 30 = 900 pixels); its centre region, columns
    # 33-47 and rows 23-37, is all object, so the mask is the object within the box:
    # rows 20-39 x columns 30-54 = 20 x 25.
    mask = one_mask(wall_and_box, (25.0, 15.0, 55.0, 45.0))
    assert mask.sum() == 20 * 25
    assert mask[20:40, 30:55].all()


def test_box_segmenter_cuts_off_what_is_not_connected(wall_and_box: np.ndarray) -> None:
    depth = wall_and_box
    depth[15:18, 25:28] = 1.55  # 9 pixels at the object's depth, across the wall from it
    depth[25, 35:40] = np.nan  # 5 object pixels without a reading
    depth[30, 40] = 0.0  # and one more
    depth[38:40, 45:50] = 1.6  # 10 pixels a little behind, still within 0.15 m
    mask = one_mask(depth, (25.0, 15.0, 55.0, 45.0))
    assert mask.sum() == 20 * 25 - 5 - 1
    assert not mask[15:18, 25:28].any() and mask[38:40, 45:50].all()


def test_box_segmenter_tolerance_grows_with_depth() -> None:
    # An object at 2 m and its step at +0.15 m: within max(0.1, 10 % of 2 m) = 0.2 m,
    # kept; a step at +0.25 m is cut. With a 0.1 m floor and no relative part, both go.
    depth = np.full((40, 40), 5.0, np.float32)
    depth[10:30, 10:30] = 2.0
    depth[10:30, 26:28] = 2.15
    depth[10:30, 28:30] = 2.25
    assert one_mask(depth, (10.0, 10.0, 30.0, 30.0)).sum() == 20 * 18
    assert one_mask(depth, (10.0, 10.0, 30.0, 30.0), relative_tolerance=0.0).sum() == 20 * 16


def test_box_segmenter_reference_is_the_median() -> None:
    # The object (columns 0-21 at 1.5 m) fills 12 of the centre region's 20 columns
    # (10-29), the wall at 3 m the rest: the median is the object's depth (a mean, 2.1 m,
    # would match neither).
    depth = np.full((40, 40), 3.0, np.float32)
    depth[:, :22] = 1.5
    mask = one_mask(depth, (0.0, 0.0, 40.0, 40.0))
    assert mask.sum() == 40 * 22 and mask[:, :22].all()


def test_box_segmenter_edge_cases(wall_and_box: np.ndarray) -> None:
    depth = wall_and_box
    # A box that overhangs the image is clipped: columns 70-79, rows 0-59 -- all wall.
    assert one_mask(depth, (70.0, -5.0, 90.0, 70.0)).sum() == 10 * 60
    # Fractional edges: x0 <= u < x1 gives columns 31-34, rows 21-23.
    assert one_mask(depth, (30.5, 20.2, 34.5, 23.9)).sum() == 4 * 3
    # A box too thin for a centre region uses its one column.
    assert one_mask(depth, (40.0, 20.0, 41.0, 40.0)).sum() == 20
    # No pixels, or no reading in the centre region: an empty mask.
    assert one_mask(depth, (10.0, 10.0, 10.0, 20.0)).sum() == 0
    assert one_mask(depth, (-20.0, 10.0, -10.0, 20.0)).sum() == 0
    depth[25:35, 40:50] = np.nan
    assert one_mask(depth, (37.5, 22.5, 52.5, 37.5)).sum() == 0
    with pytest.raises(PerceptionError, match="the box of detection 'q' is not finite"):
        one_mask(depth, (0.0, 0.0, float("nan"), 10.0))


def test_box_segmenter_keeps_the_order_of_the_detections(wall_and_box: np.ndarray) -> None:
    dets = [
        Detection((25.0, 15.0, 55.0, 45.0), 0.9, "object"),
        Detection((70.0, 0.0, 80.0, 60.0), 0.5, "wall"),
    ]
    masks = BoxSegmenter().segment(frame(60, 80, depth=wall_and_box), dets)
    assert [m.detection for m in masks] == dets
    assert [int(m.mask.sum()) for m in masks] == [500, 600]
    assert isinstance(BoxSegmenter(), Segmenter)
    with pytest.raises(ValueError):
        BoxSegmenter(min_tolerance=-1.0)


def test_segment_module_example() -> None:
    assert doctest.testmod(segment).failed == 0


@pytest.mark.parametrize("kind", ["owlvit", "owlv2"])
def test_the_whole_pipeline_accepts_the_models_output(models: dict[str, Path], kind: str) -> None:
    """Tiny random detectors and SAM drive ``perceive`` on rendered frames of a fixture
    scene: every instance's evidence answers one of the queries, and the result is a
    scene ``limp plan`` can read."""
    import limp_py
    from limp_py.perception import camera_tour, perceive, render_frames

    repo = Path(__file__).resolve().parents[2]
    scene = limp_py.Scene.from_spec(repo / "fixtures/scenes/home.json")
    frames = render_frames(scene, camera_tour(scene, spacing=4.0, headings=2)[:6],
                           width=96, height=72)
    queries = ["sofa", "table"]
    detector = DETECTORS[kind](models[f"{kind}-wide"], threshold=0.0)
    found = perceive(frames, queries, detector=detector, segmenter=SamSegmenter(models["sam"]),
                     min_views=1, min_support=0.0)
    assert found.frames == 6
    assert found.instances, "the tiny models' boxes gave no instance"
    for i in found.instances:
        assert {e["label"] for e in i.evidence} <= set(queries)
        assert 0.0 <= i.score <= 1.0
    again = perceive(frames, queries, detector=detector, segmenter=BoxSegmenter(), min_views=1,
                     min_support=0.0)
    assert again.scene(name="tiny").name == "tiny"
