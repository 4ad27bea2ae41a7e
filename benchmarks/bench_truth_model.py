"""Benchmark of the truth model (issue 4): the full Chen 2009 run, and Basilisk side by side.

Run:  python benchmarks/bench_truth_model.py [--runs 3] [--duration 30000]
          [--compare-duration 5510] [--bsk-python PATH] [--no-basilisk]
          [--zoh-check]

(a) magrobust's full model as issue 4 states it: ``chen2009_storm_scenario`` (IGRF 2005
    degree 10, gravity-gradient, drag and remanence torques, J2–J4/drag/Sun/Moon orbit,
    sensor noise, random storm, time-shared torquers) with ``BdotController`` (k = 1e6), 30,000
    simulated s at 0.1 s.  Printed: the first call (numba JIT compile or cache load, on a
    10 s run) separately, the environment preparation (orbit propagation + IGRF on the 1 s
    grid), the median of ``--runs`` tick loops, the total (environment + median run), the
    multiple of real time and the peak memory (maxrss of the process; tracemalloc peak of one
    extra, untimed run).
(b) when Basilisk's venv exists: ``_basilisk_reference.py`` runs the same rigid body +
    magnetorquers + centered-dipole field + Python B-dot for the first orbit, then magrobust
    runs that case on ``EnvironmentGrid.from_samples`` of Basilisk's logged r_N, v_N, B_N
    (0.1 s grid, so orbit and field are identical), with noise, disturbances and storm off and
    the same initial state.  Basilisk and magrobust runs alternate so both see the same
    machine load.  Printed: µs per 0.1 s step of both, the ratio, and the state agreement over
    the orbit (max attitude difference in degrees, max rate difference in deg/s).
    ``--zoh-check`` repeats Basilisk with a 0.01 s dynamics step (B-dot still at 0.1 s) to show
    how much of the difference comes from Basilisk holding the field message constant over a
    dynamics step (magrobust interpolates it at every RK4 stage).

Frames: Basilisk's sigma_BN is an MRP whose DCM [BN] maps N components to B, the same matrix
as magrobust's C_BN(q_BN) (scalar-first quaternion); the comparison is made on the DCMs.
"""

from __future__ import annotations

import argparse
import json
import math
import os
import resource
import subprocess
import sys
import tempfile
import time
import tracemalloc
from pathlib import Path

import numpy as np

from magrobust.sim import kernel as K
from magrobust.sim.attitude import CHEN2009_INERTIA_KG_M2, dcm_from_quaternion
from magrobust.sim.environment.grid import EnvironmentGrid, prepare_environment
from magrobust.sim.environment.igrf import igrf, igrf_coefficients
from magrobust.sim.fsw import BdotController
from magrobust.sim.scenario import (
    CHEN2009_ORBIT_ELEMENTS,
    Disturbances,
    InitialState,
    Scenario,
    SensorNoise,
    StormProfile,
    chen2009_storm_scenario,
)
from magrobust.sim.simulator import simulate
from magrobust.sim.spacecraft import CHEN2009_SPACECRAFT

# Basilisk's own venv: --bsk-python, else $MAGROBUST_BSK_PYTHON, else .venv-bsk in the repository.
BSK_PYTHON = Path(
    os.environ.get("MAGROBUST_BSK_PYTHON")
    or Path(__file__).resolve().parents[1] / ".venv-bsk" / "bin" / "python"
)
BSK_SCRIPT = Path(__file__).with_name("_basilisk_reference.py")
STEP_S = 0.1
FIELDS = {
    "dipole": "centered dipole (DGRF 2005 degree 1)",
    "wmm": "magneticFieldWMM on a WMM.COF of DGRF 2005 to degree 12",
}


def _load() -> str:
    one, five, fifteen = os.getloadavg()
    return f"load average {one:.2f} {five:.2f} {fifteen:.2f}"


def _cache_stats() -> str:
    hits = sum(sum(f.stats.cache_hits.values()) for f in (K.tick, K.measure))
    misses = sum(sum(f.stats.cache_misses.values()) for f in (K.tick, K.measure))
    return f"numba cache hits {hits}, misses {misses} (tick, measure)"


