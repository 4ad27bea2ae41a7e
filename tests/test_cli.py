"""The magrobust command line: check (CI gate, JUnit), design, report, compare, schema."""

from __future__ import annotations

import json
import xml.etree.ElementTree as ET
from pathlib import Path

import pytest

from magrobust.cli import main
from magrobust.pipeline.summary import TIMING_KEYS

DESIGNS = Path(__file__).resolve().parents[1] / "designs"


def _strip_timings(value):
    if isinstance(value, dict):
        return {k: _strip_timings(v) for k, v in value.items() if k not in TIMING_KEYS}
    if isinstance(value, list):
        return [_strip_timings(v) for v in value]
    return value


def _flagship_copy(tmp_path: Path, *, replace=(), name="chen2009_mu") -> Path:
    text = (DESIGNS / "chen2009_mu.yaml").read_text()
    for old, new in replace:
        assert old in text
        text = text.replace(old, new)
    path = tmp_path / f"{name}.yaml"
    path.write_text(text)
    return path


def test_check_passes_on_the_shipped_designs_with_junit(tmp_path, capsys):
    junit = tmp_path / "gate.xml"
    assert main(["check", str(DESIGNS), "--quick", "--junit", str(junit)]) == 0
    out = capsys.readouterr().out
    assert out.count("PASS") == 5
    root = ET.parse(junit).getroot()
    cases = root.findall("./testsuite/testcase")
    assert sorted(case.get("name") for case in cases) == sorted(
        p.stem for p in DESIGNS.glob("*.yaml")
    )
    assert not root.findall(".//failure") and not root.findall(".//error")


def test_check_fails_when_w2_is_100_times_larger(tmp_path, capsys):
    # 100·W2 asks for 100 times the attitude performance: robust performance is lost (μ > 1).
    path = _flagship_copy(
        tmp_path,
        replace=[('W2: "(356*s + 6)/(s + 0.12)"', 'W2: "100*(356*s + 6)/(s + 0.12)"')],
        name="chen2009_mu_w2x100",
    )
    junit = tmp_path / "gate.xml"
    assert (
        main(
            [
                "check",
                str(path),
                str(DESIGNS / "cubesat_pid.yaml"),
                "--quick",
                "--junit",
                str(junit),
            ]
        )
        == 1
    )
    err = capsys.readouterr().err
    assert "FAIL chen2009_mu" in err
    assert "synthesis.mu_peak" in err and "above the bound 1" in err
    root = ET.parse(junit).getroot()
    failures = root.findall(".//testcase/failure")
    assert len(root.findall(".//testcase")) == 2 and len(failures) == 1
    assert "synthesis.mu_peak" in failures[0].get("message") or "gamma" in failures[0].get(
        "message"
    )


def test_check_on_a_report_folder_reads_summary(tmp_path, capsys):
    folder = tmp_path / "r"
    folder.mkdir()
    summary = {"name": "x", "gate": {"passed": False, "reasons": ["synthesis.mu_peak = 1.2"]}}
    (folder / "summary.json").write_text(json.dumps(summary))
    assert main(["check", str(folder)]) == 1
    assert "synthesis.mu_peak = 1.2" in capsys.readouterr().err
    summary["gate"] = {"passed": True, "reasons": []}
    (folder / "summary.json").write_text(json.dumps(summary))
    assert main(["check", str(folder)]) == 0


def test_bad_arguments_exit_2_with_one_line(capsys):
    assert main(["design"]) == 2
    assert main(["frobnicate"]) == 2
    assert main(["check", "no/such/recipe.yaml"]) == 2
    err = capsys.readouterr().err
    assert "Traceback" not in err
    assert all(line.startswith(("magrobust: error:", "ERROR")) for line in err.splitlines())


def test_schema_prints_json(capsys):
    assert main(["schema"]) == 0
    schema = json.loads(capsys.readouterr().out)
    assert schema["title"] == "magrobust design recipe"


@pytest.fixture(scope="module")
def flagship_reports(tmp_path_factory):
    """The flagship (quick, without the HTML/PDF step) designed twice with the same seed."""
    tmp = tmp_path_factory.mktemp("flagship")
    path = _flagship_copy(
        tmp,
        replace=[
            (
                "  paper_comparison: chen2009_table1",
                "  formats: []\n  paper_comparison: chen2009_table1",
            )
        ],
    )
    folders = []
    for index in range(2):
        out = tmp / f"run{index}"
        assert main(["design", str(path), "--quick", "--out", str(out), "--no-progress"]) == 0
        folders.append(out)
    return folders


def test_same_recipe_and_seed_give_identical_summaries(flagship_reports):
    first, second = (json.loads((f / "summary.json").read_text()) for f in flagship_reports)
    assert first["simulations"], "the flagship validation must have run"
    assert _strip_timings(first) == _strip_timings(second)
    texts = [(f / "summary.json").read_text() for f in flagship_reports]
    stripped = [json.dumps(_strip_timings(json.loads(t)), sort_keys=True) for t in texts]
    assert stripped[0] == stripped[1]


def test_design_folder_contents(flagship_reports):
    folder = flagship_reports[0]
    names = {p.name for p in folder.iterdir()}
    assert {
        "summary.json",
        "recipe.yaml",
        "controller.json",
        "controller.mat",
        "design_run.json",
        "design_run.npz",
        ".magrobust-manifest.json",
        "flight_code",
        "simulations",
    } <= names
    summary = json.loads((folder / "summary.json").read_text())
    for key in (
        "name",
        "recipe_sha256",
        "magrobust_version",
        "synthesis",
        "controller",
        "step_info",
        "margins",
        "simulations",
        "gate",
    ):
        assert key in summary
    assert summary["controller"]["discrete"]["Ts"] == 0.1
    simulation = summary["simulations"][0]
    for key in (
        "scenario",
        "controller",
        "recovery_time_s",
        "energy",
        "terminal_attitude_error_deg",
        "terminal_rate_error_deg_s",
        "wall_time_s",
    ):
        assert key in simulation
    # the temporary folder was renamed into place: nothing is left beside the report
    assert not [p for p in folder.parent.iterdir() if p.name.startswith(".")]


def test_report_and_compare_commands(flagship_reports, tmp_path, capsys):
    pytest.importorskip("magrobust.report")
    folder = flagship_reports[0]
    assert (
        main(["compare", str(folder), str(flagship_reports[1]), "--out", str(tmp_path), "--no-pdf"])
        == 0
    )
    assert (tmp_path / "compare.html").exists()
    assert main(["report", str(tmp_path / "missing")]) == 2
    assert "not a magrobust report folder" in capsys.readouterr().err
