"""Does the D-K iteration's answer depend on rounding? The spread of ``musyn`` across BLAS
kernels and state coordinates.

Each case runs ``magrobust.musyn`` in a fresh subprocess with ``OPENBLAS_CORETYPE`` set
before numpy is imported (OpenBLAS picks its kernels at load time), on

- the Skogestad & Postlethwaite distillation column (``skogestad_distillation_plant()``) and
- the flagship recipe ``designs/chen2009_mu.yaml`` (its augmented plant and its synthesis
  options),

each given in two state coordinate systems: the builder's own and ``T⁻¹ A T, T⁻¹ B, C T``
with a seeded random ``T`` (standard normal entries, generator seed ``--seed``). The same
problem in other coordinates and on other kernels differs only by rounding, so any spread of
the certified μ is the iteration's sensitivity to rounding.

It prints one row per case: the certified μ, the μ lower bound on the grid, iterations,
controller order, wall time, ``dense μ`` (mussv's upper bound of the returned closed loop,
evaluated as lft(P(jω), K(jω)), on 441 frequencies from 1e-7 to 1e4 rad/s, an independent
check of the certificate: it may exceed it only by mussv's tolerance 1e-4) and ``hinfsyn γ``
(the first D-K step alone: hinfsyn on the unscaled plant in that case's coordinates,
bisection to 1e-6, no back-off; the optimum is a property of the transfer function, so this
column shows how much the H∞ step itself depends on the coordinates).
Then per problem max/min of the certified μ.
With ``--check`` it exits 1 unless max/min ≤ 1.003 for every problem, the distillation μ
≤ 0.980 in every case and no dense-grid bound contradicts a certificate (issue 13).

For experiments, ``MAGROBUST_MUSYN_OPTIONS`` (JSON) overrides musyn's options in every case,
e.g. ``MAGROBUST_MUSYN_OPTIONS='{"max_iter": 20}'``.

Usage (from the repository root)::

    python benchmarks/bench_musyn_reproducibility.py [--problems distillation chen2009]
        [--coretypes Prescott Haswell Zen] [--coordinates own random] [--seed 0]
        [--jobs 1] [--history] [--check]

A case takes 5-20 s alone (distillation) or about 1 s (chen2009); ``--jobs 2`` runs two at
a time.
"""

from __future__ import annotations

import argparse
import json
import os
import subprocess
import sys
import time
from concurrent.futures import ThreadPoolExecutor
from pathlib import Path

REPO_ROOT = Path(__file__).resolve().parent.parent
CORETYPES = ("Prescott", "Haswell", "Zen")
COORDINATES = ("own", "random")
PROBLEMS = ("distillation", "chen2009")
SPREAD_TARGET = 1.003
DISTILLATION_MU_TARGET = 0.980
# mussv's upper bound stops at its tolerance 1e-4, so on the dense grid it may exceed the
# certificate by that much; more would contradict the certificate.
DENSE_GRID_RTOL = 1e-4


def _problem(name: str):
    """(system, nmeas, ncon, blocks, musyn options) of a named problem."""
    import magrobust as mr

    if name == "distillation":
        plant = mr.skogestad_distillation_plant()
        options = {}
    elif name == "chen2009":
        from magrobust.pipeline.problem import build_problem

        recipe = mr.load_recipe(REPO_ROOT / "designs" / "chen2009_mu.yaml").recipe
        plant = build_problem(recipe).augmented_plant
        o = recipe.synthesis.options
        options = dict(
            max_iter=o.max_iter,
            rel_tol=o.rel_tol,
            max_fit_order=o.max_fit_order,
            hinf_rel_tol=o.hinf_rel_tol,
            hinf_backoff=o.hinf_backoff,
            d_extrapolation=o.d_extrapolation,
        )
    else:
        raise SystemExit(f"unknown problem {name!r}; choose from {', '.join(PROBLEMS)}")
    return plant.system, len(plant.y), len(plant.u), plant.blocks, options


def _transformed(system, seed: int):
    """The same system in the coordinates x = T x̃, T seeded standard normal."""
    import control
    import numpy as np

    rng = np.random.default_rng(seed)
    T = rng.standard_normal((system.nstates, system.nstates))
    A = np.linalg.solve(T, system.A @ T)
    B = np.linalg.solve(T, system.B)
    return control.ss(A, B, system.C @ T, system.D), float(np.linalg.cond(T))


def _lft_response(system, K, nmeas, ncon, omega):
    """lft(P(jω), K(jω)) at each frequency, shape (len(omega), nz, nw)."""
    import numpy as np

    nz, nw = system.noutputs - nmeas, system.ninputs - ncon
    plant = system(1j * omega, squeeze=False).transpose(2, 0, 1)
    controller = K(1j * omega, squeeze=False).transpose(2, 0, 1)
    responses = []
    for Pj, Kj in zip(plant, controller, strict=True):
        P11, P12, P21, P22 = Pj[:nz, :nw], Pj[:nz, nw:], Pj[nz:, :nw], Pj[nz:, nw:]
        feedback = np.linalg.solve(np.eye(nmeas) - P22 @ Kj, P21)
        responses.append(P11 + P12 @ Kj @ feedback)
    return np.array(responses)


