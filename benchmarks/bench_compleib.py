"""COMPleib benchmark of hinfsyn (issue 13 B.3): γ beside the LMI optimum, bounds, time.

Run:  PYTHONPATH=. python benchmarks/bench_compleib.py [--data FILE] [--names AC1 NN3 ...]
      [--max-states 60] [--jobs 2] [--timeout 120] [--lmi-timeout 60] [--lmi-max-states 30]
      [--no-reference] [--prove] [--python-control]

``--data`` defaults to ``$MAGROBUST_COMPLEIB`` or the repository copy
``tests/data/compleib/compleib_v1.1_nx60.json`` (111 plants, nx ≤ 60).  Each plant runs in
its own process (``--jobs`` at a time; killed after ``--timeout`` s of hinfsyn, the
reference after ``--lmi-timeout`` s more, which is also Clarabel's time limit for it; the
reference only up to ``--lmi-max-states``; the clock starts when the worker starts
hinfsyn).  Time is wall time (on a shared machine it includes waiting for a core) and the
worker's CPU time.  One row per plant: states, regular or singular,
magrobust's γ (the verified closed-loop norm) and where its loop peaks, the reference γ
(the LMI optimum: projected Gahinet–Apkarian LMIs, Clarabel, an optimizer output, timed
apart from hinfsyn; with ``--python-control`` also python-control 0.10 ``hinfsyn``, SLICOT
SB10AD, regular plants only, its loop's norm recomputed), the ratio of γ to the smallest
reference, the lower bound ``gamma_bounds[0]`` (``P`` proved by an infeasibility
certificate, ``-`` none) and γ / lower, hinfsyn's wall time and status; then the counts
against the targets of issue 13 B.3.
"""

from __future__ import annotations

import argparse
import multiprocessing as mp
import os
import queue
import signal
import sys
import time
import warnings
from pathlib import Path

import numpy as np

REPO = Path(__file__).resolve().parents[1]
DEFAULT_DATA = REPO / "tests" / "data" / "compleib" / "compleib_v1.1_nx60.json"
TIME_TARGET_S = 10.0
GAP_TARGET = 0.01


def _worker(path, name, reference, prove, python_control, lmi_max_states, lmi_time_limit, out):
    """hinfsyn on one plant (row part 1), then the references (row part 2), to ``out``."""
    warnings.simplefilter("ignore")
    import control

    from magrobust import hinfnorm, hinfsyn
    from magrobust.lti.assumptions import PlantPartition, check_hinf_assumptions
    from magrobust.synthesis.hinf_compleib import load_compleib
    from magrobust.synthesis.hinf_lmi_bound import lmi_optimum
    from magrobust.synthesis.hinf_riccati import balanced

    plant = load_compleib(path, [name])[name]
    P, ny, nu = plant.P, plant.nmeas, plant.ncon
    regular = check_hinf_assumptions(P, ny, nu).regular
    row = {"regular": regular}
    out.put(("started", {}))
    t0, c0 = time.perf_counter(), time.process_time()
    try:
        result = hinfsyn(P, ny, nu, prove_lower_bound=prove)
        row.update(
            gamma=result.gamma,
            peak=result.peak_frequency_rad_s,
            lower=result.gamma_bounds[0],
            proved=result.gamma_bounds[0] > 0,
            method=result.method,
            status="verified",
            note=result.note,
            lmi_gap=getattr(result, "lmi_optimum_gap", None),
        )
    except Exception as exc:
        row.update(status=type(exc).__name__, error=str(exc)[:200])
    row["time_s"] = time.perf_counter() - t0
    row["cpu_s"] = time.process_time() - c0
    out.put(("synthesis", row))
    if not reference:
        return
    refs = {}
    t0 = time.perf_counter()
    try:
        if P.nstates > lmi_max_states:
            raise ValueError("not computed")
        part = PlantPartition.from_statespace(balanced(P), ny, nu)
        refs["lmi_opt"] = lmi_optimum(part, time_limit_s=lmi_time_limit)
    except Exception:
        refs["lmi_opt"] = np.nan
    refs["lmi_time_s"] = time.perf_counter() - t0
    if python_control and regular:
        try:
            K, *_ = control.hinfsyn(P, ny, nu)
            refs["ct_gamma"] = hinfnorm(P.lft(K, nu=nu, ny=ny)).value
        except Exception:
            refs["ct_gamma"] = np.nan
    out.put(("reference", refs))


