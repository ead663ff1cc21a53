"""translate, plan, Plan, verify; parity with `limp plan`; the GIL released while planning."""

from __future__ import annotations

import json
import subprocess
import threading
import time
from pathlib import Path

import numpy as np
import pytest

import limp_py

from conftest import limp_binary

GOAL = "F near[fridge] & G !near[toilet]"


@pytest.fixture(scope="module")
def fridge_plan(home: limp_py.Scene) -> limp_py.Plan:
    return limp_py.plan(home, formula=GOAL)


def test_translate_offline() -> None:
    f = limp_py.translate("go to the fridge")
    assert isinstance(f, limp_py.Formula)
    assert limp_py.equivalent(f, "F near[fridge]")


def test_translate_errors() -> None:
    with pytest.raises(limp_py.TranslationError) as info:
        limp_py.translate("")
    assert isinstance(info.value, limp_py.LimpError)
    assert info.value.instruction == ""
    with pytest.raises(ValueError, match="unknown translator"):
        limp_py.translate("go to the fridge", translator="magic")  # type: ignore[arg-type]


def test_llm_without_configuration_raises_llm_error(monkeypatch: pytest.MonkeyPatch) -> None:
    for name in ("LIMP_LLM_BASE_URL", "LIMP_LLM_MODEL", "LIMP_LLM_API_KEY"):
        monkeypatch.delenv(name, raising=False)
    with pytest.raises(limp_py.LlmError, match="LIMP_LLM_BASE_URL"):
        limp_py.translate("go to the fridge", translator="llm")


def test_plan_steps_paths_verified(fridge_plan: limp_py.Plan, home: limp_py.Scene) -> None:
    p = fridge_plan
    assert p.verified and p.verification_error is None
    assert p.formula == GOAL
    assert p.scene == "home"
    assert p.steps[-1]["target_id"] == "fridge_1"
    assert p.steps[-1]["skill"] == "near"
    assert ("fridge", ["fridge_1"]) in p.referents
    assert p.paths, "a navigation step has a path"
    for path in p.paths:
        assert isinstance(path, np.ndarray)
        assert path.dtype == np.float64 and path.ndim == 2 and path.shape[1] == 3
    start = np.array(home.robot_start)
    assert np.allclose(p.paths[0][0], start)
    lengths = sum(float(np.linalg.norm(np.diff(path, axis=0), axis=1).sum()) for path in p.paths)
    assert lengths == pytest.approx(p.total_length_m, rel=1e-6)
    assert limp_py.verify(p, home)
    assert limp_py.verify(p.to_json(), home)
    assert limp_py.verify_reason(p, home) is None


def _close(a: object, b: object) -> bool:
    if isinstance(a, float) or isinstance(b, float):
        return isinstance(a, (int, float)) and isinstance(b, (int, float)) and (
            abs(a - b) <= 1e-12 * max(1.0, abs(a), abs(b))
        )
    if isinstance(a, dict) and isinstance(b, dict):
        return a.keys() == b.keys() and all(_close(a[k], b[k]) for k in a)
    if isinstance(a, list) and isinstance(b, list):
        return len(a) == len(b) and all(_close(x, y) for x, y in zip(a, b))
    return a == b


def test_plan_json_round_trip(fridge_plan: limp_py.Plan) -> None:
    text = fridge_plan.to_json()
    back = limp_py.Plan.from_json(text)
    # serde_json's default float parsing may differ in the last bit (no float_roundtrip).
    assert _close(json.loads(back.to_json()), json.loads(text))
    assert back.steps == fridge_plan.steps or _close(back.steps, fridge_plan.steps)
    with pytest.raises(limp_py.PlanJsonError) as info:
        limp_py.Plan.from_json('{"formula": 3}')
    assert info.value.line == 1


def test_verify_rejects_a_tampered_plan(fridge_plan: limp_py.Plan, home: limp_py.Scene) -> None:
    plan = json.loads(fridge_plan.to_json())
    plan["steps"][-1]["path"] = plan["steps"][-1]["path"][:1]
    plan["steps"] = plan["steps"][-1:]
    reason = limp_py.verify_reason(json.dumps(plan), home)
    assert reason is not None
    assert not limp_py.verify(json.dumps(plan), home)
    wrong = json.loads(fridge_plan.to_json())
    wrong["steps"][-1]["target_id"] = "no_such_instance"
    assert "not an instance" in (limp_py.verify_reason(json.dumps(wrong), home) or "")


