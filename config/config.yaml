# piezofgm: the paper case of Xu, Li & Guo (2018). Every key is documented in
# config/README.md and checked against workflow/schemas/config.schema.yaml.
# SI units throughout unless a key says otherwise.

beam:
  length: 20.0          # m
  width: 0.8            # m
  thickness: 0.4        # m, host FGM layer
  boundary: clamped-free        # clamped-free | clamped-clamped | simply-supported
  theory: tsdt                  # tsdt | fsdt | ebt
  modulus: plane_stress         # plane_stress: E/(1-nu^2) | uniaxial: E
  shear_correction: 0.8333333333  # fsdt only
  rotary_inertia: true          # ebt only: keep the rotary inertia of the cross-section
  elements: 8
  top:    {E: 151.0e+9, rho: 3000.0, nu: 0.3}   # z = +h/2 ("Zirconia")
  bottom: {E: 70.0e+9,  rho: 2707.0, nu: 0.3}   # z = -h/2 ("Alumina", aluminium's values)

piezo:
  enabled: true
  thickness: 0.01       # m, each layer; actuator on top, sensor at the bottom
  E: 2.0e+9              # Pa
  nu: 0.3
  rho: 1800.0           # kg/m^3
  e31: 0.0464           # C/m^2
  eps33: 1.0626e-10     # F/m, permittivity in the constitutive law
  sensor_permittivity: 1.0626e-10  # F/m, sets the sensor capacitance (the paper also lists 1.5e-8)
  sensor_stiffening: false       # condense the open-circuit sensor into K (the paper neglects it)
  max_field: 30.0                # V/um, field limit of the claims (PVDF film max. operating field, config/README.md)

damping:
  method: modal_ratios  # modal_ratios: Rayleigh a, b from target ratios | coefficients: a, b given | uniform: one ratio on every mode
  ratio: 0.01           # modal damping ratio of every flexural mode, method: uniform
  ratios: [0.01, 0.01]  # target damping ratios at the two modes below
  modes: [1, 2]         # 1-based flexural mode numbers
  a: 0.0                # s, stiffness coefficient (C = a K + b M), method: coefficients
  b: 0.0                # 1/s, mass coefficient, method: coefficients

loads:
  disturbance_position: 1.0   # x/L of the transverse point force f(t)
  output_position: 1.0        # x/L of the performance output y (deflection)
  impulse: 1.0                # N s, unit impulse of the tip force f(t) (the paper gives none)
  impulse_match: null         # or {peak_voltage: V, controller: smaller_R}: the lqr stage computes the impulse (see the scenario impulse_344V)

modal:
  n_values: [0.0, 0.5, 2.0, 3.0, 5.0, 50.0, 300.0, 10000.0]  # n with a modal artifact
  shape_points: 201           # samples along x of the stored mode shapes

table1:
  n_values: [0.0, 0.5, 5.0, 50.0, 10000.0]   # the paper's columns (last: metal-dominated)
  modes: 3
  tolerance_pct: 0.3

sweep:                        # Fig. 2: frequencies against n
  n_min: 0.01
  n_max: 1000.0
  points: 41                  # log-spaced, plus n = 0

simulation:
  t_end: 100.0                # s
  dt: 0.01                    # s
  w_min: 0.1                  # rad/s, frequency-response grid
  w_max: 1000.0               # rad/s
  w_points: 2000
  settling_band: 0.02         # settling time: last time |y| exceeds band * peak |y|

reduction:
  modes: 2                    # modes kept in the reduced model
  uncertainty:
    frequency: 0.01           # relative range of omega_i (|delta| <= 1)
    damping: 0.01             # relative range of zeta_i
    form: exact               # exact (repeated delta for omega^2) | first_order (paper Eq. 26)
  error_bound:
    kind: fitted              # fitted | paper (Eq. 46, scaled per channel) | static_corrected (reduced model + static residual, e(s) fitted to the rest)
    margin: 1.2               # e(s) must exceed margin x |G_full - G_red| on the grid (fitted, static_corrected)
    above_band_factor: 1.0    # "holds above the kept band": at w >= factor x the highest kept mode's frequency
    grid_points: 4000
    grid_low: 0.01            # grid from grid_low x the first FE frequency ...
    grid_high: 3.0            # ... to grid_high x the highest FE frequency
    paper: {gain: 1.0e-8, omega: 115.0, zeta: 1.0}   # Eq. (46): the weight of kind paper, compared under every kind

