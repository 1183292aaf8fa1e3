"""piezofgm: FGM beams with piezoelectric layers, modelling and robust control.

The chain of the reproduction of Xu, Li & Guo (2018), one subpackage per
link; a module imports only from its own link and the links before it::

    config < beam < models < synthesis < robustness < io, plotting < studies

Modules
-------
config                   schema, defaults, merging and validation of the configuration
config_file              reading configuration files (duplicate keys, syntax errors refused)
beam.materials           power-law FGM profiles and closed-form section integrals
beam.fe                  TSDT, FSDT, EBT beam elements, sparse assembly, boundary conditions
beam.eigen               the lowest modes of large models (sparse shift-invert) and the rule choosing it
beam.piezo               piezoelectric actuator and sensor layers
beam.case                the typed physical case (``BeamCase``) and Rayleigh damping
beam.modal               modal analysis, the modal data type, uncontrolled responses
models.statespace        modal state-space models and the generalized plants of the designs
models.storage           models as dataset variables (matrices, signal names, units, blocks)
models.uncertainty       the structure of the uncertainty closed on a model
models.lft               the uncertain modal model as a linear fractional transformation
models.interconnect      the one routine that closes a loop or an LFT (batched)
models.errorbound        the weight e(s) that bounds the truncated modes
models.hinfnorm          H-infinity norm of a state-space model
models.simulation        batched time and frequency responses
models.metrics           settling time, peaks, RMS
synthesis.nominal        nominal H-infinity synthesis by LMIs (``hinfsyn_lmi``)
synthesis.robust         robust synthesis against structured uncertainty (``robust_hinfsyn_lmi``)
synthesis.verification   the one verification path of every synthesis route
synthesis.lmis           the bounded-real-lemma LMI and the controller reconstruction
synthesis.obstruction    solver-free and dual proofs that no robust controller exists
synthesis.multipliers    the D step: S-procedure multipliers for a fixed closed loop
synthesis.scaling        scaling of the plant, balancing of the controller
synthesis.checks         argument checks, solver options, ``SynthesisError``
synthesis.dgkf           two-Riccati (DGKF) conditions and the central controller
synthesis.lqr            LQR and LQG designs on the modal model
robustness.montecarlo    sampled modal and material perturbations of the closed loops
robustness.mu            certified upper bounds of the structured singular value
robustness.cones         the cones of the D-G scaling LMIs, as Clarabel takes them
robustness.axis          a mu upper bound proven at every frequency (interval certificates)
robustness.margins       guaranteed stability margins and destabilising searches
io.artifacts             atomic writing of NetCDF, tables and figures with provenance
io.names                 names, units and long names of the variables passed between stages
io.closure               import closure and digest of the code a pipeline rule runs
io.logs                  the log of a stage job: messages, uncaught errors, solver warnings
plotting                 the figures (``modal``, ``control``, ``robustness``)
studies                  one function per pipeline stage; ``studies.checks`` holds the
                         pipeline's cross-key configuration rules
cli                      the ``piezofgm`` command line (``python -m piezofgm``)

The entry points below are imported lazily, so that ``import piezofgm``
(done by the workflow to find the library's files) costs nothing:
:func:`modal_analysis`, :func:`modal_state_space`, :func:`hinfsyn_lmi`,
:func:`robust_hinfsyn_lmi`, :func:`hinf_norm`, the configuration helpers and
the stage functions of :mod:`piezofgm.studies`.

Examples
--------
>>> import piezofgm
>>> res = piezofgm.modal_analysis({"beam": {"elements": 16}}, n=2.0)  # missing keys: paper case
>>> G = piezofgm.modal_state_space(res, modes=2)  # inputs V, f; outputs y, v_s
>>> G.ninputs, G.noutputs, G.nstates
(2, 2, 4)
"""

from __future__ import annotations

from piezofgm.studies import __all__ as _STUDIES  # names only: the package imports nothing

__version__ = "0.1.0"

_LAZY = {
    "modal_analysis": ("piezofgm.beam.modal", "modal_analysis"),
    "ModalData": ("piezofgm.beam.modal", "ModalData"),
    "ModalResult": ("piezofgm.beam.modal", "ModalResult"),
    "BeamCase": ("piezofgm.beam.case", "BeamCase"),
    "modal_state_space": ("piezofgm.models.statespace", "modal_state_space"),
    "hinf_norm": ("piezofgm.models.hinfnorm", "hinf_norm"),
    "hinfsyn_lmi": ("piezofgm.synthesis.nominal", "hinfsyn_lmi"),
    "robust_hinfsyn_lmi": ("piezofgm.synthesis.robust", "robust_hinfsyn_lmi"),
    "ConfigError": ("piezofgm.config", "ConfigError"),
    "resolve_config": ("piezofgm.config", "resolve_config"),
    "default_config": ("piezofgm.config", "default_config"),
    **{name: ("piezofgm.studies", name) for name in _STUDIES},
}

__all__ = sorted(_LAZY)


def __getattr__(name: str):
    if name in _LAZY:
        import importlib

        module, attr = _LAZY[name]
        return getattr(importlib.import_module(module), attr)
    raise AttributeError(f"module 'piezofgm' has no attribute {name!r}")


def __dir__() -> list[str]:
    return sorted(set(globals()) | set(__all__))
