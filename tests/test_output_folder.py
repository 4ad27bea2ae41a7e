"""Issue 13 C: a report folder never costs the user a file, and opening one runs no code.

The designs here are the CubeSat PID (0.5 s, no simulation) with the report step switched off
unless a test needs it, so each CLI call stays well under a few seconds.
"""

from __future__ import annotations

import json
import os
import signal
import stat
import subprocess
import sys
import time
from pathlib import Path

import numpy as np
import pytest

from magrobust.cli import main
from magrobust.pipeline.output import MANIFEST_FILE, load_design_run, read_manifest

REPO = Path(__file__).resolve().parents[1]
DESIGNS = REPO / "designs"


def _pid_recipe(tmp_path: Path, *, formats="[]", name="cubesat_pid") -> Path:
    text = (DESIGNS / "cubesat_pid.yaml").read_text()
    assert "\nreport:\n" in text
    text = text.replace("\nreport:\n", f"\nreport:\n  formats: {formats}\n")
    path = tmp_path / f"{name}.yaml"
    path.write_text(text)
    return path


def _design(recipe: Path, out: Path, *extra: str) -> int:
    return main(["design", str(recipe), "--quick", "--no-progress", "--out", str(out), *extra])


def _hidden(folder: Path) -> list[str]:
    return sorted(p.name for p in folder.iterdir() if p.name.startswith("."))


@pytest.fixture
def report(tmp_path) -> Path:
    out = tmp_path / "report"
    assert _design(_pid_recipe(tmp_path), out) == 0
    return out


def test_manifest_lists_every_file_with_its_sha256(report):
    import hashlib

    manifest = read_manifest(report)
    files = {p.relative_to(report).as_posix() for p in report.rglob("*") if p.is_file()}
    assert set(manifest) == files - {MANIFEST_FILE}
    for rel, digest in manifest.items():
        assert hashlib.sha256((report / rel).read_bytes()).hexdigest() == digest


def test_a_report_folder_holds_no_pickle(report):
    for path in report.rglob("*"):
        assert path.suffix not in (".pkl", ".pickle")
        if path.suffix == ".npz":
            with np.load(path, allow_pickle=False) as archive:  # raises on object arrays
                for key in archive.files:
                    assert not archive[key].dtype.hasobject


def test_an_unchanged_report_folder_is_replaced(report, tmp_path, capsys):
    before = read_manifest(report)
    assert _design(_pid_recipe(tmp_path), report) == 0
    assert set(read_manifest(report)) == set(before)
    assert _hidden(tmp_path) == []


@pytest.mark.parametrize(
    "user_file", ["data.csv", "analysis/plot.py", "notes/", "summary.json.bak"]
)
def test_a_file_the_user_added_stops_the_run_and_survives(report, tmp_path, capsys, user_file):
    path = report / user_file
    if user_file.endswith("/"):
        path.mkdir()
    else:
        path.parent.mkdir(exist_ok=True)
        path.write_text("the user's")
    capsys.readouterr()
    assert _design(_pid_recipe(tmp_path), report) == 2
    err = capsys.readouterr().err
    assert len(err.strip().splitlines()) == 1 and user_file.split("/")[0] in err
    assert "--force" in err
    assert path.exists()
    if path.is_file():
        assert path.read_text() == "the user's"
    assert _hidden(tmp_path) == []


def test_an_edited_report_file_counts_as_the_users(report, tmp_path, capsys):
    (report / "summary.json").write_text("{}  ")  # the user edited magrobust's file
    assert _design(_pid_recipe(tmp_path), report) == 2
    assert "summary.json" in capsys.readouterr().err
    assert (report / "summary.json").read_text() == "{}  "
    # --force keeps it too: it sits where the new report would write, so nothing is written
    assert _design(_pid_recipe(tmp_path), report, "--force") == 2
    assert (report / "summary.json").read_text() == "{}  "


