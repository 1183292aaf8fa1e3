"""Models built on the modal data: state space, uncertainty, truncation bound, responses.

Modules
-------
interconnect the one routine that closes a loop or an LFT (batched)
statespace   modal state-space models and the generalized plants of the designs
storage      models as dataset variables (matrices, signal names, units)
uncertainty  the structure of the uncertainty closed on a model (UncertaintyStructure)
lft          the uncertain modal model as a linear fractional transformation
errorbound   the weighting e(s) that bounds the truncated modes
hinfnorm     H-infinity norm of a state-space model
simulation   batched time and frequency responses (arrays of samples)
metrics      settling time, peaks, RMS
"""