def worker(problem: str, coordinates: str, seed: int) -> dict:
    """Run one case in this process and return its figures (printed as JSON by main)."""
    import numpy as np

    import magrobust as mr

    system, nmeas, ncon, blocks, options = _problem(problem)
    condition = 1.0
    if coordinates == "random":
        system, condition = _transformed(system, seed)
    options.update(json.loads(os.environ.get("MAGROBUST_MUSYN_OPTIONS", "{}")))
    start = time.perf_counter()
    result = mr.musyn(system, nmeas, ncon, blocks, **options)
    wall = time.perf_counter() - start
    # The first D-K step alone: hinfsyn on the unscaled plant, in these coordinates.
    hinf_gamma = mr.hinfsyn(system, nmeas, ncon, backoff=0.0, rel_tol=1e-6).gamma
    # The certificate re-checked independently: mussv's upper bound of the returned loop on
    # a dense grid six decades wider than the plant's dynamics must not exceed mu_peak.
    # Evaluated as lft(P(jω), K(jω)): below Wp's pole (1e-6 rad/s) the closed loop's
    # realization, with its near-cancelled poles there, gives its response 3e-4 off.
    dense = np.logspace(-7, 4, 441)
    response = _lft_response(system, result.K, nmeas, ncon, dense)
    dense_upper = float(np.max(mr.mussv(response, blocks).upper))
    return {
        "hinf_gamma": hinf_gamma,
        "dense_mu_upper": dense_upper,
        "mu_peak": result.mu_peak,
        "mu_lower_peak": result.mu_lower_peak,
        "iterations": len(result.history),
        "best_iteration": result.best_iteration,
        "controller_order": result.K.nstates,
        "wall_time_s": wall,
        "condition_T": condition,
        "history": [
            [
                r.iteration,
                r.controller_order,
                r.gamma,
                r.mu_peak,
                r.mu_lower_grid_peak,
                list(r.fit_orders),
            ]
            for r in result.history
        ],
    }


def _run_case(problem, coretype, coordinates, seed):
    env = {**os.environ, "OPENBLAS_CORETYPE": coretype, "PYTHONPATH": str(REPO_ROOT)}
    command = [sys.executable, __file__, "--worker", problem, coordinates, "--seed", str(seed)]
    done = subprocess.run(command, env=env, capture_output=True, text=True, cwd=REPO_ROOT)
    if done.returncode != 0:
        return {"error": done.stderr.strip().splitlines()[-1] if done.stderr else "failed"}
    return json.loads(done.stdout.strip().splitlines()[-1])


def main(argv=None) -> int:
    parser = argparse.ArgumentParser(description=__doc__.split("\n\n")[0])
    parser.add_argument("--problems", nargs="+", default=list(PROBLEMS), choices=PROBLEMS)
    parser.add_argument("--coretypes", nargs="+", default=list(CORETYPES))
    parser.add_argument("--coordinates", nargs="+", default=list(COORDINATES), choices=COORDINATES)
    parser.add_argument("--seed", type=int, default=0, help="seed of the random coordinates")
    parser.add_argument("--jobs", type=int, default=1, help="cases run at the same time")
    parser.add_argument("--history", action="store_true", help="print each case's iterations")
    parser.add_argument("--check", action="store_true", help="exit 1 unless the targets hold")
    parser.add_argument(
        "--worker", nargs=2, metavar=("PROBLEM", "COORDINATES"), help=argparse.SUPPRESS
    )
    args = parser.parse_args(argv)
    if args.worker:
        print(json.dumps(worker(*args.worker, args.seed)))
        return 0

    cases = [
        (problem, coretype, coordinates)
        for problem in args.problems
        for coretype in args.coretypes
        for coordinates in args.coordinates
    ]
    print(f"OPENBLAS_CORETYPE cases in subprocesses; random coordinates: seed {args.seed}")
    with ThreadPoolExecutor(max_workers=args.jobs) as pool:
        results = list(pool.map(lambda case: _run_case(*case, args.seed), cases))
    header = (
        f"{'case':<34} {'μ certified':>11} {'μ lower':>8} {'iter':>5} {'K order':>8} "
        f"{'wall s':>7} {'dense μ':>8} {'hinfsyn γ':>10}"
    )
    print(header)
    print("-" * len(header))
    failed = False
    for (problem, coretype, coordinates), figures in zip(cases, results, strict=True):
        name = f"{problem} / {coretype} / {coordinates}"
        if "error" in figures:
            print(f"{name:<34} error: {figures['error']}")
            failed = True
            continue
        print(
            f"{name:<34} {figures['mu_peak']:>11.5f} {figures['mu_lower_peak']:>8.4f} "
            f"{figures['iterations']:>5d} {figures['controller_order']:>8d} "
            f"{figures['wall_time_s']:>7.1f} {figures['dense_mu_upper']:>8.5f} "
            f"{figures['hinf_gamma']:>10.5f}"
        )
        if figures["dense_mu_upper"] > figures["mu_peak"] * (1 + DENSE_GRID_RTOL):
            print("    the dense-grid μ upper bound contradicts the certificate")
            failed = True
        if args.history:
            for row in figures["history"]:
                print(
                    "    "
                    + " ".join(str(v) if not isinstance(v, float) else f"{v:.5f}" for v in row)
                )
    print()
    for problem in args.problems:
        mus = [
            figures["mu_peak"]
            for (p, _, _), figures in zip(cases, results, strict=True)
            if p == problem and "mu_peak" in figures
        ]
        if not mus:
            continue
        spread = max(mus) / min(mus)
        ok = spread <= SPREAD_TARGET
        line = (
            f"{problem}: μ {min(mus):.5f} … {max(mus):.5f}, max/min {spread:.5f} "
            f"(target ≤ {SPREAD_TARGET})"
        )
        if problem == "distillation":
            ok &= max(mus) <= DISTILLATION_MU_TARGET
            line += f", max μ ≤ {DISTILLATION_MU_TARGET}: {max(mus) <= DISTILLATION_MU_TARGET}"
        print(line)
        failed |= not ok
    return 1 if (args.check and failed) else 0


if __name__ == "__main__":
    sys.exit(main())
