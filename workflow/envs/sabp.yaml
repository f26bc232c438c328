# Software of every rule for `--software-deployment-method conda` (not needed when sabp is
# installed where Snakemake runs): this repository's sabp package with the `workflow` extra and
# its pinned dependencies (pyproject.toml), installed editable.
#
# The path. Snakemake copies this file into its conda folder (.snakemake/conda/<hash>.yaml, or
# the --conda-prefix folder) and conda runs pip on the copy, from that folder, so a relative
# path here would be read from the conda folder, not from this file's. Instead pip expands
# ${SABP_REPOSITORY} in a requirement line from the environment, and the Snakefile sets
# SABP_REPOSITORY to its own folder (this repository) before any environment is created,
# wherever the conda folder is. Without the Snakefile (`conda env create -f` by hand), set it
# yourself: SABP_REPOSITORY=/path/to/the/repository.
#
# Limitations. Snakemake names an environment by this file's content and the conda folder,
# not by the repository's path: two checkouts that share one --conda-prefix share one
# environment, and its editable install points at the checkout that created it (give each
# checkout its own prefix; the default, .snakemake/conda, is per checkout). pip cannot read a
# path with spaces in this line.
channels:
  - conda-forge
dependencies:
  - python=3.11
  - pip
  - pip:
      - -e ${SABP_REPOSITORY}[workflow]
