"""Does a frame cost more as the map grows? The same number of frames timed on the map as it was early and
late in one run, alternately in this one process (A B A B ...), so that the VM's drift between minutes (10-20 %)
falls on both states alike; ``frame_time.py --growth`` compares windows minutes apart and cannot tell drift
from growth.

A first pass runs the config up to the last of ``--at`` and keeps the system's state (as a checkpoint would
hold it) at each; every round then restores each state in turn, runs the ``--frames`` frames that follow it and
records each phase's seconds and iterations. With ``--chunk N`` every round restores all states at once and runs
them side by side, N frames of one then N of the next (the order reversed every chunk: A B B A A B ...), so that
drift within a window (a 100-frame window takes one to two minutes, and the VM's speed moves by up to 40 % between
such minutes) falls on both states alike too. With ``--variants`` (frame_time.py's) every state is timed under
each variant in turn (the states themselves come from one pass of the config as it is). Reported: medians over
rounds, per variant and state; with ``--profile`` one profiled pass per state of the first variant (PyTorch's
profiler, the ops that grew most), with ``--inside`` one untimed pass per state counting the encoded points that
fall inside a sub-map (the hash-grid kernel works on those). ``--keep FILE`` keeps the states (the first pass
takes about as long as the run up to the last state) for the next invocation with the same config, ``--at`` and threads.
Run, e.g.::

    python benchmarks/map_growth.py --config configs/synthetic_apartment.yaml --at 100 600 --frames 10 --rounds 3
    python benchmarks/map_growth.py --at 1 550 --frames 50 --rounds 2 --variants dense_tables sparse_tables
    python benchmarks/map_growth.py --at 1 550 --frames 30 --rounds 1 --profile --keep /tmp/apartment_states.pt
    python benchmarks/map_growth.py --at 1 550 --frames 100 --chunk 10 --keep /tmp/apartment_states.pt

The last line is ``growth: <last state's s/frame / first state's>`` of the first variant.
"""

from __future__ import annotations

import argparse
import contextlib
import io
import statistics
import time
from pathlib import Path

import torch
import yaml

from frame_time import REPO, VARIANTS, PhaseTimer, apply_switches, build, read_config, variant_config
from mute_slam.atomic import atomic_write
from mute_slam.checkpoint import restore_system
from mute_slam.encoding import cpp_kernel
from mute_slam.map.multi_map import MultiMap


def snapshot(system) -> bytes:
    """The system's state as a checkpoint holds it (module, optimiser, mute-slam's entry), serialised."""
    checkpoint = {"state_dict": system.state_dict(), "optimizer": system.map_optimiser.optimizer.state_dict()}
    system.on_save_checkpoint(checkpoint)
    buffer = io.BytesIO()
    torch.save(checkpoint, buffer)
    return buffer.getvalue()


def restore(config: dict, blob: bytes):
    """A fresh system from the config with a snapshot loaded, as ``--ckpt_path`` resumes a run."""
    checkpoint = torch.load(io.BytesIO(blob), weights_only=False)
    system = restore_system(config, checkpoint)
    system.map_optimiser.optimizer.load_state_dict(checkpoint["optimizer"])
    return system


@contextlib.contextmanager
def counting_routes():
    """Counts, while open, the points MultiMap.route sees and those it finds inside a sub-map: [inside, all]
    (the hash-grid kernel's work follows the first)."""
    counts = [0, 0]
    route = MultiMap.route

    def counted(self, x):
        owner = route(self, x)
        counts[0] += int((owner >= 0).sum())
        counts[1] += owner.numel()
        return owner

    MultiMap.route = counted
    try:
        yield counts
    finally:
        MultiMap.route = route


def run_frames(system, dataset, frames: range, timer: PhaseTimer) -> float:
    """Seconds that ``system`` takes for ``frames`` (its mapping worker's queue included)."""
    begin = time.perf_counter()
    for index in frames:
        system.step(dataset[index], timer)
    system.slam_loop.close()
    return time.perf_counter() - begin


