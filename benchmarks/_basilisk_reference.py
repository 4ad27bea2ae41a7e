"""Basilisk reference run for ``bench_truth_model.py`` (run with Basilisk's own venv).

Not a benchmark by itself and never imported by magrobust: ``bench_truth_model.py`` runs it
as a subprocess with Basilisk's own interpreter (PyPI ``bsk``, tested with 2.12.1; by default
``.venv-bsk/bin/python`` in the repository root, see bench_truth_model.py).

The scenario mirrors magrobust's truth model with disturbances, noise and storm off:

* rigid body, 30 kg, the Chen 2009 inertia tensor (magrobust ``CHEN2009_INERTIA_KG_M2``:
  Ix 1.2, Iy 1.6, Iz 1.3, Ixy 0.12, Ixz 0.13, Iyz −0.16 kg m², products negated), no wheel;
* point-mass Earth gravity (Basilisk's ``createEarth``), circular orbit a = 6743.14 km,
  i = 40°, RAAN 90°, argument of perigee 55°, true anomaly 35° (Chen 2009 with e = 0);
* ``magneticFieldCenteredDipole`` with the degree-1 Gauss coefficients of DGRF 2005
  (IGRF-14), fixed in N: no planet state message is linked, so the planet frame is N (the
  Earth does not rotate under the dipole; the comparison feeds Basilisk's own B_N samples to
  magrobust, so this does not matter for the agreement).  With ``--wmm-cof FILE``,
  ``magneticFieldWMM`` reads that WMM-format coefficient file instead (the bsk wheel ships
  no data files);
* ``MtbEffector`` with three orthogonal torque rods, ±10 A m²;
* a Python ``SysModel`` B-dot identical to ``magrobust.sim.fsw.BdotController``: on odd
  0.1 s ticks it samples B_B = [BN] B_N and outputs zero dipole (time sharing), on even ticks
  it outputs ``m = −k ΔB/Δt`` from the two latest samples, scaled down as a whole so that the
  largest axis is at most 10 A m² (k = 1e6 A m² s/T);
* task order per 0.1 s step: spacecraft (integrates the last step with the dipole written at
  its start, RK4), field at the new position, B-dot, MTB output, recorders.

Initial attitude: a JSON file (``--initial``) with ``q_BO`` (scalar first, attitude of the
body w.r.t. magrobust's orbital frame O: x along track, z to nadir, y the negative orbit
normal) and ``omega_BO_B_rad_s`` (optionally ``inertia_kg_m2`` and ``mass_kg``), turned
into sigma_BN and ω_BN_B here as magrobust's ``simulate`` does.  Default: the tumble of
magrobust's ``chen2009_storm_scenario``.

Output (``--out FILE.npz``): t_s, r_N_m, v_N_m_s, B_N_T, sigma_BN, dcm_BN (maps N to B),
omega_BN_B_rad_s, dipole_cmd_A_m2 (the command written at each step), the initial state,
and loop_wall_s / us_per_step: the wall time of ``ExecuteSimulation`` only (setup excluded).
A one-line JSON summary goes to stdout.
"""

from __future__ import annotations

import argparse
import json
import math
import os
import time

import numpy as np
from Basilisk.architecture import messaging, sysModel
from Basilisk.simulation import MtbEffector, magneticFieldCenteredDipole, spacecraft
from Basilisk.utilities import RigidBodyKinematics as rbk
from Basilisk.utilities import SimulationBaseClass, macros, orbitalMotion, simIncludeGravBody

# magrobust CHEN2009_INERTIA_KG_M2 (textbook convention, products of inertia negated).
INERTIA_KG_M2 = [[1.2, -0.12, -0.13], [-0.12, 1.6, 0.16], [-0.13, 0.16, 1.3]]
MASS_KG = 30.0
ORBIT = dict(a_m=6743.14e3, e=0.0, i_deg=40.0, raan_deg=90.0, argp_deg=55.0, nu_deg=35.0)
MAX_DIPOLE_A_M2 = 10.0
# DGRF 2005 degree 1 (IGRF-14, nT), reference radius 6371.2 km.
G10_NT, G11_NT, H11_NT = -29554.63, -1669.05, 5077.99
REFERENCE_RADIUS_M = 6371.2e3


