"""Robustness of closed loops: Monte Carlo sampling and structured-singular-value margins.

Modules
-------
montecarlo  sampled modal and material perturbations, batched closed-loop evaluation
mu          certified upper bounds of the structured singular value
cones       the cones of mu's scaling LMIs as Clarabel takes them
axis        a mu bound proven on the whole frequency axis (interval certificates)
margins     guaranteed stability margins and destabilising searches
"""