def _collect(task, row):
    while True:
        try:
            kind, part = task["queue"].get_nowait()
        except queue.Empty:
            return
        row.update(part)
        task["stage"] = kind


def run_all(args, names, nstates):
    """Run the plants ``args.jobs`` at a time; yields finished rows in completion order."""
    # Forked workers inherit the imported modules (a spawned one spends seconds importing
    # cvxpy and control, minutes on a loaded machine).
    ctx = mp.get_context("fork")
    pending = list(names)
    running = {}
    try:
        yield from _schedule(args, ctx, pending, running, nstates)
    finally:  # interrupted (SIGINT, SIGTERM): leave no worker behind
        for task in running.values():
            if task["proc"].is_alive():
                task["proc"].kill()


def _schedule(args, ctx, pending, running, nstates):
    while pending or running:
        while pending and len(running) < args.jobs:
            name = pending.pop(0)
            q = ctx.Queue()
            proc = ctx.Process(
                target=_worker,
                args=(
                    args.data,
                    name,
                    not args.no_reference,
                    args.prove,
                    args.python_control,
                    args.lmi_max_states,
                    args.lmi_timeout,
                    q,
                ),
                daemon=True,
            )
            proc.start()
            running[name] = {
                "proc": proc,
                "queue": q,
                "start": time.perf_counter(),
                "stage": None,
                "started": None,
                "row": {"name": name, "nx": nstates[name]},
            }
        time.sleep(0.2)
        for name in list(running):
            task = running[name]
            row = task["row"]
            _collect(task, row)
            now = time.perf_counter()
            if task["stage"] == "started" and task["started"] is None:
                task["started"] = now
            elapsed = now - (task["started"] or task["start"])
            done = not task["proc"].is_alive()
            if done:
                task["proc"].join()
                _collect(task, row)
            elif task["stage"] in (None, "started") and elapsed > args.timeout:
                row.update(status="timeout", time_s=elapsed, cpu_s=np.nan)
                done = True
            elif elapsed > args.timeout + args.lmi_timeout:
                done = True
            if done:
                if task["proc"].is_alive():
                    task["proc"].kill()
                    task["proc"].join()
                row.setdefault("status", "crashed")
                row.setdefault("time_s", elapsed)
                del running[name]
                yield row


def _ratio(row):
    refs = [row.get(k, np.nan) for k in ("ct_gamma", "lmi_opt")]
    refs = [r for r in refs if np.isfinite(r) and r > 0]
    gamma = row.get("gamma", np.nan)
    return gamma / min(refs) if refs and np.isfinite(gamma) else np.nan


def format_row(row) -> str:
    kind = "reg" if row.get("regular") else "sing"
    lower = row.get("lower", np.nan)
    proof = "P" if row.get("proved") else "-"
    gap = row["gamma"] / lower if row.get("proved") else np.nan
    status = row["status"] + (f" ({row['method']})" if row.get("method") else "")
    return (
        f"{row['name']:8s} {row['nx']:3d} {kind:4s} {row.get('gamma', np.nan):12.6g} "
        f"{row.get('peak', np.nan):9.3g} {row.get('lmi_opt', np.nan):12.6g} "
        f"{row['ratio']:8.4f} {lower:12.6g} {proof} {gap:8.4f} {row['time_s']:7.2f} "
        f"{row.get('cpu_s', np.nan):6.2f}  {status}"
    )


HEADER = (
    f"{'plant':8s} {'nx':>3s} {'kind':4s} {'γ hinfsyn':>12s} {'peak r/s':>9s} "
    f"{'LMI opt':>12s} {'ratio':>8s} {'lower':>12s} {'p'} {'γ/lower':>8s} {'time s':>7s} "
    f"{'cpu s':>6s}  status"
)


