"""Per-frame wall time of the whole perception pipeline (`perceive`): rendered frames of
the `home` fixture along a camera tour, through the oracle detector, and through tiny
random-weight OWL-ViT + SAM / box segmenter built as the model tests build them.

    .venv/bin/python bench/perception/pipeline.py [--frames N] [--size WxH]

Prints one row per detector: frames, total seconds, milliseconds per frame.
"""

from __future__ import annotations

import argparse
import sys
import tempfile
import time
from pathlib import Path

REPO = Path(__file__).resolve().parents[2]
sys.path.insert(0, str(REPO / "python/tests"))

import limp_py  # noqa: E402
from limp_py.perception import (  # noqa: E402
    BoxSegmenter,
    OracleDetector,
    OwlViTDetector,
    SamSegmenter,
    camera_tour,
    perceive,
    render_frames,
)


class _Folders:
    """What the model tests' fixture needs of pytest's ``tmp_path_factory``."""

    def __init__(self, root: Path) -> None:
        self.root = root

    def mktemp(self, name: str) -> Path:
        path = self.root / name
        path.mkdir()
        return path


def tiny_models(root: Path) -> dict[str, Path]:
    """The model tests' tiny OWL-ViT, OWLv2 and SAM folders."""
    import test_perception_models as t
    import transformers

    return t.models._get_wrapped_function()(transformers, _Folders(root))


def main() -> None:
    p = argparse.ArgumentParser()
    p.add_argument("--frames", type=int, default=48)
    p.add_argument("--size", default="320x240")
    a = p.parse_args()
    w, h = (int(v) for v in a.size.split("x"))
    scene = limp_py.Scene.from_spec(REPO / "fixtures/scenes/home.json")
    frames = render_frames(scene, camera_tour(scene)[: a.frames], width=w, height=h,
                           depth_noise=0.01)
    queries = ["sofa", "table", "chair", "fridge", "box", "sink"]
    runs = [("oracle", OracleDetector(scene, miss_rate=0.15, false_positives=0.1), None)]
    with tempfile.TemporaryDirectory() as tmp:
        try:
            m = tiny_models(Path(tmp))
            det = OwlViTDetector(m["owlvit-wide"], threshold=0.0)
            runs += [("tiny OWL-ViT + SAM", det, SamSegmenter(m["sam"])),
                     ("tiny OWL-ViT + box", det, BoxSegmenter())]
        except Exception as err:  # the extra is missing: the oracle alone
            print(f"tiny models unavailable: {err}", file=sys.stderr)
        print(f"| detector | frames | {w}x{h} total s | ms per frame |")
        print("| --- | ---: | ---: | ---: |")
        for name, detector, segmenter in runs:
            t0 = time.perf_counter()
            perceive(frames, queries, detector=detector, segmenter=segmenter, min_views=1)
            dt = time.perf_counter() - t0
            print(f"| {name} | {len(frames)} | {dt:.2f} | {1000 * dt / len(frames):.1f} |")


if __name__ == "__main__":
    main()
