#!/usr/bin/env python3
"""`limp plan --ltl` end to end, per task type: median wall time (process start to plan
JSON written) and peak resident memory of the process, over several runs.

    python3 bench/planner/plan_timing.py --limp target/release/limp [--runs 7] [--mcap]

`--mcap` first builds each fixture scene into a scene MCAP (`limp scene build`) and
plans on that, as a robot would; without it the scene spec JSON is voxelised at load.
Prints a markdown table (BENCHMARKS.md / docs/benchmarks/planner.md).
"""

from __future__ import annotations

import argparse
import os
import platform
import statistics
import subprocess
import tempfile
import time
from pathlib import Path

REPO = Path(__file__).resolve().parents[2]
SCENES = REPO / "fixtures" / "scenes"

TASKS = [
    ("sequencing", "office_floor",
     "F(near[front_desk] & F(near[staircase] & F near[classroom]))"),
    ("any-order", "office_floor",
     "F near[front_desk] & F near[staircase] & F near[classroom]"),
    ("avoidance", "office_floor",
     "F(near[front_desk] & F near[staircase]) & G !near[elevator]"),
    ("disjunction", "lab_lounge", "F(near[red_sofa] | near[whiteboard])"),
    ("revisit", "lab_lounge", "F(near[tree] & F(near[red_sofa] & F near[tree]))"),
    ("pick-and-place", "lab_lounge",
     "F(near[green_plush_toy] & F(pick[green_plush_toy] & "
     "F(near[whiteboard::isinfrontof(green_plush_toy)] & "
     "F release[green_plush_toy, whiteboard::isinfrontof(green_plush_toy)])))"),
    ("scoped-avoidance", "kitchen_lounge",
     "F(pick[sprite_can] & (!near[trash_can] U release[sprite_can, sink]))"),
]


def run_once(cmd: list[str]) -> tuple[float, float]:
    """Wall seconds and peak RSS (MB) of one run; fails loudly on a non-zero exit."""
    start = time.perf_counter()
    proc = subprocess.Popen(cmd, stdout=subprocess.DEVNULL, stderr=subprocess.PIPE)
    _, status, usage = os.wait4(proc.pid, 0)
    wall = time.perf_counter() - start
    err = proc.stderr.read().decode() if proc.stderr else ""
    if os.waitstatus_to_exitcode(status) != 0:
        raise SystemExit(f"{' '.join(cmd)} failed: {err}")
    return wall, usage.ru_maxrss / 1024.0


def main() -> None:
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--limp", required=True, help="the limp binary to time")
    ap.add_argument("--runs", type=int, default=7)
    ap.add_argument("--mcap", action="store_true", help="plan on scene MCAPs")
    args = ap.parse_args()
    limp = str(Path(args.limp).resolve())
    with tempfile.TemporaryDirectory() as tmp:
        maps: dict[str, str] = {}
        for _, scene, _ in TASKS:
            spec = SCENES / f"{scene}.json"
            if args.mcap and scene not in maps:
                out = Path(tmp) / f"{scene}.mcap"
                subprocess.run([limp, "scene", "build", str(spec), "-o", str(out)],
                               check=True, capture_output=True)
                maps[scene] = str(out)
            maps.setdefault(scene, str(spec))
        print(f"machine: {platform.machine()}, {os.cpu_count()} cores, "
              f"load average {os.getloadavg()[0]:.2f}; {args.runs} runs per task; "
              f"map: {'scene MCAP' if args.mcap else 'scene spec JSON'}")
        print()
        print("| task type | scene | median wall (ms) | min (ms) | peak RSS (MB) |")
        print("| --- | --- | ---: | ---: | ---: |")
        for name, scene, formula in TASKS:
            cmd = [limp, "plan", "--map", maps[scene], "--ltl", formula,
                   "--output", str(Path(tmp) / "plan.json")]
            runs = [run_once(cmd) for _ in range(args.runs)]
            walls = [w * 1000 for w, _ in runs]
            print(f"| {name} | {scene} | {statistics.median(walls):.0f} | "
                  f"{min(walls):.0f} | {max(m for _, m in runs):.1f} |")


if __name__ == "__main__":
    main()
