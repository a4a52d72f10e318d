"""What `mute-slam fit`, `mesh` and the writers do with bad input and failing disks: one line naming the file
or option, exit status 2 (input) or 1 (environment), nothing already computed lost, no empty run folder.

Each row of the README's "What mute-slam says when..." table has a test here; the runs are 3-6 frames of the
shared TUM and Replica samples (or a broken copy), with one iteration per phase.
"""

from __future__ import annotations

import errno
import json
import os
import resource
import shutil
import subprocess
import sys
import threading

import cv2
import numpy as np
import pytest

from mute_slam.atomic import atomic_write_text, temporary_folder
from mute_slam.checkpoint import frames_done, read_checkpoint
from mute_slam.cli import main
from mute_slam.data import TUMDataset
from mute_slam.runs import FAILED_MARKER, reserve_version
from mute_slam.trajectory_io import read_tum
from tests.conftest import REPO, default_sigint, require_data

TINY = ["--model.mapping.first_iters", "2", "--model.tracking.iters", "1", "--model.mapping.iters", "1",
        "--model.bundle_adjustment.enabled", "false"]


def tum_copy(tmp_path, frames: int = 3):
    """The first ``frames`` associated frames of the shared TUM sample, in a folder of its own (freiburg1)."""
    source = require_data("tum_fr1_xyz_37")
    pairs = TUMDataset(source)
    root = tmp_path / "rgbd_dataset_freiburg1_xyz"
    for sub, paths in (("rgb", pairs.color_paths[:frames]), ("depth", pairs.depth_paths[:frames])):
        (root / sub).mkdir(parents=True)
        for path in paths:
            shutil.copy(path, root / sub / path.name)
        (root / f"{sub}.txt").write_text("".join(f"{p.stem} {sub}/{p.name}\n" for p in paths))
    shutil.copy(source / "groundtruth.txt", root / "groundtruth.txt")
    return root


def fit_args(config: str, root, runs, *extra) -> list[str]:
    return ["fit", "--config", str(REPO / "configs" / config), "--data.root", str(root), *TINY,
            "--trainer.logger.init_args.save_dir", str(runs), *extra]


def run_cli(args, capsys) -> tuple[int, list[str], str]:
    """(exit status, stderr lines as a terminal shows them, stdout) of an in-process ``mute-slam`` call. The
    progress bar is on stdout: after an error it must have been cleared, so the error line stands alone."""
    code = main(args)
    out, err = capsys.readouterr()
    if code:  # the line the cursor is on when the error is printed: empty
        assert out.rsplit("\n", 1)[-1].rsplit("\r", 1)[-1].strip() == "", out[-300:]
    return code, [line.rsplit("\r", 1)[-1] for line in err.splitlines()], out


def assert_one_line_error(code, err, expected_code, *fragments):
    assert code == expected_code, err[-5:]
    assert not any("Traceback" in line for line in err)
    last = err[-1]
    assert last.startswith("mute-slam "), last  # on its own line, not after the progress bar
    for fragment in fragments:
        assert fragment in last, (fragment, last)


def version_folders(runs, name):
    folder = runs / name
    return sorted(p.name for p in folder.iterdir()) if folder.is_dir() else []


# ---------------------------------------------------------------------------------------------- depth
def test_all_zero_depth_names_the_file_and_leaves_no_run_folder(tmp_path, capsys):
    root = tum_copy(tmp_path)
    for path in (root / "depth").iterdir():
        cv2.imwrite(str(path), np.zeros((480, 640), np.uint16))
    code, err, _ = run_cli(fit_args("tum.yaml", root, tmp_path / "runs"), capsys)
    first = sorted((root / "depth").iterdir())[0]
    assert_one_line_error(code, err, 2, f"frame 0 ({first})", "0 of 182528 pixels have depth")
    assert version_folders(tmp_path / "runs", "tum") == []  # nothing that lists as a run in TensorBoard


def test_a_frame_without_depth_mid_sequence_is_extrapolated_with_a_warning(tmp_path, capsys):
    root = tum_copy(tmp_path, frames=4)
    dead = sorted((root / "depth").iterdir())[2]
    cv2.imwrite(str(dead), np.zeros((480, 640), np.uint16))
    code, err, out = run_cli(fit_args("tum.yaml", root, tmp_path / "runs"), capsys)
    assert code == 0, err[-5:]
    assert f"mute-slam: warning: frame 2 ({dead}): 0 of 182528 pixels have depth; its pose is extrapolated" \
           in "\n".join(err)
    metrics = json.loads((tmp_path / "runs" / "tum" / "version_0" / "metrics.json").read_text())
    assert metrics["frames"] == 4 and metrics["status"] == "finished"


