"""Issue 13 D: a successful run prints no RuntimeWarning; the report's Bode plots of an exactly
zero system (a zero controller, T = 0) used to print 'divide by zero encountered in log10'."""

from __future__ import annotations

import warnings

import control
import pytest

from magrobust.report import figures


@pytest.fixture
def zero_controller():
    return control.ss([[-1.0]], [[1.0]], [[0.0]], [[0.0]])


def test_bode_of_a_zero_controller_is_silent(zero_controller):
    with warnings.catch_warnings():
        warnings.simplefilter("error", RuntimeWarning)
        fig = figures.controller_bode_figure(zero_controller, control.c2d(zero_controller, 0.1))
    assert fig.axes


def test_closed_loop_figure_of_zero_functions_is_silent(zero_controller):
    weight = control.ss([], [], [], [[0.0]])
    with warnings.catch_warnings():
        warnings.simplefilter("error", RuntimeWarning)
        fig = figures.closed_loop_figure({"T": zero_controller}, {"T": ("Wunc", weight)})
        figures.weights_figure({"Wn": weight})
    assert fig.axes


@pytest.mark.parametrize("design", ["cubesat_pid", "sp_distillation_musyn"])
def test_a_successful_design_warns_nothing(tmp_path, design):
    from pathlib import Path

    from magrobust.cli import main

    text = (Path(__file__).resolve().parents[1] / "designs" / f"{design}.yaml").read_text()
    recipe = tmp_path / f"{design}.yaml"
    recipe.write_text(text.replace("\nreport:\n", "\nreport:\n  formats: [html]\n", 1))
    with warnings.catch_warnings():
        warnings.simplefilter("error", RuntimeWarning)
        out = tmp_path / "r"
        assert main(["design", str(recipe), "--quick", "--no-progress", "--out", str(out)]) == 0
    assert (out / "report.html").is_file()
