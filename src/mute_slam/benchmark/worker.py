"""One benchmark run in its own process: ``python -m mute_slam.benchmark.worker FOLDER``.

Reads ``FOLDER/spec.json``, runs a normal ``mute-slam fit`` into ``FOLDER/version_N`` (continuing from its
``last.ckpt`` when an earlier attempt left one mid-fit, skipping the fit when an earlier attempt finished it:
``FOLDER/fit.json``), then ``mute-slam eval``, and writes ``FOLDER/result.json`` last: the run is done.
Exit status: fit's or eval's (2 = the input is wrong, trying again will not help).
"""

from __future__ import annotations

import json
import sys
from pathlib import Path

from mute_slam.atomic import atomic_write_json
from mute_slam.benchmark.suite import RunSpec
from mute_slam.runs import latest_checkpoint, versions

SPEC, RESULT, FIT_DONE = "spec.json", "result.json", "fit.json"


def newest_finished(folder: Path) -> Path | None:
    """The newest run folder whose metrics.json says ``finished``."""
    for run in reversed(versions(folder)):
        metrics = run / "metrics.json"
        if metrics.is_file() and json.loads(metrics.read_text()).get("status") == "finished":
            return run
    return None


def finished_fit(folder: Path) -> Path | None:
    """The run folder of a fit that returned (``fit.json``): metrics.json alone is written before the meshes
    and the final checkpoint, so a fit killed after it is not done."""
    done = folder / FIT_DONE
    if not done.is_file():
        return None
    run = folder / json.loads(done.read_text())["run"]
    return run if run.is_dir() else None


def fit_argv(spec: RunSpec, folder: Path) -> list[str]:
    """The fit command line: the spec's config files (written into ``FOLDER/configs``), overrides, seed and
    this folder as the logger's, so that runs land in ``FOLDER/version_N``."""
    argv = ["fit"]
    for index, (name, text) in enumerate(spec.configs):
        path = folder / "configs" / f"{index}_{name}"
        path.parent.mkdir(parents=True, exist_ok=True)
        path.write_text(text)
        argv += ["--config", str(path)]
    argv += spec.args
    if spec.root is not None:
        argv.append(f"--data.root={spec.root}")
    argv += [f"--seed_everything={spec.seed}", f"--model.seed={spec.seed}",
             f"--trainer.logger.init_args.save_dir={folder.parent}", f"--trainer.logger.init_args.name={folder.name}"]
    if resumable(folder):
        argv += ["--ckpt_path", "last"]
    return argv


def resumable(folder: Path) -> bool:
    """Whether the newest ``last.ckpt`` under ``folder`` is from the middle of a fit. One saved at the end (the
    fit failed after its last frame, in the final mesh say) has nothing left to run: the fit starts anew."""
    from mute_slam.checkpoint import at_end, read_checkpoint
    from mute_slam.errors import DataError

    if not any(folder.glob("*/checkpoints/last.ckpt")):
        return False
    try:
        return not at_end(read_checkpoint(latest_checkpoint(folder)))  # the one fit's --ckpt_path last takes
    except DataError:  # truncated by a kill while written: fit says so, and the attempt fails with its words
        return True


def eval_argv(spec: RunSpec, run: Path) -> list[str]:
    argv = ["eval", str(run)]
    for key, value in spec.eval.items():
        if key == "no_cull":
            argv += ["--no-cull"] if value else []
        else:
            argv += [f"--{key.replace('_', '-')}", str(value)]
    return argv


def main(argv: list[str] | None = None) -> int:
    from mute_slam.cli import main as cli

    folder = Path((argv if argv is not None else sys.argv[1:])[0]).resolve()
    spec = RunSpec.from_dict(json.loads((folder / SPEC).read_text()))
    run = finished_fit(folder)
    if run is None:
        args = fit_argv(spec, folder)
        print("benchmark: mute-slam " + " ".join(args), flush=True)
        code = cli(args)
        run = newest_finished(folder)
        if code or run is None:
            return code or 1
        atomic_write_json(folder / FIT_DONE, {"run": run.name})
    else:
        print(f"benchmark: the fit in {run} finished earlier; evaluating it", flush=True)
    code = cli(eval_argv(spec, run))
    if code:
        return code
    metrics = json.loads((run / "metrics.json").read_text())
    evaluation = json.loads((run / "eval.json").read_text())
    atomic_write_json(folder / RESULT, {"key": spec.key, "run": run.name, "metrics": metrics, "eval": evaluation})
    return 0


if __name__ == "__main__":
    sys.exit(main())
