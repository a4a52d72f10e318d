"""The ``mute-slam`` command."""

from __future__ import annotations

import argparse
import sys

_COMMANDS = {
    "fit": "run MUTE-SLAM on a sequence (mute-slam fit --config configs/<data set>.yaml)",
    "synth": "write a synthetic RGB-D sequence with ground truth in the Replica layout",
}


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
    parser = _parser()
    if not argv or argv[0] not in _COMMANDS:
        parser.parse_args(argv or ["--help"])
        return 0
    if argv[0] == "synth":
        from mute_slam.synthetic.command import main as synth

        return synth(argv[1:])
    print(f"mute-slam {argv[0]}: not built yet (the SLAM loop lands with its own issue)", file=sys.stderr)
    return 2


if __name__ == "__main__":
    sys.exit(main())
