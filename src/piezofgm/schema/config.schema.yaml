# JSON schema (draft 2020-12) of the piezofgm configuration.
#
# It is the single source of the keys, their types, ranges and defaults: the
# workflow validates config/config.yaml against it before any job runs, and
# piezofgm.config.resolve_config fills missing keys from the defaults below
# (the paper case of Xu, Li & Guo 2018) and applies the same checks. Every
# number must be finite: JSON Schema has no keyword for it, so
# piezofgm.config validates with a "number" type that refuses NaN and
# infinities. The pipeline's cross-key rules (config/README.md) are in
# piezofgm.studies.checks, applied by the workflow only.
# SI units throughout unless a description says otherwise.
$schema: "https://json-schema.org/draft/2020-12/schema"
title: piezofgm configuration
description: >-
  Beam, materials, piezo layers, damping, loads, analysis grids, reduced
  model, controllers, Monte Carlo and LQR settings, and figure options.
type: object
additionalProperties: false
required: [beam, piezo, damping, loads, modal, table1, sweep, simulation, reduction,
           control, montecarlo, lqr, figures]
# study, scenarios, scenario_grids and scenario_defaults (at the end) are optional.

$defs:
  n_index:
    type: number
    minimum: 0
    description: Power-law volume-fraction index n (0 = all top material).
  n_list:
    type: array
    minItems: 1
    uniqueItems: true
    items: {$ref: "#/$defs/n_index"}
  positive:
    type: number
    exclusiveMinimum: 0
  poisson:
    type: number
    exclusiveMinimum: -1
    exclusiveMaximum: 0.5
  spread:
    type: number
    minimum: 0
    exclusiveMaximum: 1
