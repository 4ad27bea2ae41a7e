"""The report's verdict, decided and printed: gate_passed and headline_rows
(magrobust/pipeline/display.py), the report's summary section (magrobust/report/sections.py)
and the page header (magrobust/report/html.py), on hand-made runs (no design is computed).

The rules checked are the documented ones: the verdict is PASSED only when the gate passed
*and* no simulation failed its criterion (display.gate_passed: "a summary that claims
otherwise is not believed"); the first lines are each simulation's verdict in words, then the
gate (display.headline_rows); the summary section lists the gate's checks as a table
(check, value, bound, result, detail) and says by which criterion each simulation is judged
(sections._summary); the page header shows the verdict, the recipe's name, title, source and
sha256 (report.html.j2).  The figures are left out (key_figure is replaced by a stand-in):
tests/test_report.py and tests/test_report_verdict.py draw them on real runs.
"""

from __future__ import annotations

import time
from datetime import UTC, datetime, timedelta
from types import SimpleNamespace

import control
import pytest

from magrobust.pipeline.design_run import GateCheck, GateVerdict, SimulationVerdict
from magrobust.pipeline.display import gate_passed, headline_rows
from magrobust.report import html as html_module
from magrobust.report import sections as sections_module
from magrobust.report.layout import FigureCounter

MET = {"met": True, "text": "criterion MET: recovered at 3000 s"}
NOT_MET = {"met": False, "text": "criterion NOT MET: the attitude did not recover"}


def _summary(*, passed=True, reasons=(), simulations=()):
    return {
        "synthesis": {"method": "musyn", "gamma": 1.25, "mu_peak": 0.875},
        "gate": {"passed": passed, "reasons": list(reasons)},
        "simulations": list(simulations),
    }


def _sim(verdict, seed=7):
    return {"scenario": "storm", "seed": seed, "verdict": verdict}


# -- gate_passed ----------------------------------------------------------------------------


@pytest.mark.parametrize(
    "summary, passed",
    [
        (_summary(), True),
        (_summary(passed=False), False),
        (_summary(simulations=[_sim(MET), _sim(MET, 8)]), True),
        # a summary that says passed beside a failed simulation is not believed
        (_summary(simulations=[_sim(MET), _sim(NOT_MET, 8)]), False),
        (_summary(passed=False, simulations=[_sim(MET)]), False),
        # a simulation not judged (no verdict) neither passes nor fails the gate
        (_summary(simulations=[_sim(None)]), True),
        (_summary(simulations=[{"scenario": "storm"}]), True),
        # no gate entry: nothing in the summary says FAILED (the run's own verdict decides)
        ({"simulations": None}, True),
        ({"gate": None, "simulations": [_sim(MET)]}, True),
        ({"gate": {}, "simulations": [_sim(NOT_MET)]}, False),
    ],
)
def test_gate_passed(summary, passed):
    assert gate_passed(summary) is passed


# -- headline_rows --------------------------------------------------------------------------


def test_headline_rows_each_simulation_then_the_gate():
    summary = _summary(
        simulations=[
            _sim(MET),
            _sim(None, seed=0),
            {"scenario": "calm", "verdict": MET},
            {"scenario": "storm", "seed": None, "verdict": NOT_MET},
        ],
        passed=False,
        reasons=["simulations.storm[seed 7]: the attitude did not recover", "μ = 1.1 ≥ 1"],
    )
    assert headline_rows(summary) == [
        ("simulation storm, seed 7", MET["text"]),
        ("simulation storm, seed 0", "n/a (not judged)"),
        ("simulation calm", MET["text"]),
        ("simulation storm", NOT_MET["text"]),
        ("gate", "FAILED: simulations.storm[seed 7]: the attitude did not recover; μ = 1.1 ≥ 1"),
    ]


def test_headline_gate_row_passed_has_no_reasons():
    assert headline_rows(_summary(simulations=[_sim(MET)]))[-1] == ("gate", "PASSED")


def test_headline_gate_row_says_why_a_claimed_pass_is_not_believed():
    summary = _summary(simulations=[_sim(NOT_MET)])
    assert headline_rows(summary)[-1] == ("gate", "FAILED: a simulation did not meet its criterion")
    # a failed gate keeps its own reasons and gains none
    summary = _summary(passed=False, reasons=["r1"], simulations=[_sim(NOT_MET)])
    assert headline_rows(summary)[-1] == ("gate", "FAILED: r1")
    summary = {"gate": {"passed": False, "reasons": None}}
    assert headline_rows(summary) == [("gate", "FAILED")]


