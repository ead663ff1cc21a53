"""``limp-perceive``: recorded RGB-D frames in, a scene MCAP that ``limp plan --map``
reads out.

    limp-perceive FRAMES -o scene.mcap (--instruction TEXT | --queries a,b,c)
                  [--detector owlvit|owlv2|oracle] [--model PATH] [--segmenter box|sam]

``FRAMES`` is a Redwood or TUM folder, a ROS 2 bag (folder or ``.mcap``) or a scene MCAP
with RGB-D keyframes. A progress bar runs over the frames on stderr; the summary of the
instances found goes to stdout. Exit codes: 0 written, 2 bad input (a frame, file,
topic, model or option, named in the message); nothing is written on error.
"""

from __future__ import annotations

import argparse
import sys
from collections.abc import Sequence
from pathlib import Path

from limp_py._native import LimpError, Scene
from limp_py.perception.frame import Frame, PerceptionError
from limp_py.perception.models import Detector
from limp_py.perception.pipeline import perceive, queries_from_instruction
from limp_py.perception.segment import BoxSegmenter, Segmenter
from limp_py.perception.sources import read_frames

__all__ = ["main"]


def _parser() -> argparse.ArgumentParser:
    p = argparse.ArgumentParser(
        prog="limp-perceive",
        description="Build a scene MCAP for `limp plan --map` from recorded RGB-D frames.",
    )
    p.add_argument("frames", type=Path, help="Redwood/TUM folder, ROS 2 bag, or scene MCAP with keyframes")
    p.add_argument("-o", "--output", type=Path, required=True, help="the scene MCAP to write")
    what = p.add_mutually_exclusive_group(required=True)
    what.add_argument("--instruction", help="look for the referents of this instruction")
    what.add_argument("--queries", help="comma-separated phrases to look for")
    p.add_argument("--translator", default="offline", choices=["offline", "llm"],
                   help="translator that reads --instruction (default offline)")
    p.add_argument("--detector", default="owlvit", choices=["owlvit", "owlv2", "oracle"])
    p.add_argument("--model", help="detector weights: a local folder or a cached hub id")
    p.add_argument("--threshold", type=float, default=0.1, help="detector score threshold (0.1)")
    p.add_argument("--segmenter", default="box", choices=["box", "sam"],
                   help="box: box interior cut at depth edges (default); sam: SAM box prompts")
    p.add_argument("--sam-model", help="SAM weights: a local folder or a cached hub id")
    p.add_argument("--truth", type=Path,
                   help="--detector oracle: the scene (spec JSON or MCAP) the frames show")
    p.add_argument("--device", default="cpu", help="torch device for the models (cpu)")
    p.add_argument("--camera", help="camera name in a scene MCAP with several")
    p.add_argument("--max-frames", type=int, help="read at most this many frames")
    p.add_argument("--stride", type=int, default=1, help="use every N-th frame (1)")
    p.add_argument("--min-views", type=int, default=2,
                   help="frames an object must be seen in (2; at most the frame count)")
    p.add_argument("--resolution", type=float, default=0.05, help="scene voxel size, m (0.05)")
    p.add_argument("--robot-start", help="x,y,z of the robot's start (default: under the first camera)")
    p.add_argument("--robot-radius", type=float, default=0.35)
    p.add_argument("--robot-height", type=float, default=0.9)
    p.add_argument("--name", default=None, help="scene name (default: the output's stem)")
    p.add_argument("--no-progress", action="store_true", help="no progress bar")
    return p


def _queries(args: argparse.Namespace) -> list[str]:
    if args.queries is not None:
        out = [q.strip() for q in args.queries.split(",") if q.strip()]
        if not out:
            raise PerceptionError("--queries: no phrase given")
        return out
    return queries_from_instruction(args.instruction, translator=args.translator)


def _models(args: argparse.Namespace) -> tuple[Detector, Segmenter | None]:
    if args.detector == "oracle":
        if args.truth is None:
            raise PerceptionError("--detector oracle needs --truth SCENE (the scene the frames show)")
        from limp_py.perception.oracle import OracleDetector

        truth = Scene.from_mcap(args.truth) if args.truth.suffix == ".mcap" else Scene.from_spec(args.truth)
        return OracleDetector(truth), None
    from limp_py.perception import models

    kw = {"threshold": args.threshold, "device": args.device}
    if args.model is not None:
        kw["model"] = args.model
    detector: Detector = (models.OwlViTDetector if args.detector == "owlvit" else models.Owlv2Detector)(**kw)
    segmenter: Segmenter
    if args.segmenter == "sam":
        skw = {"device": args.device}
        if args.sam_model is not None:
            skw["model"] = args.sam_model
        segmenter = models.SamSegmenter(**skw)
    else:
        segmenter = BoxSegmenter()
    return detector, segmenter


def _robot_start(text: str | None) -> list[float] | None:
    if text is None:
        return None
    try:
        values = [float(v) for v in text.split(",")]
    except ValueError:
        values = []
    if len(values) != 3:
        raise PerceptionError(f"--robot-start: expected x,y,z, got {text!r}")
    return values


def _progress(enabled: bool):  # type: ignore[no-untyped-def]
    if not enabled:
        return None, lambda: None
    try:
        from tqdm import tqdm
    except ImportError:
        return None, lambda: None
    bar = tqdm(unit="frame", desc="perceiving", file=sys.stderr, leave=False)

    def step(frame: Frame, masks: int) -> None:
        bar.set_postfix_str(f"{frame.frame_id}: {masks} masks")
        bar.update(1)

    return step, bar.close


def run(argv: Sequence[str] | None = None) -> int:
    args = _parser().parse_args(argv)
    try:
        queries = _queries(args)
        start = _robot_start(args.robot_start)
        detector, segmenter = _models(args)
        frames = read_frames(args.frames, camera=args.camera, max_frames=args.max_frames,
                             stride=args.stride)
        step, close = _progress(not args.no_progress)
        try:
            found = perceive(frames, queries, detector=detector, segmenter=segmenter,
                             min_views=args.min_views, progress=step)
        finally:
            close()
        scene = found.scene(name=args.name or args.output.stem, robot_start=start,
                            robot_radius=args.robot_radius, robot_height=args.robot_height,
                            resolution=args.resolution)
        scene.to_mcap(args.output)  # atomic: a failed run leaves no half file
    except (LimpError, OSError) as err:
        print(f"limp-perceive: error: {err}", file=sys.stderr)
        return 2
    print(f"{found.frames} frames, queries: {', '.join(queries)}")
    print(f"{len(found.instances)} instances ({found.dropped} seen in fewer than "
          f"{min(args.min_views, found.frames)} frames left out), "
          f"{len(found.environment)} map points, floor at z = {found.floor_z:.3f} m")
    for i in found.instances:
        c = ", ".join(f"{v:.2f}" for v in i.center)
        s = " x ".join(f"{v:.2f}" for v in i.size)
        print(f"  {i.id:<24} {i.label:<20} centre ({c})  size {s} m  score {i.score:.2f}  "
              f"{i.frames} frames")
    print(f"wrote {args.output}")
    return 0


def main() -> None:
    """The console script."""
    sys.exit(run())