@pytest.mark.parametrize("scale", ["5", "5e6"])
def test_absurd_tum_depth_scale_names_the_likely_one(tmp_path, capsys, scale):
    root = tum_copy(tmp_path)
    code, err, _ = run_cli(fit_args("tum.yaml", root, tmp_path / "runs", "--data.depth_scale", scale), capsys)
    assert_one_line_error(code, err, 2, "depth/1305031102.160407.png: median depth is", "(--data.depth_scale)",
                          "the likely depth scale is 5000 raw units per metre")
    assert version_folders(tmp_path / "runs", "tum") == []


def test_replica_cam_params_scale_is_checked_and_an_explicit_scale_wins(tmp_path, capsys):
    root = tmp_path / "office0"
    shutil.copytree(require_data("replica_office0_4frames") / "office0", root)
    params = json.loads((require_data("replica_office0_4frames") / "cam_params.json").read_text())
    params["camera"]["scale"] = 6.5535  # 1000x too small: the scene would sit at 2 km
    (tmp_path / "cam_params.json").write_text(json.dumps(params))
    code, err, _ = run_cli(fit_args("replica.yaml", root, tmp_path / "runs", "--data.max_frames", "2"), capsys)
    assert_one_line_error(code, err, 2, f"(scale in {tmp_path / 'cam_params.json'})",
                          "the likely depth scale is 6553.5")
    # --data.depth_scale wins over the file (with a warning naming both), and config.yaml records it.
    code, err, out = run_cli(fit_args("replica.yaml", root, tmp_path / "runs", "--data.max_frames", "2",
                                      "--data.depth_scale", "6553.5"), capsys)
    assert code == 0, err[-5:]
    assert "--data.depth_scale 6553.5 overrides scale 6.5535 of" in "\n".join(err)
    folder = tmp_path / out.strip().splitlines()[-1].removeprefix("run folder: ")
    assert "depth_scale: 6553.5" in (folder / "config.yaml").read_text()


def test_a_sub_map_larger_than_the_limit_names_the_frame_and_the_option(tmp_path, capsys):
    root = tum_copy(tmp_path)  # scale 100: a room at 60 m, plausible for no sensor but not absurd either
    code, err, _ = run_cli(fit_args("tum.yaml", root, tmp_path / "runs", "--data.depth_scale", "100"), capsys)
    assert_one_line_error(code, err, 2, "frame 0 (", "a new sub-map would span", "submaps.max_extent 50 m",
                          "check --data.depth_scale")
    assert any("warning:" in line and "the likely depth scale is 5000" in line for line in err)


@pytest.mark.parametrize("option, value, fragment", [
    ("--keyframes.every", "0", "keyframes.every and keyframes.pixels must be >= 1, got 0"),
    ("--submaps.max_extent", "1", "invalid submaps options"),
])
def test_an_invalid_option_is_one_line_and_leaves_no_run_folder(tmp_path, capsys, option, value, fragment):
    code, err, _ = run_cli(fit_args("tum.yaml", tum_copy(tmp_path), tmp_path / "runs", option, value), capsys)
    assert_one_line_error(code, err, 2, fragment)
    assert version_folders(tmp_path / "runs", "tum") == []


# ---------------------------------------------------------------------------------------------- disks
def test_read_only_output_folder_is_an_environment_error(tmp_path, capsys, monkeypatch):
    root, runs = tum_copy(tmp_path), tmp_path / "readonly"
    real_mkdir = os.mkdir

    def mkdir(path, *args, **kwargs):  # what a read-only mount answers (root ignores permission bits)
        if str(path).startswith(str(runs)):
            raise OSError(errno.EROFS, os.strerror(errno.EROFS), str(path))
        return real_mkdir(path, *args, **kwargs)

    monkeypatch.setattr(os, "mkdir", mkdir)
    code, err, _ = run_cli(fit_args("tum.yaml", root, runs), capsys)
    assert_one_line_error(code, err, 1, f"{runs}", "Read-only file system",
                          "write the run elsewhere (--trainer.logger.init_args.save_dir)")


