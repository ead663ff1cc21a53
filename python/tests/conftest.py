"""Shared fixtures: the fixture scenes of fixtures/scenes and the `limp` binary."""

from __future__ import annotations

import os
import shutil
import subprocess
from pathlib import Path

import pytest

import limp_py

REPO = Path(__file__).resolve().parents[2]
SCENES = REPO / "fixtures" / "scenes"
SCENE_NAMES = ["apartment", "home", "kitchen_lounge", "lab_lounge", "office_floor"]


@pytest.fixture(scope="session")
def home_path() -> Path:
    return SCENES / "home.json"


@pytest.fixture(scope="session")
def home(home_path: Path) -> limp_py.Scene:
    return limp_py.Scene.from_spec(home_path)


def limp_binary() -> Path:
    """The `limp` CLI: $LIMP_BIN, else a debug/release build in the cargo target dir
    ($CARGO_TARGET_DIR or target/), else built here with cargo."""
    env = os.environ.get("LIMP_BIN")
    if env:
        return Path(env)
    target = Path(os.environ.get("CARGO_TARGET_DIR", REPO / "target"))
    for profile in ("debug", "release"):
        candidate = target / profile / "limp"
        if candidate.is_file():
            return candidate
    if shutil.which("cargo") is None:
        pytest.fail("no limp binary: set LIMP_BIN or install cargo")
    subprocess.run(["cargo", "build", "-q", "-p", "limp-cli"], cwd=REPO, check=True)
    return target / "debug" / "limp"
