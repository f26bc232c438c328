"""The paper's figures (Figs. 3-6) and diagnostic plots, from tidy DataFrames.

Every figure has a ``draw_*`` function that returns the matplotlib Figure and a ``plot_*``
function that writes it as ``<out_stem>.png`` and ``<out_stem>.pdf`` (atomically,
:func:`sabp.plots.output.save`) and returns the two paths. Inputs are tidy tables with the
key columns ``omega`` (units of pi), ``pe_train``, ``seed``, ``pe_sim``, ``a_p`` (floats, inf
allowed) and possibly ``noise_scaling``; where several seeds are present the plots show the
mean over seeds with the 95 % Student-t interval of that mean (a band, or error bars). Missing
subsets are drawn as a panel with a note (``style.no_data``, a text of gid
``style.NO_DATA``), so a small test configuration still draws every figure. No network, no
LaTeX: matplotlib's Agg backend and mathtext only. Settings: :data:`DEFAULT_SETTINGS`.

Modules, one concern each: ``style`` (settings, rc, colours, labels, the no-data marker,
curves of a mean over seeds), ``query`` (the table queries), ``output`` (writing a figure),
and the layouts: ``barrier`` (Fig. 3 and the barrier panels), ``arrival`` (Figs. 4-6),
``training`` (training curves, optimality, learners), ``studies`` (ESM vs omega, noise
scaling, phase diagram, readings, noise-aware optimum).
"""

import matplotlib

matplotlib.use("Agg")  # before any pyplot: every module of the package is imported after this

from sabp.plots.arrival import draw_fig4, draw_fig5, draw_fig6, plot_fig4, plot_fig5, plot_fig6
from sabp.plots.barrier import draw_trajectories, plot_trajectories, snapshot_time
from sabp.plots.output import save
from sabp.plots.studies import (
    NOISE_OPTIMUM_CONTROLLERS,
    draw_claim6_dp,
    draw_esm_vs_omega,
    draw_noise_optimum,
    draw_noise_scaling,
    draw_phase_diagram,
    draw_readings,
    plot_claim6_dp,
    plot_esm_vs_omega,
    plot_noise_optimum,
    plot_noise_scaling,
    plot_phase_diagram,
    plot_readings,
)
from sabp.plots.style import DEFAULT_SETTINGS, NO_DATA, fmt_omega, fmt_value, has_no_data
from sabp.plots.training import (
    TRAINING_METRICS,
    draw_learners,
    draw_optimality,
    draw_training_curves,
    plot_learners,
    plot_optimality,
    plot_training_curves,
)

__all__ = [
    "DEFAULT_SETTINGS",
    "NOISE_OPTIMUM_CONTROLLERS",
    "NO_DATA",
    "TRAINING_METRICS",
    "draw_claim6_dp",
    "draw_esm_vs_omega",
    "draw_fig4",
    "draw_fig5",
    "draw_fig6",
    "draw_learners",
    "draw_noise_optimum",
    "draw_noise_scaling",
    "draw_optimality",
    "draw_phase_diagram",
    "draw_readings",
    "draw_trajectories",
    "draw_training_curves",
    "fmt_omega",
    "fmt_value",
    "has_no_data",
    "plot_claim6_dp",
    "plot_esm_vs_omega",
    "plot_fig4",
    "plot_fig5",
    "plot_fig6",
    "plot_learners",
    "plot_noise_optimum",
    "plot_noise_scaling",
    "plot_optimality",
    "plot_phase_diagram",
    "plot_readings",
    "plot_trajectories",
    "plot_training_curves",
    "save",
    "snapshot_time",
]