def summary(rows, stabilizable) -> list[str]:
    verified = [r for r in rows if r["status"] == "verified"]
    with_ref = [r for r in verified if np.isfinite(r["ratio"])]
    within = [r for r in with_ref if r["ratio"] <= 1 + GAP_TARGET]
    far = [r for r in with_ref if r["ratio"] > 1 + GAP_TARGET]
    explained = [r for r in far if r.get("note")]
    proved = [r for r in verified if r.get("proved")]
    gaps = np.array([r["gamma"] / r["lower"] for r in proved])
    slow = [r for r in rows if r["time_s"] > TIME_TARGET_S]
    lines = [
        f"plants: {len(rows)}; stabilizable: {stabilizable}; verified controller: {len(verified)}"
        f" (target: every stabilizable plant)",
        f"with an LMI optimum: {len(with_ref)}; γ within 1 % of it: {len(within)}; further, "
        f"the result saying how far and why: {len(explained)} of {len(far)}",
        f"γ below the LMI optimum by > 1e-6 (the optimizer output above an achieved γ): "
        f"{sum(r['ratio'] < 1 - 1e-6 for r in with_ref)}",
        f"proved lower bound: {len(proved)} of {len(verified)}; lower bound above γ: "
        f"{sum(r['lower'] > r['gamma'] for r in proved)} (target 0)",
    ]
    if len(gaps):
        lines.append(
            f"γ / proved lower bound: median {np.median(gaps):.4f}, max {gaps.max():.4f}; "
            f"≤ 1.01: {int(np.sum(gaps <= 1.01))}, ≤ 1.1: {int(np.sum(gaps <= 1.1))}"
        )
    cpu = [r for r in rows if np.isfinite(r.get("cpu_s", np.nan))]
    if cpu:
        worst_cpu = max(cpu, key=lambda r: r["cpu_s"])
        lines.append(
            f"hinfsyn CPU time: worst {worst_cpu['cpu_s']:.1f} s ({worst_cpu['name']}); over "
            f"{TIME_TARGET_S:.0f} s: {sum(r['cpu_s'] > TIME_TARGET_S for r in cpu)}"
        )
    worst = max(rows, key=lambda r: r["time_s"])
    lines.append(
        f"hinfsyn time: worst {worst['time_s']:.1f} s ({worst['name']}); over "
        f"{TIME_TARGET_S:.0f} s: {len(slow)} (target 0)"
        + ("".join(f"\n  {r['name']} ({r['nx']} states): {r['time_s']:.1f} s" for r in slow))
    )
    for r in rows:
        if r["status"] != "verified":
            lines.append(f"  {r['name']}: {r['status']} {r.get('error', '')}")
    for r in far:
        lines.append(f"  {r['name']}: {r['ratio'] - 1:.2%} above the LMI optimum: {r.get('note')}")
    return lines


def main():
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--data", default=os.environ.get("MAGROBUST_COMPLEIB", DEFAULT_DATA))
    parser.add_argument("--names", nargs="*")
    parser.add_argument("--max-states", type=int, default=60)
    parser.add_argument("--jobs", type=int, default=1, help="plants run at once (processes)")
    parser.add_argument("--timeout", type=float, default=120.0, help="s of hinfsyn per plant")
    parser.add_argument(
        "--lmi-timeout", type=float, default=60.0, help="s more for the LMI optimum reference"
    )
    parser.add_argument(
        "--lmi-max-states",
        type=int,
        default=30,
        help="the LMI optimum reference only up to this many states (its SDP costs ~n⁶)",
    )
    parser.add_argument("--no-reference", action="store_true")
    parser.add_argument(
        "--python-control",
        action="store_true",
        help="also run python-control's hinfsyn (SB10AD) on regular plants; it can take minutes",
    )
    parser.add_argument(
        "--prove", action="store_true", default=None, help="prove lower bounds on every plant"
    )
    args = parser.parse_args()
    import magrobust.synthesis.hinf  # noqa: F401  (imported once, before the workers fork)

    signal.signal(signal.SIGTERM, lambda *_: sys.exit(143))
    from magrobust.lti.assumptions import check_hinf_assumptions
    from magrobust.synthesis.hinf_compleib import load_compleib

    plants = load_compleib(args.data, args.names)
    names = sorted(
        (n for n, p in plants.items() if p.nstates <= args.max_states),
        key=lambda n: (plants[n].nstates, n),
    )
    stabilizable = sum(
        check_hinf_assumptions(
            plants[n].P, plants[n].nmeas, plants[n].ncon
        ).stabilizing_controller_exists
        for n in names
    )
    print(HEADER, flush=True)
    rows = []
    for k, row in enumerate(run_all(args, names, {n: plants[n].nstates for n in names}), 1):
        row["ratio"] = _ratio(row)
        rows.append(row)
        print(format_row(row) + f"   [{k}/{len(names)}]", flush=True)
    rows.sort(key=lambda r: (r["nx"], r["name"]))
    print()
    print(HEADER)
    for row in rows:
        print(format_row(row))
    print()
    print("\n".join(summary(rows, stabilizable)))


if __name__ == "__main__":
    main()
