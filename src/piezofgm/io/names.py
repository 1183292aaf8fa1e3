"""Names, units and long names of the NetCDF variables that pass between stages.

One artifact, one namespace class: what the stage writing an artifact puts in
it and what the stages reading it look up are the same constants. Each
constant is a :class:`Var`, a ``str`` (so ``ds[ClosedLoop.Y_IMPULSE]`` works)
that also carries the CF ``units`` and ``long_name`` the writer stores.

Artifacts (under the results directory) and their readers:

===================  ==============================  ==========================================
namespace            artifact                        read by
===================  ==============================  ==========================================
:class:`Modal`       ``modal/modal_n<n>.nc``         reduction, synthesis, closedloop, lqr,
                                                     montecarlo, margins, table1, Figs. 3-4
:class:`Sweep`       ``modal/sweep.nc``              Fig. 2
:class:`Reduction`   ``reduction/reduction_n<n>.nc``  synthesis, margins, control claims, Fig. 7
:class:`Synthesis`   ``synthesis/<kind>_n<n>.nc``    closedloop, lqr, montecarlo, margins
:class:`ClosedLoop`  ``closedloop/closedloop_n<n>.nc``  control claims, tables, Figs. 5, 6, 8-10
:class:`Lqr`         ``lqr/lqr_n<n>.nc``             montecarlo, margins, tables, Figs. 11-12
:class:`MonteCarlo`  ``montecarlo/montecarlo_n<n>.nc``  margins, tables, Fig. 8
:class:`Margins`     ``margins/margins_n<n>.nc``     tables
:class:`Stability`   ``stability/stability_n<n>.nc``  Fig. stability_boundary
===================  ==============================  ==========================================

The modal artifact's own variables (``frequency_hz``, ``mode_shape``, ...)
are written and read by the modal data type (:mod:`piezofgm.beam.modal`);
:class:`Modal` names what the modal stage adds to them. State spaces are
stored under a prefix (:func:`piezofgm.models.statespace.statespace_to_dataset`);
the prefixes are constants here too.
"""

from __future__ import annotations

from typing import Any

import numpy as np

__all__ = [
    "Var",
    "Modal",
    "Sweep",
    "Reduction",
    "Synthesis",
    "ClosedLoop",
    "Lqr",
    "MonteCarlo",
    "Margins",
    "Stability",
]


class Var(str):
    """A variable name with its CF ``units`` and ``long_name``.

    Parameters
    ----------
    name : str
        The NetCDF variable (or coordinate) name.
    units, long_name : str
        The CF attributes stored with it.

    Examples
    --------
    >>> v = Var("peak_y", "m", "peak |y| of the impulse response")
    >>> v == "peak_y", v.units
    (True, 'm')
    >>> v.variable(("controller",), [1e-3, 2e-4])[2]
    {'units': 'm', 'long_name': 'peak |y| of the impulse response'}
    """

    units: str
    long_name: str

    def __new__(cls, name: str, units: str, long_name: str) -> "Var":
        obj = super().__new__(cls, name)
        obj.units = units
        obj.long_name = long_name
        return obj

    def __reduce__(self):
        return (Var, (str(self), self.units, self.long_name))

    @property
    def name(self) -> str:
        """The name as a plain ``str``."""
        return str.__str__(self)

    def attrs(self, **extra: Any) -> dict[str, Any]:
        """``{"units": ..., "long_name": ..., **extra}``."""
        return {"units": self.units, "long_name": self.long_name, **extra}

    def variable(self, dims, data, **extra: Any) -> tuple:
        """An xarray variable tuple ``(dims, data, attrs)`` of this name's attributes."""
        return (dims, np.asarray(data), self.attrs(**extra))

    def coord(self, data, **extra: Any) -> tuple:
        """A dimension coordinate tuple ``(name, data, attrs)`` (the dimension is the name)."""
        return (self.name, np.asarray(data), self.attrs(**extra))

    def with_long_name(self, long_name: str) -> "Var":
        """The same name and units with another long name."""
        return Var(self.name, self.units, long_name)


# Coordinates shared by several artifacts (same meaning, same attributes).
N = Var("n", "1", "volume-fraction index")
TIME = Var("time", "s", "time after the impulse")
OMEGA_MODES = Var("omega_modes", "rad/s", "natural frequencies of the full model")
REDUCTION_MODES = Var("reduction_modes", "1", "modes kept in the reduced model")
CONTROLLER_KINDS = ("nominal", "robust")
"""The two H-infinity designs (file names ``synthesis/<kind>_n<n>.nc``)."""


