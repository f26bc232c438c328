"""Pure helpers of the Snakemake workflow: expand the studies of a config into jobs, build paths.

The workflow's face (``import sabp.workflow_grid as wg`` in the Snakefile, the rules and the
scripts); each name has its home in one module, from the bottom up:

- ``values``: ConfigError, settings in one key order, the number a path key stands for;
- ``axes``: the parameter axes a study varies (fields of physics and training);
- ``keys``: the keys of the jobs and the wildcard patterns of their paths;
- ``paths``: output paths, and keys read back from wildcards, paths and metadata;
- ``expand``: the studies of a config expanded into keys;
- ``tables``: result tables read with their keys as columns (pandas, imported when called).

The checks of a config before any job are ``sabp.config``'s (above the claims and the DP,
whose settings they check).

The package's own modules import the module that is a name's home, not this face. The layout
is documented in docs/workflow.md.
"""

from sabp.workflow_grid.axes import *  # noqa: F403
from sabp.workflow_grid.expand import *  # noqa: F403
from sabp.workflow_grid.keys import *  # noqa: F403
from sabp.workflow_grid.paths import *  # noqa: F403
from sabp.workflow_grid.tables import *  # noqa: F403
from sabp.workflow_grid.values import *  # noqa: F403