def test_force_replaces_only_manifest_files(report, tmp_path):
    (report / "analysis").mkdir()
    (report / "analysis" / "plot.py").write_text("print('mine')")
    (report / "notes.txt").write_text("mine")
    old_json = (report / "design_run.json").read_bytes()
    recipe = _pid_recipe(tmp_path)
    text = recipe.read_text() + "# edited after the first design\n"
    recipe.write_text(text)
    assert _design(recipe, report, "--force") == 0
    assert (report / "analysis" / "plot.py").read_text() == "print('mine')"
    assert (report / "notes.txt").read_text() == "mine"
    manifest = read_manifest(report)
    assert "notes.txt" not in manifest and "analysis/plot.py" not in manifest
    assert (report / "recipe.yaml").read_text() == text  # the new report is in place
    assert old_json != (report / "design_run.json").read_bytes()
    assert _hidden(tmp_path) == []


def test_a_folder_without_manifest_is_not_touched(tmp_path, capsys):
    folder = tmp_path / "old"
    folder.mkdir()
    (folder / "summary.json").write_text("{}")  # looks like a report, but magrobust did not say so
    (folder / "data.csv").write_text("1,2")
    assert _design(_pid_recipe(tmp_path), folder) == 2
    assert "no manifest" in capsys.readouterr().err
    assert sorted(p.name for p in folder.iterdir()) == ["data.csv", "summary.json"]


def test_working_directory_home_and_root_are_refused(tmp_path, monkeypatch, capsys):
    work = tmp_path / "work"
    work.mkdir()
    (work / "important.txt").write_text("keep")
    recipe = _pid_recipe(tmp_path)
    monkeypatch.chdir(work)
    monkeypatch.setenv("HOME", str(tmp_path / "home"))
    (tmp_path / "home").mkdir()
    for out in (".", str(work), str(tmp_path), str(tmp_path / "home"), "/"):
        assert _design(recipe, Path(out), "--force") == 2
        err = capsys.readouterr().err
        assert "refused" in err and len(err.strip().splitlines()) == 1
    link = tmp_path / "link_to_work"
    link.symlink_to(work, target_is_directory=True)
    assert _design(recipe, link, "--force") == 2
    assert (work / "important.txt").read_text() == "keep"


def test_a_link_to_a_report_folder_is_followed_not_removed(report, tmp_path):
    link = tmp_path / "latest"
    link.symlink_to(report, target_is_directory=True)
    assert _design(_pid_recipe(tmp_path), link) == 0
    assert link.is_symlink() and link.resolve() == report.resolve()
    assert read_manifest(report) is not None


def test_a_link_inside_a_report_folder_is_not_followed(report, tmp_path, capsys):
    precious = tmp_path / "precious"
    precious.mkdir()
    (precious / "thesis.tex").write_text("years of work")
    (report / "simulations_link").symlink_to(precious, target_is_directory=True)
    assert _design(_pid_recipe(tmp_path), report) == 2
    assert _design(_pid_recipe(tmp_path), report, "--force") == 0
    assert (precious / "thesis.tex").read_text() == "years of work"
    assert (report / "simulations_link").is_symlink()


def test_out_in_an_impossible_place_is_one_line(tmp_path, capsys):
    recipe = _pid_recipe(tmp_path)
    blocker = tmp_path / "file"
    blocker.write_text("x")
    for out in (blocker, blocker / "below", Path("/proc/magrobust-test/out")):
        assert _design(recipe, out) == 2
        err = capsys.readouterr().err
        assert len(err.strip().splitlines()) == 1 and "--out" in err
    assert blocker.read_text() == "x"


def test_report_folders_honour_the_umask(tmp_path):
    previous = os.umask(0o027)
    try:
        out = tmp_path / "r"
        assert _design(_pid_recipe(tmp_path), out) == 0
    finally:
        os.umask(previous)
    assert stat.S_IMODE(out.stat().st_mode) == 0o750
    assert stat.S_IMODE((out / "summary.json").stat().st_mode) == 0o640


# -- magrobust report DIR: from data only ---------------------------------------------------


def test_report_rerenders_from_data(tmp_path, capsys):
    out = tmp_path / "r"
    assert _design(_pid_recipe(tmp_path, formats="[html]"), out) == 0
    html = (out / "report.html").read_text()
    (out / "report.html").unlink()
    assert main(["report", str(out)]) == 0
    rendered = (out / "report.html").read_text()
    strip = [line for line in html.splitlines() if "UTC" not in line]
    assert strip == [line for line in rendered.splitlines() if "UTC" not in line]
    assert "report.html" in read_manifest(out)
    # the re-rendered page is magrobust's again: the folder can be replaced afterwards
    assert _design(_pid_recipe(tmp_path, formats="[html]"), out) == 0