class Modal:
    """What the modal stage adds to the modal data type's dataset: the beam without piezo layers."""

    MODE_NOPIEZO = Var("mode_nopiezo", "1", "flexural mode number (no piezo)")
    FREQUENCY_HZ_NOPIEZO = Var("frequency_hz_nopiezo", "Hz", "natural frequency without piezo layers")
    MODE_SHAPE_NOPIEZO = Var("mode_shape_nopiezo", "kg-1/2",
                             "mass-normalised mode shape without piezo layers")
    DAMPING_RATIO_NOPIEZO = Var("damping_ratio_nopiezo", "1", "Rayleigh damping ratio without piezo layers")
    AXIAL_MODE_NOPIEZO = Var("axial_mode_nopiezo", "1", "axial mode number (no piezo)")
    AXIAL_FREQUENCY_HZ_NOPIEZO = Var("axial_frequency_hz_nopiezo", "Hz",
                                     "axial natural frequency without piezo")
    X = "x"
    """Axial-coordinate dimension of the mode shapes (written by the modal data type)."""


class Sweep:
    """The Fig. 2 sweep: first frequencies against n."""

    FREQUENCY_HZ = Var("frequency_hz", "Hz", "natural frequency of the flexural mode")
    PIEZO = Var("piezo", "1", "piezo layers included (1) or not (0)")
    MODE = Var("mode", "1", "flexural mode number")
    N = N


class Reduction:
    """Full and reduced models, the uncertain LFT model and the truncation weight e(s)."""

    CHANNELS = ("y", "v_s")
    FULL_MODEL = "G_full"
    """State-space prefix of the full-order model."""
    REDUCED_MODEL = "G_red"
    """State-space prefix of the reduced (design) model."""
    UNCERTAIN_MODEL = "M"
    """Prefix of the uncertain LFT model (:func:`piezofgm.models.lft.uncertain_model_to_dataset`)."""
    R_OMEGA_ATTR = "r_omega"
    """Attribute of ``M_A``: the relative frequency range of the uncertain model."""
    R_ZETA_ATTR = "r_zeta"
    """Attribute of ``M_A``: the relative damping range of the uncertain model."""

    G_FULL_MAG = Var("G_full_mag", "m/V | V/V", "|G_full| from actuator voltage to y (m/V) and v_s (V/V)")
    G_RED_MAG = Var("G_red_mag", "m/V | V/V", "|G_red| from actuator voltage to y (m/V) and v_s (V/V)")
    G_FULL_YF_MAG = Var("G_full_yf_mag", "m/N", "|G_full| from f to y")
    G_RED_YF_MAG = Var("G_red_yf_mag", "m/N", "|G_red| from f to y")
    ERROR_MAG = Var("error_mag", "m/V | V/V", "|G_full - G_red| from actuator voltage")
    E_MAG = Var("e_mag", "m/V | V/V", "|e(jw)| of the truncation weight of the uncertain model "
                "(error_bound_kind: fitted, paper or static_corrected)")
    E_RATIO = Var("e_ratio", "1", "|e| / |G_full - G_red| on the fit grid")
    E_GAIN = Var("e_gain", "m/V | V/V",
                 "high-frequency gain k of e(s) = k s^2/(s^2 + 2 zeta_e w_e s + w_e^2)")
    E_OMEGA = Var("e_omega", "rad/s", "corner frequency w_e of e(s)")
    E_ZETA = Var("e_zeta", "1", "damping ratio zeta_e of e(s)")
    E_MIN_RATIO = Var("e_min_ratio", "1", "min over the fit grid of |e| / |G_full - G_red|")
    E_MIN_RATIO_VERIFICATION = Var("e_min_ratio_verification", "1",
                                   "min of |e| / |G_full - G_red| on the 4x denser grid "
                                   "plus the truncated modal frequencies")
    E_LOG_OVERBOUND = Var("e_log_overbound", "decade",
                          "mean over log frequency of log10(|e| / |G_full - G_red|)")
    E_BINDING_FREQUENCY = Var("e_binding_frequency", "rad/s", "grid frequency where |e| / |error| is smallest")
    STATIC_RESIDUAL = Var("static_residual", "m/V | V/V",
                          "static gain of the truncated modes from V (G_full(0) - G_red(0) of the plain "
                          "truncation; a high-pass e(s) does not bound it; carried by static_feedthrough "
                          "under error_bound_kind = static_corrected)")
    ERROR_BOUND_KIND_ATTR = "error_bound_kind"
    """Global attribute: ``reduction.error_bound.kind`` (fitted, paper, static_corrected)."""
    PAPER_SCALE_ATTR = "paper_channel_scaling"
    """Global attribute: the rule that scales the paper's e(s) to each channel (text)."""
    STATIC_FEEDTHROUGH = Var("static_feedthrough", "m/V | m/N | V/V | V/N",
                             "feedthrough D added to G_red (and the uncertain model M): the dropped modes' "
                             "static gain under error_bound_kind = static_corrected, 0 otherwise")
    PAPER_SCALE = Var("paper_e_scale", "1 | V/m",
                      "factor of the paper's e(s) per channel: 1 for V -> y, |static_residual(v_s)| / "
                      "|static_residual(y)| for V -> v_s")
    BOUND_HOLDS = Var("bound_holds", "1",
                      "1 if the e(s) of the uncertain model bounds |G_full - G_red| at every frequency "
                      "of the verification grid (fit grid 4x denser plus the truncated modal frequencies)")
    BOUND_HOLDS_ABOVE_BAND = Var("bound_holds_above_band", "1",
                                 "1 if the e(s) of the uncertain model bounds |G_full - G_red| at every "
                                 "verification-grid frequency >= bound_band_edge")
    BOUND_MIN_RATIO_ABOVE_BAND = Var("bound_min_ratio_above_band", "1",
                                     "min of |e| / |G_full - G_red| on the verification grid at "
                                     "frequencies >= bound_band_edge")
    BOUND_BAND_EDGE = Var("bound_band_edge", "rad/s",
                          "edge of the kept band: error_bound.above_band_factor x the highest kept "
                          "mode's frequency")
    INPUT = Var("input", "1", "input of the feedthrough (actuator voltage V, tip force f)")
    MARGIN = Var("margin", "1", "required |e| / |error| on the grid")
    PAPER_E_MAG = Var("paper_e_mag", "m/V", "|e(jw)| of the paper's Eq. (46)")
    PAPER_E_RATIO = Var("paper_e_ratio", "1", "paper's |e| / |G_full - G_red| in the channel V -> y")
    PAPER_E_MIN_RATIO = Var("paper_e_min_ratio", "1",
                            "min over the grid of the paper's |e| / |G_full - G_red| (V -> y)")
    PAPER_E_BOUNDS_FROM = Var("paper_e_bounds_from", "rad/s",
                              "lowest frequency above which the paper's e(s) bounds the V -> y "
                              "error on the grid (nan: nowhere up to the grid end)")
    OMEGA_MODES = OMEGA_MODES
    REDUCTION_MODES = REDUCTION_MODES
    N = N
    OMEGA = Var("omega", "rad/s", "frequency of the fit grid")
    CHANNEL = Var("channel", "1", "output channel of the actuator-to-output error")
    MODE = Var("mode", "1", "mode number")


