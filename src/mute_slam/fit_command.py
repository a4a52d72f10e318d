"""``mute-slam fit``: LightningCLI with mute-slam's policy sections, resume by ``--ckpt_path last``, one run
folder per fit, and a failed fit that saves what it has and leaves no run folder that looks like a run."""

from __future__ import annotations

import logging
import os
import signal
import sys
import threading
import warnings
from dataclasses import dataclass
from pathlib import Path

from mute_slam.errors import DataError, RunError, user_error
from mute_slam.runs import close_failed_run, latest_checkpoint, reserve_version


def quiet_lightning() -> None:
    """Lightning's start-up chatter (accelerator lines, a cloud-logging tip, deprecations inside Lightning and
    its jsonargparse calls) says nothing about a SLAM run; its other warnings still show."""
    for name in ("lightning.pytorch", "lightning.fabric"):
        logging.getLogger(name).setLevel(logging.WARNING)
    os.environ.setdefault("JSONARGPARSE_DEPRECATION_WARNINGS", "off")  # about Lightning's own calls
    warnings.filterwarnings("ignore", message="LightningCLI's args parameter is intended")
    warnings.filterwarnings("ignore", message=r".*isinstance\(treespec, LeafSpec\)")


def _logger_args(config):
    init = getattr(config.trainer.get("logger"), "init_args", None)
    return init if init is not None and init.get("save_dir") else None


def _runs_dir(init) -> Path:
    """``<save_dir>/<name>``: the logger's folder of versions."""
    return Path(init.save_dir) / (init.get("name") or "lightning_logs")


def resolve_resume(config) -> None:
    """``--ckpt_path last`` (or a checkpoint inside a run folder) continues that run in its own folder: the
    checkpoint path is made explicit and checked, the TensorBoard logger is pointed at the run's version and
    told to drop what the killed run logged after its checkpoint (TensorBoard's ``purge_step``)."""
    from mute_slam.checkpoint import at_end, frames_done, read_checkpoint

    ckpt, init = config.get("ckpt_path"), _logger_args(config)
    if not ckpt:
        return
    runs = None if init is None else _runs_dir(init)
    if ckpt == "last":
        if runs is None:
            raise DataError("--ckpt_path last needs a logger with a save_dir (trainer.logger)")
        path = latest_checkpoint(runs)
    else:
        path = Path(ckpt)
    checkpoint = read_checkpoint(path)
    if at_end(checkpoint, config.trainer.get("max_epochs") or 1):
        raise DataError(f"--ckpt_path {ckpt}: {path} was saved at the end of its run ({frames_done(checkpoint)} "
                        f"frames, all tracked), so there is nothing left to resume; `mute-slam mesh --ckpt {path} "
                        "--out mesh.ply` writes its map's mesh, and a fit without --ckpt_path starts a new run")
    config.ckpt_path = str(path)
    if runs is not None and path.parent.name == "checkpoints" and path.parent.parent.parent.resolve() == runs.resolve():
        init.version = path.parent.parent.name
        init.purge_step = frames_done(checkpoint)


@dataclass
class RunFolder:
    path: Path
    created: bool  # by this fit: removed again if the fit fails before saving anything


def reserve_run_folder(config) -> RunFolder | None:
    """The fit's run folder, created now so that two fits started at once get two folders."""
    init = _logger_args(config)
    if init is None:
        return None
    runs = _runs_dir(init)
    if init.get("version") is not None:
        version = init.version if isinstance(init.version, str) else f"version_{init.version}"
        return RunFolder(runs / version, created=not (runs / version).exists())
    init.version = reserve_version(runs)
    return RunFolder(runs / f"version_{init.version}", created=True)


