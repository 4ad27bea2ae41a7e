"""Issue 15 "Bad input": a general interconnection that cannot be built is refused by
``magrobust check`` with one line naming the file and the key path, exit 2, before synthesis.

Each case is one change to a small valid recipe (:data:`GOOD`), which the first test checks
loads; the ``no_long_computation`` fixture (conftest.py) fails a case that reaches synthesis.
"""

from __future__ import annotations

from pathlib import Path

import pytest

from magrobust.cli import main
from magrobust.recipes import parse_recipe

GOOD = """\
name: general_bad
uncertain:
  - {name: k, ureal: {nominal: 2.0, percent: 20}}
interconnection:
  systems:
    G: {tf: "k/(s + 1)", input: u, output: y_G}
    Wp: {weight: "0.5", input: e, output: z_p}
  sums: {e: [y_G, w]}
  w: [w]
  u: [u]
  z: [z_p]
  y: [e]
  plant: G
synthesis: {method: hinf}
"""


@pytest.fixture(autouse=True)
def _refused_before_synthesis(no_long_computation):
    """Every case here must be refused before synthesis (see conftest.py)."""


def _refused(tmp_path: Path, capsys, old: str, new: str, *needles: str) -> str:
    assert old in GOOD, old
    path = tmp_path / "bad.yaml"
    path.write_text(GOOD.replace(old, new, 1))
    code = main(["check", str(path)])
    err = capsys.readouterr().err
    assert code == 2, err
    assert len(err.strip().splitlines()) == 1, err
    assert "Traceback" not in err
    assert str(path) in err, err
    for needle in needles:
        assert needle in err, err
    return err


def test_the_base_recipe_is_valid():
    recipe = parse_recipe(GOOD)
    assert recipe.general


def test_unknown_signal(tmp_path, capsys):
    _refused(
        tmp_path,
        capsys,
        "input: e, output: z_p",
        "input: e2, output: z_p",
        "interconnection.systems.Wp.input:",
        "unknown signal 'e2'",
    )


def test_signal_driven_twice(tmp_path, capsys):
    _refused(
        tmp_path,
        capsys,
        "output: z_p",
        "output: y_G",
        "interconnection.systems.Wp.output:",
        "drives signal 'y_G'",
    )


def test_algebraic_loop(tmp_path, capsys):
    _refused(
        tmp_path,
        capsys,
        "  sums: {e: [y_G, w]}",
        "    F: {gain: 0.5, input: e, output: f}\n  sums: {e: [y_G, w, f]}",
        "algebraic loop",
        "e → f → e",
    )


def test_mismatched_dimensions(tmp_path, capsys):
    _refused(
        tmp_path,
        capsys,
        '{weight: "0.5", input: e',
        '{weight: "0.5", diagonal: 2, input: e',
        "interconnection.systems.Wp",
        "mismatched dimensions",
    )


def test_an_input_left_unconnected(tmp_path, capsys):
    _refused(tmp_path, capsys, "w: [w]", "w: [w, n]", "interconnection.w[1]:", "'n'", "unconnected")


def test_an_output_left_unconnected(tmp_path, capsys):
    _refused(
        tmp_path,
        capsys,
        "  sums:",
        '    W2: {weight: "1", input: e, output: z2}\n  sums:',
        "interconnection.systems.W2.output:",
        "'z2'",
        "unconnected",
    )


def test_an_uncertain_name_declared_twice_differently(tmp_path, capsys):
    _refused(
        tmp_path,
        capsys,
        "  - {name: k, ureal: {nominal: 2.0, percent: 20}}",
        "  - {name: k, ureal: {nominal: 2.0, percent: 20}}\n"
        "  - {name: k, ureal: {nominal: 3.0, percent: 20}}",
        "uncertain[1]:",
        "'k' again with different values",
    )


def test_an_uncertain_name_declared_twice_alike_is_accepted():
    text = GOOD.replace(
        "  - {name: k, ureal: {nominal: 2.0, percent: 20}}",
        "  - {name: k, ureal: {nominal: 2.0, percent: 20}}\n"
        "  - {name: k, ureal: {nominal: 2.0, percent: 20}}",
    )
    assert [e.name for e in parse_recipe(text).uncertain] == ["k", "k"]


def test_a_range_that_does_not_contain_its_nominal(tmp_path, capsys):
    _refused(
        tmp_path,
        capsys,
        "percent: 20}",
        "range: [2.5, 3.0]}",
        "uncertain[0].ureal:",
        "does not contain the nominal 2.0",
    )


@pytest.mark.parametrize("percent", ["0", "-5"])
def test_a_percent_not_above_zero(tmp_path, capsys, percent):
    _refused(
        tmp_path,
        capsys,
        "percent: 20}",
        f"percent: {percent}}}",
        "uncertain[0].ureal.percent:",
        "greater than 0",
    )


def test_a_tf_text_naming_an_undeclared_parameter(tmp_path, capsys):
    _refused(
        tmp_path,
        capsys,
        '"k/(s + 1)"',
        '"k/(J*s + 1)"',
        "interconnection.systems.G.tf:",
        "J",
    )


def test_an_uncertain_system_naming_an_undeclared_element(tmp_path, capsys):
    _refused(
        tmp_path,
        capsys,
        "  sums:",
        "    D: {uncertain: [dyn], input: e, output: q}\n  sums:",
        "interconnection.systems.D.uncertain:",
        "'dyn'",
    )