properties:
  beam:
    type: object
    description: Host FGM beam, its finite-element model and boundary conditions.
    additionalProperties: false
    required: [length, width, thickness, boundary, theory, modulus, shear_correction,
               rotary_inertia, elements, top, bottom]
    properties:
      length:
        $ref: "#/$defs/positive"
        description: Beam length L (m).
        default: 20.0
      width:
        $ref: "#/$defs/positive"
        description: Beam width b (m).
        default: 0.8
      thickness:
        $ref: "#/$defs/positive"
        description: Thickness h of the host FGM layer (m), piezo layers excluded.
        default: 0.4
      boundary:
        type: string
        enum: [clamped-free, clamped-clamped, simply-supported]
        description: >-
          Supports. clamped-free: cantilever clamped at x = 0; simply-supported:
          w = 0 at both ends, axial displacement held at x = 0 only (pinned-roller).
        default: clamped-free
      theory:
        type: string
        enum: [tsdt, fsdt, ebt]
        description: Beam theory (Reddy third-order, first-order shear, Euler-Bernoulli).
        default: tsdt
      modulus:
        type: string
        enum: [plane_stress, uniaxial]
        description: "Bending modulus convention: plane_stress E/(1-nu^2) or uniaxial E."
        default: plane_stress
      shear_correction:
        type: number
        exclusiveMinimum: 0
        maximum: 1
        description: Shear correction factor (fsdt only).
        default: 0.8333333333
      rotary_inertia:
        type: boolean
        description: Keep the rotary inertia of the cross-section (ebt only).
        default: true
      elements:
        type: integer
        minimum: 1
        maximum: 2000
        description: Number of beam finite elements.
        default: 8
      top:
        type: object
        description: Constituent at the top surface z = +h/2.
        additionalProperties: false
        required: [E, rho, nu]
        properties:
          E:
            $ref: "#/$defs/positive"
            description: Young's modulus of the top constituent (Pa).
            default: 151.0e+9
          rho:
            $ref: "#/$defs/positive"
            description: Mass density of the top constituent (kg/m^3).
            default: 3000.0
          nu:
            $ref: "#/$defs/poisson"
            description: Poisson's ratio of the top constituent.
            default: 0.3
      bottom:
        type: object
        description: Constituent at the bottom surface z = -h/2.
        additionalProperties: false
        required: [E, rho, nu]
        properties:
          E:
            $ref: "#/$defs/positive"
            description: Young's modulus of the bottom constituent (Pa).
            default: 70.0e+9
          rho:
            $ref: "#/$defs/positive"
            description: Mass density of the bottom constituent (kg/m^3).
            default: 2707.0
          nu:
            $ref: "#/$defs/poisson"
            description: Poisson's ratio of the bottom constituent.
            default: 0.3

  piezo:
    type: object
    description: Piezoelectric actuator (top) and sensor (bottom) layers.
    additionalProperties: false
    required: [enabled, thickness, E, nu, rho, e31, eps33, sensor_permittivity, sensor_stiffening, max_field]
    properties:
      enabled:
        type: boolean
        description: Include the piezo layers (the control stages need them).
        default: true
      thickness:
        $ref: "#/$defs/positive"
        description: Thickness of each piezo layer (m).
        default: 0.01
      E:
        $ref: "#/$defs/positive"
        description: Young's modulus of the piezo material (Pa).
        default: 2.0e+9
      nu:
        $ref: "#/$defs/poisson"
        description: Poisson's ratio of the piezo material.
        default: 0.3
      rho:
        $ref: "#/$defs/positive"
        description: Mass density of the piezo material (kg/m^3).
        default: 1800.0
      e31:
        type: number
        description: Piezoelectric stress constant e31 (C/m^2).
        default: 0.0464
      eps33:
        $ref: "#/$defs/positive"
        description: Permittivity eps33 in the constitutive law (F/m).
        default: 1.0626e-10
      sensor_permittivity:
        $ref: "#/$defs/positive"
        description: Permittivity that sets the sensor capacitance (F/m).
        default: 1.0626e-10
      sensor_stiffening:
        type: boolean
        description: >-
          Condense the open-circuit sensor's converse effect into the stiffness
          (Theta_s Theta_s^T / C_s with eps33); the paper neglects it (false).
        default: false
      max_field:
        $ref: "#/$defs/positive"
        description: "Largest electric field the actuator layer may carry (V/um); the claims flag a design whose peak voltage over piezo.thickness exceeds it at loads.impulse. Default: the \"maximum operating voltage\" of PVDF piezo film, 750 V/mil = 30 V/um (DC, 25 C; breakdown 80 V/um), Measurement Specialties, Piezo Film Sensors Technical Manual, Table 1 \"Typical properties of piezo film\". It is a manufacturer's typical figure for thin (9-110 um) films, not a measured property of the paper's 10 mm layers, which the paper does not give."
        default: 30.0

  damping:
    type: object
    description: "Damping of the full model: Rayleigh C = a K + b M (modal_ratios, coefficients) or one modal damping ratio for every mode (uniform)."
    additionalProperties: false
    required: [method, ratios, modes, a, b, ratio]
    properties:
      method:
        type: string
        enum: [modal_ratios, coefficients, uniform]
        description: "modal_ratios: Rayleigh a, b from target ratios at two modes; coefficients: Rayleigh a, b given; uniform: damping.ratio on every flexural mode (no Rayleigh matrix)."
        default: modal_ratios
      ratio:
        type: number
        exclusiveMinimum: 0
        exclusiveMaximum: 1
        description: "Modal damping ratio of every flexural mode, method uniform (0 is refused: undamped modes have no settling time and an unbounded H-infinity norm)."
        default: 0.01
      ratios:
        type: array
        minItems: 2
        maxItems: 2
        items: {type: number, minimum: 0, exclusiveMaximum: 1}
        description: Target damping ratios at the two modes of damping.modes.
        default: [0.01, 0.01]
      modes:
        type: array
        minItems: 2
        maxItems: 2
        uniqueItems: true
        items: {type: integer, minimum: 1}
        description: 1-based flexural mode numbers of the target ratios (distinct).
        default: [1, 2]
      a:
        type: number
        minimum: 0
        description: Stiffness-proportional coefficient a (s), method coefficients.
        default: 0.0
      b:
        type: number
        minimum: 0
        description: Mass-proportional coefficient b (1/s), method coefficients.
        default: 0.0

  loads:
    type: object
    description: Disturbance force, performance output and impulse.
    additionalProperties: false
    required: [disturbance_position, output_position, impulse, impulse_match]
    properties:
      disturbance_position:
        type: number
        minimum: 0
        maximum: 1
        description: Position x/L of the transverse disturbance force f(t).
        default: 1.0
      output_position:
        type: number
        minimum: 0
        maximum: 1
        description: Position x/L of the performance output y (deflection).
        default: 1.0
      impulse:
        $ref: "#/$defs/positive"
        description: Impulse of f(t) in time-domain simulations (N s); the paper gives none, a unit impulse is the default.
        default: 1.0
      impulse_match:
        type: [object, "null"]
        additionalProperties: false
        required: [peak_voltage, controller]
        description: >-
          null: the impulse is loads.impulse. Otherwise the impulse is computed by the lqr stage so
          that the peak actuator voltage of one LQR design on the full-order model equals
          peak_voltage (the loop is linear: impulse = peak_voltage / the design's peak voltage per
          unit impulse); the closedloop and montecarlo stages read it from the lqr artifact, which
          records it, and loads.impulse is not used.
        default: null
        properties:
          peak_voltage:
            $ref: "#/$defs/positive"
            description: Target peak |V| (V) of that LQR design (the paper's LQR with the small R, Sec. 6.4, reaches 344 V).
            default: 344.0
          controller:
            type: string
            enum: [smaller_R, R_settling, R_voltage, R_common]
            description: >-
              The LQR design whose peak voltage is matched: smaller_R, the smaller weight of the
              pair of Figs. 11-12 (selection matched: R_settling and R_voltage; given: the first
              two of lqr.R), or a matched weight by name (lqr.selection matched).
            default: smaller_R

  modal:
    type: object
    description: FE modal database (one artifact per n).
    additionalProperties: false
    required: [n_values, shape_points]
    properties:
      n_values:
        $ref: "#/$defs/n_list"
        description: Values of n with a modal artifact (must contain every n other stages use).
        default: [0.0, 0.5, 2.0, 3.0, 5.0, 50.0, 300.0, 10000.0]
      shape_points:
        type: integer
        minimum: 2
        maximum: 100000
        description: Samples along x of the stored mode shapes.
        default: 201

  table1:
    type: object
    description: Table 1, natural frequencies with and without piezo layers.
    additionalProperties: false
    required: [n_values, modes, tolerance_pct]
    properties:
      n_values:
        $ref: "#/$defs/n_list"
        description: Columns of Table 1 (the paper's are 0, 0.5, 5, 50 and a metal-dominated n).
        default: [0.0, 0.5, 5.0, 50.0, 10000.0]
      modes:
        type: integer
        minimum: 1
        description: Number of modes (rows) per column.
        default: 3
      tolerance_pct:
        $ref: "#/$defs/positive"
        description: Allowed deviation from the paper (percent) before a cell is flagged.
        default: 0.3

  sweep:
    type: object
    description: Fig. 2, frequencies against n.
    additionalProperties: false
    required: [n_min, n_max, points]
    properties:
      n_min:
        $ref: "#/$defs/positive"
        description: Smallest n of the log-spaced sweep (n = 0 is added).
        default: 0.01
      n_max:
        $ref: "#/$defs/positive"
        description: Largest n of the sweep.
        default: 1000.0
      points:
        type: integer
        minimum: 2
        maximum: 10000
        description: Number of log-spaced n values.
        default: 41

  simulation:
    type: object
    description: Time and frequency grids of the responses.
    additionalProperties: false
    required: [t_end, dt, w_min, w_max, w_points, settling_band]
    properties:
      t_end:
        $ref: "#/$defs/positive"
        description: End time of the impulse responses (s).
        default: 100.0
      dt:
        $ref: "#/$defs/positive"
        description: Time step of the impulse responses (s).
        default: 0.01
      w_min:
        $ref: "#/$defs/positive"
        description: Lowest frequency of the frequency-response grid (rad/s).
        default: 0.1
      w_max:
        $ref: "#/$defs/positive"
        description: Highest frequency of the frequency-response grid (rad/s).
        default: 1000.0
      w_points:
        type: integer
        minimum: 2
        maximum: 1000000
        description: Number of log-spaced frequencies.
        default: 2000
      settling_band:
        type: number
        exclusiveMinimum: 0
        exclusiveMaximum: 1
        description: "Settling time: last time |y| exceeds settling_band x peak |y|."
        default: 0.02

  reduction:
    type: object
    description: Reduced modal model, modal uncertainty and truncation bound e(s).
    additionalProperties: false
    required: [modes, uncertainty, error_bound]
    properties:
      modes:
        type: integer
        minimum: 1
        description: Number of modes kept in the reduced model (fewer than the FE gives).
        default: 2
      uncertainty:
        type: object
        description: Modal-parameter uncertainty of the kept modes.
        additionalProperties: false
        required: [frequency, damping, form]
        properties:
          frequency:
            $ref: "#/$defs/spread"
            description: Relative range of omega_i (|delta| <= 1).
            default: 0.01
          damping:
            $ref: "#/$defs/spread"
            description: Relative range of zeta_i (|delta| <= 1).
            default: 0.01
          form:
            type: string
            enum: [exact, first_order]
            description: "LFT form: exact (repeated delta for omega^2) or first_order (paper Eq. 26)."
            default: exact
      error_bound:
        type: object
        description: The weight e(s) bounding the truncated modes (fitted, the paper's, or fitted after a static correction).
        additionalProperties: false
        required: [kind, margin, grid_points, grid_low, grid_high, above_band_factor, paper]
        properties:
          kind:
            type: string
            enum: [fitted, paper, static_corrected]
            description: "fitted: the tightest e(s) of the paper's form above margin x the truncation error; paper: Eq. (46) (error_bound.paper) on V -> y, scaled to V -> v_s by the ratio of the dropped modes' static gains; static_corrected: the reduced model carries the dropped modes' static residual as a feedthrough D and e(s) is fitted to the remaining error."
            default: fitted
          margin:
            type: number
            minimum: 1
            description: e(s) must exceed margin x |G_full - G_red| on the grid (kinds fitted and static_corrected).
            default: 1.2
          above_band_factor:
            type: number
            exclusiveMinimum: 0
            description: "The reduction artifact reports whether e(s) bounds the error above the kept band: at frequencies >= above_band_factor x the highest kept mode's frequency."
            default: 1.0
          grid_points:
            type: integer
            minimum: 10
            maximum: 1000000
            description: Frequencies of the fit grid.
            default: 4000
          grid_low:
            type: number
            exclusiveMinimum: 0
            exclusiveMaximum: 1
            description: The fit grid starts at grid_low x the lowest FE flexural frequency.
            default: 0.01
          grid_high:
            type: number
            exclusiveMinimum: 1
            description: The fit grid ends at grid_high x the highest FE flexural frequency.
            default: 3.0
          paper:
            type: object
            description: "The paper's Eq. (46) e(s) = gain s^2/(s^2 + 2 zeta omega s + omega^2): the weight of kind paper, and compared with the error under every kind."
            additionalProperties: false
            required: [gain, omega, zeta]
            properties:
              gain:
                $ref: "#/$defs/positive"
                description: High-frequency gain of e(s) (m/V).
                default: 1.0e-8
              omega:
                $ref: "#/$defs/positive"
                description: Corner frequency of e(s) (rad/s).
                default: 115.0
              zeta:
                $ref: "#/$defs/positive"
                description: Damping ratio of the denominator of e(s).
                default: 1.0

  control:
    type: object
    description: H-infinity output-feedback designs (nominal and robust).
    additionalProperties: false
    required: [n_values, n_reference, effort_weight, noise_weight, backoff, tolerance, robust, on_infeasible]
    properties:
      n_values:
        $ref: "#/$defs/n_list"
        description: Values of n with a controller design (a subset of modal.n_values).
        default: [2.0, 3.0, 5.0, 50.0, 300.0]
      n_reference:
        $ref: "#/$defs/n_index"
        description: n of Figs. 5-7, 9, 11, 12 (one of control.n_values).
        default: 2.0
      effort_weight:
        $ref: "#/$defs/positive"
        description: Weight of the actuator voltage in z (m/V), regularises D12.
        default: 1.0e-7
      noise_weight:
        $ref: "#/$defs/positive"
        description: Sensor-noise channel weight (V), regularises D21.
        default: 1.0e-3
      backoff:
        type: number
        minimum: 1
        description: Re-solve at this factor above the optimal level.
        default: 1.02
      tolerance:
        type: number
        minimum: 0
        description: Verified norm must be <= (1 + tolerance) x level.
        default: 0.02
      on_infeasible:
        type: string
        enum: [error, record]
        description: >-
          What the synthesis stage does when no verified controller is found (the LMI search
          fails or the controller fails a check): error stops the run naming the stage and the
          case; record writes an artifact with feasible = 0 and the reason instead of a controller,
          and the case's tables state that claim (a scenario's finding). The paper case uses
          error; the scenarios of the default study use record.
        default: error
      robust:
        type: object
        description: Options of the robust synthesis.
        additionalProperties: false
        required: [multiplier, beta_points, samples]
        properties:
          multiplier:
            type: string
            enum: [scalar, per_block]
            description: "scalar: one beta (paper); per_block: one scaling per uncertainty block."
            default: per_block
          beta_points:
            type: integer
            minimum: 3
            maximum: 1000
            description: Points of the 1-D beta search (log grid, then golden section).
            default: 5
          samples:
            type: integer
            minimum: 0
            description: Random uncertainty samples of the a-posteriori robustness check.
            default: 200

  montecarlo:
    type: object
    description: Monte Carlo robustness checks of the controllers.
    additionalProperties: false
    required: [samples, seed, material, material_samples, material_damping, confidence, margin]
    properties:
      samples:
        type: integer
        minimum: 1
        description: Random modal-parameter samples per n.
        default: 1000
      seed:
        type: integer
        minimum: 0
        description: Seed of the random generator.
        default: 20180418
      material:
        type: object
        description: Relative spreads of the material parameters (1 sigma for normal, half-width for uniform).
        additionalProperties: false
        required: [distribution, E_top, E_bottom, rho_top, rho_bottom, n, piezo_E, piezo_rho,
                   piezo_e31]
        properties:
          distribution:
            type: string
            enum: [normal, uniform]
            description: Distribution of the relative perturbations.
            default: normal
          E_top: {$ref: "#/$defs/spread", description: Relative spread of beam.top.E., default: 0.05}
          E_bottom: {$ref: "#/$defs/spread", description: Relative spread of beam.bottom.E., default: 0.05}
          rho_top: {$ref: "#/$defs/spread", description: Relative spread of beam.top.rho., default: 0.05}
          rho_bottom: {$ref: "#/$defs/spread", description: Relative spread of beam.bottom.rho., default: 0.05}
          n: {$ref: "#/$defs/spread", description: Relative spread of the index n., default: 0.05}
          piezo_E: {$ref: "#/$defs/spread", description: Relative spread of piezo.E., default: 0.05}
          piezo_rho: {$ref: "#/$defs/spread", description: Relative spread of piezo.rho., default: 0.05}
          piezo_e31: {$ref: "#/$defs/spread", description: Relative spread of piezo.e31., default: 0.05}
      material_samples:
        type: integer
        minimum: 0
        description: FE re-runs per n for the material level (0 disables it).
        default: 200
      material_damping:
        type: string
        enum: [coefficients, ratios]
        description: "Damping of the material samples: coefficients keeps the nominal Rayleigh a, b (C = a K + b M follows the sampled K, M); ratios re-derives a, b per sample from damping.ratios."
        default: coefficients
      confidence:
        type: number
        exclusiveMinimum: 0
        exclusiveMaximum: 1
        description: Two-sided level of the Clopper-Pearson interval of the stable fractions.
        default: 0.95
      margin:
        type: object
        description: Structured-singular-value stability margin of each closed loop.
        additionalProperties: false
        required: [grid_points, epsilon, search_samples]
        properties:
          grid_points:
            type: integer
            minimum: 10
            description: Log-spaced frequencies between simulation.w_min and w_max (plus 0, the closed-loop pole frequencies and a local refinement at the peak).
            default: 60
          epsilon:
            type: number
            minimum: 0
            maximum: 0.5
            description: "Complex regularisation of the real blocks (bound of mu for delta + epsilon delta_c, continuous in frequency). 0: the plain real D-G bound (proven at every frequency either way, not only on the grid); epsilon > 0 needs D scalings of order 1/epsilon^2 and can be very conservative for lightly damped loops."
            default: 0.0
          search_samples:
            type: integer
            minimum: 0
            description: "Random directions of the destabilising-perturbation search, scanned from the guaranteed margin up (besides the box vertices and points on its edges, scanned from zero)."
            default: 200

  lqr:
    type: object
    description: LQR (with observer) designs compared with the robust controller.
    additionalProperties: false
    required: [selection, R, Q, q_scale, observer, common_settling_time]
    properties:
      selection:
        type: string
        enum: [matched, given]
        description: "matched: three weights per n, R_settling (LQR settling time = robust controller's), R_voltage (LQR peak voltage = robust controller's) and R_common (settling time = lqr.common_settling_time, the same for every n); given: the list R."
        default: matched
      R:
        type: array
        minItems: 1
        uniqueItems: true
        items: {$ref: "#/$defs/positive"}
        description: Input weights compared (1/V^2), used with selection given.
        default: [1.0e-4, 1.0e-1]
      common_settling_time:
        $ref: "#/$defs/positive"
        description: "Settling time (s) that the weight R_common gives the LQR at every n (selection matched): one target for all n, so that the initial voltages of different n are compared at equal performance (\"smaller n needs a larger initial voltage\", Fig. 10). Default: the paper's settling time of its robust controller, 10 s (Sec. 6.4). A target above a case's open-loop settling time cannot be matched (the claim is then untestable)."
        default: 10.0
      Q:
        type: string
        enum: [modal_energy, identity]
        description: "State weight: modal_energy diag(w_i^2, 1) per mode, or identity."
        default: modal_energy
      q_scale:
        $ref: "#/$defs/positive"
        description: Scale factor of Q.
        default: 1.0
      observer:
        type: object
        description: Kalman observer intensities.
        additionalProperties: false
        required: [process_noise, sensor_noise]
        properties:
          process_noise:
            $ref: "#/$defs/positive"
            description: Tip-force intensity (N^2 s).
            default: 1.0
          sensor_noise:
            $ref: "#/$defs/positive"
            description: Sensor-noise intensity (V^2 s).
            default: 1.0e-6

  figures:
    type: object
    description: Figure options and the n values of the figures.
    additionalProperties: false
    required: [dpi, formats, fig3_n, fig4_n, fig5_thickness, fig8_n, fig10_n, style]
    properties:
      dpi:
        type: integer
        minimum: 30
        maximum: 1200
        description: Resolution of raster figures.
        default: 150
      formats:
        type: array
        minItems: 1
        uniqueItems: true
        items: {type: string, enum: [png, pdf, svg]}
        description: File formats written for every figure.
        default: [png, pdf]
      fig3_n:
        $ref: "#/$defs/n_index"
        description: n of Fig. 3, mode shapes (one of modal.n_values).
        default: 2.0
      fig4_n:
        $ref: "#/$defs/n_list"
        description: n values of Fig. 4, uncontrolled responses (a subset of modal.n_values).
        default: [3.0, 5.0, 50.0, 300.0]
      fig5_thickness:
        type: array
        minItems: 1
        uniqueItems: true
        items: {$ref: "#/$defs/positive"}
        description: >-
          Piezo-layer thicknesses (m) of Fig. 5: the nominal controller is designed again for
          each (stage thickness, at control.n_reference). The paper compares thicknesses in
          Fig. 5 (Sec. 6.2) but its legend is lost in the OCR; default: half, once and twice
          the paper's 0.01 m.
        default: [0.005, 0.01, 0.02]
      fig8_n:
        $ref: "#/$defs/n_list"
        description: n values of Fig. 8, robust-controller envelopes (a subset of control.n_values).
        default: [2.0, 3.0, 5.0, 50.0, 300.0]
      fig10_n:
        $ref: "#/$defs/n_list"
        description: n values of Fig. 10, control voltages (a subset of control.n_values).
        default: [2.0, 5.0, 50.0, 300.0]
      style:
        type: string
        minLength: 1
        description: Matplotlib style name applied to every figure.
        default: default

  study:
    type: object
    description: >-
      Which scenarios of the study a run builds besides the paper case (an overlay's way to a
      small run: study: {scenarios: none}).
    additionalProperties: false
    required: [scenarios]
    properties:
      scenarios:
        type: [string, array]
        minItems: 1
        uniqueItems: true
        items: {type: string, minLength: 1}
        description: >-
          all: every scenario of scenarios and scenario_grids; none: the paper case alone; or a
          list of names, each a scenario's name or a grid's name (all the points of that grid).
          An unknown name is refused, naming the known ones.
        default: all

  scenarios:
    type: object
    description: >-
      Named scenarios: name -> a nested partial configuration (the shape of this file) of
      overrides of the paper case; each scenario's artifacts are built under
      results/scenarios/<name>/ by the same rules (piezofgm.studies.scenarios). A name is made
      of letters, digits and _ . = + - (not "paper", the paper case itself). Each scenario is
      validated like the main configuration; an error names the scenario and the key.
    propertyNames: {pattern: "^[A-Za-z0-9_.=+-]+$"}
    additionalProperties: {type: object}
    default:
      impulse_344V:
        loads: {impulse_match: {peak_voltage: 344.0, controller: smaller_R}}

  scenario_grids:
    type: object
    description: >-
      Grids of scenarios: grid -> {dotted.key: [values]}, expanded into the product of the
      values; a point is named <grid>_<dotted.key>=<value> for every key with more than one
      value (numbers as format(v, "g")), so the name says its values. An empty grid (no keys,
      or a key without values) is refused, and so are two scenarios of one name.
    propertyNames: {pattern: "^[A-Za-z0-9_.=+-]+$"}
    additionalProperties:
      type: object
      additionalProperties:
        type: array
        items: {type: [number, string, boolean]}
    default:
      uniform:
        damping.method: [uniform]
        damping.ratio: [0.001, 0.002, 0.005, 0.01]
        control.effort_weight: [1.0e-8, 3.0e-8, 1.0e-7]
        reduction.error_bound.grid_points: [16000]
      rayleigh:
        control.effort_weight: [1.0e-8, 3.0e-8]
      error_bound:
        reduction.error_bound.kind: [paper, static_corrected]
      paper_method:
        control.robust.multiplier: [scalar]
        reduction.error_bound.kind: [fitted, paper]

  scenario_defaults:
    type: object
    description: >-
      A nested partial configuration applied under every scenario's own overrides (not to the
      paper case), to keep scenarios cheap: by default each scenario designs controllers at
      control.n_reference only, with fewer Monte Carlo samples than the paper case.
    default:
      control: {n_values: [2.0], on_infeasible: record}
      montecarlo: {samples: 200, material_samples: 40}
