"""dkpy reference run of the Skogestad-Postlethwaite distillation-column D-K iteration.

This script runs inside dkpy's own virtual environment (never magrobust's), so it imports
nothing from magrobust. It builds ``dkpy.example_skogestad2006_p325()`` (Skogestad &
Postlethwaite, *Multivariable Feedback Control*, 2nd ed., 2005, section 8.12.4, p. 325)
and runs dkpy's D-K iteration exactly as dkpy's example
``examples/1_example_dk_iter_fixed_order.py`` does:

- controller synthesis ``dkpy.HinfSynSlicot()`` (``control.hinfsyn``, SLICOT SB10AD),
- structured singular value ``dkpy.SsvLmiBisection()`` with its defaults (LMI upper bound
  per frequency, CLARABEL at 1e-9 tolerances, bisection atol 1e-5 / rtol 1e-4, all CPUs),
- D-scale fit ``dkpy.DScaleFitSlicot()`` (SLICOT SB10YD, stable minimum-phase fits),
- ``n_iterations=3`` with fit order 4, on ``omega = np.logspace(-3, 3, 61)`` rad/s,
- block structure ``[[1, 1], [1, 1], [2, 2]]`` (two scalar complex input-uncertainty blocks
  and the 2x2 full complex performance block).

It prints one JSON line on standard output with the peak mu that dkpy reports (the largest
LMI upper bound over the 61 grid frequencies, not certified between them), the wall-clock
time of ``synthesize`` alone, per-iteration mu peaks, the peak frequency, the settings, and
the plant's state-space matrices so another tool can check it solves the identical problem.

A second mode, ``--evaluate-closed-loop FILE``, serves as an independent check of another
tool's mu: FILE holds a closed loop ``{"A", "B", "C", "D", "blocks"}`` (blocks in MATLAB's
``[[R, C], ...]`` format, complex blocks only) and the script prints the peak of dkpy's mu
upper bound for it over ``--grid-points`` log-spaced frequencies spanning ``--decades``
(default 1e-3 to 1e3 rad/s, dkpy's own range; ``--dense-grid`` uses the same range).

Usage::

    .venv-dkpy/bin/python benchmarks/_dkpy_reference.py [--runs N] [--dense-grid N]
    .venv-dkpy/bin/python benchmarks/_dkpy_reference.py --evaluate-closed-loop N.json
"""

import argparse
import json
import os
import statistics
import sys
import time
from importlib.metadata import version

import control
import dkpy
import joblib
import numpy as np

GRID_LOG10_START = -3.0
GRID_LOG10_STOP = 3.0
GRID_POINTS = 61
FIT_ORDER = 4
N_ITERATIONS = 3
BLOCKS = [[1, 1], [1, 1], [2, 2]]


class _RecordingDkIterFixedOrder(dkpy.DkIterFixedOrder):
    """``DkIterFixedOrder`` that also records the mu sweep seen at each iteration.

    dkpy calls ``_get_fit_order`` once per iteration with the current controller's
    frequency-wise mu (the last call, which ends the loop, sees the final controller), so
    recording there changes nothing in the iteration itself.
    """

    def __init__(self, *args, **kwargs):
        super().__init__(*args, **kwargs)
        self.mu_sweeps = []

    def _get_fit_order(self, iteration, omega, mu_omega, *args, **kwargs):
        self.mu_sweeps.append(np.asarray(mu_omega, dtype=float).copy())
        return super()._get_fit_order(iteration, omega, mu_omega, *args, **kwargs)


def _matrix_to_list(matrix):
    """Return a real matrix as nested lists of floats for JSON."""
    return np.asarray(matrix, dtype=float).tolist()


