# Software of every rule for `--software-deployment-method conda`: the sabp package of this
# repository with its pinned dependencies (pyproject.toml). Not needed when sabp is installed.
channels:
  - conda-forge
dependencies:
  - python=3.11
  - pip
  - pip:
      - -e ../..
