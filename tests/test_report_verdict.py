"""Issue 14: the report and the CLI tell the truth about the design.

Points 1 (the first lines say whether each simulation met its criterion), 5 (defaults and
paper values taken are listed with their source), 7 (CLI, report and JSON agree; one way to
show a missing value; compare readable at 80 columns; README) and 8 (the PDF: the recipe as an
appendix, no page holding only a table's tail, labelled markers).  The runs are real: the
shipped recipes in quick mode (600 s storm runs, a few D-K iterations).
"""

from __future__ import annotations

import re
import shutil
import subprocess
from dataclasses import replace
from pathlib import Path

import pytest

from magrobust.cli import _comparison_lines, _summary_rows, main
from magrobust.pipeline import GateVerdict
from magrobust.pipeline.display import fmt, margin_text, not_available
from magrobust.pipeline.run import run_design
from magrobust.report import SECTION_IDS, render_html, write_report
from magrobust.report.compare import comparison_rows
from magrobust.report.figures import simulation_figure, to_svg

ROOT = Path(__file__).resolve().parents[1]
DESIGNS = ROOT / "designs"


@pytest.fixture(scope="module")
def pd_quick():
    """The shipped PD recipe, quick: its 600 s storm run cannot recover (a failed mission)."""
    return run_design(DESIGNS / "chen2009_classical_pd.yaml", quick=True, progress=False)


@pytest.fixture(scope="module")
def mu_quick():
    return run_design(DESIGNS / "chen2009_mu.yaml", quick=True, progress=False, simulate=False)


def _header(html: str) -> str:
    return html.split("<header>", 1)[1].split("</header>", 1)[0]


# -- point 1: the verdict in words, first -------------------------------------------------


def test_first_lines_state_the_failed_simulation_with_its_terminal_errors(pd_quick):
    (sim,) = pd_quick.simulations
    header = _header(render_html(pd_quick))
    assert "criterion NOT MET" in header and "criterion MET:" not in header
    assert "did not recover" in header
    # the terminal errors of this very run, as the one formatter writes them
    assert fmt(list(sim.terminal_attitude_error_deg)) in header
    assert "FAILED" in header and "PASSED" not in header


def test_report_does_not_say_pass_when_a_simulation_failed_although_the_summary_does(pd_quick):
    # A summary (or run) that claims PASS while its simulation failed: the page must still
    # say FAILED and NOT MET, because its verdict comes from the simulations' own verdicts.
    assert not pd_quick.summary["simulations"][0]["verdict"]["met"]
    lying_summary = dict(pd_quick.summary, gate={"passed": True, "reasons": []})
    lying = replace(
        pd_quick,
        gate=GateVerdict(True, (), pd_quick.gate.checks, pd_quick.gate.simulations),
        summary=lying_summary,
    )
    html = render_html(lying)
    header = _header(html)
    assert "PASSED" not in header
    assert "FAILED" in header and "criterion NOT MET" in header
    assert "Summary: gate FAILED" in html


def test_check_of_a_report_folder_does_not_believe_a_pass_beside_a_failed_run(
    pd_quick, tmp_path, capsys
):
    from magrobust.pipeline.summary import summary_json

    lying = dict(pd_quick.summary, gate={"passed": True, "reasons": []})
    (tmp_path / "summary.json").write_text(summary_json(lying))
    assert main(["check", str(tmp_path)]) == 1
    assert capsys.readouterr().err.startswith("FAIL chen2009_classical_pd")


def test_cli_summary_starts_with_the_verdict(pd_quick):
    rows = _summary_rows(pd_quick.summary, pd_quick.timings_s)
    assert rows[0][0] == "simulation storm, seed 2009"
    assert rows[0][1] == pd_quick.summary["simulations"][0]["verdict"]["text"]
    assert rows[1] == ("gate", "FAILED: " + "; ".join(pd_quick.gate.reasons))


# -- point 5: defaults and paper values taken ----------------------------------------------


def test_defaults_taken_are_listed_with_their_source(tmp_path):
    text = (DESIGNS / "chen2009_classical_pd.yaml").read_text()
    # no assumptions, no sensors, no sequence: those values come from Chen 2009 and defaults
    text = re.sub(r"\nassumptions:\n(  .*\n|\n)*?(?=\n# The linearized)", "\n", text)
    text = re.sub(r"  sequence:\n(    .*\n)+", "", text)
    text = re.sub(r"      sensors: .*\n", "", text)
    text = text.replace("report:\n", "report:\n  formats: []\n")
    path = tmp_path / "pd.yaml"
    path.write_text(text)
    run = run_design(path, quick=True, progress=False)
    assert not run.assumptions
    taken = {d.key: d for d in run.defaults}
    sensor = taken["validation.scenarios[0].sensors.attitude_3sigma_deg"]
    assert sensor.value == 0.05 and "Chen, Jing & Li (2009)" in sensor.source
    assert taken["validation.sequence.bdot_gain_A_m2_s_T"].value == 5.0e6
    assert taken["gate.simulations.attitude_box_deg"].value == 20.0
    assert {d["key"] for d in run.summary["defaults"]} == set(taken)
    html = render_html(run)
    assert "The recipe states no assumptions" not in html
    assert "Values the recipe does not set: taken from a default or a paper" in html
    assert "validation.scenarios[0].sensors.attitude_3sigma_deg" in html