@pytest.mark.parametrize("summary", [{}, {"gate": None}, {"gate": {"reasons": ["r"]}}])
def test_headline_has_no_gate_row_without_a_gate_verdict(summary):
    assert headline_rows(summary) == []


# -- the report's summary section ------------------------------------------------------------

CHECKS = (
    GateCheck("synthesis.mu_peak", 0.875, 1.0, "<", True, "synthesis.mu_peak = 0.875 < 1"),
    GateCheck(
        "simulations.storm[seed 7].recovery_time_s",
        None,
        600.0,
        "<",
        False,
        "simulations.storm[seed 7]: the attitude did not recover",
    ),
)
VERDICTS = (
    SimulationVerdict("simulations.storm[seed 7]", False, "recovered (…)", NOT_MET["text"]),
    SimulationVerdict("simulations.storm", True, "no criterion", MET["text"]),
)


def _run(*, gate_passed_=True, summary=None, checks=CHECKS, verdicts=VERDICTS, **fields):
    run = {
        "name": "demo",
        "summary": summary if summary is not None else _summary(),
        "gate": GateVerdict(gate_passed_, (), checks, verdicts),
        "synthesis": SimpleNamespace(method="musyn", result=None),
        "controller_continuous": None,
        "quick": False,
        "defaults": (),
        "recipe": SimpleNamespace(
            report=SimpleNamespace(title="A <demo> title"), source="Chen, Jing & Li (2009)"
        ),
        "recipe_sha256": "ab" * 32,
    }
    run.update(fields)
    return SimpleNamespace(**run)


@pytest.fixture
def no_key_figure(monkeypatch):
    monkeypatch.setattr(sections_module, "key_figure", lambda run, figs: None)


@pytest.mark.parametrize(
    "run_passed, summary_passed, title",
    [
        (True, True, "Summary: gate PASSED"),
        (False, True, "Summary: gate FAILED"),
        (True, False, "Summary: gate FAILED"),
        (False, False, "Summary: gate FAILED"),
    ],
)
def test_summary_title_is_passed_only_when_run_and_summary_agree(
    no_key_figure, run_passed, summary_passed, title
):
    run = _run(gate_passed_=run_passed, summary=_summary(passed=summary_passed))
    section = sections_module._summary(run, FigureCounter())
    assert (section.id, section.title) == ("summary", title)


def test_summary_title_is_failed_when_a_simulation_failed_behind_a_passed_gate(no_key_figure):
    run = _run(summary=_summary(simulations=[_sim(NOT_MET)]))
    assert sections_module._summary(run, FigureCounter()).title == "Summary: gate FAILED"


def test_summary_items_checks_and_criteria(no_key_figure):
    summary = _summary(simulations=[_sim(NOT_MET)])
    controller = control.tf([1.0, 2.0], [1.0, 3.0, 2.0, 1.0])
    defaults = (object(), object(), object())
    run = _run(summary=summary, controller_continuous=controller, quick=True, defaults=defaults)
    section = sections_module._summary(run, FigureCounter())
    assert section.items == (
        ("simulation storm, seed 7", NOT_MET["text"]),
        ("gate", "FAILED: a simulation did not meet its criterion"),
        ("synthesis method", "musyn"),
        ("γ (H∞ norm of the unscaled closed loop)", "1.25"),
        ("μ peak (certified upper bound)", "0.875"),
        ("controller order", "3"),
        ("mode", "quick (shortened simulations, fewer iterations)"),
        ("values not set by the recipe", "3, taken from defaults or papers (listed under Recipe)"),
    )
    (table,) = section.tables
    assert table.header == ("check", "value", "bound", "result", "detail")
    assert table.caption == "Gate checks"
    assert table.rows == (
        ("synthesis.mu_peak", "0.875", "< 1", "pass", "synthesis.mu_peak = 0.875 < 1"),
        (
            "simulations.storm[seed 7].recovery_time_s",
            "n/a",
            "< 600",
            "FAIL",
            "simulations.storm[seed 7]: the attitude did not recover",
        ),
    )
    assert section.paragraphs == (
        "Simulation storm[seed 7] is judged by: recovered (…).",
        "Simulation storm is judged by: no criterion.",
    )
    assert section.figures == ()


