"""A run's config.yaml is read back by one reader: the submaps and keyframes sections reach the model's
policies (as on the CLI), and a missing or broken file is one clear error."""

from __future__ import annotations

import pytest
import yaml

from conftest import REPO
from mute_slam.errors import DataError
from mute_slam.run_config import instantiate, read_run_config


def test_policy_sections_reach_the_loop(tmp_path):
    config = yaml.safe_load((REPO / "configs" / "synthetic.yaml").read_text())
    config["submaps"] = {"threshold": 0.3, "expand": 2.0}
    config["keyframes"] = {"every": 3, "pixels": 100}
    config["data"]["init_args"]["root"] = str(tmp_path)
    path = tmp_path / "config.yaml"
    path.write_text(yaml.safe_dump(config))
    model, data = instantiate(read_run_config(path), with_data=False)
    assert data is None
    assert (model.slam_loop.allocation.threshold, model.slam_loop.allocation.expand) == (0.3, 2.0)
    assert (model.slam_loop.keyframing.every, model.slam_loop.keyframing.pixels) == (3, 100)
    assert model.slam_loop.mapping.config.iters == 20  # the model section too


def test_missing_or_broken_run_config_is_one_clear_error(tmp_path):
    with pytest.raises(DataError, match="run config not found"):
        read_run_config(tmp_path / "config.yaml")
    broken = tmp_path / "broken.yaml"
    broken.write_text("model: [unclosed\n")
    with pytest.raises(DataError, match="not valid YAML"):
        read_run_config(broken)
    broken.write_text("trainer: {}\n")
    with pytest.raises(DataError, match="no model section"):
        read_run_config(broken)
