# A design with uncertain real parameters in a plant coefficient, in the general
# interconnection form: one attitude axis of a small satellite whose inertia J is known to
# ±20 % and whose torque-actuator gain ka to ±10 %, written into the transfer function as
# ureal parameters (the text is parsed, never evaluated). musyn covers the two real
# parameters by complex discs (mixed real μ-synthesis does not exist yet; the report and
# summary.json say so); the μ analysis of the result keeps them real. Synthesis only.
name: axis_inertia_ureal_mu
description: >-
  One attitude axis G = ka/(J s² + Kd s + Kp) (rigid body with a baseline PD closed) with
  J = 0.05 kg m² ± 20 % and ka = 1 ± 10 %, four-block robust performance (input disturbance,
  sensor noise; weighted angle and torque) by D-K iteration.
source: >-
  Rigid-body axis J θ'' = T (Euler's equation about a principal axis); inertia, its ±20 %,
  actuator gain, baseline gains and weights are this recipe's assumptions

assumptions:
  - topic: plant
    value: J = 0.05 kg m² ± 20 %, ka = 1 ± 10 %, Kp = 0.0005 N m/rad, Kd = 0.01 N m s/rad
    reason: >-
      A 3U-CubeSat-class axis whose inertia is known before deployment of its appendages to
      about ±20 %, with an actuator gain calibrated to ±10 %; the baseline PD (ωn = 0.1 rad/s)
      makes G stable, as H∞ Riccati synthesis needs no pole of G on the imaginary axis.
  - topic: weights
    value: Wd = 1e-3 N m, Wn = 5e-4 rad, Wp makeweight(1000, 1 rad/s, 0.5), Wu = 1000 (s + 1)/(s + 100)
    reason: >-
      As in designs/rollyaw_mu_ultidyn.yaml, for one axis: 1 mN m disturbance, 0.03° noise,
      angle error below 1e-3 rad per unit disturbance at low frequency, bounded torque.

uncertain:
  - name: J
    ureal: {nominal: 0.05, percent: 20}
    description: axis moment of inertia (kg m²)
  - name: ka
    ureal: {nominal: 1.0, percent: 10}
    description: torque-actuator gain

interconnection:
  systems:
    G:
      tf: "ka/(J*s^2 + 0.01*s + 0.0005)"
      input: u_G
      output: y_G
      description: torque (N m) to angle (rad), with the baseline PD
    Wd: {gain: 0.001, input: d, output: d_w}
    Wn: {gain: 0.0005, input: n, output: n_w}
    Wp: {weight: {makeweight: {dc_gain: 1000, crossover_rad_s: 1.0, hf_gain: 0.5}}, input: y_G, output: z_p}
    Wu: {weight: "1000*(s + 1)/(s + 100)", input: u, output: z_u}
  sums:
    u_G: [u, d_w]
    y: [y_G, n_w]
  w: [d, n]
  u: [u]
  z: [z_p, z_u]
  y: [y]
  plant: G

synthesis:
  method: musyn
  options: {max_iter: 4, max_fit_order: 2}

discretization:
  Ts_s: 0.1
  method: tustin

# Robust performance: the certified μ (complex cover of J and ka) below 1, stated.
gate:
  mu_peak_max: 1.0

report:
  title: One axis with uncertain inertia and actuator gain (ureal), μ-synthesis
