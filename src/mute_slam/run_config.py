"""A run's saved ``config.yaml``: the one reader that rebuilds its model and data set (``mesh``, ``eval``).

The ``submaps:`` and ``keyframes:`` sections are the model's allocation and keyframing policies; the CLI
and this reader link them the same way (:func:`add_policy_arguments`).
"""

from __future__ import annotations

from pathlib import Path

import yaml

from mute_slam.errors import DataError


def add_policy_arguments(parser) -> None:
    """Top-level ``submaps:`` and ``keyframes:`` sections, handed to the model as its policies."""
    from mute_slam.keyframing import Keyframing
    from mute_slam.map.allocation import SubmapAllocation

    parser.add_class_arguments(SubmapAllocation, "submaps")
    parser.add_class_arguments(Keyframing, "keyframes")
    parser.link_arguments("submaps", "model.submaps", apply_on="instantiate")
    parser.link_arguments("keyframes", "model.keyframes", apply_on="instantiate")


def read_yaml(path: Path, missing: str):
    """A YAML file's content; ``missing`` is the error when there is no such file, a broken one names it."""
    if not path.is_file():
        raise DataError(missing)
    try:
        return yaml.safe_load(path.read_text())
    except yaml.YAMLError as error:
        raise DataError(f"{path}: not valid YAML ({str(error).splitlines()[0]})") from None


def read_run_config(path: Path) -> dict:
    """The sections of a run's ``config.yaml`` (DataError naming the file when it is missing or broken)."""
    config = read_yaml(path, f"run config not found: {path} (pass --config)")
    if not isinstance(config, dict) or "model" not in config:
        raise DataError(f"{path}: not a mute-slam run config (no model section)")
    return config


def instantiate(config: dict, with_data: bool = False):
    """(model, data module or None) built from the sections of :func:`read_run_config`."""
    built = _build(config, model=True, data=with_data)
    return built.model, built.get("data")


def instantiate_data(config: dict):
    """The data module alone, without building the model (``eval`` needs only the frames)."""
    return _build(config, model=False, data=True).data


def _build(config: dict, model: bool, data: bool):
    from jsonargparse import ArgumentParser

    import mute_slam.components  # noqa: F401 - short class names in the config resolve to imported classes
    from mute_slam.plugins import load_plugins

    load_plugins()
    parser = ArgumentParser(exit_on_error=False)
    sections = {}
    if model:
        from mute_slam.system import MuteSLAM

        parser.add_class_arguments(MuteSLAM, "model", fail_untyped=False)
        add_policy_arguments(parser)
        sections.update({key: config.get(key) or {} for key in ("model", "submaps", "keyframes")})
    if data:
        from mute_slam.data import FrameDataModule

        parser.add_subclass_arguments(FrameDataModule, "data")
        sections["data"] = config["data"]
    return parser.instantiate_classes(parser.parse_object(sections))
