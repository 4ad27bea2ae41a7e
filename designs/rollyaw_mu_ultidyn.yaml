# A MIMO μ design with an ultidyn block, in the general interconnection form: the roll/yaw
# axes of designs/rollyaw_hinf_mixed_sensitivity.yaml with unmodelled actuator dynamics, a
# full 2×2 multiplicative input uncertainty Δ_act (‖Δ‖∞ ≤ 1) weighted by Wi, robust
# performance by D-K iteration. Synthesis only.
#
# Model: the roll/yaw equations of a spacecraft with a pitch momentum wheel, orbital rate
# neglected (textbook form, e.g. Sidi, Spacecraft Dynamics and Control, 1997, momentum-bias
# attitude control):  Ix φ'' + h ψ' = Tx,  Iz ψ'' − h φ' = Tz,  with a baseline PD already
# closed on each axis (T = u − Kp angle − Kd rate), so that G has no pole on the imaginary axis.
# Every number is an assumption (below): the design shows the form, it reproduces no source.
name: rollyaw_mu_ultidyn
description: >-
  Roll/yaw attitude of a momentum-biased microsatellite (2 torques, 2 angles, gyroscopic
  coupling h) with 10 % actuator uncertainty at low frequency rising to 200 % above 5 rad/s
  (a full 2×2 ultidyn, so cross-coupling between the torquers is covered), μ-synthesis of
  robust performance around a baseline PD.
source: >-
  Momentum-bias roll/yaw equations (Sidi 1997); inertias, wheel momentum, baseline gains and
  weights are this recipe's assumptions

assumptions:
  - topic: plant
    value: Ix = 0.05, Iz = 0.04 kg m², h = 0.005 N m s, Kp = 0.0005 N m/rad, Kd = 0.01 N m s/rad
    reason: >-
      A 3U-CubeSat-class body with a small bias wheel (nutation frequency h/√(Ix Iz) = 0.11
      rad/s); the baseline PD (per axis, ωn = 0.1 rad/s) makes G stable, as H∞ Riccati synthesis
      needs no pole of G on the imaginary axis. State x = (φ, ψ, p, r): φ' = p, ψ' = r,
      p' = (−Kp φ − Kd p − h r + u_x)/Ix, r' = (−Kp ψ − Kd r + h p + u_z)/Iz.
  - topic: weights
    value: Wd = 1e-3 N m, Wn = 5e-4 rad, Wp makeweight(1000, 1 rad/s, 0.5), Wu = 1000 (s + 1)/(s + 100)
    reason: >-
      Disturbance torques up to 1 mN m and 0.03° attitude noise per axis; Wp asks the angle
      error below 1e-3 rad per unit disturbance at low frequency with a 1 rad/s crossover;
      Wu bounds the torque demand (10 per N m at DC, 1000 per N m above 100 rad/s). The noise
      is 5e-4 rad, not the H∞ design's 1e-4: with 1e-4 the D-scaled plants of the D-K iteration
      became too badly scaled for the H∞ step (measured).
  - topic: uncertainty
    value: Δ_act full 2×2, Wi = makeweight(0.1, 5 rad/s, 2) per torque
    reason: >-
      Magnetic torquers and their drive electronics: gain known to 10 % at low frequency,
      unmodelled dynamics (coil inductance, PWM) above about 5 rad/s; a full block because the
      torquers' fields also couple.

uncertain:
  - name: Delta_act
    ultidyn: {size: [2, 2], bound: 1.0}
    description: unmodelled actuator dynamics, multiplicative at the plant input

interconnection:
  systems:
    G:
      ss:
        A: [[0, 0, 1, 0], [0, 0, 0, 1], [-0.01, 0, -0.2, -0.1], [0, -0.0125, 0.125, -0.25]]
        B: [[0, 0], [0, 0], [20.0, 0], [0, 25.0]]
        C: [[1, 0, 0, 0], [0, 1, 0, 0]]
        D: [[0, 0], [0, 0]]
      input: u_G
      output: y_G
      description: roll/yaw dynamics with the baseline PD, torques (N m) to angles (rad)
    Wd: {gain: 0.001, diagonal: 2, input: d, output: d_w}
    Wn: {gain: 0.0005, diagonal: 2, input: n, output: n_w}
    Wp:
      weight: {makeweight: {dc_gain: 1000, crossover_rad_s: 1.0, hf_gain: 0.5}}
      diagonal: 2
      input: y_G
      output: z_p
    Wu: {weight: "1000*(s + 1)/(s + 100)", diagonal: 2, input: u, output: z_u}
    Wi:
      weight: {makeweight: {dc_gain: 0.1, crossover_rad_s: 5.0, hf_gain: 2.0}}
      diagonal: 2
      input: u
      output: z_del
    Delta_act: {uncertain: [Delta_act], input: z_del, output: w_del}
  sums:
    u_G: [u, d_w, w_del]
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

# Robust performance: the certified μ below 1 (the default gate for musyn, stated).
gate:
  mu_peak_max: 1.0

report:
  title: Roll/yaw μ-synthesis with a 2×2 ultidyn actuator uncertainty