def full_model(duration_s: float, runs: int) -> dict:
    """Part (a): the paper's storm scenario with B-dot, as issue 4 states it."""
    print(f"(a) magrobust full model: chen2009_storm_scenario, B-dot, {duration_s:g} s at 0.1 s")
    short = chen2009_storm_scenario(duration_s=10.0)
    start = time.perf_counter()
    env_short = prepare_environment(short, CHEN2009_SPACECRAFT)
    first_env = time.perf_counter() - start
    start = time.perf_counter()
    simulate(short, BdotController(1e6), environment=env_short)
    first_sim = time.perf_counter() - start
    print(
        f"  first call (JIT or cache load): simulate {first_sim:.3f} s, "
        f"prepare_environment {first_env:.3f} s (10 s runs); {_cache_stats()}"
    )

    scenario = chen2009_storm_scenario(duration_s=duration_s)
    start = time.perf_counter()
    env = prepare_environment(scenario, CHEN2009_SPACECRAFT)
    env_wall = time.perf_counter() - start
    print(
        f"  environment (orbit + IGRF-10 on the {scenario.environment_step_s:g} s grid, "
        f"{env.t_s.size} rows): {env_wall:.3f} s"
    )
    loops, totals = [], []
    for _ in range(runs):
        start = time.perf_counter()
        result = simulate(scenario, BdotController(1e6), environment=env)
        totals.append(time.perf_counter() - start)
        loops.append(result.wall_time_s)
    loop, run_total = float(np.median(loops)), float(np.median(totals))
    total = env_wall + run_total
    n = scenario.n_ticks
    print(
        f"  tick loop, median of {runs}: {loop:.3f} s ({1e6 * loop / n:.2f} µs/step; "
        f"runs {', '.join(f'{x:.3f}' for x in loops)} s)"
    )
    print(f"  simulate() call, median: {run_total:.3f} s (loop + noise/storm draws + result)")
    print(
        f"  total (environment + simulate): {total:.3f} s = {duration_s / total:,.0f} × real time"
    )
    tracemalloc.start()
    simulate(scenario, BdotController(1e6), environment=env)
    _, traced_peak = tracemalloc.get_traced_memory()
    tracemalloc.stop()
    maxrss_mb = resource.getrusage(resource.RUSAGE_SELF).ru_maxrss / 1024
    print(
        f"  peak memory: process maxrss {maxrss_mb:.0f} MiB; tracemalloc peak of one run "
        f"{traced_peak / 2**20:.1f} MiB; environment table {env.table.nbytes / 2**20:.1f} MiB"
    )
    print(
        f"  recovery time {result.recovery_time_s}, terminal |ω_BO| "
        f"{np.linalg.norm(result.terminal_rate_error_deg_s):.4f} °/s"
    )
    return dict(
        first_sim_s=first_sim,
        first_env_s=first_env,
        env_s=env_wall,
        loop_s=loop,
        loops_s=loops,
        simulate_s=run_total,
        total_s=total,
        maxrss_mib=maxrss_mb,
        traced_peak_mib=traced_peak / 2**20,
        n_ticks=n,
    )


def _write_wmm_cof(path: Path) -> None:
    """DGRF 2005 (magrobust's IGRF-14 file) to degree 12 in WMM.COF format, no secular change."""
    coeffs = igrf_coefficients()
    i = int(np.flatnonzero(coeffs.epochs == 2005.0)[0])
    lines = ["    2005.0            DGRF-2005       01/01/2005"]
    for n, m, g, h in zip(coeffs.degree, coeffs.order, coeffs.g_nT[i], coeffs.h_nT[i], strict=True):
        if n <= 12:
            lines.append(f"{n:3d}{m:3d}{g:11.2f}{h:11.2f}{0.0:11.2f}{0.0:11.2f}")
    path.write_text("\n".join([*lines, "9" * 48, "9" * 48]) + "\n")


