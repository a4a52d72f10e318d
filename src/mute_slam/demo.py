"""``make demo``: MUTE-SLAM end to end on the embedded synthetic room (about 4.5 minutes on 2 cores)."""

from __future__ import annotations

import json
import sys
from pathlib import Path

from mute_slam.cli import main as cli

CONFIG = Path(__file__).resolve().parents[2] / "configs" / "synthetic.yaml"


def main(argv: list[str] | None = None) -> int:
    args = ["fit", "--config", str(CONFIG), *(argv if argv is not None else sys.argv[1:])]
    print("mute-slam demo: " + " ".join(["mute-slam", *args]), flush=True)
    code = cli(args)
    runs = sorted(Path("runs/synthetic").glob("version_*/metrics.json"), key=lambda p: p.stat().st_mtime)
    if code == 0 and runs:
        metrics = json.loads(runs[-1].read_text())
        print(f"\ndemo done: {metrics['frames']} frames, ATE RMSE {metrics.get('ate_rmse_m', float('nan')) * 100:.2f} cm, "
              f"{metrics['submaps']} sub-map(s), {metrics['seconds_per_frame']:.2f} s/frame")
        print(f"outputs: {runs[-1].parent} (trajectory/, mesh/final.ply, metrics.json, eval.json, config.yaml, "
              "TensorBoard events)")
        print(f"reconstruction metrics: mute-slam eval {runs[-1].parent}")
        print("watch it: tensorboard --logdir runs")
    return code


if __name__ == "__main__":
    sys.exit(main())
