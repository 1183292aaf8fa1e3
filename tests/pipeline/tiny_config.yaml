# The tiny case of the workflow tests, and an overlay for a small run of your own:
#   snakemake --cores 2 --configfile tests/pipeline/tiny_config.yaml
# (merged onto config/config.yaml as every overlay is; `piezofgm check-config
# config/config.yaml tests/pipeline/tiny_config.yaml` prints what it builds).
# The smallest sets of n the consistency checks allow, few samples, short
# horizons and coarse grids: the paper case and two tiny scenarios.
modal:
  n_values: [0.0, 2.0]
  shape_points: 41
table1:
  n_values: [0.0]
sweep:
  points: 4
simulation:
  t_end: 20.0
  dt: 0.05
  w_points: 300
control:
  n_values: [2.0]
  n_reference: 2.0
  robust:
    samples: 20
montecarlo:
  samples: 20
  material_samples: 4
  margin:
    grid_points: 15
    search_samples: 20
figures:
  dpi: 60
  fig3_n: 2.0
  fig4_n: [2.0]
  fig8_n: [2.0]
  fig10_n: [2.0]
# Two tiny scenarios: uniform_low reads the damping (uniform 1 %: below the Rayleigh
# default's on every mode above the second) and the effort weight (1e-8)
# otherwise; same overrides keys with the values they already have (its artifacts equal the paper
# case's in data). study.scenarios selects them alone: as an overlay, the default study's grids
# stay in the merged configuration but are not built, and the two scenarios keep config.yaml's
# scenario_defaults.montecarlo (200 samples, 40 material samples); the workflow tests replace the
# scenario sections instead (tests/pipeline/conftest.py), so their scenarios inherit the sizes above.
study:
  scenarios: [uniform_low, same]
scenario_defaults:
  control: {n_values: [2.0], on_infeasible: record}
scenarios:
  uniform_low:
    damping: {method: uniform, ratio: 0.01}   # its robust design succeeds at the first search (0.5 %: after three)
    control: {effort_weight: 1.0e-8}
  same:
    damping: {method: modal_ratios}
    control: {effort_weight: 1.0e-7}
