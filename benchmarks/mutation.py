"""Mutation testing of magrobust's core with mutmut 3: killed and surviving mutants per module.

Each target (a module or a package folder) runs in its own scratch copy of the checkout (in
the system's temporary directory, so nothing is written into the checkout), with mutmut
configured to mutate only that target and to run only the fast tests that cover it.
mutmut then runs, for each mutant, only the tests that reached the mutated function.

    nice python benchmarks/mutation.py                      # every target (hours on 2 cores)
    nice python benchmarks/mutation.py lti/discretize.py    # one target
    python benchmarks/mutation.py --list                    # the targets and their tests

Limits stated in benchmarks/README.md: mutmut does not mutate decorated functions, so the
numba-compiled kernels (``@njit``) are not mutated; their Python callers are.  Equivalent
mutants (no test can tell them from the original) are listed in :data:`EQUIVALENT` with the
reason, and left out of the percentage.
"""

from __future__ import annotations

import argparse
import json
import os
import re
import shutil
import subprocess
import sys
import tempfile
from fnmatch import fnmatch
from pathlib import Path

# the named equivalent mutants of each group of targets, in files beside this one
from _mutation_equivalent_pipeline import EQUIVALENT as EQUIVALENT_PIPELINE
from _mutation_equivalent_synthesis import EQUIVALENT_SYNTHESIS

ROOT = Path(__file__).resolve().parents[1]

_MUSSV_TESTS = [
    "tests/test_mussv.py",
    "tests/test_mussv_properties.py",
    "tests/test_mussv_mutants.py",
]
# Seconds-long random sweeps left out of the mutant runs (their cases are in the fast files).
_MUSSV_SLOW = (
    "not random_structures and not mixed_bounds_properties and not commuting_scaling"
    " and not closed_form and not ab13md and not brute_force"
)

# hinfsyn tests of a few seconds each; the random-plant sweeps stay out of the mutant runs.
_HINF_FAST = "not lmi_and_riccati_agree and not gamma_is_the_closed_loop and not musyn"

#: target (relative to magrobust/) → the fast tests that cover it.
TARGETS = {
    "lti/discretize.py": ["tests/test_discretize.py", "tests/test_discretization_report.py"],
    "sim/fsw/": [
        "tests/test_fsw_controllers.py",
        "tests/test_feedback_linearization.py",
        "tests/test_fsw_mutants.py",
        # the property tests (2-6 s each) exercise the compiled kernels, which mutmut does
        # not mutate; the Python code they reach is checked by the others
        "-k",
        "not never_emit_nan and not perpendicular_torque and not nearly_parallel "
        "and not keeps_the_direction and not follows_ydd_equals_v",
    ],
    "pipeline/gate.py": [
        "tests/test_gate.py",
        "tests/test_gate_mission.py",
        "tests/test_gate_mutants.py",
        "tests/test_pipeline.py",
        # the runs of the pipeline (1-25 s each) are left out: the others reach every line
        "-k",
        "gate and not real_run and not full_storm and not exit_codes and not certified_mu "
        "and not unscaled_closed_loop",
    ],
    "pipeline/validation.py": ["tests/test_validation_mutants.py"],
    "synthesis/hinf.py": ["tests/test_hinf_mutants.py", "tests/test_hinf.py", "-m", "not slow"],
    "synthesis/hinf_riccati.py": [
        "tests/test_hinf_mutants.py",
        "tests/test_hinf.py",
        "-k",
        _HINF_FAST,
    ],
    "synthesis/hinf_result.py": [
        "tests/test_hinf_mutants.py",
        "tests/test_hinf.py",
        "-k",
        _HINF_FAST,
    ],
    "synthesis/mu*.py": ["tests/test_mussv.py", "tests/test_musyn.py"],
    **{
        f"synthesis/{name}.py": [*_MUSSV_TESTS, "-m", "not slow", "-k", _MUSSV_SLOW]
        for name in ("mu", "mu_lower", "mu_upper", "mu_lmi")
    },
    "report/verdict": ["tests/test_report_verdict_mutants.py"],
}