def test_summary_without_checks_controller_quick_or_defaults(no_key_figure):
    run = _run(checks=(), verdicts=())
    section = sections_module._summary(run, FigureCounter())
    assert section.tables == () and section.paragraphs == ()
    assert section.items == (
        ("gate", "PASSED"),
        ("synthesis method", "musyn"),
        ("γ (H∞ norm of the unscaled closed loop)", "1.25"),
        ("μ peak (certified upper bound)", "0.875"),
    )


def test_summary_carries_the_key_figure_of_this_run(monkeypatch):
    figure, asked = object(), []
    monkeypatch.setattr(
        sections_module, "key_figure", lambda run, figs: asked.append((run, figs)) or figure
    )
    run, counter = _run(), FigureCounter()
    section = sections_module._summary(run, counter)
    assert section.figures == (figure,)
    # drawn for this run and numbered by the page's own figure counter
    assert asked == [(run, counter)]


# -- the page header -----------------------------------------------------------------------


@pytest.fixture
def summary_only(monkeypatch, no_key_figure):
    """render_html with the summary section alone (the others need a real design)."""
    monkeypatch.setattr(
        html_module,
        "report_sections",
        lambda run: (sections_module._summary(run, FigureCounter()),),
    )


def _header(page: str) -> str:
    return page.split("<header>", 1)[1].split("</header>", 1)[0]


WHEN = datetime(2026, 12, 17, 6, 45, tzinfo=UTC)


def test_page_says_passed_when_run_and_summary_pass(summary_only):
    run = _run(summary=_summary(simulations=[_sim(MET)]), checks=CHECKS[:1], verdicts=())
    page = html_module.render_html(run, generated_at=WHEN)
    header = _header(page)
    assert '<span class="verdict passed">PASSED</span>' in header
    assert "FAILED" not in header and "verdict failed" not in header
    assert "<h1>Design report: demo</h1>" in header
    # the recipe's title is escaped, then its source
    assert '<p class="subtitle">A &lt;demo&gt; title · Chen, Jing &amp; Li (2009)</p>' in header
    assert f"recipe sha256 <code>{'ab' * 32}</code>" in header
    # the simulation's verdict in words is a headline; the gate's row is the badge instead
    assert f"<strong>simulation storm, seed 7:</strong> {MET['text']}" in header
    assert "<strong>gate:</strong>" not in header
    assert "<title>magrobust design report — demo</title>" in page
    assert "<footer>Generated by magrobust on 2026-12-17 06:45 UTC.</footer>" in page
    assert "Summary: gate PASSED" in page
    # the stylesheet is inlined (the page is self-contained)
    assert ".verdict.passed {" in page


@pytest.mark.parametrize(
    "run_passed, summary",
    [
        (False, _summary(simulations=[_sim(MET)])),
        (True, _summary(passed=False, simulations=[_sim(MET)])),
        (True, _summary(simulations=[_sim(NOT_MET)])),
    ],
)
def test_page_says_failed_when_either_verdict_fails(summary_only, run_passed, summary):
    run = _run(gate_passed_=run_passed, summary=summary)
    header = _header(html_module.render_html(run, generated_at=WHEN))
    assert '<span class="verdict failed">FAILED</span>' in header
    assert "PASSED" not in header and "verdict passed" not in header


def test_page_without_title_or_source(summary_only):
    run = _run(recipe=SimpleNamespace(report=SimpleNamespace(title=None), source=""))
    header = _header(html_module.render_html(run, generated_at=WHEN))
    assert "subtitle" not in header
    run = _run(recipe=SimpleNamespace(report=SimpleNamespace(title="T"), source=None))
    header = _header(html_module.render_html(run, generated_at=WHEN))
    assert '<p class="subtitle">T</p>' in header


def test_page_time_stamp_defaults_to_now_in_utc(summary_only, monkeypatch):
    # a machine whose local time is 9 h ahead of UTC must still stamp UTC
    monkeypatch.setenv("TZ", "Etc/GMT-9")
    time.tzset()
    try:
        page = html_module.render_html(_run())
    finally:
        monkeypatch.undo()
        time.tzset()
    now = datetime.now(UTC)
    stamps = {
        (now - timedelta(minutes=minutes)).strftime("on %Y-%m-%d %H:%M UTC.") for minutes in (0, 1)
    }
    assert any(stamp in page for stamp in stamps), stamps


def test_page_time_stamp_defaults_to_now(summary_only):
    before = datetime.now(UTC).replace(second=0, microsecond=0)
    page = html_module.render_html(_run())
    after = datetime.now(UTC)
    stamps = {moment.strftime("%Y-%m-%d %H:%M UTC") for moment in (before, after)}
    assert any(stamp in page for stamp in stamps)
