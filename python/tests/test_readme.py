"""The README's Python example runs as written (from the repository root)."""

from __future__ import annotations

import re

import pytest
from conftest import REPO


def test_the_readme_python_example_runs(monkeypatch: pytest.MonkeyPatch, capsys) -> None:
    text = (REPO / "README.md").read_text()
    blocks = re.findall(r"```python\n(.*?)```", text, flags=re.S)
    assert len(blocks) == 1, "the README has one Python example"
    monkeypatch.chdir(REPO)
    exec(compile(blocks[0], "README.md", "exec"), {})
    out = capsys.readouterr().out.splitlines()
    assert out[0].startswith("F(near[red_sofa] & F near[whiteboard])"), out
    assert out[-1] == "['mug_1']", out
