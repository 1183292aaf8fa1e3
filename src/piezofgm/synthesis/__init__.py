"""Controller synthesis: LMI H-infinity (nominal and robust), DGKF, LQR, verification.

Modules
-------
nominal       :func:`hinfsyn_lmi`, nominal H-infinity synthesis by LMIs (back-off,
              bisection fallback, Riccati refinement of singular problems)
robust        :func:`robust_hinfsyn_lmi`, robust synthesis against structured
              uncertainty (S-procedure multipliers: grid and golden section, or
              D-K iteration)
verification  the one verification path of every synthesis route
              (:func:`~piezofgm.synthesis.verification.verify_controller`,
              :class:`VerifiedController`), the scaled small-gain certificate,
              robust stability on uncertainty samples, checks on the full-order model
lmis          the bounded-real-lemma LMI, the scaled problem data, the controller
              reconstruction and the back-off shared by the LMI routes; every solve
              counted by status, an inaccurate level used only if its LMI holds
obstruction   checked proofs that no robust controller exists for the S-procedure
              formulation (Parrott's bound; per-block dual certificates)
multipliers   the multiplier (D) step of the D-K iteration
scaling       scaling of the plant and balancing of the controller realisation
checks        argument checks, solver options, :class:`SynthesisError`
dgkf          two-Riccati (DGKF) conditions and the central controller
lqr           LQR and LQG designs on the modal model

Inside the package a module imports only those before it in the order
``checks`` < ``scaling`` < ``verification`` < ``dgkf`` < ``obstruction`` <
``lmis`` < ``multipliers`` < ``nominal``, ``robust`` (``dgkf`` and ``lqr``
import none of them). The public names
(:func:`hinfsyn_lmi`, :func:`robust_hinfsyn_lmi`, their array forms
:func:`hinfsyn_lmi_data` and :func:`robust_hinfsyn_lmi_data`, :class:`SynthesisError`,
:class:`VerifiedController`) are loaded lazily.
"""

from __future__ import annotations

from typing import TYPE_CHECKING

if TYPE_CHECKING:  # the lazy names, for type checkers and for static import closures
    from piezofgm.synthesis.checks import SynthesisError
    from piezofgm.synthesis.nominal import hinfsyn_lmi, hinfsyn_lmi_data
    from piezofgm.synthesis.robust import robust_hinfsyn_lmi, robust_hinfsyn_lmi_data
    from piezofgm.synthesis.verification import VerifiedController

_LAZY = {
    "hinfsyn_lmi": ("piezofgm.synthesis.nominal", "hinfsyn_lmi"),
    "hinfsyn_lmi_data": ("piezofgm.synthesis.nominal", "hinfsyn_lmi_data"),
    "robust_hinfsyn_lmi": ("piezofgm.synthesis.robust", "robust_hinfsyn_lmi"),
    "robust_hinfsyn_lmi_data": ("piezofgm.synthesis.robust", "robust_hinfsyn_lmi_data"),
    "SynthesisError": ("piezofgm.synthesis.checks", "SynthesisError"),
    "VerifiedController": ("piezofgm.synthesis.verification", "VerifiedController"),
}

__all__ = sorted(_LAZY)


def __getattr__(name: str):
    if name in _LAZY:
        import importlib

        module, attr = _LAZY[name]
        return getattr(importlib.import_module(module), attr)
    raise AttributeError(f"module 'piezofgm.synthesis' has no attribute {name!r}")


def __dir__() -> list[str]:
    return sorted(set(globals()) | set(__all__))