def result_of(system, timer: PhaseTimer, frames: range, seconds: float) -> dict:
    """Seconds per frame, per phase (seconds per frame, milliseconds per iteration) and the map's size."""
    return {"s_per_frame": seconds / len(frames), "phases": timer.window(frames),
            "submaps": len(system.state.scene.multimap), "keyframes": len(system.state.keyframes)}


def timed_frames(system, dataset, start: int, count: int, profile: bool = False) -> dict:
    """:func:`result_of` frames ``start .. start + count - 1``; with ``profile``, self CPU seconds per frame by
    op name."""
    timer, frames = PhaseTimer(), range(start, start + count)
    profiler = torch.profiler.profile(activities=[torch.profiler.ProfilerActivity.CPU]) if profile else None
    if profiler:
        profiler.__enter__()
    seconds = run_frames(system, dataset, frames, timer)
    if profiler:
        profiler.__exit__(None, None, None)
    result = result_of(system, timer, frames, seconds)
    if profiler:
        result["ops"] = {e.key: e.self_cpu_time_total / 1e6 / count for e in profiler.key_averages()}
    return result


def interleaved_frames(systems: dict, dataset, count: int, chunk: int) -> dict[int, dict]:
    """:func:`result_of` the ``count`` frames after each state (``systems``: state's frame -> system), run
    ``chunk`` frames at a time, state after state, the order reversed every chunk."""
    timers = {start: PhaseTimer() for start in systems}
    seconds = dict.fromkeys(systems, 0.0)
    order = list(systems)
    for offset in range(0, count, chunk):
        for start in order:
            frames = range(start + offset, start + min(offset + chunk, count))
            seconds[start] += run_frames(systems[start], dataset, frames, timers[start])
        order.reverse()
    return {start: result_of(system, timers[start], range(start, start + count), seconds[start])
            for start, system in systems.items()}


def report(name: str, at: list[int], runs: dict[int, list[dict]]) -> None:
    """One variant's table: per state, s/frame (median and per round), map size, and per phase s/frame and ms
    per iteration."""
    width = 28
    print(f"\n{name:34s}" + "".join(f"{f'after frame {s}':>{width}s}" for s in at))
    median = {s: statistics.median(r["s_per_frame"] for r in runs[s]) for s in at}
    print(f"{'s/frame (median of rounds)':34s}" + "".join(f"{median[s]:{width}.3f}" for s in at))
    print(f"{'  per round':34s}" + "".join(
        f"{' '.join(format(r['s_per_frame'], '.3f') for r in runs[s]):>{width}s}" for s in at))
    for key in ("submaps", "keyframes"):
        print(f"{key:34s}" + "".join(f"{runs[s][0][key]:{width}d}" for s in at))
    for phase in runs[at[0]][0]["phases"]:
        cells = []
        for s in at:
            per_frame = statistics.median(r["phases"][phase][0] for r in runs[s])
            per_iteration = statistics.median(r["phases"][phase][1] for r in runs[s])
            cells.append(f"{per_frame:.3f} s, {per_iteration:.0f} ms/it")
        print(f"  {phase:32s}" + "".join(f"{c:>{width}s}" for c in cells))
    print(f"{'growth':34s}{median[at[-1]] / median[at[0]]:{width}.2f}")