def euler_321_to_quaternion(roll, pitch, yaw):
    """magrobust.sim.scenario.euler_321_to_quaternion (C_BO = R1(roll) R2(pitch) R3(yaw))."""
    cr, sr = math.cos(roll / 2), math.sin(roll / 2)
    cp, sp = math.cos(pitch / 2), math.sin(pitch / 2)
    cy, sy = math.cos(yaw / 2), math.sin(yaw / 2)
    return [
        cr * cp * cy + sr * sp * sy,
        sr * cp * cy - cr * sp * sy,
        cr * sp * cy + sr * cp * sy,
        cr * cp * sy - sr * sp * cy,
    ]


DEFAULT_INITIAL = {
    "q_BO": euler_321_to_quaternion(math.radians(60), math.radians(-50), math.radians(135)),
    "omega_BO_B_rad_s": [math.radians(w) for w in (3.0, -4.0, 2.0)],
}


def dcm_from_quaternion(q):
    """C_BN of a scalar-first quaternion, magrobust's convention (maps N components to B)."""
    q0, q1, q2, q3 = q
    return np.array(
        [
            [
                q0 * q0 + q1 * q1 - q2 * q2 - q3 * q3,
                2 * (q1 * q2 + q0 * q3),
                2 * (q1 * q3 - q0 * q2),
            ],
            [
                2 * (q1 * q2 - q0 * q3),
                q0 * q0 - q1 * q1 + q2 * q2 - q3 * q3,
                2 * (q2 * q3 + q0 * q1),
            ],
            [
                2 * (q1 * q3 + q0 * q2),
                2 * (q2 * q3 - q0 * q1),
                q0 * q0 - q1 * q1 - q2 * q2 + q3 * q3,
            ],
        ]
    )


def orbital_dcm(r, v):
    """C_ON (maps N to O) and the orbit rate |r × v| / r², as magrobust.sim.kernel.orbital_dcm."""
    h = np.cross(r, v)
    z = -r / np.linalg.norm(r)
    y = -h / np.linalg.norm(h)
    return np.array([np.cross(y, z), y, z]), np.linalg.norm(h) / np.dot(r, r)


class BdotModule(sysModel.SysModel):
    """magrobust's BdotController with the truth model's time sharing, as a Basilisk module."""

    def __init__(self, gain, max_dipole, control_period_s):
        super().__init__()
        self.gain = gain
        self.max_dipole = max_dipole
        self.period_ns = round(control_period_s * 1e9)
        self.period_s = control_period_s
        self.stateInMsg = messaging.SCStatesMsgReader()
        self.magInMsg = messaging.MagneticFieldMsgReader()
        self.cmdOutMsg = messaging.MTBCmdMsg()
        self.payload = messaging.MTBCmdMsgPayload()

    def Reset(self, CurrentSimNanos):
        self.previous = None
        self.dipole = (0.0, 0.0, 0.0)
        self.write((0.0, 0.0, 0.0), CurrentSimNanos)

    def write(self, dipole, nanos):
        self.payload.mtbDipoleCmds = list(dipole)
        self.cmdOutMsg.write(self.payload, nanos, self.moduleID)

    def UpdateState(self, CurrentSimNanos):
        k = CurrentSimNanos // self.period_ns
        if k % 2 == 1:  # magnetometer tick: sample, update the dipole, torquers off
            sigma = self.stateInMsg().sigma_BN
            B_N = self.magInMsg().magField_N
            bx, by, bz = (rbk.MRP2C(sigma) @ np.asarray(B_N)).tolist()
            t_s = k * self.period_s
            if self.previous is not None:
                px, py, pz, pt = self.previous
                scale = -self.gain / (t_s - pt)
                mx, my, mz = scale * (bx - px), scale * (by - py), scale * (bz - pz)
                largest = max(abs(mx), abs(my), abs(mz))
                if largest > self.max_dipole:
                    shrink = self.max_dipole / largest
                    mx, my, mz = mx * shrink, my * shrink, mz * shrink
                self.dipole = (mx, my, mz)
            self.previous = (bx, by, bz, t_s)
            self.write((0.0, 0.0, 0.0), CurrentSimNanos)
        else:
            self.write(self.dipole, CurrentSimNanos)


