"""COMPleib benchmark of hinfsyn beside python-control's hinfsyn and the LMI optimum.

Run:  PYTHONPATH=. python benchmarks/bench_compleib.py [--data FILE] [--names AC1 NN3 ...]
      [--max-states 60] [--no-reference] [--prove]

``--data`` defaults to ``$MAGROBUST_COMPLEIB`` or the repository copy
``tests/data/compleib/compleib_v1.1_nx60.json`` (111 plants, nx ≤ 60).  For each plant it
prints: states, magrobust's γ (the verified closed-loop norm), its proved lower bound, the
reference γ (python-control 0.10 ``hinfsyn``, SLICOT SB10AD, regular plants only, its
closed loop's norm recomputed), the LMI optimum (projected Gahinet–Apkarian LMIs, Clarabel,
an optimizer output) where it is solved, the ratio of our γ to the best reference,
wall time of magrobust's hinfsyn and status.
"""

from __future__ import annotations

import argparse
import os
import time
import warnings
from pathlib import Path

import numpy as np

REPO = Path(__file__).resolve().parents[1]
DEFAULT_DATA = REPO / "tests" / "data" / "compleib" / "compleib_v1.1_nx60.json"


def _run_one(path, name, reference, prove, rows):
    import control

    from magrobust import hinfnorm, hinfsyn
    from magrobust.lti.assumptions import PlantPartition, check_hinf_assumptions
    from magrobust.synthesis.hinf_compleib import load_compleib
    from magrobust.synthesis.hinf_lmi_bound import lmi_optimum
    from magrobust.synthesis.hinf_riccati import balanced

    plant = load_compleib(path, [name])[name]
    row = {"name": name, "nx": plant.nstates}
    t0 = time.perf_counter()
    try:
        result = hinfsyn(plant.P, plant.nmeas, plant.ncon, prove_lower_bound=prove)
        row.update(
            gamma=result.gamma,
            lower=result.gamma_bounds[0],
            method=result.method,
            status="verified",
        )
    except Exception as exc:
        row.update(gamma=np.nan, lower=np.nan, method="-", status=type(exc).__name__)
        row["error"] = str(exc)[:160]
    row["time_s"] = time.perf_counter() - t0
    if reference:
        try:  # SB10AD needs a regular plant (on singular ones it can run for minutes)
            if not check_hinf_assumptions(plant.P, plant.nmeas, plant.ncon).regular:
                raise ValueError("singular plant")
            K, *_ = control.hinfsyn(plant.P, plant.nmeas, plant.ncon)
            row["ct_gamma"] = hinfnorm(plant.P.lft(K, nu=plant.ncon, ny=plant.nmeas)).value
        except Exception:
            row["ct_gamma"] = np.nan
        try:
            part = PlantPartition.from_statespace(balanced(plant.P), plant.nmeas, plant.ncon)
            row["lmi_opt"] = lmi_optimum(part)
        except Exception:
            row["lmi_opt"] = np.nan
    rows.append(row)


def run(path, name, reference, prove):
    rows = []
    _run_one(path, name, reference, prove, rows)
    return rows[0]


def main():
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--data", default=os.environ.get("MAGROBUST_COMPLEIB", DEFAULT_DATA))
    parser.add_argument("--names", nargs="*")
    parser.add_argument("--max-states", type=int, default=60)
    parser.add_argument("--no-reference", action="store_true")
    parser.add_argument(
        "--prove",
        action="store_true",
        help="prove lower bounds on every plant (default: ≤ 16 states)",
    )
    args = parser.parse_args()
    warnings.simplefilter("ignore")
    from magrobust.synthesis.hinf_compleib import load_compleib

    plants = load_compleib(args.data, args.names)
    names = sorted(
        (n for n, p in plants.items() if p.nstates <= args.max_states),
        key=lambda n: (plants[n].nstates, n),
    )
    header = f"{'plant':10s} {'nx':>3s} {'γ ours':>12s} {'lower':>12s} {'γ ct':>12s} "
    header += f"{'LMI opt':>12s} {'ratio':>7s} {'time s':>7s}  status"
    print(header, flush=True)
    rows = []
    for name in names:
        row = run(args.data, name, not args.no_reference, True if args.prove else None)
        rows.append(row)
        refs = [row.get(k, np.nan) for k in ("ct_gamma", "lmi_opt")]
        refs = [r for r in refs if np.isfinite(r)]
        ref = min(refs) if refs else np.nan
        gamma = row.get("gamma", np.nan)
        row["ratio"] = gamma / ref if np.isfinite(ref) and ref > 0 else np.nan
        status = row["status"] + (f" ({row['method']})" if row.get("method") else "")
        print(
            f"{name:10s} {plants[name].nstates:3d} {gamma:12.6g} {row.get('lower', np.nan):12.6g} "
            f"{row.get('ct_gamma', np.nan):12.6g} {row.get('lmi_opt', np.nan):12.6g} "
            f"{row['ratio']:7.4f} {row['time_s']:7.2f}  {status}",
            flush=True,
        )
    verified = [r for r in rows if r["status"] == "verified"]
    with_ref = [r for r in verified if np.isfinite(r["ratio"])]
    within = [r for r in with_ref if r["ratio"] <= 1.01]
    print()
    print(f"plants: {len(rows)}; verified controller: {len(verified)}")
    print(f"with a reference: {len(with_ref)}; γ within 1 % of the best reference: {len(within)}")
    print(f"γ below the best reference by > 1e-6: {sum(r['ratio'] < 1 - 1e-6 for r in with_ref)}")
    proved = [r for r in verified if r.get("lower", 0) > 0]
    tight = [r for r in proved if r["gamma"] <= 1.01 * r["lower"]]
    print(f"proved lower bound > 0: {len(proved)}; γ within 1 % of it: {len(tight)}")
    slow = max(rows, key=lambda r: r["time_s"])
    print(
        f"worst time: {slow['time_s']:.1f} s ({slow['name']}); over 10 s: "
        f"{sum(r['time_s'] > 10 for r in rows)}"
    )
    failed = [r for r in rows if r["status"] != "verified"]
    for r in failed:
        print(f"  {r['name']}: {r['status']} {r.get('error', '')}")


if __name__ == "__main__":
    main()