class Synthesis:
    """An H-infinity controller (nominal or robust) and its certificates."""

    CONTROLLER = "K"
    """State-space prefix of the controller."""
    KIND_ATTR = "kind"
    """Global attribute: ``nominal`` or ``robust``."""
    FEASIBLE = Var("feasible", "1", "a verified controller was found (1), or the design is infeasible (0: "
                                    "control.on_infeasible record; no controller in the artifact)")
    REASON = Var("reason", "1", "why no controller was found (empty when feasible)")
    N = N


class ClosedLoop:
    """Open- and closed-loop responses of the reduced and full models."""

    MODELS = ("reduced", "full")
    CONTROLLERS = ("open_loop", "nominal", "robust")

    Y_IMPULSE = Var("y_impulse", "m",
                    "tip deflection after the impulse of the tip force (NaN after divergence)")
    V_IMPULSE = Var("V_impulse", "V",
                    "actuator voltage after the impulse of the tip force (NaN after divergence)")
    T_FY_MAG = Var("T_fy_mag", "m/N", "|T(jw)| from tip force f to y")
    T_FV_MAG = Var("T_fV_mag", "V/N", "|T(jw)| from tip force f to the actuator voltage")
    BAND_PEAK = Var("band_peak", "m/N",
                    "peak of |T_fy| in the band of each FE mode (geometric-mean band edges)")
    BAND_PEAK_RATIO = Var("band_peak_ratio", "1",
                          "band peak of |T_fy| relative to the open loop of the same model")
    T_FY_AT_MODES = Var("T_fy_at_modes", "m/N", "|T_fy| at the FE natural frequencies")
    SPECTRAL_ABSCISSA = Var("spectral_abscissa", "1/s", "largest real part of the poles")
    STABLE = Var("stable", "1", "closed loop stable (1) or not (0)")
    DESIGNED = Var("designed", "1", "the controller exists (1), or its synthesis record holds none (0: its "
                                    "responses are NaN)")
    DIVERGENCE_TIME = Var("divergence_time", "s",
                          "time from which an unstable response is cut (nan: not cut)")
    PEAK_Y = Var("peak_y", "m", "peak |y| of the impulse response")
    PEAK_V = Var("peak_V", "V", "peak |V| of the impulse response")
    SETTLING_TIME = Var("settling_time", "s",
                        "last time |y| exceeds settling_band x peak |y| (inf: not settled/unstable)")
    OMEGA_MODES = OMEGA_MODES
    IMPULSE = Var("impulse", "N s", "impulse of the tip force")
    SETTLING_BAND = Var("settling_band", "1", "relative settling band")
    REDUCTION_MODES = REDUCTION_MODES.with_long_name("modes of the reduced (design) model")
    N = N
    MODEL = Var("model", "1", "beam model")
    CONTROLLER = Var("controller", "1", "controller (open_loop: none)")
    TIME = TIME
    OMEGA = Var("omega", "rad/s", "frequency")
    MODE = Var("mode", "1", "FE flexural mode number")


