"""The README's Python example runs as printed and gives the values its comments state."""

from __future__ import annotations

import re
from pathlib import Path

import pytest

README = Path(__file__).resolve().parents[1] / "README.md"


def test_readme_python_example_runs(monkeypatch):
    monkeypatch.chdir(README.parent)  # the example names designs/... as run from the checkout
    block = re.findall(r"```python\n(.*?)```", README.read_text(encoding="utf-8"), re.S)[0]
    namespace: dict = {}
    exec(compile(block.replace("display=True", "display=False"), "README.md", "exec"), namespace)
    # The comment's figure: certified μ 0.976 on the distillation column (benchmarks/README).
    assert namespace["result"].mu_peak == pytest.approx(0.976, abs=5e-4)
    assert namespace["run"].gate.passed
    assert namespace["sim"].euler_BO_deg.shape[1] == 3
