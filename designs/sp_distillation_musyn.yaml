# The distillation-column μ-synthesis benchmark of Skogestad & Postlethwaite, Multivariable
# Feedback Control, 2nd ed. (2005), section 8.12.4 (also dkpy.example_skogestad2006_p325).
# Synthesis only: no attitude simulation.
name: sp_distillation_musyn
description: >-
  D-K iteration on G(s) = 1/(75 s + 1) [[87.8, -86.4], [108.2, -109.6]] with diagonal input
  uncertainty Wi and sensitivity weight Wp; the book reaches μ ≈ 1.02 after a few iterations.
source: Skogestad & Postlethwaite (2005), section 8.12.4, Table 8.2

assumptions:
  - key: weights.Wp
    reason: >-
      The book's MATLAB code (Table 8.2) moves the integrator of the usual performance weight
      to -1e-5/10 rad/s so that the weight is stable; used exactly, as dkpy does.
  - key: discretization.Ts_s
    reason: >-
      The book designs in continuous time; K(z) at 0.5 s (well above the 1/75 s plant pole and
      the 0.05 rad/s bandwidth) is given for completeness.

plant:
  kind: skogestad_distillation

# S&P (2005) section 8.12.4, restated (the benchmark cannot change them).
weights:
  Wi: "(s + 0.2)/(0.5*s + 1)"
  Wp: "0.5*(10*s + 1)/(10*s + 1e-5)"

synthesis:
  method: musyn
  options: {max_iter: 8, rel_tol: 1.0e-3}

discretization:
  Ts_s: 0.5
  method: tustin

# The book's robust performance is just above 1 (μ ≈ 1.02 after its iterations), so the gate
# bounds the certified μ at 1.1: the benchmark checks that the D-K iteration gets as close as
# the book. γ, the H∞ norm of the unscaled closed loop (about 3.3), is reported, not gated:
# D-K iteration does not promise it below 1.
gate:
  gamma_max: null
  mu_peak_max: 1.1

quick:
  max_iter: 4

report:
  title: Skogestad–Postlethwaite distillation column, μ-synthesis
