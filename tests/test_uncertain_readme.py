"""The README's uncertain-model example runs as printed and its comment holds."""

from __future__ import annotations

import re
from pathlib import Path

import control
import numpy as np

README = Path(__file__).resolve().parents[1] / "README.md"


def test_readme_uncertain_example_runs_and_says_what_lftdata_gives():
    blocks = re.findall(r"```python\n(.*?)```", README.read_text(encoding="utf-8"), re.S)
    block = next(b for b in blocks if "lftdata" in b)
    namespace: dict = {}
    exec(compile(block, "README.md", "exec"), namespace)
    data = namespace["data"]
    # the README's sentence: k, m1, m2 twice each, and the ultidyn as one full 1×1 block
    assert dict(zip(data.names, data.repetitions, strict=True)) == {
        "Delta_act": 1,
        "m1": 2,
        "m2": 2,
        "k": 2,
    }
    # usubs is the formula at those values (hand-evaluated coefficients)
    G_hot = namespace["G_hot"]
    formula = control.tf([95.0], [1.1 * 0.6, 0, 95.0 * (1.1 + 0.6), 0, 0])
    points = 1j * np.logspace(-1, 2, 30)
    np.testing.assert_allclose(
        np.asarray(G_hot(points)).ravel(), np.asarray(formula(points)).ravel(), rtol=1e-9
    )
