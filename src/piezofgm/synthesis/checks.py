"""Argument checks, solver options and the error type of the LMI synthesis.

Internal module of :mod:`piezofgm.synthesis`: the public entry points
(:func:`~piezofgm.synthesis.hinfsyn_lmi`,
:func:`~piezofgm.synthesis.robust_hinfsyn_lmi`) validate their arguments
here, so that every message names the bad argument the same way.
"""

from __future__ import annotations

import math
from typing import Any, Sequence

import numpy as np

from piezofgm.models.hinfnorm import state_space_data

__all__ = [
    "CLARABEL_RETRY",
    "OUTCOMES",
    "SOLVED",
    "SynthesisError",
    "check_bool",
    "check_common",
    "check_float",
    "check_int",
    "plant_data",
    "solver_options",
]

#: cvxpy statuses whose solution is used (an inaccurate one only through a
#: verified controller)
SOLVED = ("optimal", "optimal_inaccurate")


#: What a synthesis without a controller found (:attr:`SynthesisError.outcome`):
#:
#: - ``infeasible``: proven, with a checked certificate that no controller exists
#:   for the formulation (:mod:`piezofgm.synthesis.obstruction`);
#: - ``solver_failure``: a solve failed or ended inaccurate without passing the
#:   residual check, and no controller was verified;
#: - ``not_verified``: controllers were rebuilt, none passed the verification;
#: - ``not_found``: every LMI solved, infeasible at each multiplier searched, but
#:   no proof covers all multipliers.
#:
#: Only ``infeasible`` says that no controller exists; the others leave it open.
OUTCOMES = ("infeasible", "solver_failure", "not_verified", "not_found")


class SynthesisError(RuntimeError):
    """Raised when a synthesis fails (infeasible LMI, solver trouble, or a
    controller that fails the a-posteriori verification).

    Parameters
    ----------
    message : str
        What failed.
    outcome : str, optional
        One of :data:`OUTCOMES` (default ``'solver_failure'``, the outcome that
        claims nothing).
    certificate : dict, optional
        The checked proof of an ``infeasible`` outcome
        (:meth:`~piezofgm.synthesis.obstruction.Obstruction.as_dict`).
    solve_counts : dict, optional
        Solves of the design by final status.
    """

    def __init__(self, message: str = "", *, outcome: str = "solver_failure",
                 certificate: dict[str, Any] | None = None, solve_counts: dict[str, int] | None = None):
        super().__init__(message)
        if outcome not in OUTCOMES:
            raise ValueError(f"outcome must be one of {OUTCOMES}, got {outcome!r}")
        if outcome == "infeasible" and not certificate:
            raise ValueError("an 'infeasible' outcome needs its certificate")
        self.outcome = outcome
        self.certificate = dict(certificate or {})
        self.solve_counts = dict(solve_counts or {})


def check_int(value: Any, name: str, low: int = 1) -> int:
    """``value`` as an int ``>= low``; TypeError / ValueError naming ``name`` otherwise."""
    if isinstance(value, bool) or not isinstance(value, (int, np.integer)):
        raise TypeError(f"{name} must be an integer, got {type(value).__name__}")
    if value < low:
        raise ValueError(f"{name} must be >= {low}, got {value}")
    return int(value)


def check_float(value: Any, name: str, low: float | None = None, high: float | None = None,
                low_open: bool = True) -> float:
    """``value`` as a finite float in ``(low, high]`` (``[low, high]`` if not ``low_open``).

    Raises
    ------
    TypeError
        If ``value`` is not a real number.
    ValueError
        If it is not finite or out of range (the message names ``name``).
    """
    if isinstance(value, bool) or not isinstance(value, (int, float, np.floating, np.integer)):
        raise TypeError(f"{name} must be a number, got {type(value).__name__}")
    value = float(value)
    if not math.isfinite(value):
        raise ValueError(f"{name} must be finite, got {value}")
    if low is not None and (value <= low if low_open else value < low):
        raise ValueError(f"{name} must be {'>' if low_open else '>='} {low}, got {value}")
    if high is not None and value > high:
        raise ValueError(f"{name} must be <= {high}, got {value}")
    return value