#: a target that is not a whole file: the files mutmut mutates and, among their mutants,
#: the functions counted (mutmut's mutant-name patterns).
GROUPS = {
    # the code that decides and prints the report's PASSED / FAILED and the verdict rows
    "report/verdict": (
        ["pipeline/display.py", "report/html.py", "report/sections.py"],
        [
            "magrobust.pipeline.display.x_gate_passed__mutmut_*",
            "magrobust.pipeline.display.x_headline_rows__mutmut_*",
            "magrobust.report.sections.x__summary__mutmut_*",
            "magrobust.report.html.x_render_html__mutmut_*",
        ],
    ),
}

_D = "magrobust.lti.discretize."
_REAL_LOG = (
    "unreachable check: a real matrix with no eigenvalue on the closed negative real axis has "
    "a real principal logarithm (Higham, Functions of Matrices, 2008, Thm 1.31), and d2c has "
    "refused the others just before"
)
_REAL_POLY = (
    "np.poly of real or conjugate-pair roots is already real, so real_if_close returns before "
    "reading tol, and .real follows anyway"
)

#: mutant name → why no test can kill it (excluded from the percentage).
EQUIVALENT: dict[str, str] = {
    _D + "x__as_statespace__mutmut_1": "ct.ss(StateSpace) returns an equal copy (names kept)",
    _D + "x__c2d_matched__mutmut_8": "ct.tf(TransferFunction) returns an equal copy",
    _D + "x__c2d_matched__mutmut_9": (
        "a StateSpace has the same zeros(), poles(), dcgain() and evaluation as its tf"
    ),
    _D + "x__c2d_matched__mutmut_46": "adds 0.0 to the candidates a second time (already first)",
    _D + "x__c2d_matched__mutmut_49": "a 20th candidate, used only if 19 candidates were roots",
    _D + "x__c2d_matched__mutmut_51": "scale only widens a 1e-6 exclusion around each root",
    _D + "x__c2d_matched__mutmut_57": "scale only widens a 1e-6 exclusion around each root",
    _D + "x__c2d_matched__mutmut_61": "scale is not read when there are no roots",
    _D + "x__c2d_matched__mutmut_70": "> vs >= at exactly 1e-6 scale from a root (measure zero)",
    _D + "x__c2d_matched__mutmut_71": "scale only widens a 1e-6 exclusion around each root",
    _D + "x__c2d_matched__mutmut_75": "K(0) and dcgain() agree where s0 = 0 is not a root",
    _D + "x__c2d_matched__mutmut_94": "np.poly([]) is [1.0], so gain * poly = [gain]",
    _D + "x__c2d_matched__mutmut_12": (
        "ct.ss(tf) (slycot TD04AD) returns a minimal realization, removing what minreal would"
    ),
    _D + "x__c2d_matched__mutmut_13": "minreal of a tf changes its form, not its response",
    **{
        _D + f"x__c2d_matched__mutmut_{k}": "tf_d already carries the names; ct.ss keeps them"
        for k in (122, 123, 125, 126)
    },
    _D + "x__c2d_matched__mutmut_97": _REAL_POLY,
    _D + "x__c2d_matched__mutmut_99": _REAL_POLY,
    _D + "x__c2d_matched__mutmut_101": _REAL_POLY,
    _D + "x__c2d_matched__mutmut_105": _REAL_POLY,
    _D + "x__c2d_matched__mutmut_107": _REAL_POLY,
    _D + "x__c2d_matched__mutmut_109": _REAL_POLY,
    _D + "x__check_system__mutmut_13": "numpy 2 reads trim_zeros' 'F' as 'f'",
    _D + "x__check_system__mutmut_21": "numpy 2 reads trim_zeros' 'F' as 'f'",
    _D + "x_c2d__mutmut_40": "ct.ss stores float matrices: asarray(dtype=None) is the same",
    _D + "x_c2d__mutmut_42": "ct.ss stores float matrices: asarray(dtype=None) is the same",
    _D + "x_d2c__mutmut_40": "ct.ss stores float matrices: asarray(dtype=None) is the same",
    _D + "x_d2c__mutmut_42": "ct.ss stores float matrices: asarray(dtype=None) is the same",
    _D + "x_d2c__mutmut_46": "eigvals of a 0×0 matrix is the empty array",
    _D + "x_d2c__mutmut_55": "< vs <= on |Im λ| at exactly 1e-12 |λ| (measure zero)",
    _D + "x_d2c__mutmut_56": "same threshold for |λ| ≤ 1 (every stable discrete pole)",
    _D + "x_d2c__mutmut_62": "a 2e-12 instead of 1e-12 imaginary tolerance (measure zero)",
    _D + "x_d2c__mutmut_112": "< vs <= at exactly 1e-10 from z = -1 (measure zero)",
    **{
        _D + f"x_d2c__mutmut_{k}": _REAL_LOG
        for k in (80, 82, 84, 86, 87, 88, 93, 96, 98, 100, 101, 102, 103, 104)
    },
    **EQUIVALENT_SYNTHESIS,
}