def build_and_run(duration_s, initial, step_s, control_period_s, gain, wmm_cof):
    sim = SimulationBaseClass.SimBaseClass()
    process = sim.CreateNewProcess("process")
    process.addTask(sim.CreateNewTask("dyn", macros.sec2nano(step_s)))
    if control_period_s != step_s:
        process.addTask(sim.CreateNewTask("fsw", macros.sec2nano(control_period_s)), -1)
    fsw_task = "fsw" if control_period_s != step_s else "dyn"

    sc = spacecraft.Spacecraft()
    sc.ModelTag = "sat"
    sc.hub.mHub = float(initial.get("mass_kg", MASS_KG))
    sc.hub.r_BcB_B = [[0.0], [0.0], [0.0]]
    sc.hub.IHubPntBc_B = [
        list(map(float, row)) for row in initial.get("inertia_kg_m2", INERTIA_KG_M2)
    ]
    gravity = simIncludeGravBody.gravBodyFactory()
    earth = gravity.createEarth()
    earth.isCentralBody = True
    gravity.addBodiesTo(sc)
    oe = orbitalMotion.ClassicElements()
    oe.a, oe.e = ORBIT["a_m"], ORBIT["e"]
    oe.i = math.radians(ORBIT["i_deg"])
    oe.Omega = math.radians(ORBIT["raan_deg"])
    oe.omega = math.radians(ORBIT["argp_deg"])
    oe.f = math.radians(ORBIT["nu_deg"])
    r0, v0 = orbitalMotion.elem2rv(earth.mu, oe)
    r0, v0 = np.asarray(r0, float), np.asarray(v0, float)
    C_ON, rate = orbital_dcm(r0, v0)
    C_BO = dcm_from_quaternion(np.asarray(initial["q_BO"]) / np.linalg.norm(initial["q_BO"]))
    C_BN0 = C_BO @ C_ON
    sigma0 = np.asarray(rbk.C2MRP(C_BN0))
    omega0 = np.asarray(initial["omega_BO_B_rad_s"], float) - C_BO[:, 1] * rate  # eq. (10)
    sc.hub.r_CN_NInit = r0.tolist()
    sc.hub.v_CN_NInit = v0.tolist()
    sc.hub.sigma_BNInit = [[s] for s in sigma0]
    sc.hub.omega_BN_BInit = [[w] for w in omega0]
    sim.AddModelToTask("dyn", sc, 100)

    if wmm_cof:
        from Basilisk.simulation import magneticFieldWMM

        field = magneticFieldWMM.MagneticFieldWMM()
        field.configureWMMFile(os.path.abspath(wmm_cof))
        epoch = messaging.EpochMsgPayload()
        epoch.year, epoch.month, epoch.day = 2005, 1, 1
        epoch.hours, epoch.minutes, epoch.seconds = 0, 0, 0.0
        epoch_msg = messaging.EpochMsg().write(epoch)
        field.epochInMsg.subscribeTo(epoch_msg)
    else:
        field = magneticFieldCenteredDipole.MagneticFieldCenteredDipole()
        field.g10, field.g11, field.h11 = G10_NT * 1e-9, G11_NT * 1e-9, H11_NT * 1e-9
        field.planetRadius = REFERENCE_RADIUS_M
    field.ModelTag = "field"
    field.addSpacecraftToModel(sc.scStateOutMsg)
    sim.AddModelToTask("dyn", field, 90)

    bdot = BdotModule(gain, MAX_DIPOLE_A_M2, control_period_s)
    bdot.ModelTag = "bdot"
    bdot.stateInMsg.subscribeTo(sc.scStateOutMsg)
    bdot.magInMsg.subscribeTo(field.envOutMsgs[0])
    sim.AddModelToTask(fsw_task, bdot, 80)

    mtb = MtbEffector.MtbEffector()
    mtb.ModelTag = "mtb"
    params = messaging.MTBArrayConfigMsgPayload()
    params.numMTB = 3
    params.GtMatrix_B = [1.0, 0.0, 0.0, 0.0, 1.0, 0.0, 0.0, 0.0, 1.0]
    params.maxMtbDipoles = [MAX_DIPOLE_A_M2] * 3
    params_msg = messaging.MTBArrayConfigMsg().write(params)
    mtb.mtbParamsInMsg.subscribeTo(params_msg)
    mtb.mtbCmdInMsg.subscribeTo(bdot.cmdOutMsg)
    mtb.magInMsg.subscribeTo(field.envOutMsgs[0])
    sc.addDynamicEffector(mtb)
    sim.AddModelToTask("dyn", mtb, 70)

    log_ns = macros.sec2nano(control_period_s)
    state_log = sc.scStateOutMsg.recorder(log_ns)
    field_log = field.envOutMsgs[0].recorder(log_ns)
    cmd_log = bdot.cmdOutMsg.recorder(log_ns)
    for recorder in (state_log, field_log):
        sim.AddModelToTask("dyn", recorder, 0)
    sim.AddModelToTask(fsw_task, cmd_log, 0)

    sim.InitializeSimulation()
    sim.ConfigureStopTime(macros.sec2nano(duration_s))
    start = time.perf_counter()
    sim.ExecuteSimulation()
    wall = time.perf_counter() - start

    sigma = np.asarray(state_log.sigma_BN)
    n_steps = round(duration_s / step_s)
    return dict(
        t_s=state_log.times() * macros.NANO2SEC,
        r_N_m=np.asarray(state_log.r_BN_N),
        v_N_m_s=np.asarray(state_log.v_BN_N),
        B_N_T=np.asarray(field_log.magField_N),
        t_field_s=field_log.times() * macros.NANO2SEC,
        sigma_BN=sigma,
        dcm_BN=np.array([rbk.MRP2C(s) for s in sigma]),
        omega_BN_B_rad_s=np.asarray(state_log.omega_BN_B),
        dipole_cmd_A_m2=np.asarray(cmd_log.mtbDipoleCmds)[:, :3],
        sigma_BN0=sigma0,
        omega_BN_B0=omega0,
        q_BO0=np.asarray(initial["q_BO"], float),
        omega_BO_B0=np.asarray(initial["omega_BO_B_rad_s"], float),
        loop_wall_s=wall,
        n_steps=n_steps,
        us_per_step=1e6 * wall / n_steps,
        step_s=step_s,
    )