def _run_basilisk(python, duration_s, initial, step_s, out: Path, wmm_cof: Path | None):
    with tempfile.NamedTemporaryFile("w", suffix=".json", delete=False) as handle:
        json.dump(initial, handle)
    command = [
        str(python),
        str(BSK_SCRIPT),
        "--duration",
        f"{duration_s:.1f}",
        "--initial",
        handle.name,
        "--step",
        f"{step_s:g}",
        "--out",
        str(out),
    ]
    if wmm_cof is not None:
        command += ["--wmm-cof", str(wmm_cof)]
    done = subprocess.run(command, capture_output=True, text=True, check=False)
    os.unlink(handle.name)
    if done.returncode != 0:
        raise RuntimeError(f"Basilisk run failed:\n{done.stderr[-3000:]}")
    summary = json.loads(done.stdout.strip().splitlines()[-1])
    with np.load(out) as data:
        record = {key: data[key] for key in data.files}
    return summary, record


def _mrp_to_dcm(sigma: np.ndarray) -> np.ndarray:
    """[BN] of MRPs sigma_BN, shape (n, 3) → (n, 3, 3) (Schaub & Junkins eq. 3.153)."""
    s2 = np.einsum("ij,ij->i", sigma, sigma)
    tilde = np.zeros((sigma.shape[0], 3, 3))
    tilde[:, 0, 1], tilde[:, 0, 2], tilde[:, 1, 2] = -sigma[:, 2], sigma[:, 1], -sigma[:, 0]
    tilde -= np.transpose(tilde, (0, 2, 1))
    scale = (1.0 + s2) ** 2
    return (
        np.eye(3)
        + (8.0 * tilde @ tilde - 4.0 * (1.0 - s2)[:, None, None] * tilde) / scale[:, None, None]
    )


def _angle_between_deg(C_a: np.ndarray, C_b: np.ndarray) -> np.ndarray:
    """Rotation angle of C_a C_bᵀ (deg), accurate for small angles (via its skew part)."""
    D = C_a @ np.transpose(C_b, (0, 2, 1))
    skew = 0.5 * np.stack(
        [D[:, 1, 2] - D[:, 2, 1], D[:, 2, 0] - D[:, 0, 2], D[:, 0, 1] - D[:, 1, 0]], axis=1
    )
    cosine = 0.5 * (np.trace(D, axis1=1, axis2=2) - 1.0)
    return np.degrees(np.arctan2(np.linalg.norm(skew, axis=1), cosine))


def _comparison_scenario(duration_s: float, initial: InitialState) -> Scenario:
    return Scenario(
        name="basilisk comparison",
        orbit=dict(CHEN2009_ORBIT_ELEMENTS, e=0.0),
        duration_s=duration_s,
        environment_step_s=STEP_S,
        perturbations=(),
        disturbances=Disturbances(gravity_gradient=False, aerodynamic=False, residual_dipole=False),
        storm=StormProfile(mode="none"),
        sensors=SensorNoise(0.0, 0.0, 0.0),
        initial=initial,
        decimation=1,
    )


def _grid_from_basilisk(record) -> EnvironmentGrid:
    """magrobust's environment grid from Basilisk's 0.1 s logs of r_N, v_N and B_N."""
    t = STEP_S * np.arange(record["t_s"].size)
    for key in ("t_s", "t_field_s"):
        if np.max(np.abs(record[key] - t)) > 1e-9:
            raise RuntimeError(f"Basilisk's {key} log is not on the 0.1 s grid from 0.")
    return EnvironmentGrid.from_samples(t, record["r_N_m"], record["v_N_m_s"], record["B_N_T"])


def _agreement(result, record, n: int) -> dict:
    C_mag = dcm_from_quaternion(result.q_BN)
    C_bsk = _mrp_to_dcm(record["sigma_BN"][: n + 1])
    conversion = np.max(np.abs(C_bsk - record["dcm_BN"][: n + 1]))
    angle = _angle_between_deg(C_mag, C_bsk)
    rate = np.degrees(
        np.linalg.norm(result.omega_BN_B_rad_s - record["omega_BN_B_rad_s"][: n + 1], axis=1)
    )
    dipole = np.max(np.abs(result.dipole_B_A_m2[:-1] - record["dipole_cmd_A_m2"][:n]))
    t = result.t_s
    marks = {}
    for mark in (600.0, 1500.0, 3000.0, t[-1]):
        i = min(round(mark / STEP_S), n)
        marks[float(t[i])] = (float(np.max(angle[: i + 1])), float(np.max(rate[: i + 1])))
    return dict(
        max_angle_deg=float(angle.max()),
        max_rate_deg_s=float(rate.max()),
        max_dipole_diff_A_m2=float(dipole),
        mrp_dcm_check=float(conversion),
        initial_angle_deg=float(angle[0]),
        initial_rate_deg_s=float(rate[0]),
        final_rate_norm_deg_s=float(np.degrees(np.linalg.norm(result.omega_BN_B_rad_s[-1]))),
        marks=marks,
    )