def _limited_fit(args, limit_bytes, cwd):
    def limit():
        resource.setrlimit(resource.RLIMIT_FSIZE, (limit_bytes, limit_bytes))

    return subprocess.run([sys.executable, "-m", "mute_slam.cli", *args], capture_output=True, text=True, cwd=cwd,
                          preexec_fn=limit, env={**os.environ, "OMP_NUM_THREADS": "2"})


CHECKPOINT_EVERY_2 = """trainer:
  callbacks:
    - class_path: mute_slam.callbacks.FrameProgressBar
    - class_path: mute_slam.callbacks.FrameCheckpoint
      init_args: {every: 2}
"""


def test_full_disk_mid_run_saves_the_trajectory_and_marks_the_run_failed(tmp_path):
    root = tum_copy(tmp_path, frames=4)
    (tmp_path / "ckpt.yaml").write_text(CHECKPOINT_EVERY_2)
    runs = tmp_path / "runs"
    # 1 MB per file: config, events and trajectory fit, a checkpoint (about 75 MB) does not.
    done = _limited_fit([*fit_args("tum.yaml", root, runs), "--config", str(tmp_path / "ckpt.yaml")],
                        1 << 20, tmp_path)
    err = [line.rsplit("\r", 1)[-1] for line in done.stderr.splitlines()]
    folder = runs / "tum" / "version_0"
    assert_one_line_error(done.returncode, err, 1, f"{folder / 'checkpoints' / 'last.ckpt'}: File too large",
                          f"saved in {folder}: trajectory/estimated.tum, metrics.json")
    stamps, _ = read_tum(folder / "trajectory" / "estimated.tum")
    assert len(stamps) == 2  # the two frames tracked before the failed checkpoint after frame 1
    metrics = json.loads((folder / "metrics.json").read_text())
    assert metrics["status"] == "failed" and metrics["frames"] == 2
    assert "File too large" in (folder / FAILED_MARKER).read_text()
    assert not list((folder / "checkpoints").glob(".*"))  # the temporary file of the failed write is gone


def test_full_disk_at_the_end_writes_the_trajectory_before_meshes_and_checkpoints(tmp_path):
    root = tum_copy(tmp_path)
    runs = tmp_path / "runs"
    done = _limited_fit(fit_args("tum.yaml", root, runs), 1 << 20, tmp_path)
    folder = runs / "tum" / "version_0"
    err = [line.rsplit("\r", 1)[-1] for line in done.stderr.splitlines()]
    assert_one_line_error(done.returncode, err, 1, "last.ckpt: File too large", "trajectory/estimated.tum")
    assert len(read_tum(folder / "trajectory" / "estimated.tum")[0]) == 3
    assert json.loads((folder / "metrics.json").read_text())["frames"] == 3


# ---------------------------------------------------------------------------------------------- checkpoints
@pytest.mark.parametrize("content", [b"", b"not a checkpoint\n", b"PK\x03\x04truncated zip"])
def test_broken_checkpoint_is_one_line_for_mesh_and_for_resume(tmp_path, capsys, content):
    bad = tmp_path / "runs" / "tum" / "version_0" / "checkpoints" / "last.ckpt"
    bad.parent.mkdir(parents=True)
    bad.write_bytes(content)
    code, err, _ = run_cli(["mesh", "--ckpt", str(bad), "--out", str(tmp_path / "m.ply")], capsys)
    assert_one_line_error(code, err, 2, f"{bad}: not a readable checkpoint")
    code, err, _ = run_cli(fit_args("tum.yaml", tum_copy(tmp_path), tmp_path / "runs", "--ckpt_path", "last"), capsys)
    assert_one_line_error(code, err, 2, f"{bad}: not a readable checkpoint")
    assert version_folders(tmp_path / "runs", "tum") == ["version_0"]  # no new folder for a failed resume


