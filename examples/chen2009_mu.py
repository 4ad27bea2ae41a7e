"""Flagship design from Python: the μ-synthesis attitude controller of Chen, Jing & Li (2009).

The same run as ``magrobust design designs/chen2009_mu.yaml``, through the Python API: the
recipe (the paper's weights with W2's low-frequency gain raised, D-K iteration, K(z) at
0.1 s, the storm validation, and every assumption where the paper is silent, stated in the
recipe) goes through :func:`magrobust.run_design`, and the result object is what the report
is made from.

Usage: ``python designs/chen2009_mu.yaml [--quick] [--out reports/chen2009_mu]``.
"""

from __future__ import annotations

import argparse
from pathlib import Path

import magrobust as mr

RECIPE = Path(__file__).resolve().parents[1] / "designs" / "chen2009_mu.yaml"


def main(argv=None) -> int:
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--quick", action="store_true", help="shortened run (the test suite's)")
    parser.add_argument("--out", default=None, help="report folder (default: none written)")
    args = parser.parse_args(argv)
    run = mr.run_design(mr.load_recipe(RECIPE), quick=args.quick, out_dir=args.out)
    synthesis = run.synthesis
    print(f"μ peak {synthesis.mu_peak:.4f} (lower bound {synthesis.mu_lower_peak:.4f}), "
          f"γ {synthesis.gamma:.4f}, {synthesis.iterations} D-K iterations")  # fmt: skip
    for result in run.simulations:
        recovered = "not recovered" if result.recovery_time_s is None else (
            f"recovered at {result.recovery_time_s:.4g} s"
        )  # fmt: skip
        print(f"{result.scenario_name}: {recovered}, energy {result.energy:.4g} A² m² s")
    print(f"gate: {'passed' if run.gate.passed else 'FAILED'}")
    return 0 if run.gate.passed else 1


if __name__ == "__main__":
    raise SystemExit(main())