class Lqr:
    """LQR/LQG designs matched to the robust controller, and their full-order responses."""

    LQG_PREFIX = "Klqg_"
    """State-space prefix of the LQG controller of weight label ``<label>``: ``Klqg_<label>``."""
    ROBUST = "robust"
    """First entry of :attr:`CONTROLLER_ALL`: the robust H-infinity controller."""

    R = Var("R", "1/V^2", "LQR input weight")
    MATCHED = Var("matched", "1", "weight found by matching the robust controller (1) or given (0)")
    GAIN = Var("gain", "V per state unit", "LQR gain K of V = -K x_r on [eta_1, eta_1_dot, ...]")
    RESPONSE_Y = Var("response_y", "m", "tip deflection impulse response on the full-order model")
    RESPONSE_V = Var("response_V", "V", "actuator voltage impulse response on the full-order model")
    STABLE_FULL = Var("stable_full", "1", "stable on the full-order model (1/0)")
    SETTLING_TIME = Var("settling_time", "s", "settling time of the tip deflection (last exit of the band)")
    PEAK_Y = Var("peak_y", "m", "peak |y|")
    RMS_Y = Var("rms_y", "m", "RMS of y over the horizon")
    PEAK_V = Var("peak_V", "V", "peak |V|")
    RMS_V = Var("rms_V", "V", "RMS of V over the horizon")
    ROBUST_SETTLING_TIME = Var("robust_settling_time", "s",
                               "settling time of the robust controller (target of R_settling)")
    ROBUST_PEAK_V = Var("robust_peak_V", "V", "peak voltage of the robust controller (target of R_voltage)")
    COMMON_SETTLING_TIME = Var("common_settling_time", "s",
                               "settling time shared by every n (target of R_common; nan: not matched)")
    OPEN_LOOP_SETTLING_TIME = Var("open_loop_settling_time", "s",
                                  "settling time of the uncontrolled full model from its modal poles "
                                  "(limit of the LQR settling time as R -> inf)")
    IMPULSE = Var("impulse", "N s", "impulse of the tip force of the responses (loads.impulse, or computed "
                                    "by loads.impulse_match)")
    IMPULSE_MATCHED_TO = Var("impulse_matched_to", "1", "design whose peak voltage loads.impulse_match sets "
                                                        "(empty: loads.impulse)")
    N = N
    WEIGHT = Var("weight", "1", "LQR weight label")
    CONTROLLER = Var("controller", "1", "LQR / LQG design")
    CONTROLLER_ALL = Var("controller_all", "1", "controller (robust H-infinity first)")
    TIME = TIME
    REDUCED_STATE = Var("reduced_state", "1", "reduced modal state")