def run_reference(runs=1, dense_grid_points=0, decades=(GRID_LOG10_START, GRID_LOG10_STOP)):
    """Run dkpy's D-K iteration on the distillation example and collect the figures.

    Parameters
    ----------
    runs : int
        Number of timed D-K runs; ``wall_time_s`` is their median, the mu figures come from
        the last run (the iteration is deterministic).
    dense_grid_points : int
        When positive, also evaluate dkpy's mu upper bound for the final closed loop on
        this many log-spaced frequencies over ``decades`` (outside the timing).
    decades : tuple of float
        log10 of the first and last frequency (rad/s) of the dense grid.

    Returns
    -------
    dict
        JSON-ready record: ``mu_peak``, ``wall_time_s`` (s, median), ``wall_times_s``,
        ``iterations``,
        ``dkpy_version``, ``settings``, ``mu_peak_per_iteration``,
        ``peak_frequency_rad_s``, ``controller_states``, ``plant``.
    """
    example = dkpy.example_skogestad2006_p325()
    plant = example["P"]
    n_y = example["n_y"]
    n_u = example["n_u"]
    omega = np.logspace(GRID_LOG10_START, GRID_LOG10_STOP, GRID_POINTS)
    block_structure = [
        dkpy.ComplexFullBlock(1, 1),
        dkpy.ComplexFullBlock(1, 1),
        dkpy.ComplexFullBlock(2, 2),
    ]
    load_before = os.getloadavg()[0]
    wall_times_s = []
    for _ in range(runs):
        dk_iter = _RecordingDkIterFixedOrder(
            controller_synthesis=dkpy.HinfSynSlicot(),
            structured_singular_value=dkpy.SsvLmiBisection(),
            d_scale_fit=dkpy.DScaleFitSlicot(),
            n_iterations=N_ITERATIONS,
            fit_order=FIT_ORDER,
        )
        start = time.perf_counter()
        controller, closed_loop, mu_peak, _, _ = dk_iter.synthesize(
            plant, n_y, n_u, omega, block_structure
        )
        wall_times_s.append(time.perf_counter() - start)

    final_sweep = dk_iter.mu_sweeps[-1]
    peak_index = int(np.argmax(final_sweep))
    record = {
        "mu_peak": float(mu_peak),
        "mu_kind": "max over the 61-point grid of dkpy's LMI (D-scaled) upper bound",
        "wall_time_s": statistics.median(wall_times_s),
        "wall_times_s": wall_times_s,
        "iterations": N_ITERATIONS,
        "mu_peak_per_iteration": [float(np.max(sweep)) for sweep in dk_iter.mu_sweeps],
        "peak_frequency_rad_s": float(omega[peak_index]),
        "omega_rad_s": omega.tolist(),
        "mu_final_sweep": final_sweep.tolist(),
        "load_average_1min_before": load_before,
        "blas_threads_env": {
            name: os.environ.get(name) for name in ("OPENBLAS_NUM_THREADS", "OMP_NUM_THREADS")
        },
        "controller_states": int(controller.nstates),
        "dkpy_version": version("dkpy"),
        "control_version": version("control"),
        "slycot_version": version("slycot"),
        "cvxpy_version": version("cvxpy"),
        "clarabel_version": version("clarabel"),
        "settings": {
            "example": "dkpy.example_skogestad2006_p325",
            "dk_iteration": "DkIterFixedOrder",
            "n_iterations": N_ITERATIONS,
            "fit_order": FIT_ORDER,
            "omega_rad_s": {
                "logspace_start_decade": GRID_LOG10_START,
                "logspace_stop_decade": GRID_LOG10_STOP,
                "points": GRID_POINTS,
            },
            "block_structure": BLOCKS,
            "controller_synthesis": "HinfSynSlicot (control.hinfsyn, SLICOT SB10AD)",
            "structured_singular_value": (
                "SsvLmiBisection defaults: CLARABEL tol 1e-9, bisection atol 1e-5 rtol 1e-4, "
                "initial guess 10, n_jobs=-1 (joblib, all CPUs)"
            ),
            "d_scale_fit": "DScaleFitSlicot (SLICOT SB10YD, stable minimum-phase)",
        },
        "plant": {
            "A": _matrix_to_list(plant.A),
            "B": _matrix_to_list(plant.B),
            "C": _matrix_to_list(plant.C),
            "D": _matrix_to_list(plant.D),
            "n_u": int(n_u),
            "n_y": int(n_y),
            "n_states": int(plant.nstates),
            "inputs": list(plant.input_labels),
            "outputs": list(plant.output_labels),
        },
    }

    if dense_grid_points > 0:
        dense_omega = np.logspace(decades[0], decades[1], dense_grid_points)
        record["dense_grid"] = _mu_bound_sweep(closed_loop, BLOCKS, dense_omega)
    return record