def basilisk_comparison(
    python: Path, duration_s: float, runs: int, zoh_check: bool, field: str
) -> dict:
    """Part (b): Basilisk and magrobust on the same orbit, field and initial state."""
    base = chen2009_storm_scenario(duration_s=10.0).initial
    initial = {
        "q_BO": list(base.q_BO),
        "omega_BO_B_rad_s": list(base.omega_BO_B_rad_s),
        "inertia_kg_m2": CHEN2009_INERTIA_KG_M2.tolist(),
        "mass_kg": CHEN2009_SPACECRAFT.mass_kg,
    }
    n = round(duration_s / STEP_S)
    bsk_duration = (n + 2) * STEP_S  # the grid must reach one tick beyond the run
    print(
        f"\n(b) Basilisk vs magrobust: rigid body + 3 MTB (±10 A m²) + {FIELDS[field]} "
        f"+ B-dot k = 1e6, time-shared, {n * STEP_S:g} s at 0.1 s"
    )
    scenario = _comparison_scenario(n * STEP_S, InitialState(base.q_BO, base.omega_BO_B_rad_s))
    bsk_us, mag_us, mag_call_us = [], [], []
    record = env = result = summary = None
    with tempfile.TemporaryDirectory() as folder:
        out = Path(folder) / "bsk.npz"
        cof = None
        if field == "wmm":
            cof = Path(folder) / "DGRF2005.COF"
            _write_wmm_cof(cof)
        for i in range(runs):
            summary, rec = _run_basilisk(python, bsk_duration, initial, STEP_S, out, cof)
            bsk_us.append(1e6 * float(rec["loop_wall_s"]) / n_steps_of(rec))
            if record is None:
                record = rec
                env = _grid_from_basilisk(record)
                # Warm up (numba cache load) so that no timed run pays for it.
                simulate(
                    _comparison_scenario(1.0, scenario.initial),
                    BdotController(1e6),
                    environment=env,
                )
            start = time.perf_counter()
            result = simulate(scenario, BdotController(1e6), environment=env)
            mag_call_us.append(1e6 * (time.perf_counter() - start) / n)
            mag_us.append(1e6 * result.wall_time_s / n)
            print(
                f"  run {i + 1}: Basilisk {bsk_us[-1]:.1f} µs/step, magrobust "
                f"{mag_us[-1]:.2f} µs/step (tick loop), {_load()}"
            )
        zoh = None
        if zoh_check:
            _, fine = _run_basilisk(python, bsk_duration, initial, 0.01, out, cof)
            # The recorders log every 0.1 s whatever the dynamics step.
            env_fine = _grid_from_basilisk(fine)
            zoh = _agreement(simulate(scenario, BdotController(1e6), environment=env_fine), fine, n)
    bsk, mag, mag_call = (float(np.median(x)) for x in (bsk_us, mag_us, mag_call_us))
    pair_ratio = float(np.median(np.divide(bsk_us, mag_us)))
    agree = _agreement(result, record, n)
    if field == "wmm":  # Basilisk's planet frame is N here (no planet state message)
        gap = np.linalg.norm(
            igrf(record["r_N_m"], 2005.0, max_degree=12) - record["B_N_T"], axis=1
        ).max()
        print(f"  Basilisk WMM vs magrobust igrf(r_N, 2005.0, degree 12): max {gap * 1e9:.1e} nT")
    print(
        f"  Basilisk {summary['basilisk']}: median {bsk:.1f} µs per 0.1 s step "
        f"(ExecuteSimulation only; python {python})"
    )
    print(
        f"  magrobust: median {mag:.2f} µs per step (tick loop), {mag_call:.2f} µs per step "
        f"for the whole simulate() call"
    )
    print(
        f"  ratio Basilisk / magrobust: {bsk / mag:.1f} (tick loop), {bsk / mag_call:.1f} "
        f"(whole call); median of the {runs} back-to-back pairs' ratios {pair_ratio:.1f}"
    )
    print(
        f"  initial state: attitude difference {agree['initial_angle_deg']:.1e}°, rate "
        f"{agree['initial_rate_deg_s']:.1e} °/s; MRP→DCM check {agree['mrp_dcm_check']:.1e}"
    )
    print(
        f"  agreement over {n * STEP_S:g} s: max attitude difference "
        f"{agree['max_angle_deg']:.3e}°, max rate difference {agree['max_rate_deg_s']:.3e} °/s, "
        f"max dipole command difference {agree['max_dipole_diff_A_m2']:.3e} A m²"
    )
    for mark, (angle, rate) in agree["marks"].items():
        print(f"    up to t = {mark:7.1f} s: attitude {angle:.3e}°, rate {rate:.3e} °/s")
    print(f"  |ω_BN| at the end: {agree['final_rate_norm_deg_s']:.4f} °/s (from 5.4 °/s)")
    if zoh is not None:
        print(
            f"  zoh check (Basilisk dynamics at 0.01 s, B-dot at 0.1 s): max attitude "
            f"difference {zoh['max_angle_deg']:.3e}°, max rate {zoh['max_rate_deg_s']:.3e} °/s"
        )
    return dict(
        pair_ratio=pair_ratio,
        bsk_us=bsk,
        mag_us=mag,
        mag_call_us=mag_call,
        bsk_runs_us=bsk_us,
        mag_runs_us=mag_us,
        agreement=agree,
        zoh=zoh,
    )


