"""Wall time of ``lftdata`` for a model with 20 uncertain parameters, each occurring 3 times.

Model: a cascade of 20 first-order sections, section i being
``p_i · (1/s) / (1 + p_i · (1/s) · w_i) · (1 + 0.1 p_i)`` with ``p_i = ureal(f"p{i}", 1 + i/10,
percent=20)``, so each parameter enters three times (60 Δ channels and 40 states before
reduction).  The target of issue 15 is ≤ 1 s.  Prints the median of several runs and the
block structure found.

Run: ``python benchmarks/bench_lftdata.py [--runs N]``.
"""

from __future__ import annotations

import argparse
import statistics
import time

import control

from magrobust import lftdata, ureal

INTEGRATOR = control.tf([1.0], [1.0, 0.0])


def build_model(n_parameters: int = 20):
    model = None
    for i in range(n_parameters):
        p = ureal(f"p{i}", 1.0 + i / 10, percent=20)
        section = p * INTEGRATOR / (1 + p * INTEGRATOR * (0.5 + i / 20)) * (1 + 0.1 * p)
        model = section if model is None else section * model
    return model


def main() -> None:
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--runs", type=int, default=7)
    args = parser.parse_args()
    start = time.perf_counter()
    model = build_model()
    build_s = time.perf_counter() - start
    counts = {}
    for occurrence in model.occurrences:
        counts[occurrence.name] = counts.get(occurrence.name, 0) + 1
    times = []
    for _ in range(args.runs):
        start = time.perf_counter()
        data = lftdata(model)
        times.append(time.perf_counter() - start)
    median = statistics.median(times)
    print(
        f"lftdata: {len(counts)} parameters, occurrences per parameter "
        f"{sorted(set(counts.values()))}, {len(model.occurrences)} Δ channels before and "
        f"{data.n_w} after reduction, {data.M.nstates} states"
    )
    print(f"lftdata median wall time over {args.runs} runs: {median:.4f} s (target ≤ 1 s)")
    print(f"building the model by arithmetic (not included): {build_s:.4f} s")
    print(f"all runs: {', '.join(f'{t:.4f}' for t in times)} s")


if __name__ == "__main__":
    main()
