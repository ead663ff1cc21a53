"""`limp plan --mcap-out` read by an independent reader (the PyPI ``mcap`` and
``mcap-protobuf-support`` packages): the TPSM of every navigation step agrees with the
plan's geometry, computed here from the scene spec, not by limp.
"""

from __future__ import annotations

import json
import math
import subprocess
from pathlib import Path

import pytest
from conftest import SCENES, limp_binary

mcap_reader = pytest.importorskip("mcap.reader")
decoder = pytest.importorskip("mcap_protobuf.decoder")

FORMULA = (
    "F(near[green_plush_toy] & F(pick[green_plush_toy] & F(near[whiteboard] & "
    "F release[green_plush_toy, whiteboard]))) & G !near[red_sofa]"
)


@pytest.fixture(scope="module")
def planned(tmp_path_factory: pytest.TempPathFactory) -> tuple[dict, dict, Path]:
    d = tmp_path_factory.mktemp("plan")
    spec_path = SCENES / "lab_lounge.json"
    proc = subprocess.run(
        [
            str(limp_binary()), "plan", "--map", str(spec_path), "--ltl", FORMULA,
            "--output", str(d / "plan.json"), "--mcap-out", str(d / "plan.mcap"),
        ],
        capture_output=True,
        text=True,
    )
    assert proc.returncode == 0, proc.stderr
    plan = json.loads((d / "plan.json").read_text())
    return plan, json.loads(spec_path.read_text()), d / "plan.mcap"


def _decoded(path: Path) -> dict[str, list[tuple[int, object]]]:
    out: dict[str, list[tuple[int, object]]] = {}
    with path.open("rb") as f:
        reader = mcap_reader.make_reader(f, decoder_factories=[decoder.DecoderFactory()])
        for _, channel, message, proto in reader.iter_decoded_messages():
            out.setdefault(channel.topic, []).append((message.log_time, proto))
    return out


def test_each_navigation_step_has_a_tpsm_consistent_with_the_scene(planned) -> None:
    plan, spec, path = planned
    theta = plan["near_threshold"]
    centers = {o["id"]: o["center"][:2] for o in spec["objects"]}
    decoded = _decoded(path)
    nav = decoded["/map/nav"][0][1]
    grids = decoded["/plan/tpsm"]
    nav_steps = [k for k, s in enumerate(plan["steps"]) if s.get("path")]
    # Each step's TPSM is logged when the animation begins that step (its event).
    events = decoded["/plan/events"]
    assert len(events) == len(plan["steps"])
    assert [t for t, _ in grids] == [events[k][0] for k in nav_steps]
    sofa = centers["sofa_red"]
    resolved = {r["crd"]: [i["id"] for i in r["resolved"]] for r in plan["referents"]}
    for (_, grid), k in zip(grids, nav_steps):
        step = plan["steps"][k]
        # A `near` step may end near any instance of its referent; a step that walks to a
        # pick or release must end near that skill's target.
        if step["skill"] == "near":
            targets = resolved[step["args"][0]]
        else:
            targets = [plan["steps"][k + 1]["target_id"]]
        assert step["target_id"] in targets or step["skill"] != "near"
        assert grid.column_count == nav.column_count
        assert grid.cell_size.x == nav.cell_size.x
        res, nx = grid.cell_size.x, grid.column_count
        ox, oy = grid.pose.position.x, grid.pose.position.y
        half_diag = res * math.sqrt(2) / 2
        goal_count = 0
        for i in range(len(grid.data) // grid.cell_stride):
            value = int.from_bytes(grid.data[i * 6 : i * 6 + 1], "little", signed=True)
            goal = grid.data[i * 6 + 1] == 1
            cx, cy = ox + (i % nx + 0.5) * res, oy + (i // nx + 0.5) * res
            to_sofa = math.hypot(cx - sofa[0], cy - sofa[1])
            if to_sofa < theta - half_diag:
                assert value == -1, f"step {k + 1}: cell {i} near the sofa is not forbidden"
            if goal:
                goal_count += 1
                assert value == 1
                assert any(
                    math.hypot(cx - centers[t][0], cy - centers[t][1]) <= theta + half_diag
                    for t in targets
                ), (k, i)
                assert to_sofa > theta - half_diag
        assert goal_count > 0
        # The path ends where the subgoal holds: a walk toward a `near` target stops at the
        # first state within θ of it (exactly, so on the goal region's edge), a walk to a
        # skill ends in the goal region. Either way the end's cell is a goal cell or
        # borders one.
        end = step["path"][-1]
        assert any(
            math.hypot(end[0] - centers[t][0], end[1] - centers[t][1]) <= theta + 1e-6
            for t in targets
        ), f"step {k + 1} does not end within θ of its target"
        ex, ey = int((end[0] - ox) / res), int((end[1] - oy) / res)
        assert any(
            grid.data[((ey + dy) * nx + ex + dx) * 6 + 1] == 1
            for dx in (-1, 0, 1)
            for dy in (-1, 0, 1)
            if 0 <= ex + dx < nx and 0 <= (ey + dy) * nx + ex + dx < len(grid.data) // 6
        ), f"step {k + 1} does not end in or beside its goal region"


def test_paths_subgoals_and_the_plan_json_are_in_the_file(planned) -> None:
    plan, _, path = planned
    decoded = _decoded(path)
    (update,) = [m for _, m in decoded["/plan/path"]]
    nav_steps = [k for k, s in enumerate(plan["steps"]) if s.get("path")]
    assert [e.id for e in update.entities] == [f"step_{k + 1}" for k in nav_steps]
    for e, k in zip(update.entities, nav_steps):
        xy = [(p.x, p.y) for p in e.lines[0].points]
        assert xy == [(p[0], p[1]) for p in plan["steps"][k]["path"]]
    logs = [m.message for _, m in decoded["/plan/subgoal"]]
    assert logs == [f"step {k + 1}: {plan['steps'][k]['subgoal']}" for k in nav_steps]
    with path.open("rb") as f:
        metadata = {m.name: m.metadata for m in mcap_reader.make_reader(f).iter_metadata()}
    assert json.loads(metadata["limp.plan"]["json"]) == plan
    assert metadata["limp.scene"]["name"] == "lab_lounge"