def test_plan_errors(home: limp_py.Scene) -> None:
    with pytest.raises(limp_py.UnknownLabelError):
        limp_py.plan(home, formula="F near[giraffe]")
    with pytest.raises(limp_py.TaskError):
        limp_py.plan(home, formula="G F near[fridge]")
    with pytest.raises(limp_py.LtlSyntaxError) as syntax:
        limp_py.plan(home, formula="F near[fridge")
    assert syntax.value.source == "F near[fridge"
    with pytest.raises(limp_py.ConfigError):
        limp_py.plan(home, formula="F near[fridge]", near=-1.0)
    # A sample count the machine could not allocate is refused by name, not an abort.
    with pytest.raises(limp_py.ConfigError, match="`fmt_samples`: must be at most 100000") as big:
        limp_py.plan(home, formula="F near[fridge]", fmt_samples=10**8)
    assert big.value.field == "fmt_samples"
    with pytest.raises(ValueError, match="instruction or a formula"):
        limp_py.plan(home)
    with pytest.raises(limp_py.InfeasibleError) as infeasible:
        limp_py.plan(home, formula="F near[fridge] & G !near[fridge]")
    assert isinstance(infeasible.value, limp_py.PlanError)
    assert infeasible.value.reason


def test_plan_from_instruction(home: limp_py.Scene) -> None:
    p = limp_py.plan(home, "go to the fridge")
    assert p.instruction == "go to the fridge"
    assert p.verified
    assert p.steps[-1]["target_id"] == "fridge_1"


def _cli_plan(args: list[str], out: Path) -> dict[str, object]:
    proc = subprocess.run(
        [str(limp_binary()), "plan", *args, "--output", str(out)], capture_output=True, text=True
    )
    assert proc.returncode == 0, proc.stderr
    result: dict[str, object] = json.loads(out.read_text())
    return result


def test_plan_equals_cli_plan(home_path: Path, home: limp_py.Scene, tmp_path: Path) -> None:
    cli = _cli_plan(
        ["--map", str(home_path), "--ltl", GOAL, "--seed", "3", "--near", "0.9"], tmp_path / "a.json"
    )
    py = limp_py.plan(home, formula=GOAL, seed=3, near=0.9)
    assert json.loads(py.to_json()) == cli


def test_instruction_plan_equals_cli_plan(
    home_path: Path, home: limp_py.Scene, tmp_path: Path
) -> None:
    instruction = "go to the fridge"
    cli = _cli_plan(["--map", str(home_path), "--instruction", instruction], tmp_path / "b.json")
    py = limp_py.plan(home, instruction)
    assert json.loads(py.to_json()) == cli


def test_gil_is_released_while_planning(home: limp_py.Scene) -> None:
    ticks: list[float] = []
    stop = threading.Event()

    def tick() -> None:
        while not stop.is_set():
            ticks.append(time.perf_counter())
            time.sleep(0.001)

    thread = threading.Thread(target=tick)
    thread.start()
    try:
        time.sleep(0.01)
        t0 = time.perf_counter()
        limp_py.plan(home, formula="F near[toilet] & F near[fridge]", fmt_samples=4000)
        t1 = time.perf_counter()
    finally:
        stop.set()
        thread.join()
    if t1 - t0 < 0.05:
        pytest.skip(f"planning took only {t1 - t0:.3f} s, too short to observe")
    during = [t for t in ticks if t0 < t < t1]
    # With the GIL held for the whole call the thread could not run at all.
    assert len(during) >= 5, f"{len(during)} ticks in {t1 - t0:.3f} s of planning"


def test_an_ambiguous_referent_is_recorded_and_strict_refuses_it() -> None:
    from conftest import SCENES

    lab = limp_py.Scene.from_spec(SCENES / "lab_lounge.json")
    plan = json.loads(limp_py.plan(lab, formula="F near[table]").to_json())
    (table,) = plan["referents"]
    assert [i["id"] for i in table["resolved"]] == ["table_1", "table_2"]
    assert table["ambiguity"]["chosen"] == [plan["steps"][0]["target_id"]]
    with pytest.raises(limp_py.InfeasibleError, match="strict refuses to choose"):
        limp_py.plan(lab, formula="F near[table]", strict=True)
    assert limp_py.plan(lab, formula="F near[brown_table]", strict=True).verified