control:
  n_values: [2.0, 3.0, 5.0, 50.0, 300.0]   # n with a controller design
  n_reference: 2.0            # n of Figs. 5-7, 9, 11, 12
  effort_weight: 1.0e-7       # m/V, 1 V costs as 0.1 um of tip deflection (regularises D12; chosen for >= 6 dB on mode 1 at n_reference)
  noise_weight: 1.0e-3        # V, sensor-noise channel (regularises D21)
  backoff: 1.02               # re-solve at this factor above the optimal level
  tolerance: 0.02             # verified norm must be <= (1 + tolerance) x level
  on_infeasible: error        # error | record: no verified controller stops the run, or is recorded (scenarios)
  robust:
    multiplier: per_block     # per_block (one multiplier per block, D-K iteration) | scalar (the paper's one beta, golden section); default: the smaller certified alpha (n = 2: 2.4e-4 vs 4.5e-4 m/N, peak 750 V vs 2160 V), also the faster
    beta_points: 5            # coarse log grid of the scalar beta (1e-3..1e3 x internal scale)
    samples: 200              # random uncertainty samples in the a-posteriori check

montecarlo:
  samples: 1000
  seed: 20180418
  material:                   # relative spreads (1 sigma for normal, half-width for uniform)
    distribution: normal      # normal | uniform
    E_top: 0.05
    E_bottom: 0.05
    rho_top: 0.05
    rho_bottom: 0.05
    n: 0.05
    piezo_E: 0.05
    piezo_rho: 0.05
    piezo_e31: 0.05
  material_samples: 200       # FE re-runs per n for the material level
  material_damping: coefficients  # coefficients: nominal Rayleigh a, b kept | ratios: re-derived per sample
  confidence: 0.95            # Clopper-Pearson interval of the stable fractions
  margin:                     # mu upper bound (D-G scalings) per closed loop
    grid_points: 60           # log grid over simulation.w_min..w_max (+ 0, pole frequencies, refinement)
    epsilon: 0.0              # complex regularisation of the real blocks (0: plain real bound)
    search_samples: 200       # directions of the destabilising-perturbation search

lqr:
  selection: matched          # matched: R_settling (same settling time as robust), R_voltage (same peak voltage) | given: R
  R: [1.0e-4, 1.0e-1]         # 1/V^2, input weights compared with selection: given
  Q: modal_energy             # modal_energy: diag(w_i^2, 1) per mode | identity
  q_scale: 1.0
  observer:
    process_noise: 1.0        # N^2 s, tip-force intensity
    sensor_noise: 1.0e-6      # V^2 s, sensor-noise intensity
  common_settling_time: 10.0  # s, R_common: one settling-time target for every n (the paper's robust 10 s, Sec. 6.4)

figures:
  dpi: 150
  formats: [png, pdf]
  fig3_n: 2.0
  fig4_n: [3.0, 5.0, 50.0, 300.0]
  fig5_thickness: [0.005, 0.01, 0.02]  # m, Fig. 5: one nominal design per piezo-layer thickness
  fig8_n: [2.0, 3.0, 5.0, 50.0, 300.0]
  fig10_n: [2.0, 5.0, 50.0, 300.0]
  style: default

# The default study (config/README.md, "Scenarios"): readings of what the paper
# leaves unsaid, each built under results/scenarios/<name>/ by the same rules.
study:
  scenarios: all              # all | none (the paper case alone) | [names]: scenario or grid names (an overlay's small run)
scenario_defaults:            # under every scenario's own overrides (not the paper case)
  control: {n_values: [2.0], on_infeasible: record}  # control.n_reference only; no controller is a finding
  montecarlo: {samples: 200, material_samples: 40}  # a fifth of the paper case's (the 5-minute budget of the study)

scenario_grids:               # one scenario per point: <grid>_<key>=<value>...
  uniform:                    # uniform modal damping x effort weight (12 scenarios)
    damping.method: [uniform]
    damping.ratio: [0.001, 0.002, 0.005, 0.01]
    control.effort_weight: [1.0e-8, 3.0e-8, 1.0e-7]
    reduction.error_bound.grid_points: [16000]  # 4000 points miss the sharp peaks at 0.1-0.2 % (the fit is refused)
  rayleigh:                   # the Rayleigh default at the other effort weights
    control.effort_weight: [1.0e-8, 3.0e-8]
  error_bound:                # the truncation bounds of issue 7 (fitted is the paper case's)
    reduction.error_bound.kind: [paper, static_corrected]
  paper_method:               # the paper's robust design (one scalar multiplier beta) under the fitted and the Eq. (46) bounds
    control.robust.multiplier: [scalar]
    reduction.error_bound.kind: [fitted, paper]

scenarios:
  impulse_344V:               # the impulse that gives the LQR with the smaller R a 344 V peak (paper Sec. 6.4)
    loads: {impulse_match: {peak_voltage: 344.0, controller: smaller_R}}
