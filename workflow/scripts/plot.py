"""Snakemake script of the plot rules: the registry entry of the rule (workflow/figures.yaml)
draws the figure from the rule's inputs (sabp.plots.draw)."""
from pathlib import Path

from sabp.figures import figure_of_rule, load_registry
from sabp.io import script_log
from sabp.plots.draw import plot_settings

snakemake = globals()["snakemake"]
script_log(snakemake.log[0])

registry = Path(snakemake.scriptdir).parent / "figures.yaml"
figure = figure_of_rule(load_registry(registry), snakemake.rule)
figure.draw_function()(snakemake.input, snakemake.params,
                       plot_settings(snakemake.params.settings),
                       str(Path(snakemake.output.png).with_suffix("")), snakemake.output)