def test_report_refuses_to_overwrite_an_edited_page(tmp_path, capsys):
    out = tmp_path / "r"
    assert _design(_pid_recipe(tmp_path, formats="[html]"), out) == 0
    (out / "report.html").write_text("my annotated copy")
    assert main(["report", str(out)]) == 2
    assert "changed since magrobust wrote it" in capsys.readouterr().err
    assert (out / "report.html").read_text() == "my annotated copy"


def _crafted(report: Path, name: str, content: bytes) -> None:
    (report / name).write_bytes(content)


@pytest.mark.parametrize(
    "name, content",
    [
        ("design_run.json", b"{not json"),
        ("design_run.json", b'{"format": 1, "run": {"$dataclass": "os.system", "fields": {}}}'),
        ("design_run.json", b'{"format": 1, "run": {"$dataclass": "magrobust.cli.main"}}'),
        ("design_run.json", b'{"format": 1, "run": {"$array": "a999999"}}'),
        ("design_run.json", b'{"format": 1, "run": ' + b"[" * 100000 + b"]" * 100000 + b"}"),
        ("design_run.json", b'{"format": 2, "run": null}'),
        ("design_run.json", b'{"format": 1, "run": {"$mystery": 1}}'),
        ("design_run.npz", b"PK\x03\x04 not a zip"),
        ("recipe.yaml", b"name: edited\n"),
        ("summary.json", b"[]"),
    ],
)
def test_a_corrupt_or_crafted_folder_is_one_line_and_exit_2(report, capsys, name, content):
    _crafted(report, name, content)
    assert main(["report", str(report)]) == 2
    err = capsys.readouterr().err
    assert len(err.strip().splitlines()) == 1 and "Traceback" not in err


def test_an_object_array_is_not_unpickled(report, capsys):
    # an .npz holding a pickled object array: np.load(allow_pickle=False) refuses it
    data = json.loads((report / "design_run.json").read_text())
    np.savez(report / "design_run.npz", a0=np.array([object()], dtype=object))
    data["run"] = {"$array": "a0"}
    (report / "design_run.json").write_text(json.dumps(data))
    assert main(["report", str(report)]) == 2
    assert "Traceback" not in capsys.readouterr().err


def test_load_design_run_rebuilds_the_run(report):
    run = load_design_run(report)
    summary = json.loads((report / "summary.json").read_text())
    assert run.summary["gate"] == summary["gate"]
    assert run.recipe.name == "cubesat_pid" and run.out_dir == report


# -- signals while writing -------------------------------------------------------------------


def _default_sigint():
    # A test run started in the background (``pytest &``, nohup) ignores SIGINT, and children
    # inherit that; Python then installs no KeyboardInterrupt handler.  Restore the default.
    signal.signal(signal.SIGINT, signal.SIG_DFL)


def _run_until_staging(tmp_path: Path, sig: int) -> subprocess.CompletedProcess:
    """Start a design that writes a PDF; send ``sig`` once its staging folder exists."""
    recipe = _pid_recipe(tmp_path, formats="[html, pdf]")
    out = tmp_path / "out"
    env = {**os.environ, "PYTHONPATH": str(REPO)}
    command = [sys.executable, "-m", "magrobust.cli", "design", str(recipe), "--quick"]
    process = subprocess.Popen(
        [*command, "--no-progress", "--out", str(out)],
        cwd=tmp_path,
        env=env,
        stdout=subprocess.PIPE,
        stderr=subprocess.PIPE,
        text=True,
        preexec_fn=_default_sigint,
    )
    deadline = time.monotonic() + 120
    while time.monotonic() < deadline and process.poll() is None:
        if any(p.name.startswith(".out-") for p in tmp_path.iterdir()):
            process.send_signal(sig)
            break
        time.sleep(0.005)
    else:
        process.kill()
        pytest.fail("the staging folder never appeared")
    stdout, stderr = process.communicate(timeout=120)
    return subprocess.CompletedProcess(process.args, process.returncode, stdout, stderr)