EQUIVALENT.update(EQUIVALENT_PIPELINE)

_STATUS = re.compile(r"^\s*(magrobust\.\S+): (.+)$")


def _copy_checkout(destination: Path) -> None:
    """The tracked and new (not ignored) files of the working tree, as they are now."""
    listed = subprocess.run(
        ["git", "ls-files", "-z", "--cached", "--others", "--exclude-standard"],
        cwd=ROOT,
        check=True,
        capture_output=True,
    ).stdout.split(b"\0")
    for name in filter(None, listed):
        source = ROOT / os.fsdecode(name)
        if source.is_file():
            target = destination / os.fsdecode(name)
            target.parent.mkdir(parents=True, exist_ok=True)
            shutil.copy2(source, target)


def _existing_tests(tests: list[str], root: Path) -> list[str]:
    """The selection without test files that do not exist (yet); options are kept."""
    return [t for t in tests if not t.startswith("tests/") or (root / t.split("::")[0]).exists()]


def _configure(scratch: Path, target: str, tests: list[str]) -> None:
    """Append a [tool.mutmut] section for this target to the scratch copy's pyproject.toml."""
    if target in GROUPS:
        patterns = [f"magrobust/{path}" for path in GROUPS[target][0]]
    else:
        patterns = [f"magrobust/{target}" + ("*" if target.endswith("/") else "")]
    also_copy = [
        p for p in ("designs", "examples", "README.md", "benchmarks") if (scratch / p).exists()
    ]
    section = (
        "\n[tool.mutmut]\n"
        f"source_paths = {json.dumps(['magrobust'])}\n"
        f"only_mutate = {json.dumps(patterns)}\n"
        f"also_copy = {json.dumps(also_copy)}\n"
        f"pytest_add_cli_args_test_selection = {json.dumps(tests)}\n"
        'pytest_add_cli_args = ["-q", "-x", "-p", "no:cacheprovider", "-W", "ignore"]\n'
        "use_git_change_detection = false\n"
    )
    with open(scratch / "pyproject.toml", "a", encoding="utf-8") as handle:
        handle.write(section)


def run_target(target: str, *, max_children: int, keep: bool) -> dict:
    """mutmut on one target in a scratch copy; the count of each mutant status."""
    scratch = Path(tempfile.mkdtemp(prefix="magrobust-mutation-"))
    try:
        _copy_checkout(scratch)
        tests = _existing_tests(TARGETS[target], scratch)
        if not tests:
            raise SystemExit(f"{target}: none of its tests exist ({TARGETS[target]})")
        _configure(scratch, target, tests)
        env = dict(os.environ)
        env.pop("PYTHONPATH", None)  # mutmut puts its mutants/ folder first itself
        env.setdefault("NUMBA_CACHE_DIR", str(scratch / "numba-cache"))
        subprocess.run(
            ["mutmut", "run", "--max-children", str(max_children), *_names(target)],
            cwd=scratch,
            env=env,
            check=False,
            stdout=subprocess.DEVNULL,
        )
        return _statuses(scratch, env, target)
    finally:
        if not keep:
            shutil.rmtree(scratch, ignore_errors=True)
        else:
            print(f"{target}: scratch copy kept in {scratch}", file=sys.stderr)