class FitSession:
    """One ``mute-slam fit``: what its failure handling needs to know (the run folder, the CLI once built)."""

    def __init__(self) -> None:
        self.folder: RunFolder | None = None
        self.cli = None
        self.stopped_by_user = False
        self._sigint = None

    def stop_on_ctrl_c(self, datamodule) -> None:
        """The first Ctrl-C ends the run after the frame in progress, writing everything as at the end of the
        sequence; a second one interrupts at once."""
        if threading.current_thread() is not threading.main_thread() or not hasattr(datamodule, "request_stop"):
            return
        if signal.getsignal(signal.SIGINT) is signal.SIG_IGN:
            return  # started in the background by a shell (``&``): Ctrl-C is not meant for this process
        self._sigint = signal.getsignal(signal.SIGINT)

        def stop(signum, frame):
            signal.signal(signal.SIGINT, self._sigint)
            self.stopped_by_user = True
            datamodule.request_stop()
            print("\nmute-slam: stopping after this frame (Ctrl-C again to interrupt)", file=sys.stderr, flush=True)

        signal.signal(signal.SIGINT, stop)

    def restore_ctrl_c(self) -> None:
        if self._sigint is not None:
            signal.signal(signal.SIGINT, self._sigint)
            self._sigint = None

    def rescue(self, status: str, message: str) -> str:
        """Save the trajectory of the frames done so far (and metrics.json with ``status``), if not yet saved,
        then close the run folder; returns what is in it now, or why nothing could be saved."""
        model = getattr(self.cli, "model", None)
        notes = []
        if model is not None and getattr(model, "_trainer", None) is not None:
            try:
                model.finish(status)
            except Exception as error:  # a full disk may refuse this too: say so, keep the first error
                reason, _ = user_error(error) or (str(error), 1)
                notes.append(f"the trajectory could not be saved ({reason})")
        if self.folder is not None:
            notes.insert(0, close_failed_run(self.folder.path, self.folder.created, message))
        return "; ".join(note for note in notes if note)


def run_fit(argv: list[str]) -> int:
    from lightning.pytorch.cli import LightningCLI

    import mute_slam.components  # noqa: F401 - short class names in YAML resolve to imported classes
    from mute_slam.data import FrameDataModule
    from mute_slam.plugins import load_plugins
    from mute_slam.run_config import add_policy_arguments
    from mute_slam.system import MuteSLAM

    session = FitSession()

    class MuteSLAMCLI(LightningCLI):
        def add_arguments_to_parser(self, parser) -> None:
            add_policy_arguments(parser)

        def before_instantiate_classes(self) -> None:
            config = self.config[self.subcommand]
            resolve_resume(config)
            session.folder = reserve_run_folder(config)

        def before_fit(self) -> None:
            session.cli = self
            session.stop_on_ctrl_c(self.datamodule)

        def after_fit(self) -> None:
            session.restore_ctrl_c()
            metrics = self.model.run_metrics
            if session.stopped_by_user:
                print(f"stopped by Ctrl-C after {metrics.get('frames', 0)} frames; outputs written as at the end")
            if "ate_rmse_m" in metrics:
                print(f"ATE RMSE: {metrics['ate_rmse_m'] * 100:.2f} cm over {metrics['ate_pairs']} poses")
            closures = len(metrics.get("loop_closures", []))
            print(f"sub-maps: {metrics.get('submaps')}, loops closed: {closures}, "
                  f"seconds per frame: {metrics.get('seconds_per_frame') or 0:.2f}")
            print(f"run folder: {self.trainer.log_dir}")

    quiet_lightning()
    load_plugins()
    if "--help-all" in argv:
        argv = [arg if arg != "--help-all" else "--help" for arg in argv]
    elif {"-h", "--help"} & set(argv):
        from mute_slam.fit_help import fit_help

        print(fit_help())
        return 0
    try:
        MuteSLAMCLI(MuteSLAM, FrameDataModule, subclass_mode_data=True, auto_configure_optimizers=False,
                    save_config_kwargs={"overwrite": True}, parser_kwargs={"parser_mode": "omegaconf"},
                    args=["fit", *argv])
    except (SystemExit, KeyboardInterrupt) as stop:
        session.restore_ctrl_c()
        if isinstance(stop, SystemExit) and (session.cli is None or stop.code in (0, None)):
            raise  # --help, or a parse error jsonargparse has reported
        # Ctrl-C (Lightning turns it into a graceful stop and exit status 1 once the fit runs)
        saved = session.rescue("interrupted", "interrupted (Ctrl-C)")
        raise RunError("interrupted" + (f"; {saved}" if saved else ""), 130) from None
    except Exception as error:
        session.restore_ctrl_c()
        reported = user_error(error)
        saved = session.rescue("failed", reported[0] if reported else f"{type(error).__name__}: {error}")
        if reported is None:  # a bug: its traceback, after saving what can be saved
            if saved:
                print(f"mute-slam fit: {saved}", flush=True)
            raise
        message, code = reported
        raise RunError(f"{message}; {saved}" if saved else message, code) from error
    return 0
