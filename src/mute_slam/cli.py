"""The ``mute-slam`` command: ``fit`` (LightningCLI), ``synth``, ``mesh``, ``eval``, ``benchmark`` and ``bag-info``.

An error the user can act on (bad input, a read-only or full disk) ends with one line naming the file or
option and exit status 2 or 1; ``MUTE_SLAM_DEBUG=1`` shows its traceback as well.
"""

from __future__ import annotations

import argparse
import os
import signal
import sys
import warnings

from mute_slam.errors import user_error

_COMMANDS = {
    "fit": "run MUTE-SLAM on a sequence (mute-slam fit --config configs/<data set>.yaml)",
    "synth": "write a synthetic RGB-D sequence with ground truth in the Replica layout",
    "mesh": "extract the mesh of a checkpoint (mute-slam mesh --ckpt PATH --voxel 0.02 --out FILE.ply)",
    "eval": "evaluate a run folder: ATE and, with a ground-truth mesh, reconstruction metrics (eval.json)",
    "benchmark": "run a suite of fits (suites/*.yaml) locally or on Ray and write the tables of results",
    "bag-info": "list a ROS bag's topics, types and counts (the --data.*_topic options of configs/rosbag.yaml)",
}


def _parser() -> argparse.ArgumentParser:
    parser = argparse.ArgumentParser(
        prog="mute-slam",
        description="MUTE-SLAM: neural RGB-D SLAM with multiple tri-plane hash-encoded sub-maps.",
        epilog="Set MUTE_SLAM_DEBUG=1 to see the traceback of an error.",
    )
    sub = parser.add_subparsers(dest="command", metavar="COMMAND")
    for name, text in _COMMANDS.items():
        sub.add_parser(name, help=text, add_help=False)
    return parser


def _one_line_warnings() -> None:
    """mute-slam's own warnings as ``mute-slam: warning: ...`` lines, without the source line Python adds."""
    from mute_slam.errors import DataWarning

    default = warnings.showwarning

    def show(message, category, filename, lineno, file=None, line=None):
        if issubclass(category, DataWarning):
            print(f"mute-slam: warning: {message}", file=file or sys.stderr)
        else:
            default(message, category, filename, lineno, file, line)

    warnings.showwarning = show


def _run(command: str, argv: list[str]) -> int:
    if command == "synth":
        from mute_slam.synthetic.command import main as synth

        return synth(argv)
    if command == "mesh":
        from mute_slam.mesh_command import main as mesh

        return mesh(argv)
    if command == "eval":
        from mute_slam.eval_command import main as evaluate

        return evaluate(argv)
    if command == "benchmark":
        from mute_slam.benchmark.command import main as benchmark

        return benchmark(argv)
    if command == "bag-info":
        from mute_slam.bag_info_command import main as bag_info

        return bag_info(argv)
    from mute_slam.fit_command import run_fit

    return run_fit(argv)


def main(argv: list[str] | None = None) -> int:
    """Entry point of the console script."""
    argv = list(sys.argv[1:] if argv is None else argv)
    if not argv or argv[0] not in _COMMANDS:
        _parser().parse_args(argv or ["--help"])
        return 0
    _one_line_warnings()
    if hasattr(signal, "SIGXFSZ"):  # past a file-size limit a write fails with EFBIG instead of killing us
        signal.signal(signal.SIGXFSZ, signal.SIG_IGN)
    try:
        return _run(argv[0], argv[1:])
    except BrokenPipeError:  # the output went to a pager or `head` that has quit: nothing to say
        sys.stderr.close()
        return 0
    except Exception as error:
        reported = user_error(error)
        if reported is None or os.environ.get("MUTE_SLAM_DEBUG"):
            raise
        message, code = reported
        sys.stderr.flush()
        print(f"mute-slam {argv[0]}: error: {message}", file=sys.stderr)
        return code


if __name__ == "__main__":
    sys.exit(main())
