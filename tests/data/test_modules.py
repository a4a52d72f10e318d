"""Every data module offers its data set's options under the data set's names and defaults, plus the frame
options declared once on the base, and the CLI sees all of them."""

from __future__ import annotations

import inspect

import pytest
from jsonargparse import ArgumentParser

from mute_slam import data
from mute_slam.data import FrameDataModule, FrameDataset

PAIRS = [
    (data.SyntheticDataModule, data.SyntheticDataset),
    (data.ReplicaDataModule, data.ReplicaDataset),
    (data.ScanNetDataModule, data.ScanNetDataset),
    (data.TUMDataModule, data.TUMDataset),
    (data.ApartmentDataModule, data.ApartmentDataset),
    (data.SevenScenesDataModule, data.SevenScenesDataset),
    (data.FolderDataModule, data.FolderDataset),
    (data.RosbagDataModule, data.RosbagDataset),
]


def _parameters(cls) -> dict[str, inspect.Parameter]:
    return {name: p for name, p in inspect.signature(cls.__init__).parameters.items()
            if name != "self" and p.kind not in (p.VAR_KEYWORD, p.VAR_POSITIONAL)}


def test_frame_options_are_declared_once_with_the_datasets_defaults():
    base, dataset = _parameters(FrameDataModule), _parameters(FrameDataset)
    assert set(dataset) == {"max_frames", "stride", "resize", "crop_edge"}
    assert set(base) == set(dataset) | {"realtime", "fps"}  # the stream's options: how frames are served
    assert all(base[name].default == dataset[name].default for name in dataset)


@pytest.mark.parametrize(("module", "dataset"), PAIRS, ids=[m.__name__ for m, _ in PAIRS])
def test_module_options_are_its_datasets(module, dataset):
    own, theirs = _parameters(module), _parameters(dataset)
    assert not set(own) & set(_parameters(FrameDataModule))  # frame options come from the base only
    for name, parameter in own.items():
        assert name in theirs, f"{module.__name__}.{name} is not an option of {dataset.__name__}"
        if theirs[name].default is not inspect.Parameter.empty:
            assert parameter.default == theirs[name].default, name


@pytest.mark.parametrize("module", [m for m, _ in PAIRS], ids=[m.__name__ for m, _ in PAIRS])
def test_the_cli_sees_the_frame_options_of_every_module(module):
    parser = ArgumentParser(exit_on_error=False)
    parser.add_subclass_arguments(FrameDataModule, "data")
    config = parser.parse_args(["--data", f"{module.__module__}.{module.__name__}", "--data.max_frames", "3",
                                "--data.stride", "2", "--data.crop_edge", "4"])
    built = parser.instantiate_classes(config).data
    assert built.frame_options == {"stride": 2, "max_frames": 3, "resize": None, "crop_edge": 4}
