# The distillation-column μ-synthesis problem of Skogestad & Postlethwaite, Multivariable
# Feedback Control, 2nd ed. (2005), section 8.12.4, written out in the general interconnection
# form: G(s) = 1/(75 s + 1) [[87.8, -86.4], [108.2, -109.6]] (eq. 8.143) with input
# uncertainty G (I + Wi Δ), Δ = diag(δ1, δ2), and the sensitivity weight Wp, as in the book's
# MATLAB code (Table 8.2). This is what `plant: {kind: skogestad_distillation}` expands into;
# tests/test_recipe_general.py checks that it equals magrobust.skogestad_distillation_plant()
# (frequency responses to 1e-9) and gives the same certified μ.
name: sp_distillation_general
description: >-
  D-K iteration on the distillation column with diagonal input uncertainty (two 1×1 ultidyn
  blocks) and the book's performance weight, stated as named systems and signals.
source: Skogestad & Postlethwaite (2005), section 8.12.4, eq. (8.143), Table 8.2

uncertain:
  - {name: delta_1, ultidyn: {size: [1, 1]}, description: input 1 (reflux) gain/dynamics}
  - {name: delta_2, ultidyn: {size: [1, 1]}, description: input 2 (boilup) gain/dynamics}

interconnection:
  systems:
    G:
      tf:
        - ["87.8/(75*s + 1)", "-86.4/(75*s + 1)"]
        - ["108.2/(75*s + 1)", "-109.6/(75*s + 1)"]
      input: u_G
      output: y_G
    Wi: {weight: "(s + 0.2)/(0.5*s + 1)", diagonal: 2, input: u, output: z_del}
    Wp: {weight: "0.5*(10*s + 1)/(10*s + 1e-5)", diagonal: 2, input: e, output: z_p}
    Delta: {uncertain: [delta_1, delta_2], input: z_del, output: w_del}
  sums:
    u_G: [u, w_del]
    e: [y_G, w]
    v: [-e]
  w: [w]
  u: [u]
  z: [z_p]
  y: [v]
  plant: G

synthesis:
  method: musyn
  options: {max_iter: 4}

discretization:
  Ts_s: 0.5
  method: tustin

gate:
  gamma_max: null
  mu_peak_max: 1.1
