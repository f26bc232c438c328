"""Every shipped config passes the checks the Snakefile runs before any job (the schema with
its defaults, then sabp.config.check_config), and expands to its grid."""

from pathlib import Path

import pytest

import sabp.config as sabp_config
import sabp.workflow_grid as wg
from tests.conftest import effective_config

CONFIG = Path(__file__).resolve().parents[1] / "config"
SHIPPED = sorted(p.name for p in CONFIG.glob("*.yaml") if p.name != "schema.yaml")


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