class MonteCarlo:
    """Monte Carlo robustness of the closed loops, at the modal and the material level.

    Per-level variables are named ``<level>_<key>``: :meth:`level` builds them.
    """

    LEVELS = ("modal", "material")
    STABLE = Var("stable", "1", "closed loop asymptotically stable (1/0)")
    STABLE_FRACTION = Var("stable_fraction", "1", "stable fraction")
    STABLE_CI_LOW = Var("stable_ci_low", "1", "lower Clopper-Pearson bound of the stable fraction")
    STABLE_CI_HIGH = Var("stable_ci_high", "1", "upper Clopper-Pearson bound of the stable fraction")
    ENVELOPE_Y = Var("envelope_y", "m", "min and max over the stable samples of the impulse response y "
                     "(tip deflection); NaN for a controller whose responses are not simulated")
    #: The (level, controllers) whose envelopes the stage simulates: those Fig. 8 draws.
    ENVELOPE_CONTROLLERS = {"modal": ("open_loop", "robust"), "material": ("robust",)}
    MODAL_BOX_SIZE = Var("modal_box_size", "1", "max |d| of the sample (the sample lies in the box of that size)")
    MATERIAL_REL_OMEGA = Var("material_rel_omega", "1",
                             "relative change of the reduced-mode frequencies of the material samples")
    MATERIAL_REL_ZETA = Var("material_rel_zeta", "1",
                            "relative change of the reduced-mode damping ratios of the material samples")
    MATERIAL_IN_BOX = Var("material_in_box", "1",
                          "material sample's reduced-mode parameters inside the design box (1/0)")
    R_OMEGA = Var("r_omega", "1", "relative range of the frequencies")
    R_ZETA = Var("r_zeta", "1", "relative range of the damping ratios")
    N = N
    CONTROLLER = Var("controller", "1",
                     "closed loop (open_loop: V = 0; lqr_*: state feedback, lqg_*: observer)")
    STATISTIC = Var("statistic", "1", "envelope statistic over the stable samples")
    TIME = TIME

    @staticmethod
    def level(level: str, var: Var) -> Var:
        """The variable ``var`` of one level: ``<level>_<var>``, long name ``<level> level: ...``.

        Examples
        --------
        >>> v = MonteCarlo.level("modal", MonteCarlo.STABLE_FRACTION)
        >>> str(v), v.long_name
        ('modal_stable_fraction', 'modal level: stable fraction')
        """
        if level not in MonteCarlo.LEVELS:
            raise ValueError(f"level must be one of {MonteCarlo.LEVELS}, got {level!r}")
        return Var(f"{level}_{var}", var.units, f"{level} level: {var.long_name}")


class Margins:
    """Robust stability margins (structured singular value)."""

    GUARANTEED_MARGIN = Var("guaranteed_margin", "1",
                            "guaranteed robust stability margin 1 / max mu (stable for max |d| below it)")
    DESTABILIZING_SCALE = Var("destabilizing_scale", "1",
                              "smallest max |d| of a destabilising perturbation found (upper bound of the "
                              "margin; inf: none up to the search limit)")
    MARGIN_GAP = Var("margin_gap", "1",
                     "destabilising scale / guaranteed margin (>= 1; how far the bound may be from the true margin)")
    LMI_STATUS = Var("lmi_status", "1", "Clarabel status of a D-G scaling LMI")
    LMI_SOLVES = Var("dg_lmi_solves", "1", "D-G scaling LMIs solved for the controller's margin, by solver status")
    N = N
    CONTROLLER = Var("controller", "1", "controller")
    BLOCK = Var("block", "1", "real uncertainty block")


class Stability:
    """The damping ratio of the higher modes below which each controller loses stability on the full model."""

    CRITICAL_RATIO = Var("critical_damping_ratio", "1",
                         "damping ratio of the modes above the design model below which the full-model loop is "
                         "unstable (0: stable down to ratio_low; nan: unstable up to ratio_high)")
    BRACKET_LOW = Var("bracket_low", "1", "largest ratio found unstable (final bisection bracket)")
    BRACKET_HIGH = Var("bracket_high", "1", "smallest ratio found stable above every unstable one")
    STABLE_AT_LOW = Var("stable_at_low", "1", "full-model loop stable at ratio_low (ratio -> 0+) (1/0)")
    STABLE_AT_HIGH = Var("stable_at_high", "1", "full-model loop stable at ratio_high (1/0)")
    STABLE_AT_DESIGN = Var("stable_at_design", "1",
                           "full-model loop stable with the modal artifact's own damping ratios (1/0)")
    MONOTONE = Var("monotone", "1", "the scanned stable ratios form one upper interval (1/0)")
    RATIO_LOW = Var("ratio_low", "1", "lower end of the bracket (stands for ratio -> 0+)")
    RATIO_HIGH = Var("ratio_high", "1", "upper end of the bracket")
    KEPT_MODES = Var("kept_modes", "1", "modes 1..kept_modes keep their damping (reduction.modes)")
    EFFORT_WEIGHT = Var("effort_weight", "m/V", "control.effort_weight of the H-infinity designs")
    N = N
    CONTROLLER = Var("controller", "1", "controller (nominal, robust, lqg_<weight label>)")
