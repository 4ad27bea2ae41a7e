# Chen, Jing & Li (2009): the quasi-PD baseline of the magnetic-storm comparison (Table I).
#
# Where the paper is silent, the choice is stated in `assumptions:` (machine-readable: the
# report lists them; an entry with `key:` must repeat that recipe value, the loader checks it).
name: chen2009_quasi_pd
description: >-
  quasi-PD attitude acquisition with the three magnetorquers, validated in the
  magnetic-storm scenario of section V (the same scenario as chen2009_mu).
source: Chen, Jing & Li (2009), section IV.B, eq. (28) and Table I

assumptions:
  - key: synthesis.options.zeta
    reason: >-
      ζ and ωn of eq. (28) are not printed. They are the μ design's transform (31):
      2ζωn = a1 = 5.02247 1/s, ωn² = a0 = 0.11235 1/s², so the quasi-PD is the μ controller
      with K = 0 and the comparison isolates what K(z) adds.
  - key: synthesis.options.omega_n_rad_s
    reason: See synthesis.options.zeta (ωn = sqrt(0.11235) rad/s).
  - key: validation.scenarios[0].orbit.epoch
    reason: The paper says "IGRF 2005" but gives no date; the start of 2005 is taken.
  - key: validation.scenarios[0].initial.euler_BO_deg
    reason: >-
      The initial tumble is not printed. A large attitude error on every axis (roll 60°,
      pitch -50°, yaw 135°), as in magrobust.sim.chen2009_storm_scenario.
  - key: validation.scenarios[0].initial.omega_BO_B_deg_s
    reason: Not printed; a 5.4 °/s tumble, as in magrobust.sim.chen2009_storm_scenario.
  - key: validation.scenarios[0].initial.h_wheel_N_m_s
    reason: >-
      The wheel is stopped when the tumble starts; the paper's sequence (section II) spins it
      up to 0.4 N m s first.
  - key: validation.spacecraft.wheel_nominal_momentum_N_m_s
    reason: >-
      The paper gives the bias magnitude 0.4 N m s, not its sign. With +0.4 along y_B (the
      negative orbit normal once captured) the momentum bias gives roll/yaw a negative
      stiffness -h n in the orbital frame, and by the Kelvin-Tait-Chetaev theorem damping
      the relative rate then destabilizes the attitude; -0.4 (momentum along the positive
      orbit normal) makes it stiff (examples/chen2009_table1.py).
  - key: validation.frequency_scale
    reason: >-
      The paper's transform puts the fast pole of G(s) at 5 rad/s, which would need about
      1 N m; the torquers give about 1e-4 N m, so the flight law is the design with
      s -> s/sigma. The PD and mu recipes use sigma = 0.064 (the fast pole at the nutation
      frequency 0.32 rad/s); with it this quasi-PD does not recover in the storm scenario
      (pitch left 49° and yaw 117° off at 35,000 s). sigma = 0.045, the nearest of the
      surveyed bandwidths (examples/chen2009_table1.py --sigmas) at which it recovers, is
      taken here. Measured effect (seed 2009): recovered at 3.03e4 s, roll/pitch/yaw inside
      ±20° from 2.83e4 s to the end, terminal error (0.3, -0.5, 1.5)°; sigma = 0.03 also
      recovers (2.97e4 s). Its consequence: this quasi-PD flies at 0.7 times the PD's and the
      mu recipe's bandwidth (ωn 0.0151 rad/s against 0.0215), so the comparison of the three
      recipes with Table I is not at one bandwidth.
  - key: validation.sequence
    reason: >-
      The paper gives no switching criteria for spin-up -> detumbling -> acquisition. Spin-up
      ends within 1 % of 0.4 N m s (wheel loop 0.2 1/s, 0.01 N m); B-dot with gain 5e6
      A m² s/T; acquisition starts once the transverse relative rate has stayed below
      0.5 °/s for 300 s (magrobust.sim.fsw.RecoverySequence defaults).
  - key: validation.scenarios[0].recovery
    reason: >-
      No recovery criterion is printed. Table I's terminal errors, each with one component
      at 19.93°-19.99°, suggest the clock stopped when all three angles entered ±20°
      (examples/chen2009_table1.py reports that time too). Here a stricter one that counts
      only a lasting recovery: pitch axis within 10° of the negative orbit normal and
      relative rate below 0.05 °/s, held for at least 10 min until the end of the run.
  - key: validation.scenarios[0].storm.correlation_time_s
    reason: >-
      The paper gives only the 40 %–80 % bounds; a seeded random profile with knots every
      30 min stays inside them.
  - key: validation.scenarios[0].seeds
    reason: One seed (storm profile and sensor noise); the paper shows a single run.
  - key: validation.spacecraft.inertia_B_kg_m2
    reason: >-
      The paper prints Ixy, Ixz, Iyz without a sign convention; the textbook one
      (off-diagonal entries -Ixy, -Ixz, -Iyz) is used.