def test_unset_weights_of_a_robust_design_are_listed_as_the_papers(mu_quick, tmp_path):
    from magrobust.pipeline.defaults import taken_defaults
    from magrobust.recipes import load_recipe

    # the flagship sets every weight: none is listed
    assert not [d for d in mu_quick.defaults if d.key.startswith("weights.")]
    text = (
        (DESIGNS / "chen2009_mu.yaml")
        .read_text()
        .replace('  W2: "(356*s + 0.356)/(s + 0.12)"\n', "")
    )
    path = tmp_path / "mu.yaml"
    path.write_text(text)
    recipe = load_recipe(path).recipe
    listed = {d.key: d for d in taken_defaults(recipe, weights_used=True)}
    assert listed["weights.W2"].value == "(356*s + 0.356)/(s + 0.12)"
    assert "section V.A" in listed["weights.W2"].source
    assert "weights.W1" not in listed
    assert not [
        k for k in taken_defaults(recipe, weights_used=False) if k.key.startswith("weights")
    ]


# -- point 7: one formatter, the same values everywhere -------------------------------------


def test_missing_and_not_applicable_values_are_words_not_dashes(pd_quick, capsys):
    assert fmt(None) == "n/a" and not_available("quick") == "n/a (quick)"
    rows = dict(_summary_rows(pd_quick.summary, {}))
    assert (
        rows["γ (H∞ norm of the unscaled closed loop)"]
        == "not applicable (pd: no generalized plant)"
    )
    assert rows["μ peak (certified upper bound)"] == "not applicable (pd: no generalized plant)"
    html = render_html(pd_quick).replace("&#39;", "'")
    shared = [label for label in rows if label.startswith(("simulation", "γ", "μ", "gate"))]
    for label in shared:  # the same sentences on the page as in the terminal
        assert rows[label] in html, label
    (entry,) = pd_quick.summary["simulations"]
    for value in (entry["energy"], entry["energy_total"]):
        assert f"<td>{fmt(value)}</td>" in html
    assert "—" not in "".join(rows.values())


def test_cli_report_and_json_agree_on_gamma_mu_and_margins(mu_quick):
    summary = mu_quick.summary
    rows = dict(_summary_rows(summary, {}))
    gamma = rows["γ (H∞ norm of the unscaled closed loop)"]
    assert gamma == fmt(summary["synthesis"]["gamma"])
    assert rows["μ peak (certified upper bound)"].startswith(fmt(summary["synthesis"]["mu_peak"]))
    html = render_html(mu_quick)
    assert f"<td>{gamma}</td>" in html
    margins = summary["margins"]
    # the flagship's loop gain never reaches 1: JSON null + the flag, ∞ (no crossover) in text
    assert margins["phase_margin_deg"] is None and margins["gain_crossover"] is False
    assert margin_text(margins["phase_margin_deg"], margins["gain_crossover"]) == "∞ (no crossover)"
    assert "∞ (no crossover)" in rows["gain / phase / disk margin"]
    assert "∞ (no crossover)" in html and "never crosses 1" in html


def test_weighted_channels_are_drawn_and_below_0_db_when_mu_below_1(mu_quick):
    import numpy as np

    from magrobust.report.selection import weighted_channels

    channels = weighted_channels(mu_quick)
    labels = [label for label, _ in channels]
    assert labels == ["z_unc ← w_unc", "z1 ← w", "z1 ← n", "z2 ← w", "z2 ← n"]
    assert mu_quick.synthesis.mu_peak < 1
    omega = np.logspace(-5, 3, 400)
    for _, sys in channels:  # μ < 1 ⇒ every diagonal-block entry below 1 (a certificate)
        assert np.max(np.abs(sys(1j * omega))) < 1.0
    html = render_html(mu_quick)
    assert "The weighted closed-loop channels that μ bounds" in html
    assert "1/|W2|" not in html  # S is no longer drawn against W2, which does not bound it


