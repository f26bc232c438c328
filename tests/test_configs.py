"""Every shipped config passes the checks the Snakefile runs before any job (the schema with
its defaults, then sabp.config.check_config), and expands to its grid."""

import copy
from pathlib import Path

import pytest
import yaml

import sabp.config as sabp_config
import sabp.workflow_grid as wg

CONFIG = Path(__file__).resolve().parents[1] / "config"
SHIPPED = sorted(p.name for p in CONFIG.glob("*.yaml") if p.name != "schema.yaml")


def _overlay(base: dict, extra: dict) -> dict:
    """Snakemake's --configfile overlay: nested mappings updated key by key."""
    out = copy.deepcopy(base)
    for key, value in extra.items():
        if isinstance(value, dict) and isinstance(out.get(key), dict):
            out[key] = _overlay(out[key], value)
        else:
            out[key] = value
    return out


def effective_config(name: str) -> dict:
    """A config as the Snakefile sees it: a file without `studies` overlays config.yaml."""
    cfg = yaml.safe_load((CONFIG / name).read_text())
    if "studies" not in cfg:
        cfg = _overlay(yaml.safe_load((CONFIG / "config.yaml").read_text()), cfg)
    return sabp_config.apply_seeds(sabp_config.coerce_numbers(cfg))


@pytest.mark.parametrize("name", SHIPPED)
def test_every_shipped_config_is_valid_and_expands(name):
    cfg = effective_config(name)
    schema = sabp_config.config_schema(CONFIG / "schema.yaml")
    sabp_config.check_config(cfg, lambda c: sabp_config.validate_config(c, schema))
    assert wg.run_keys(cfg) and wg.rollout_keys(cfg)


def test_the_readings_cells_hold_the_default_and_the_two_other_noise_readings():
    cfg = effective_config("readings.yaml")
    cells = cfg["studies"]["sorting"]["cells"]
    readings = [c.get("noise_reading") for c in cells if set(c) <= {"noise_reading"}]
    assert readings == [None, "paper", "rescaled"]  # None: the default, paper_rates
    assert {"heading_noise": "reset", "noise_reading": "paper"} in cells
    assert {cfg["studies"][s]["noise_scaling"] for s in
            ("stokes_sorting", "stokes_noisy_training")} == {"stokes"}
