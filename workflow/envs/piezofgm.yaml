# Software environment of every rule, for `snakemake --software-deployment-method conda`.
# The default installation is pip (`make reproduce`); this file gives conda users
# the same stack: Python 3.11 and the piezofgm package with its dependencies
# (pyproject.toml), installed from the repository root.
channels:
  - conda-forge
  - nodefaults
dependencies:
  - python=3.11
  - pip
  - numpy>=1.26
  - scipy>=1.11
  - xarray>=2024.1
  - netcdf4>=1.6
  - matplotlib-base>=3.8
  - pyyaml>=6
  - jsonschema>=4.20
  - pip:
      - cvxpy>=1.5
      - clarabel>=0.9
      - control>=0.10
      - -e ../..
