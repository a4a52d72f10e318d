"""Every shipped config runs a few frames (on the synthetic scene or a sequence in its own layout)."""

from __future__ import annotations

import json

import pytest

from conftest import REPO
from mute_slam.cli import main
from mute_slam.data import SyntheticDataset
from mute_slam.synthetic.sequence import SequenceSpec, write_sequence
from tests.data.layouts import (write_apartment, write_folder, write_rosbag, write_scannet, write_seven_scenes,
                                write_tum_sequence)

TINY = ["--model.mapping.first_iters", "2", "--model.tracking.iters", "1", "--model.mapping.iters", "1"]
SYNTHETIC_TINY = ["--data.frames", "3", "--data.width", "48", "--data.height", "36"]  # + --data.root (cache)
# configs/realsense.yaml needs a camera in the same process: tests/data/test_realsense.py runs it on
# librealsense's software device.
LIVE = {"realsense.yaml"}
CONFIGS = sorted(name for p in (REPO / "configs").rglob("*.yaml")
                 if (name := p.relative_to(REPO / "configs").as_posix()) not in LIVE)


def _frames(tmp_path):
    data = SyntheticDataset("room", 3, 48, 36, root=tmp_path / "cache")
    return [data[i] for i in range(len(data))]


def _intrinsics(frames) -> list[str]:
    c = frames[0].camera
    return ["--data.intrinsics", f"[{c.fx}, {c.fy}, {c.cx}, {c.cy}]"]


# Each real-data config on a 3-frame fixture in its own layout (see tests/data/layouts.py).
LAYOUTS = {
    "tum.yaml": lambda tmp: ["--data.root", str(write_tum_sequence(tmp / "tum", f := _frames(tmp))),
                             *_intrinsics(f), "--data.distortion", "[]", "--data.resize", "null",
                             "--data.crop_edge", "2"],
    "scannet.yaml": lambda tmp: ["--data.root", str(write_scannet(tmp / "scannet", _frames(tmp))),
                                 "--data.crop_edge", "2"],
    "apartment.yaml": lambda tmp: ["--data.root", str(write_apartment(tmp / "apartment", f := _frames(tmp))),
                                   *_intrinsics(f)],
    "7scenes.yaml": lambda tmp: ["--data.root", str(write_seven_scenes(tmp / "seq-01", _frames(tmp)))],
    "folder.yaml": lambda tmp: ["--data.root", str(write_folder(tmp / "mine", _frames(tmp)))],
    "rosbag.yaml": lambda tmp: ["--data.root", str(write_rosbag(tmp / "seq.bag", _frames(tmp), depth="32FC1")),
                                "--data.pose_topic", "/groundtruth", "--data.resize", "null", "--data.crop_edge", "2"],
}


def _fit(args, tmp_path, capsys, monkeypatch):
    """The fit in this process (as the console script runs it, without the 6 s of imports per config)."""
    monkeypatch.chdir(tmp_path)
    code = main(["fit", *args, *TINY, "--trainer.logger.init_args.save_dir", str(tmp_path / "runs")])
    out, err = capsys.readouterr()
    assert code == 0, err[-3000:]
    folder = tmp_path / out.strip().splitlines()[-1].removeprefix("run folder: ")
    return json.loads((folder / "metrics.json").read_text())


@pytest.mark.parametrize("name", CONFIGS)
def test_config_runs(name, tmp_path, capsys, monkeypatch):
    if name.startswith("ablations/"):
        args = ["--config", str(REPO / "configs" / "synthetic.yaml"), "--config", str(REPO / "configs" / name),
                *SYNTHETIC_TINY, "--data.root", str(tmp_path / "cache")]
    elif name.startswith("synthetic"):
        args = ["--config", str(REPO / "configs" / name), *SYNTHETIC_TINY, "--data.root", str(tmp_path / "cache")]
    elif name == "replica.yaml":
        sequence = write_sequence(SequenceSpec("room", 3, 48, 36), tmp_path / "replica_room")
        args = ["--config", str(REPO / "configs" / name), "--data.root", str(sequence)]
    elif name in LAYOUTS:
        args = ["--config", str(REPO / "configs" / name), *LAYOUTS[name](tmp_path)]
    else:
        pytest.fail(f"no smoke run defined for configs/{name}")
    metrics = _fit(args, tmp_path, capsys, monkeypatch)
    assert metrics["frames"] == 3 and "ate_rmse_m" in metrics