def main():
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--duration", type=float, default=3000.0, help="simulated s")
    parser.add_argument("--initial", help="JSON file with q_BO and omega_BO_B_rad_s")
    parser.add_argument("--step", type=float, default=0.1, help="dynamics task step (s)")
    parser.add_argument("--control-period", type=float, default=0.1, help="B-dot period (s)")
    parser.add_argument("--gain", type=float, default=1e6, help="B-dot gain (A m² s/T)")
    parser.add_argument("--wmm-cof", help="WMM-format coefficient file (default: dipole)")
    parser.add_argument("--out", required=True, help="output .npz")
    args = parser.parse_args()
    initial = DEFAULT_INITIAL
    if args.initial:
        with open(args.initial) as handle:
            initial = json.load(handle)
    record = build_and_run(
        args.duration, initial, args.step, args.control_period, args.gain, args.wmm_cof
    )
    np.savez(args.out, **record)
    import Basilisk

    summary = {
        "basilisk": getattr(Basilisk, "__version__", "unknown"),
        "duration_s": args.duration,
        "n_steps": record["n_steps"],
        "loop_wall_s": record["loop_wall_s"],
        "us_per_step": record["us_per_step"],
        "field": "wmm" if args.wmm_cof else "centered dipole",
    }
    print(json.dumps(summary))


if __name__ == "__main__":
    main()