def n_steps_of(record) -> int:
    return int(record["n_steps"])


def main() -> int:
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--runs", type=int, default=3)
    parser.add_argument("--duration", type=float, default=30000.0, help="part (a), s")
    orbit_s = 2 * math.pi * math.sqrt(CHEN2009_ORBIT_ELEMENTS["a_m"] ** 3 / K.MU_EARTH_M3_S2)
    parser.add_argument(
        "--compare-duration",
        type=float,
        default=math.ceil(orbit_s),
        help="part (b), s (default: one orbit)",
    )
    parser.add_argument("--bsk-python", type=Path, default=BSK_PYTHON)
    parser.add_argument("--no-basilisk", action="store_true")
    parser.add_argument("--zoh-check", action="store_true")
    parser.add_argument(
        "--field", choices=sorted(FIELDS), default="dipole", help="Basilisk's field module"
    )
    parser.add_argument("--skip-full", action="store_true", help="part (b) only")
    parser.add_argument("--json", type=Path, help="write the figures here")
    args = parser.parse_args()
    threads = {k: os.environ.get(k, "unset") for k in ("OPENBLAS_NUM_THREADS", "OMP_NUM_THREADS")}
    print(f"{_load()}; {os.cpu_count()} CPUs; {threads}; python {sys.version.split()[0]}")
    figures = {"load_before": os.getloadavg()}
    if not args.skip_full:
        figures["full"] = full_model(args.duration, args.runs)
    if args.no_basilisk:
        pass
    elif not args.bsk_python.exists():
        print(
            f"\n(b) skipped: {args.bsk_python} does not exist; install Basilisk in a venv of "
            "its own: python3 -m venv .venv-bsk && .venv-bsk/bin/pip install bsk (in the "
            "repository root), or set MAGROBUST_BSK_PYTHON / --bsk-python"
        )
    else:
        figures["basilisk"] = basilisk_comparison(
            args.bsk_python, args.compare_duration, args.runs, args.zoh_check, args.field
        )
    figures["load_after"] = os.getloadavg()
    print(f"\n{_load()}")
    if args.json:
        args.json.write_text(json.dumps(figures, indent=1, default=float))
    return 0


if __name__ == "__main__":
    sys.exit(main())
