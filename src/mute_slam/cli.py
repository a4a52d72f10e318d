"""The ``mute-slam`` command: ``fit`` (LightningCLI), ``synth``, and component discovery."""

from __future__ import annotations

import argparse
import sys
from pathlib import Path

from mute_slam.errors import DataError

_COMMANDS = {
    "fit": "run MUTE-SLAM on a sequence (mute-slam fit --config configs/<data set>.yaml)",
    "synth": "write a synthetic RGB-D sequence with ground truth in the Replica layout",
    "mesh": "extract the mesh of a checkpoint (mute-slam mesh --ckpt PATH --voxel 0.02 --out FILE.ply)",
    "eval": "evaluate a run folder: ATE and, with a ground-truth mesh, reconstruction metrics (eval.json)",
}
def latest_checkpoint(runs: Path) -> Path:
    """``checkpoints/last.ckpt`` of the most recent run under ``runs`` (``<save_dir>/<name>``)."""
    found = sorted(runs.glob("*/checkpoints/last.ckpt"), key=lambda p: p.stat().st_mtime)
    if not found:
        raise DataError(f"--ckpt_path last: no run under {runs} has checkpoints/last.ckpt (add FrameCheckpoint)")
    return found[-1]


def resolve_resume(config) -> None:
    """``--ckpt_path last`` (or a checkpoint inside a run folder) continues that run in its own folder: the
    checkpoint path is made explicit and the TensorBoard logger is pointed at the run's version."""
    ckpt = config.get("ckpt_path")
    logger = config.trainer.get("logger")
    init = getattr(logger, "init_args", None)
    if not ckpt or init is None or not hasattr(init, "save_dir"):
        return
    runs = Path(init.save_dir) / (init.get("name") or "lightning_logs")
    path = latest_checkpoint(runs) if ckpt == "last" else Path(ckpt)
    if not path.is_file():
        raise DataError(f"--ckpt_path: checkpoint not found: {path}")
    config.ckpt_path = str(path)
    if path.parent.name == "checkpoints" and path.parent.parent.parent.resolve() == runs.resolve():
        init.version = path.parent.parent.name


def run_fit(argv: list[str]) -> int:
    from lightning.pytorch.cli import LightningCLI

    import mute_slam.components  # noqa: F401 - short class names in YAML resolve to imported classes
    from mute_slam.data import FrameDataModule
    from mute_slam.plugins import load_plugins
    from mute_slam.run_config import add_policy_arguments
    from mute_slam.system import MuteSLAM

    class MuteSLAMCLI(LightningCLI):
        def add_arguments_to_parser(self, parser) -> None:
            add_policy_arguments(parser)

        def before_instantiate_classes(self) -> None:
            resolve_resume(self.config[self.subcommand])

        def after_fit(self) -> None:
            metrics = self.model.run_metrics
            if "ate_rmse_m" in metrics:
                print(f"ATE RMSE: {metrics['ate_rmse_m'] * 100:.2f} cm over {metrics['ate_pairs']} poses")
            print(f"sub-maps: {metrics.get('submaps')}, seconds per frame: {metrics.get('seconds_per_frame') or 0:.2f}")
            print(f"run folder: {self.trainer.log_dir}")

    load_plugins()
    MuteSLAMCLI(
        MuteSLAM,
        FrameDataModule,
        subclass_mode_data=True,
        auto_configure_optimizers=False,
        save_config_kwargs={"overwrite": True},
        parser_kwargs={"parser_mode": "omegaconf"},
        args=["fit", *argv],
    )
    return 0


def _parser() -> argparse.ArgumentParser:
    parser = argparse.ArgumentParser(
        prog="mute-slam",
        description="MUTE-SLAM: neural RGB-D SLAM with multiple tri-plane hash-encoded sub-maps.",
    )
    sub = parser.add_subparsers(dest="command", metavar="COMMAND")
    for name, text in _COMMANDS.items():
        sub.add_parser(name, help=text, add_help=False)
    return parser


def main(argv: list[str] | None = None) -> int:
    """Entry point of the console script."""
    argv = list(sys.argv[1:] if argv is None else argv)
    if not argv or argv[0] not in _COMMANDS:
        _parser().parse_args(argv or ["--help"])
        return 0
    try:
        if argv[0] == "synth":
            from mute_slam.synthetic.command import main as synth

            return synth(argv[1:])
        if argv[0] == "mesh":
            from mute_slam.mesh_command import main as mesh

            return mesh(argv[1:])
        if argv[0] == "eval":
            from mute_slam.eval_command import main as evaluate

            return evaluate(argv[1:])
        return run_fit(argv[1:])
    except DataError as error:  # bad input: one line naming the file or option, no traceback
        print(f"mute-slam {argv[0]}: error: {error}", file=sys.stderr)
        return 2


if __name__ == "__main__":
    sys.exit(main())