# The linearized axis of eq. (32) with the μ design's transform (31), for the loop analysis.
plant:
  kind: chen2009
  a0: 0.11235
  a1: 5.02247
  b0: 0.006

synthesis:
  method: quasi_pd
  options: {zeta: 7.49205, omega_n_rad_s: 0.335187}

discretization: null

# The magnetic-storm scenario of section V.A. Printed: the spacecraft (30 kg, inertia,
# remanence <= 0.1 A m², 10 A m² torquers, 0.4 N m s bias), the orbit, IGRF 2005 degree 10,
# the field at 40 %–80 % per body axis, the disturbances, J2–J4/drag/Sun/Moon, the 3σ sensor
# noises. Not printed (see assumptions): epoch, initial tumble, wheel state, recovery
# criterion, storm time profile, duration, seed.
validation:
  spacecraft:
    mass_kg: 30.0
    # I = [[Ix, -Ixy, -Ixz], [-Ixy, Iy, -Iyz], [-Ixz, -Iyz, Iz]] with the printed
    # Ixy = 0.12, Ixz = 0.13, Iyz = -0.16 (textbook sign convention, kg m²)
    inertia_B_kg_m2:
      - [1.2, -0.12, -0.13]
      - [-0.12, 1.6, 0.16]
      - [-0.13, 0.16, 1.3]
    max_dipole_A_m2: 10.0
    wheel_nominal_momentum_N_m_s: -0.4   # sign: see assumptions
  frequency_scale: 0.045                 # see assumptions (0.064 does not recover)
  sequence:
    enabled: true
    bdot_gain_A_m2_s_T: 5.0e6
    wheel_gain_per_s: 0.2
    max_wheel_torque_N_m: 0.01
    spin_up_tolerance: 0.01
    detumble_rate_threshold_deg_s: 0.5
    detumble_dwell_s: 300.0
  scenarios:
    - name: storm
      orbit: {a_m: 6743140.0, e: 0.0126, i_deg: 40.0, raan_deg: 90.0, argp_deg: 55.0,
              nu_deg: 35.0, epoch: 2005.0}
      duration_s: 35000.0        # covers the paper's slowest recovery (2.867e4 s)
      control_period_s: 0.1
      field_model: igrf
      igrf_degree: 10
      perturbations: [J2, J3, J4, drag, sun, moon]
      storm: {mode: random, min_factor: 0.4, max_factor: 0.8, correlation_time_s: 1800.0}
      disturbances: {gravity_gradient: true, aerodynamic: true, residual_dipole: true}
      sensors: {attitude_3sigma_deg: 0.05, rate_3sigma_deg_s: 0.005, magnetometer_3sigma_T: 2.0e-8}
      initial:
        euler_BO_deg: [60.0, -50.0, 135.0]      # roll, pitch, yaw (3-2-1) of B from O
        omega_BO_B_deg_s: [3.0, -4.0, 2.0]
        h_wheel_N_m_s: 0.0                      # the sequence starts with the spin-up
      recovery: {pitch_axis_tolerance_deg: 10.0, rate_tolerance_deg_s: 0.05, min_dwell_s: 600.0}
      seeds: [2009]
      decimation: 10

# No γ or μ for a classical law. The mission criterion is the default one (the report lists
# it): recovered, and roll/pitch/yaw inside ±20° for at least the final 600 s.
gate:
  gamma_max: null
  mu_peak_max: null

# --quick (the test suite): the acquisition controller alone, from where the recovery sequence
# hands over (wheel spun up to its bias, rates far below the 0.5 °/s detumbling threshold),
# with the pitch axis 35° off; 6000 s covers that acquisition (recovered at 3.2e3-4.6e3 s
# by the three Chen designs), so every quick run flies the designed controller.
quick:
  duration_s: 6000.0
  start: acquisition
  initial:
    euler_BO_deg: [20.0, -15.0, 25.0]
    omega_BO_B_deg_s: [0.02, 0.02, -0.02]
    h_wheel_N_m_s: -0.4                     # validation.spacecraft.wheel_nominal_momentum_N_m_s

report:
  title: quasi-PD attitude recovery (Chen, Jing & Li 2009)
  paper_comparison: chen2009_table1
