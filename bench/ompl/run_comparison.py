#!/usr/bin/env python3
"""limp FMT* vs OMPL FMT (k-nearest) on every fmt-bench-problem/1 problem.

Runs both planners on the same problem, sample count and seed, interleaved (so that
machine load affects both alike), and prints a markdown table of medians over the
seeds: solve time, cost, cost / reference, the ratio of mean costs, success, peak RSS,
and the 1-minute load average seen during the run.

Usage:
  python3 bench/ompl/run_comparison.py --limp 'target/release/limp fmt' \
      --ompl /tmp/fmt_ompl --problems ../shared/bench/problems \
      --samples 1000 5000 20000 50000 --seeds 1 2 3 4 5 --raw results.jsonl
`--limp` is a command prefix taking `--problem P --samples N --seed S --json`, or, with
`--limp-style positional`, `P N S` (the `limp-bench` example `fmt_problem`).
"""
import argparse
import glob
import json
import os
import shlex
import statistics
import subprocess
import sys


def run(cmd):
    out = subprocess.run(cmd, capture_output=True, text=True, timeout=900)
    line = out.stdout.strip().splitlines()
    if not line:
        raise RuntimeError(f"{cmd}: no output, stderr: {out.stderr[-500:]}")
    return json.loads(line[-1])


def med(xs):
    xs = [x for x in xs if x is not None]
    return statistics.median(xs) if xs else None


def main():
    ap = argparse.ArgumentParser()
    ap.add_argument("--limp", required=True)
    ap.add_argument("--limp-style", choices=["cli", "positional"], default="cli")
    ap.add_argument("--ompl", required=True)
    ap.add_argument("--problems", required=True)
    ap.add_argument("--samples", type=int, nargs="+", default=[1000, 5000, 20000, 50000])
    ap.add_argument("--seeds", type=int, nargs="+", default=[1, 2, 3, 4, 5])
    ap.add_argument("--raw")
    args = ap.parse_args()
    raw = open(args.raw, "w") if args.raw else None
    rows = []
    loads = [os.getloadavg()[0]]
    for path in sorted(glob.glob(os.path.join(args.problems, "*.json"))):
        prob = json.load(open(path))
        ref = prob.get("reference", {}).get("cost")
        for n in args.samples:
            res = {"limp": [], "ompl": []}
            for s in args.seeds:
                if args.limp_style == "cli":
                    lcmd = shlex.split(args.limp) + ["--problem", path, "--samples", str(n), "--seed", str(s), "--json"]
                else:
                    lcmd = shlex.split(args.limp) + [path, str(n), str(s)]
                for name, cmd in (("limp", lcmd), ("ompl", [args.ompl, path, str(n), str(s)])):
                    r = run(cmd)
                    r["planner"] = name
                    res[name].append(r)
                    if raw:
                        raw.write(json.dumps(r) + "\n")
                        raw.flush()
            row = {"problem": prob["name"], "n": n, "ref": ref}
            for name in ("limp", "ompl"):
                rs = res[name]
                row[name] = {
                    "ms": med([r["solve_ms"] for r in rs]),
                    "cost": med([r["cost"] for r in rs if r["success"]]),
                    "succ": sum(1 for r in rs if r["success"]),
                    "rss": med([r.get("peak_rss_kib") for r in rs]),
                    "cc": med([r.get("collision_checks") for r in rs]),
                    "mean_cost": (statistics.mean([r["cost"] for r in rs if r["success"]])
                                  if any(r["success"] for r in rs) else None),
                }
            rows.append(row)
            loads.append(os.getloadavg()[0])
            l, o = row["limp"], row["ompl"]
            print(f"{row['problem']} n={n}: limp {l['ms']:.1f} ms cost {l['cost']} | "
                  f"ompl {o['ms']:.1f} ms cost {o['cost']}", file=sys.stderr, flush=True)
    runs = len(args.seeds)
    print(f"load average (1 min) during the run: min {min(loads):.1f}, median "
          f"{statistics.median(loads):.1f}, max {max(loads):.1f}")
    print()
    print(f"| problem | n | ref cost | limp ms | OMPL ms | speed-up | limp cost (/ref) | OMPL cost (/ref) "
          f"| mean cost limp/OMPL | success limp/OMPL | peak RSS limp/OMPL MiB |")
    print("|---|---:|---:|---:|---:|---:|---:|---:|---:|---:|---:|")
    for row in rows:
        l, o, ref = row["limp"], row["ompl"], row["ref"]
        def c(x):
            if x["cost"] is None:
                return "-"
            return f"{x['cost']:.3f} ({x['cost'] / ref:.4f})" if ref else f"{x['cost']:.3f}"
        speed = o["ms"] / l["ms"] if l["ms"] else float("nan")
        mr = (f"{l['mean_cost'] / o['mean_cost']:.4f}"
              if l["mean_cost"] and o["mean_cost"] else "-")
        print(f"| {row['problem']} | {row['n']} | {ref:.3f} | {l['ms']:.1f} | {o['ms']:.1f} | {speed:.1f}x "
              f"| {c(l)} | {c(o)} | {mr} | {l['succ']}/{runs} / {o['succ']}/{runs} "
              f"| {l['rss'] / 1024:.1f} / {o['rss'] / 1024:.1f} |")


if __name__ == "__main__":
    main()