def main() -> None:
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--config", type=Path, default=REPO / "configs" / "synthetic_apartment.yaml")
    parser.add_argument("--root", help="--data.root for the config")
    parser.add_argument("--at", type=int, nargs="+", default=[100, 600],
                        help="frames after which the map's state is kept and timed (default 100 600)")
    parser.add_argument("--frames", type=int, default=10, help="frames timed after each state (default 10)")
    parser.add_argument("--rounds", type=int, default=3)
    parser.add_argument("--chunk", type=int, default=0, metavar="N",
                        help="run the states side by side, N frames of each in turn (default 0: each state's "
                             "frames in one go)")
    parser.add_argument("--threads", type=int, default=torch.get_num_threads())
    parser.add_argument("--variants", nargs="+", default=["default"], choices=list(VARIANTS))
    parser.add_argument("--profile", action="store_true", help="one profiled pass per state: the ops that grew")
    parser.add_argument("--inside", action="store_true",
                        help="one untimed pass per state: the share of encoded points inside a sub-map")
    parser.add_argument("--keep", type=Path,
                        help="a file for the states: read where it holds this config's states at --at, else "
                             "written after the first pass (which then need not be run again)")
    args = parser.parse_args()
    torch.set_num_threads(args.threads)
    at = sorted(args.at)
    config = read_config(args.config, args.root, at[-1] + args.frames)
    side_by_side = f", side by side in chunks of {args.chunk}" if args.chunk else ""
    print(f"{args.config.name}, states after frames {at}, {args.frames} frames each{side_by_side}, {args.rounds} "
          f"rounds, {torch.get_num_threads()} threads")
    cpp_kernel.load()

    torch.manual_seed(0)
    system, dataset = build(config, {})
    # The states depend on the config (not on how many frames are timed after them) and the thread count.
    data_options = {k: v for k, v in config["data"]["init_args"].items() if k != "max_frames"}
    key = {"config": yaml.safe_dump({**config, "data": {**config["data"], "init_args": data_options}}), "at": at,
           "threads": torch.get_num_threads()}
    kept = torch.load(args.keep, weights_only=False) if args.keep and args.keep.exists() else None
    if kept and kept["key"] == key:
        states = kept["states"]
        print(f"states read from {args.keep}")
    else:
        states = {}
        for index in range(at[-1]):
            system.step(dataset[index])
            if index + 1 in at:
                system.slam_loop.close()
                states[index + 1] = snapshot(system)
        if args.keep:
            atomic_write(args.keep, lambda tmp: torch.save({"key": key, "states": states}, tmp))
    del system

    configs = {name: variant_config(config, VARIANTS[name]) for name in args.variants}
    runs: dict[tuple[str, int], list[dict]] = {(name, start): [] for name in args.variants for start in at}
    for round_ in range(args.rounds):
        for name in args.variants:
            apply_switches(VARIANTS[name])
            if args.chunk:
                torch.manual_seed(round_)  # the renderer's jitter: every variant of a round draws the same
                systems = {start: restore(configs[name], states[start]) for start in at}
                for start, result in interleaved_frames(systems, dataset, args.frames, args.chunk).items():
                    runs[name, start].append(result)
                del systems
                continue
            for start in at:
                torch.manual_seed(round_)
                runs[name, start].append(timed_frames(restore(configs[name], states[start]), dataset, start,
                                                      args.frames))
    for name in args.variants:
        report(name, at, {s: runs[name, s] for s in at})
    median = {s: statistics.median(r["s_per_frame"] for r in runs[args.variants[0], s]) for s in at}

    if args.profile:
        apply_switches(VARIANTS[args.variants[0]])
        ops = {s: timed_frames(restore(configs[args.variants[0]], states[s]), dataset, s, args.frames,
                               profile=True)["ops"] for s in at}
        first, last = ops[at[0]], ops[at[-1]]
        grown = sorted(set(first) | set(last), key=lambda k: last.get(k, 0) - first.get(k, 0), reverse=True)
        print(f"\nops that grew most, self CPU ms per frame after frame {at[0]} -> after frame {at[-1]}:")
        for key in grown[:15]:
            print(f"  {key[:60]:60s} {1000 * first.get(key, 0):8.1f} -> {1000 * last.get(key, 0):8.1f}")
    if args.inside:
        print()
        apply_switches(VARIANTS[args.variants[0]])
        for start in at:
            with counting_routes() as counts:
                timed_frames(restore(configs[args.variants[0]], states[start]), dataset, start, args.frames)
            print(f"after frame {start}: {counts[1] / args.frames / 1e3:.0f} k points encoded per frame, "
                  f"{100 * counts[0] / max(counts[1], 1):.1f} % inside a sub-map")
    print(f"growth: {median[at[-1]] / median[at[0]]:.2f}")


if __name__ == "__main__":
    main()