def test_compare_is_readable_at_80_columns_and_in_a_pipe(
    pd_quick, mu_quick, monkeypatch, capsys, tmp_path
):
    rows = comparison_rows([pd_quick.summary, mu_quick.summary])
    lines = _comparison_lines(rows, 80)
    assert max(len(line) for line in lines) <= 80
    text = "\n".join(lines)
    for row in rows:  # no value is cut: every number appears whole
        for value in (row.energy, row.recovery_time_s, row.attitude_error_deg, row.mu_peak):
            for number in re.findall(r"-?\d[\d.e+-]*", value):
                assert re.search(rf"(?<![\d.]){re.escape(number)}(?![\d.])", text), number
    assert "…" not in text
    folder = tmp_path / "pd"
    (folder).mkdir()
    from magrobust.pipeline.summary import summary_json

    (folder / "summary.json").write_text(summary_json(pd_quick.summary))
    monkeypatch.setenv("COLUMNS", "80")
    assert main(["compare", str(folder)]) == 0
    out = capsys.readouterr().out
    assert max(len(line) for line in out.splitlines()) <= 80
    assert "mission NOT MET" in out


def test_readme_refers_only_to_files_in_the_repository():
    readme = (ROOT / "README.md").read_text(encoding="utf-8")
    paths = set(re.findall(r"\]\(([^)#:]+)\)", readme))  # markdown links and images
    paths |= {
        p
        for p in re.findall(r"`([\w./-]+\.(?:py|yaml|md|png|json|toml))`", readme)
        if "/" in p or p.endswith(".md")
    }
    missing = sorted(p for p in paths if not (ROOT / p).exists() and not (DESIGNS / p).exists())
    assert not missing, missing


def test_readme_error_sample_is_the_real_output(tmp_path, capsys, monkeypatch):
    readme = (ROOT / "README.md").read_text(encoding="utf-8")
    sample = re.search(r"```\n\$ magrobust check designs/x\.yaml\n(.*)\n```", readme)
    assert sample, "the README shows the output of magrobust check designs/x.yaml"
    (tmp_path / "designs").mkdir()
    text = (DESIGNS / "chen2009_mu.yaml").read_text().replace("max_iter: 20", "max_iter: -3")
    (tmp_path / "designs" / "x.yaml").write_text(text)
    monkeypatch.chdir(tmp_path)
    assert main(["check", "designs/x.yaml"]) == 2
    err = capsys.readouterr().err.strip()
    assert err == sample.group(1)
    assert err.count("designs/x.yaml") == 1  # the path once


# -- point 8: the PDF ------------------------------------------------------------------------


def test_recipe_text_is_the_appendix_and_markers_are_labelled(pd_quick):
    assert SECTION_IDS[-1] == "recipe-text"
    html = render_html(pd_quick)
    recipe_section = html.split('<section id="recipe">', 1)[1].split("</section>", 1)[0]
    assert "<pre>" not in recipe_section
    assert html.index("Appendix: the recipe file") > html.index('<section id="versions">')
    svg = to_svg(simulation_figure(pd_quick.simulations[0], box_deg=20.0))
    assert "±20° box" in svg
    stage_rows = html.split("Wall time of each stage", 1)[1].split("</table>", 1)[0]
    assert "<td>report</td>" in stage_rows


def test_recovery_marker_is_labelled():
    from magrobust.sim import chen2009_storm_scenario, simulate
    from magrobust.sim.fsw import BdotController
    from magrobust.sim.scenario import RecoveryCriterion

    scenario = chen2009_storm_scenario(
        duration_s=300.0, perturbations=("J2",), recovery=RecoveryCriterion(180.0, 1e6, 0.0)
    )
    result = simulate(scenario, BdotController(wheel_momentum_target_N_m_s=0.4))
    assert result.recovery_time_s is not None
    svg = to_svg(simulation_figure(result))
    assert f"recovered at {result.recovery_time_s:.5g} s" in svg


@pytest.mark.skipif(
    shutil.which("pdftotext") is None, reason="pdftotext (poppler) is not installed"
)
def test_pdf_pages_end_with_the_appendix_and_no_page_holds_only_the_stage_table(pd_quick, tmp_path):
    files = write_report(pd_quick, tmp_path, pdf=True)
    pages = []
    count = int(
        re.search(
            r"Pages:\s+(\d+)",
            subprocess.run(["pdfinfo", str(files.pdf)], capture_output=True, text=True).stdout,
        ).group(1)
    )
    for page in range(1, count + 1):
        text = subprocess.run(
            ["pdftotext", "-f", str(page), "-l", str(page), "-layout", str(files.pdf), "-"],
            capture_output=True,
            text=True,
        ).stdout
        pages.append(re.sub(r"Design report: \S+|page \d+ of \d+", "", text).strip())
    appendix = next(i for i, text in enumerate(pages) if "Appendix: the recipe file" in text)
    versions = next(i for i, text in enumerate(pages) if "Wall time of each stage" in text)
    assert appendix >= versions and appendix >= len(pages) - 3
    # the recipe's YAML is not in the middle of the report: only on the appendix pages
    assert not any("bdot_gain_A_m2_s_T: 5.0e6" in text for text in pages[:appendix])
    # the stage-time table shares its page with other content
    stage_page = pages[versions]
    assert "Appendix" in stage_page or "Versions" in stage_page or "package" in stage_page