def check_bool(value: Any, name: str) -> bool:
    """``value`` as a bool; TypeError naming ``name`` otherwise."""
    if not isinstance(value, (bool, np.bool_)):
        raise TypeError(f"{name} must be a bool, got {type(value).__name__}")
    return bool(value)


#: Clarabel settings of the one retry after a solver failure (``NumericalError``,
#: ``InsufficientProgress``): ten times the default static regularisation of the
#: KKT system (1e-8). Badly scaled LMIs (a truncation weight of 1e-8 beside modal
#: terms of order 1) can stall the factorisation at the default, depending on the
#: solver release and the floating-point kernels of the machine; a solve that
#: succeeds at the default is never repeated, so its result is unchanged.
CLARABEL_RETRY = {"static_regularization_constant": 1e-7}


def solver_options(solver: str, options: dict[str, Any] | None) -> dict[str, Any]:
    """cvxpy ``solve`` keyword arguments: Clarabel single-threaded unless asked
    otherwise (the LMIs are small; its threads cost more than they gain, and
    pipeline jobs already run in parallel)."""
    if options is not None and not isinstance(options, dict):
        raise TypeError(f"solver_options must be a dict, got {type(options).__name__}")
    opts = dict(options or {})
    if str(solver).upper() == "CLARABEL":
        opts.setdefault("max_threads", 1)
    return opts


def plant_data(P: Any, nmeas: Any, ncon: Any) -> tuple[np.ndarray, np.ndarray, np.ndarray, np.ndarray, int, int]:
    """``(A, B, C, D, nmeas, ncon)`` of a generalized plant, checked.

    Raises
    ------
    TypeError, ValueError
        If ``P`` is not a continuous-time ``control.StateSpace`` with states,
        or ``nmeas`` / ``ncon`` leave no exogenous channel.
    """
    A, B, C, D = state_space_data(P, "P")
    nmeas = check_int(nmeas, "nmeas")
    ncon = check_int(ncon, "ncon")
    if nmeas >= C.shape[0]:
        raise ValueError(
            f"nmeas = {nmeas} must be smaller than the number of outputs of P ({C.shape[0]})"
        )
    if ncon >= B.shape[1]:
        raise ValueError(f"ncon = {ncon} must be smaller than the number of inputs of P ({B.shape[1]})")
    if A.shape[0] == 0:
        raise ValueError("P has no states; a static problem is not supported")
    return A, B, C, D, nmeas, ncon


def check_common(backoff: Any, retry_backoffs: Any, tol: Any, stability_margin: Any,
                 eps: Any) -> tuple[float, tuple[float, ...], float, float, float]:
    """The options shared by the nominal and the robust synthesis, checked:
    ``(backoff, retry_backoffs, tol, stability_margin, eps)``."""
    backoff = check_float(backoff, "backoff", low=1.0)
    if isinstance(retry_backoffs, (int, float)):
        retry_backoffs = (retry_backoffs,)
    retry = tuple(check_float(b, "retry_backoffs[i]", low=1.0) for b in _as_sequence(retry_backoffs))
    tol = check_float(tol, "tol", low=0.0, high=1.0)
    stability_margin = check_float(stability_margin, "stability_margin", low=0.0, low_open=False)
    eps = check_float(eps, "eps", low=0.0, high=1e-2)
    return backoff, retry, tol, stability_margin, eps


def _as_sequence(values: Any) -> Sequence:
    if isinstance(values, (str, bytes)) or not hasattr(values, "__iter__"):
        raise TypeError(f"retry_backoffs must be a sequence of numbers, got {type(values).__name__}")
    return tuple(values)
