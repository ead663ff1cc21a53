"""The CLI and Python are two shells over one pipeline façade (`limp_pipeline`): for every
fixture instruction (`fixtures/scenes/coverage.json`, each in its scene), `limp plan
--output` and `limp_py.plan(...).to_json()` give the same bytes, and when there is no
plan both refuse with the same reason.
"""

from __future__ import annotations

import json
import subprocess
import tempfile
from concurrent.futures import ThreadPoolExecutor
from pathlib import Path

import pytest

import limp_py

from conftest import SCENES, limp_binary

COVERAGE = json.loads((SCENES / "coverage.json").read_text())["instructions"]


def _cli(args: list[str], out: Path) -> tuple[int, str | None, str]:
    """`limp plan ARGS --output OUT`: exit code, the file written (if any), stderr."""
    proc = subprocess.run([str(limp_binary()), "plan", *args, "--output", str(out)],
                          capture_output=True, text=True)
    return proc.returncode, out.read_text() if out.exists() else None, proc.stderr


def _py(scenes: dict[str, limp_py.Scene], scene: str, instruction: str) -> tuple[str, str]:
    """("plan", JSON + newline as the CLI writes it) or ("refused", the reason)."""
    try:
        return "plan", limp_py.plan(scenes[scene], instruction).to_json() + "\n"
    except (limp_py.TranslationError, limp_py.InfeasibleError) as e:
        return "refused", str(e)


def test_cli_and_python_plans_are_byte_identical_on_every_fixture_instruction() -> None:
    scenes = {name: limp_py.Scene.from_spec(SCENES / f"{name}.json") for name in
              sorted({row["scene"] for row in COVERAGE})}
    with tempfile.TemporaryDirectory() as tmp, ThreadPoolExecutor(max_workers=2) as pool:
        cli = list(pool.map(
            lambda kv: _cli(
                ["--map", str(SCENES / f"{kv[1]['scene']}.json"), "--instruction", kv[1]["instruction"]],
                Path(tmp) / f"{kv[0]}.json",
            ),
            enumerate(COVERAGE),
        ))
        py = list(pool.map(lambda row: _py(scenes, row["scene"], row["instruction"]), COVERAGE))
    planned = 0
    for row, (code, cli_json, stderr), (kind, py_out) in zip(COVERAGE, cli, py):
        label = f"{row['id']} ({row['scene']}): {row['instruction']!r}"
        if kind == "plan":
            assert cli_json == py_out, label
            assert code == (0 if json.loads(py_out)["verified"] else 1), (label, stderr)
            planned += 1
        else:
            assert code == 1 and cli_json is None, (label, code, stderr)
            assert py_out in stderr, (label, py_out, stderr)
    # The offline translator understands most of the development set (docs/translator.md).
    assert planned >= 120, planned


@pytest.mark.parametrize("frame", ["viewer", "map"])
def test_options_reach_both_shells_alike(home_path: Path, home: limp_py.Scene, tmp_path: Path,
                                         frame: str) -> None:
    goal = "F near[fridge] & G !near[toilet]"
    out = tmp_path / "plan.json"
    code, text, stderr = _cli(
        ["--map", str(home_path), "--ltl", goal, "--seed", "7", "--near", "1.2",
         "--fmt-samples", "500", "--frame", frame, "--comparator-threshold", "isnextto=0.7"],
        out,
    )
    assert code == 0, stderr
    py = limp_py.plan(home, formula=goal, seed=7, near=1.2, fmt_samples=500, frame=frame,
                      thresholds={"isnextto": 0.7})
    assert text == py.to_json() + "\n"

