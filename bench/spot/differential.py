#!/usr/bin/env python3
"""Differential corpus of limp's Büchi automata against Spot's.

Takes random LTL formulas from Spot's ``randltl`` (general ones, and co-safe ones kept
by ``ltlfilt --syntactic-guarantee``, over 2, 3 and 4 atoms), translates each with limp
(``limp automaton --kind buchi|ba --format hoa``) and with Spot (``ltl2tgba``,
``ltl2tgba -B``), and records for each formula a handful of lasso words with Spot's
verdict on each (``autfilt --accept-word`` on Spot's Büchi automaton), plus the sizes
of both translations. The words are random ultimately periodic words over the
formula's atoms, and one word Spot's automaton accepts and one its negation's accepts
(``%w``), made total by reading unmentioned atoms as false.

It writes the corpus as JSON (``fixtures/ltl/spot_corpus.json`` by default), which
``crates/automaton/tests/spot_corpus.rs`` checks without Spot, and prints a size table.
It also asks Spot whether limp's TGBA and Spot's have the same language
(``autfilt --equivalent-to``) and lists the formulas where they do not.

Spot is a checking tool, never a dependency: this script is the only thing that runs
it. Usage, from the repository root, after ``cargo build --bin limp``::

    python3 bench/spot/differential.py [--spot ../shared/tools/spot/bin]
        [--limp target/debug/limp] [--general 200] [--cosafe 100] [--seed 7]
        [--words 4] [--out fixtures/ltl/spot_corpus.json]
"""

from __future__ import annotations

import argparse
import json
import random
import re
import subprocess
import sys
import tempfile
from concurrent.futures import ThreadPoolExecutor
from pathlib import Path
from typing import Any

ATOMS = ["a", "b", "c", "d"]
ATOM_COUNTS = [2, 3, 4]


def run(cmd: list[str], stdin: str | None = None) -> str:
    """Runs a command, returns its stdout; raises with its stderr on failure.

    autfilt and ltlfilt exit 1 when no automaton or formula matches, which is an answer.
    """
    proc = subprocess.run(cmd, input=stdin, capture_output=True, text=True, check=False)
    filters = ("autfilt", "ltlfilt")
    if proc.returncode != 0 and not (proc.returncode == 1 and Path(cmd[0]).name in filters):
        raise RuntimeError(f"{' '.join(cmd)} exited {proc.returncode}: {proc.stderr.strip()}")
    return proc.stdout


