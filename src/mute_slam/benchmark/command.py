"""``mute-slam benchmark SUITE.yaml --out DIR``: every run of a suite as a normal fit and eval, then the
tables; run again, it runs only what is not done. ``--compare A B`` prints B's differences from A."""

from __future__ import annotations

import argparse
from pathlib import Path

from mute_slam.errors import DataError, RunError


def parser() -> argparse.ArgumentParser:
    p = argparse.ArgumentParser(prog="mute-slam benchmark", description=__doc__)
    p.add_argument("suite", type=Path, nargs="?", help="suite file (suites/*.yaml)")
    p.add_argument("--out", type=Path, help="output folder: runs/, results.csv, results.json, results.md")
    p.add_argument("--backend", choices=("local", "ray"), default="local", help="where runs execute (default local)")
    p.add_argument("--workers", type=int, help="local: runs at once (default: cores // threads)")
    p.add_argument("--address", help="ray: cluster address (auto, HOST:PORT); default: start one on 127.0.0.1")
    p.add_argument("--threads", type=int, help="threads per run (default: the suite's, else 1)")
    p.add_argument("--data-dir", type=Path, help="where relative data roots are (default: the suite's, else data)")
    p.add_argument("--only", nargs="+", metavar="ROW/CONFIG", help="run only these (shell patterns, e.g. 'room/*')")
    p.add_argument("--retries", type=int, default=1, help="tries again after a crash, from last.ckpt (default 1)")
    p.add_argument("--list", action="store_true", help="list the runs and whether they are done, run nothing")
    p.add_argument("--compare", nargs=2, type=Path, metavar=("A", "B"), help="compare two results.json files")
    p.add_argument("--by", choices=("row+config", "row"), default="row+config", help="--compare: match lines by")
    return p


def main(argv: list[str]) -> int:
    args = parser().parse_args(argv)
    if args.compare:
        from mute_slam.benchmark.compare import compare, format_comparison, read_results

        a, b = args.compare
        print(format_comparison(compare(read_results(a), read_results(b), args.by), str(a), str(b)))
        return 0
    if args.suite is None or args.out is None:
        raise DataError("give a suite and --out DIR (mute-slam benchmark suites/smoke.yaml --out bench), "
                        "or --compare A B")
    return sweep(args)


def sweep(args) -> int:
    from mute_slam.benchmark import backends
    from mute_slam.benchmark.execute import done_result
    from mute_slam.benchmark.progress import SweepProgress
    from mute_slam.benchmark.results import run_row, write_results
    from mute_slam.benchmark.suite import load_suite

    if args.retries < 0:
        raise DataError(f"--retries {args.retries}: must be 0 or more")
    suite = load_suite(args.suite, args.data_dir, args.threads)
    if args.only:
        suite = suite.select(args.only)
    out = args.out.resolve()
    threads = max(run.threads for run in suite.runs)
    records: dict[int, dict] = {}
    for index, spec in enumerate(suite.runs):
        if spec.row in suite.missing:
            records[index] = {"status": "no data", "error": f"data root not found: {suite.missing[spec.row]}"}
        elif (stored := done_result(spec, spec.folder(out))) is not None:
            records[index] = {"status": "cached", "error": "", **stored}
    if args.list:
        for index, spec in enumerate(suite.runs):
            status = records.get(index, {}).get("status", "to run")
            print(f"{status:8s}  {spec.name}  ->  {spec.folder(out).relative_to(out)}")
        return 0
    todo = [i for i in range(len(suite.runs)) if i not in records]
    if args.backend == "local":
        slots = backends.local_workers(args.workers, threads)
    else:
        slots = max(1, (args.workers or backends.cores()) // threads)
    progress = SweepProgress(len(suite.runs), slots)
    for index, record in records.items():
        progress.skipped(suite.runs[index], "done earlier" if record["status"] == "cached" else record["status"])
    specs = [suite.runs[i] for i in todo]
    try:
        if specs and args.backend == "local":
            done = backends.run_local(specs, out, args.retries, slots, progress)
        elif specs:
            done = backends.run_ray(specs, out, args.retries, args.address, slots * threads, progress)
        else:
            done = []
    except KeyboardInterrupt:
        raise RunError(f"interrupted: {progress.done} of {len(suite.runs)} runs done; the same command continues "
                       "the others from their checkpoints", 130) from None
    records.update(zip(todo, done))
    runs = [run_row(spec, {"metrics": {}, "eval": {}, **records[i]}, out) for i, spec in enumerate(suite.runs)]
    write_results(suite, runs, out)
    print(progress.summary())
    print((out / "results.md").read_text())
    print(f"written: {out / 'results.csv'}, {out / 'results.json'}, {out / 'results.md'}")
    failed = [r for r in runs if r["status"] == "failed"]
    return 1 if failed else 0