def test_resuming_a_run_that_ended_says_nothing_is_left_and_how_to_mesh_it(tmp_path, capsys):
    """Lightning would return at once from a checkpoint saved after the last frame, without the end-of-run
    outputs and with exit status 0 (a benchmark run whose final mesh had failed so retried in vain)."""
    root, runs = tum_copy(tmp_path), tmp_path / "runs"
    assert run_cli(fit_args("tum.yaml", root, runs), capsys)[0] == 0
    ckpt = runs / "tum" / "version_0" / "checkpoints" / "last.ckpt"
    assert frames_done(read_checkpoint(ckpt)) == 3
    code, err, _ = run_cli(fit_args("tum.yaml", root, runs, "--ckpt_path", "last"), capsys)
    assert_one_line_error(code, err, 2, f"{ckpt} was saved at the end of its run (3 frames",
                          f"mute-slam mesh --ckpt {ckpt}")
    assert version_folders(runs, "tum") == ["version_0"]


def test_a_torch_file_that_is_not_a_mute_slam_checkpoint(tmp_path, capsys):
    import torch

    foreign = tmp_path / "weights.pt"
    torch.save({"weights": torch.zeros(3)}, foreign)
    code, err, _ = run_cli(["mesh", "--ckpt", str(foreign), "--out", str(tmp_path / "m.ply")], capsys)
    assert_one_line_error(code, err, 2, f"{foreign}: a PyTorch file but not a mute-slam checkpoint")


# ---------------------------------------------------------------------------------------------- ground truth
def _nan_rows(root, keep: int):
    """Ground truth with NaN poses around all but the first ``keep`` frames."""
    stamps = [float(line.split()[0]) for line in (root / "rgb.txt").read_text().splitlines()]
    rows = []
    for line in (root / "groundtruth.txt").read_text().splitlines():
        if line.startswith("#"):
            continue
        t = float(line.split()[0])
        if min(abs(t - s) for s in stamps[keep:]) < 0.05 and min(abs(t - s) for s in stamps[:keep]) > 0.005:
            line = " ".join([line.split()[0]] + ["nan"] * 7)
        rows.append(line)
    (root / "groundtruth.txt").write_text("\n".join(rows) + "\n")


def test_ground_truth_with_nan_rows_says_how_many_poses_ate_used(tmp_path, capsys):
    root = tum_copy(tmp_path, frames=6)
    _nan_rows(root, keep=4)
    code, err, out = run_cli(fit_args("tum.yaml", root, tmp_path / "runs"), capsys)
    assert code == 0, err[-5:]
    assert "2 of 6 ground-truth poses are not finite (NaN or inf)" in "\n".join(err)
    assert "ATE RMSE:" in out and "over 4 poses" in out


def test_ground_truth_with_fewer_than_three_finite_poses_says_why_there_is_no_ate(tmp_path, capsys):
    root = tum_copy(tmp_path, frames=4)
    _nan_rows(root, keep=2)
    code, err, out = run_cli(fit_args("tum.yaml", root, tmp_path / "runs"), capsys)
    assert code == 0, err[-5:]
    assert "ATE needs 3 frames with a finite ground-truth pose, the run has 2 (of 4 frames): no eval.json" \
           in "\n".join(err)
    assert "ATE RMSE" not in out
    assert not (tmp_path / "runs" / "tum" / "version_0" / "eval.json").exists()


# ---------------------------------------------------------------------------------------------- run folders
def test_concurrent_fits_never_share_a_version_folder(tmp_path):
    runs = tmp_path / "runs"
    got, barrier = [], threading.Barrier(8)

    def reserve():
        barrier.wait()
        got.append(reserve_version(runs))

    threads = [threading.Thread(target=reserve) for _ in range(8)]
    for thread in threads:
        thread.start()
    for thread in threads:
        thread.join()
    assert sorted(got) == list(range(8))
    assert sorted(p.name for p in runs.iterdir()) == sorted(f"version_{n}" for n in range(8))


@pytest.mark.parametrize("umask, mode", [(0o022, 0o644), (0o027, 0o640)])
def test_written_files_and_folders_respect_the_umask(tmp_path, umask, mode):
    old = os.umask(umask)
    try:
        path = atomic_write_text(tmp_path / "out" / "metrics.json", "{}")
        folder = temporary_folder(tmp_path / "room")  # a synthetic cache folder is renamed from one
    finally:
        os.umask(old)
    assert path.stat().st_mode & 0o777 == mode
    assert folder.stat().st_mode & 0o777 == mode | 0o111 & ~umask