def formulas(spot: Path, count: int, seed: int, cosafe: bool) -> list[str]:
    """`count` distinct random formulas, spread over ATOM_COUNTS atoms."""
    out: list[str] = []
    per = -(-count // len(ATOM_COUNTS))
    for i, n in enumerate(ATOM_COUNTS):
        gen = run([str(spot / "randltl"), "-n", str(per * (40 if cosafe else 3)),
                   "--seed", str(seed + i), *ATOMS[:n]])
        filt = [str(spot / "ltlfilt"), "--unique", "--ignore-errors"]
        if cosafe:
            filt.append("--syntactic-guarantee")
        kept = [f for f in run(filt, gen).splitlines() if f.strip() not in ("0", "1")]
        out.extend(kept[:per])
    return out[:count]


def formula_atoms(formula: str) -> list[str]:
    """The atoms a..d that occur in a Spot-printed formula (atoms are single letters)."""
    return sorted(set(re.findall(r"[a-d]", formula.replace("xor", " "))))


def spot_word(letters: list[list[str]], cycle: list[list[str]], atoms: list[str]) -> str:
    """A total lasso word in Spot's syntax (`a & !b; cycle{!a & b}`)."""
    def letter(true: list[str]) -> str:
        return " & ".join(a if a in true else f"!{a}" for a in atoms) or "1"
    prefix = "".join(letter(x) + "; " for x in letters)
    return prefix + "cycle{" + "; ".join(letter(x) for x in cycle) + "}"


def parse_spot_word(word: str, atoms: list[str]) -> tuple[list[list[str]], list[list[str]]] | None:
    """A word printed by `%w` (letters are cubes) made total: unmentioned atoms false."""
    match = re.fullmatch(r"\s*(.*?)\s*cycle\{(.*)\}\s*", word)
    if not match:
        return None

    def letters(text: str) -> list[list[str]]:
        out = []
        for cube in filter(None, (x.strip() for x in text.split(";"))):
            lits = [lit.strip() for lit in cube.split("&")]
            out.append(sorted(a for a in atoms if a in lits))
        return out

    return letters(match.group(1)), letters(match.group(2))


def stats(hoa: str, spot: Path) -> tuple[int, int]:
    """(states, edges) of an automaton in HOA, as autfilt counts them."""
    s, e = run([str(spot / "autfilt"), "--stats=%s,%e"], hoa).strip().split(",")
    return int(s), int(e)


def one(formula: str, klass: str, spot: Path, limp: Path, rng: random.Random,
        n_words: int, tmp: Path, index: int) -> dict[str, Any]:
    atoms = formula_atoms(formula)
    spot_tgba = run([str(spot / "ltl2tgba"), "-H", "-f", formula])
    spot_ba = run([str(spot / "ltl2tgba"), "-B", "-H", "-f", formula])
    limp_tgba = run([str(limp), "automaton", "--kind", "buchi", "--format", "hoa", "--ltl", formula])
    limp_ba = run([str(limp), "automaton", "--kind", "ba", "--format", "hoa", "--ltl", formula])
    ba_file = tmp / f"spot{index}.hoa"
    ba_file.write_text(spot_ba)

    words: list[tuple[list[list[str]], list[list[str]]]] = []
    for f in (formula, f"!({formula})"):
        w = run([str(spot / "ltl2tgba"), "-B", "--stats=%w", "-f", f]).strip()
        parsed = parse_spot_word(w, atoms) if w else None
        if parsed and parsed[1]:
            words.append(parsed)
    while len(words) < n_words + 2:
        def letter() -> list[str]:
            return sorted(a for a in atoms if rng.random() < 0.5)
        words.append(([letter() for _ in range(rng.randint(0, 3))],
                       [letter() for _ in range(rng.randint(1, 3))]))

    verdicts = []
    for prefix, cycle in words:
        text = spot_word(prefix, cycle, atoms)
        count = run([str(spot / "autfilt"), f"--accept-word={text}", "--count", str(ba_file)])
        verdicts.append({"prefix": prefix, "cycle": cycle, "spot_accepts": count.strip() == "1"})

    same = run([str(spot / "autfilt"), f"--equivalent-to={ba_file}", "--count"], limp_tgba)
    (ss, se), (bs, _) = stats(spot_tgba, spot), stats(spot_ba, spot)
    (ls, le), (lbs, _) = stats(limp_tgba, spot), stats(limp_ba, spot)
    return {
        "formula": formula, "class": klass, "atoms": atoms, "words": verdicts,
        "spot_states": ss, "spot_edges": se, "spot_ba_states": bs,
        "limp_states": ls, "limp_edges": le, "limp_ba_states": lbs,
        "_same_language": same.strip() == "1",
    }


def main() -> int:
    root = Path(__file__).resolve().parents[2]
    ap = argparse.ArgumentParser(description=__doc__.split("\n\n")[0])
    ap.add_argument("--spot", type=Path, default=root.parent / "shared/tools/spot/bin")
    ap.add_argument("--limp", type=Path, default=root / "target/debug/limp")
    ap.add_argument("--general", type=int, default=200)
    ap.add_argument("--cosafe", type=int, default=100)
    ap.add_argument("--seed", type=int, default=7)
    ap.add_argument("--words", type=int, default=4, help="random words per formula")
    ap.add_argument("--out", type=Path, default=root / "fixtures/ltl/spot_corpus.json")
    args = ap.parse_args()
    if not (args.spot / "ltl2tgba").is_file():
        print(f"Spot not found at {args.spot} (pass --spot DIR)", file=sys.stderr)
        return 2
    if not args.limp.is_file():
        print(f"limp not found at {args.limp} (cargo build --bin limp)", file=sys.stderr)
        return 2

    jobs = [(f, "general") for f in formulas(args.spot, args.general, args.seed, False)]
    jobs += [(f, "cosafe") for f in formulas(args.spot, args.cosafe, args.seed + 100, True)]
    rng = random.Random(args.seed)
    seeds = [rng.randrange(2**32) for _ in jobs]
    with tempfile.TemporaryDirectory() as tmp, ThreadPoolExecutor(4) as pool:
        rows = list(pool.map(
            lambda i: one(jobs[i][0], jobs[i][1], args.spot, args.limp,
                          random.Random(seeds[i]), args.words, Path(tmp), i),
            range(len(jobs))))

    differ = [r["formula"] for r in rows if not r.pop("_same_language")]
    header = {
        "about": "limp's Büchi automata against Spot 2.12.1; written by bench/spot/differential.py",
        "command": f"python3 bench/spot/differential.py --general {args.general} "
                   f"--cosafe {args.cosafe} --seed {args.seed} --words {args.words}",
    }
    with args.out.open("w") as out:
        out.write("{\n")
        for key, value in header.items():
            out.write(f"  {json.dumps(key)}: {json.dumps(value)},\n")
        out.write('  "formulas": [\n')
        out.write(",\n".join("    " + json.dumps(r, ensure_ascii=False) for r in rows))
        out.write("\n  ]\n}\n")

    print(f"{len(rows)} formulas, {sum(len(r['words']) for r in rows)} words -> {args.out}")
    print(f"language differs from Spot's (autfilt --equivalent-to): {len(differ)}")
    for f in differ:
        print(f"  {f}")
    print("| class | formulas | TGBA states limp / Spot | limp > Spot | limp ≥ 2× Spot | "
          "BA states limp / Spot | limp BA > Spot BA |")
    print("| --- | --- | --- | --- | --- | --- | --- |")
    for klass in ("general", "cosafe", None):
        rs = [r for r in rows if klass is None or r["class"] == klass]
        if not rs:
            continue
        bigger = sum(r["limp_states"] > r["spot_states"] for r in rs)
        double = sum(r["limp_states"] >= 2 * r["spot_states"] for r in rs)
        ba_bigger = sum(r["limp_ba_states"] > r["spot_ba_states"] for r in rs)
        print(f"| {klass or 'all'} | {len(rs)} | {sum(r['limp_states'] for r in rs)} / "
              f"{sum(r['spot_states'] for r in rs)} | {bigger} | {double} | "
              f"{sum(r['limp_ba_states'] for r in rs)} / {sum(r['spot_ba_states'] for r in rs)} | "
              f"{ba_bigger} |")
    return 1 if differ else 0


if __name__ == "__main__":
    sys.exit(main())