@pytest.mark.parametrize("sig, code", [(signal.SIGTERM, 143), (signal.SIGINT, 130)])
def test_a_signal_while_writing_removes_the_staging_folder(tmp_path, sig, code):
    result = _run_until_staging(tmp_path, sig)
    assert result.returncode == code, result.stderr
    assert result.stderr.strip().splitlines()[-1] in (
        "magrobust: error: terminated",
        "magrobust: error: interrupted",
    )
    assert "Traceback" not in result.stderr
    assert _hidden(tmp_path) == []
    assert not (tmp_path / "out").exists()


def _wait_until_numpy_is_loading(pid: int, timeout_s: float = 60.0) -> None:
    """Wait until the child maps numpy's libraries (Linux /proc/PID/maps).

    magrobust installs its interrupt hook before its heavy imports, numpy first among them;
    a SIGINT sent earlier (in the interpreter's own start-up) is not magrobust's to handle,
    and a fixed sleep made the test depend on the machine's load.  Where /proc is missing,
    fall back to a short sleep.
    """
    maps = Path(f"/proc/{pid}/maps")
    if not maps.exists():
        time.sleep(0.3)
        return
    deadline = time.monotonic() + timeout_s
    while time.monotonic() < deadline:
        try:
            if "numpy" in maps.read_text():
                return
        except OSError:  # the process already ended
            return
        time.sleep(0.002)


def test_sigint_during_start_up_is_one_line(tmp_path):
    env = {**os.environ, "PYTHONPATH": str(REPO)}
    process = subprocess.Popen(
        [sys.executable, "-m", "magrobust.cli", "schema"],
        cwd=tmp_path,
        env=env,
        stdout=subprocess.PIPE,
        stderr=subprocess.PIPE,
        text=True,
        preexec_fn=_default_sigint,
    )
    _wait_until_numpy_is_loading(process.pid)
    process.send_signal(signal.SIGINT)  # python-control, scipy and numba are being imported
    _, stderr = process.communicate(timeout=60)
    if process.returncode == 0:
        pytest.skip("the imports finished within 0.3 s on this machine")
    assert process.returncode == 130
    assert stderr.strip() == "magrobust: error: interrupted"


@pytest.mark.parametrize("design", ["sp_distillation_musyn", "chen2009_quasi_pd"])
def test_the_rebuilt_run_renders_the_same_page(tmp_path, design):
    # μ bounds, D-scalings, K(s)/K(z), the discretization report, simulation histories: the
    # page re-rendered from design_run.json/.npz equals the page of the run in memory.
    from datetime import UTC, datetime

    from magrobust.pipeline.output import write_outputs
    from magrobust.pipeline.run import run_design
    from magrobust.report.html import render_html

    run = run_design(DESIGNS / f"{design}.yaml", quick=True, progress=False)
    recipe = run.recipe.model_copy(
        update={"report": run.recipe.report.model_copy(update={"formats": []})}
    )
    written = write_outputs(type(run)(**{**run.__dict__, "recipe": recipe}), tmp_path / "r")
    rebuilt = load_design_run(tmp_path / "r")
    stamp = datetime(2026, 1, 1, tzinfo=UTC)
    assert render_html(rebuilt, generated_at=stamp) == render_html(written, generated_at=stamp)


def test_data_that_decodes_but_is_no_design_run_is_one_line(tmp_path, capsys):
    out = tmp_path / "r"
    assert _design(_pid_recipe(tmp_path, formats="[html]"), out) == 0
    data = json.loads((out / "design_run.json").read_text())
    data["run"]["fields"]["simulations"] = {"$tuple": [1, "two"]}
    data["run"]["fields"]["weights"] = {"W1": {"$path": "/etc/passwd"}}
    (out / "design_run.json").write_text(json.dumps(data))
    (out / "report.html").unlink()
    assert main(["report", str(out)]) == 2
    err = capsys.readouterr().err
    assert len(err.strip().splitlines()) == 1 and "re-run the design" in err