def test_help_lists_mute_slams_own_options_and_runs_start_quietly(tmp_path, capsys):
    assert main(["fit", "--help"]) == 0
    text = capsys.readouterr().out
    for option in ("--data.root", "--data.max_frames", "--data.depth_scale", "--data.max_dt_depth", "--ckpt_path",
                   "--submaps.max_extent", "--model.tracking.OPTION", "TUMDataModule", "FolderDataModule"):
        assert option in text, option
    assert "--trainer.accelerator" not in text  # Lightning's Trainer flags are behind --help-all
    code, err, out = run_cli(fit_args("tum.yaml", tum_copy(tmp_path), tmp_path / "runs"), capsys)
    assert code == 0
    noise = ("LightningCLI's args", "Tip:", "deprecated", "GPU available", "v_num", "Epoch 0")
    assert not [text for text in (out, *err) if any(n in text for n in noise)], (out, err)
    assert "Frames: 100%" in out and "3/3" in out  # the bar counts frames of the sequence


def _start_and_wait_for_a_checkpoint(tmp_path):
    """A 12-frame fit in a subprocess, once it has written its first checkpoint (after frame 1)."""
    import time

    root = tum_copy(tmp_path, frames=12)
    (tmp_path / "ckpt.yaml").write_text(CHECKPOINT_EVERY_2 + """    - class_path: mute_slam.callbacks.MeshCheckpoint
      init_args: {every: 0, voxel: 0.1, per_submap: false}
""")
    process = subprocess.Popen([sys.executable, "-m", "mute_slam.cli", *fit_args("tum.yaml", root, tmp_path / "runs"),
                                "--config", str(tmp_path / "ckpt.yaml")],
                               cwd=tmp_path, stdout=subprocess.PIPE, stderr=subprocess.PIPE, text=True,
                               preexec_fn=default_sigint)
    checkpoint = tmp_path / "runs" / "tum" / "version_0" / "checkpoints" / "last.ckpt"
    deadline = time.time() + 300
    while not checkpoint.exists():
        assert process.poll() is None and time.time() < deadline, "the run ended before it could be stopped"
        time.sleep(0.05)
    return process, checkpoint


def test_ctrl_c_ends_the_run_after_the_frame_in_progress_with_every_output(tmp_path):
    import signal

    process, checkpoint = _start_and_wait_for_a_checkpoint(tmp_path)
    process.send_signal(signal.SIGINT)
    stdout, stderr = process.communicate(timeout=300)
    folder = checkpoint.parent.parent
    assert process.returncode == 0, stderr[-2000:]
    metrics = json.loads((folder / "metrics.json").read_text())
    assert metrics["status"] == "stopped" and 2 <= metrics["frames"] < 12
    assert f"stopped by Ctrl-C after {metrics['frames']} frames" in stdout
    assert stdout.strip().splitlines()[-1] == f"run folder: {folder}"
    assert len(read_tum(folder / "trajectory" / "estimated.tum")[0]) == metrics["frames"]
    assert (folder / "mesh" / "final.ply").is_file() and not (folder / FAILED_MARKER).exists()
    # The final checkpoint holds every processed frame.
    assert frames_done(read_checkpoint(checkpoint)) == metrics["frames"]


def test_a_second_ctrl_c_interrupts_at_once_and_still_saves_the_trajectory(tmp_path):
    import signal

    process, checkpoint = _start_and_wait_for_a_checkpoint(tmp_path)
    process.send_signal(signal.SIGINT)
    # The second Ctrl-C once the first has been taken: two signals sent while the main thread is inside one
    # long native call would reach Python's handler as one.
    said = []
    while not said or "stopping after this frame" not in said[-1]:
        said.append(process.stderr.readline())
        assert said[-1], "the run ended without taking the first Ctrl-C: " + "".join(said)[-2000:]
    process.send_signal(signal.SIGINT)
    _, rest = process.communicate(timeout=300)
    stderr = "".join(said) + rest
    folder = checkpoint.parent.parent
    assert process.returncode == 130, stderr[-2000:]
    assert stderr.splitlines()[-1].startswith(f"mute-slam fit: error: interrupted; saved in {folder}: "
                                              "trajectory/estimated.tum")
    metrics = json.loads((folder / "metrics.json").read_text())
    assert len(read_tum(folder / "trajectory" / "estimated.tum")[0]) == metrics["frames"] < 12