def _names(target: str) -> list[str]:
    """The mutant-name patterns of a group target (none: every mutant of the files)."""
    return list(GROUPS[target][1]) if target in GROUPS else []


def _statuses(scratch: Path, env, target: str) -> dict[str, str]:
    """mutant name → mutmut's status (killed, survived, timeout, not checked, ...)."""
    listing = subprocess.run(
        ["mutmut", "results", "--all", "true"],
        cwd=scratch,
        env={k: v for k, v in env.items() if k != "PYTHONPATH"},
        check=True,
        capture_output=True,
        text=True,
    ).stdout
    statuses: dict[str, str] = {}
    for line in listing.splitlines():
        match = _STATUS.match(line)
        patterns = _names(target)
        if match and (not patterns or any(fnmatch(match.group(1), p) for p in patterns)):
            statuses[match.group(1)] = match.group(2).strip()
    return statuses


def tabulate(results: dict[str, dict[str, str]]) -> str:
    """Markdown table: killed / surviving / other per target, equivalents left out."""
    lines = [
        "| module | mutants | equivalent | killed | survived | other | killed % |",
        "|---|---:|---:|---:|---:|---:|---:|",
    ]
    for target, statuses in results.items():
        equivalent = sum(name in EQUIVALENT for name in statuses)
        counted = {n: s for n, s in statuses.items() if n not in EQUIVALENT}
        killed = sum(s == "killed" for s in counted.values())
        survived = sum(s == "survived" for s in counted.values())
        other = len(counted) - killed - survived
        share = f"{100 * killed / len(counted):.1f}" if counted else "–"
        lines.append(
            f"| magrobust/{target} | {len(statuses)} | {equivalent} | {killed} | {survived} "
            f"| {other} | {share} |"
        )
    return "\n".join(lines)


def main(argv=None) -> int:
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("targets", nargs="*", help=f"default: all of {list(TARGETS)}")
    parser.add_argument("--list", action="store_true", help="print the targets and their tests")
    parser.add_argument("--max-children", type=int, default=1, help="parallel mutants (1)")
    parser.add_argument("--keep", action="store_true", help="keep the scratch copies")
    parser.add_argument("--survivors", action="store_true", help="print surviving mutants")
    parser.add_argument("--json", type=Path, help="also write the statuses to this file")
    parser.add_argument(
        "--from-scratch",
        type=Path,
        metavar="DIR",
        help="tabulate a kept scratch copy (--keep) of the single target given, no new run",
    )
    args = parser.parse_args(argv)
    if args.list:
        for target, tests in TARGETS.items():
            print(f"magrobust/{target}: {' '.join(tests)}")
        return 0
    unknown = [t for t in args.targets if t not in TARGETS]
    if unknown:
        parser.error(f"unknown targets {unknown}; choose from {list(TARGETS)}")
    results = {}
    if args.from_scratch is not None:
        if len(args.targets) != 1:
            parser.error("--from-scratch needs exactly one target")
        results[args.targets[0]] = _statuses(args.from_scratch, os.environ, args.targets[0])
    for target in [] if args.from_scratch else args.targets or list(TARGETS):
        results[target] = run_target(target, max_children=args.max_children, keep=args.keep)
        print(tabulate({target: results[target]}).splitlines()[-1], file=sys.stderr, flush=True)
    print(tabulate(results))
    if args.survivors:
        for statuses in results.values():
            for name, status in sorted(statuses.items()):
                if status != "killed" and name not in EQUIVALENT:
                    print(f"{status}: {name}")
    if args.json:
        args.json.write_text(json.dumps(results, indent=1, sort_keys=True))
    return 0


if __name__ == "__main__":
    sys.exit(main())
