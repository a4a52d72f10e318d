"""``make demo``: MUTE-SLAM end to end on the embedded synthetic scene."""

from __future__ import annotations

import sys


def main() -> int:
    print("mute-slam demo: not built yet (it needs the synthetic scene and the SLAM loop)")
    return 0


if __name__ == "__main__":
    sys.exit(main())