def _mu_bound_at(response, blocks):
    """dkpy's LMI mu upper bound for one frequency response, or None where its solver fails.

    CLARABEL can abort on a badly conditioned frequency (a Rust panic raised as a
    ``BaseException``); dkpy then loses the whole sweep, so each frequency is solved on its
    own, retried with dkpy's better-conditioned ``objective="minimize"``, and reported as
    failed only when both attempts fail.
    """
    for objective in ("constant", "minimize"):
        try:
            mu, _, _, _ = dkpy.SsvLmiBisection(n_jobs=None, objective=objective).compute_ssv(
                response[:, :, np.newaxis], block_structure=blocks
            )
        except (KeyboardInterrupt, SystemExit):
            raise
        except BaseException:  # pyo3's PanicException derives from BaseException only
            continue
        if mu is not None and mu[0] is not None:
            return float(mu[0])
    return None


def _mu_bound_sweep(closed_loop, blocks, omega):
    """Peak of dkpy's LMI mu upper bound over ``omega`` (rad/s), both cores through joblib."""
    response = closed_loop(1j * omega)
    mu_omega = joblib.Parallel(n_jobs=-1)(
        joblib.delayed(_mu_bound_at)(response[:, :, k], blocks) for k in range(omega.size)
    )
    solved = [k for k, mu in enumerate(mu_omega) if mu is not None]
    if not solved:
        raise RuntimeError("dkpy's LMI solver failed at every frequency of the sweep")
    peak_index = max(solved, key=lambda k: mu_omega[k])
    return {
        "mu_peak": mu_omega[peak_index],
        "peak_frequency_rad_s": float(omega[peak_index]),
        "points": int(omega.size),
        "omega_range_rad_s": [float(omega[0]), float(omega[-1])],
        "failed_frequencies_rad_s": [
            float(omega[k]) for k, mu in enumerate(mu_omega) if mu is None
        ],
    }


def evaluate_closed_loop(
    closed_loop_record, grid_points, decades=(GRID_LOG10_START, GRID_LOG10_STOP)
):
    """Peak of dkpy's mu upper bound for a given closed loop on a log-spaced grid.

    Parameters
    ----------
    closed_loop_record : dict
        ``A``, ``B``, ``C``, ``D`` (nested lists) of the closed loop and ``blocks`` in
        MATLAB's ``[[R, C], ...]`` format (complex full blocks).
    grid_points : int
        Number of log-spaced frequencies.
    decades : tuple of float
        log10 of the first and last frequency (rad/s).

    Returns
    -------
    dict
        ``mu_peak``, ``peak_frequency_rad_s``, ``points``, ``omega_range_rad_s``,
        ``failed_frequencies_rad_s``, ``wall_time_s`` (s), ``dkpy_version``.
    """
    closed_loop = control.ss(
        np.array(closed_loop_record["A"], dtype=float),
        np.array(closed_loop_record["B"], dtype=float),
        np.array(closed_loop_record["C"], dtype=float),
        np.array(closed_loop_record["D"], dtype=float),
    )
    omega = np.logspace(decades[0], decades[1], grid_points)
    start = time.perf_counter()
    record = _mu_bound_sweep(closed_loop, closed_loop_record["blocks"], omega)
    record["wall_time_s"] = time.perf_counter() - start
    record["dkpy_version"] = version("dkpy")
    return record


def main(argv=None):
    """Parse arguments, run the reference, print one JSON line."""
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument(
        "--dense-grid",
        type=int,
        default=0,
        metavar="N",
        help="also re-evaluate the final mu bound on N frequencies (untimed)",
    )
    parser.add_argument(
        "--runs", type=int, default=1, metavar="N", help="timed D-K runs (median; default 1)"
    )
    parser.add_argument(
        "--evaluate-closed-loop",
        metavar="FILE",
        help="instead of the D-K run, evaluate dkpy's mu bound for the closed loop in FILE",
    )
    parser.add_argument(
        "--grid-points",
        type=int,
        default=200,
        metavar="N",
        help="frequencies for --evaluate-closed-loop (default 200)",
    )
    parser.add_argument(
        "--decades",
        type=float,
        nargs=2,
        default=(GRID_LOG10_START, GRID_LOG10_STOP),
        metavar=("START", "STOP"),
        help="log10 range (rad/s) of --dense-grid and --evaluate-closed-loop (default -3 3)",
    )
    args = parser.parse_args(argv)
    if args.evaluate_closed_loop:
        with open(args.evaluate_closed_loop, encoding="utf-8") as handle:
            record = evaluate_closed_loop(json.load(handle), args.grid_points, args.decades)
    else:
        record = run_reference(
            runs=args.runs, dense_grid_points=args.dense_grid, decades=args.decades
        )
    json.dump(record, sys.stdout)
    sys.stdout.write("\n")
    return 0


if __name__ == "__main__":
    sys.exit(main())
