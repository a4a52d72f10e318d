"""Seconds per frame of MUTE-SLAM split by phase and by op, peak memory and ATE, for variants side by side.

Every variant runs the same config on the same frames in this one process (library use, no Trainer, so no
TensorBoard or mesh callbacks: the "callbacks" share of a CLI run is not in these numbers). Phases come
from the loop's own results (tracking, mapping, BA; allocation and keyframing are the rest of the frame;
with concurrency the mapping side runs beside tracking, so the phases add up to more than the frame time);
ops from one profiled pass of the first variant (PyTorch's profiler, self CPU time by op name).
Run, e.g.::

    python benchmarks/frame_time.py                                  # demo config, synthetic room, 30 frames
    python benchmarks/frame_time.py --config configs/tum.yaml --root ../shared/data/tum_fr1_xyz_37
    python benchmarks/frame_time.py --frames 60 --variants default no_early_stop --rounds 2
    python benchmarks/frame_time.py --config configs/synthetic_apartment.yaml --frames 650 --growth 100

The last line is ``seconds per frame: <x>`` of the first variant.
"""

from __future__ import annotations

import argparse
import copy
import resource
import statistics
import time
from pathlib import Path

import torch
import yaml

import mute_slam  # noqa: F401 - CPU set-up
from mute_slam.components import MLPDecoder
from mute_slam.encoding import cpp_kernel
from mute_slam.hooks import PhaseResult, SLAMHooks, TrackingResult
from mute_slam.map import MultiMap
from mute_slam.map.submap import SubMap
from mute_slam.metrics import TooFewPairs
from mute_slam.metrics.trajectory_report import trajectory_ate
from mute_slam.run_config import instantiate

REPO = Path(__file__).resolve().parents[1]

# name: overrides merged into the config's ``model`` section; ``_shared_lookup`` is SubMap.shared_lookup,
# ``_one_pass`` MultiMap.one_pass, ``_onednn`` MLPDecoder.onednn.
VARIANTS: dict[str, dict] = {
    "default": {},  # the config as it is (tracking stops early at 3e-4, one lookup pass, sequential)
    "no_early_stop": {"tracking": {"stop_below": 0.0}},
    "odometry": {"tracking": {"odometry": True}},  # the initial pose refined by ICP of the last keyframe's depth
    "constant_velocity": {"tracking": {"odometry": False}},  # the paper's guess alone
    "early_stop_6e-4": {"tracking": {"stop_below": 6e-4}},
    "separate_lookups": {"_shared_lookup": False},
    "one_pass": {"_one_pass": True},  # a batch over several sub-maps in one kernel call (not one call per sub-map)
    "concurrent": {"concurrency": {"enabled": True}},
    "decoders_onednn": {"_onednn": True},  # the decoders' layers through oneDNN, not PyTorch's modules (MKL)
    "sparse_tables": {"mapping": {"sparse_tables": True}},  # row-sparse table gradients, lazy Adam
    "dense_tables": {"mapping": {"sparse_tables": False}},  # dense table gradients, Adam over whole tables
    "no_relocalisation": {"relocalisation": {"enabled": False}},  # no relocalisation (loop closure keeps features)
    "no_loop_closure": {"loop_closure": {"enabled": False}},  # no loop search at keyframes
    "no_places": {"relocalisation": {"enabled": False}, "loop_closure": {"enabled": False}},  # no place features
    "tracking_stratified_32": {"tracking": {"n_stratified": 32}},  # free-space samples per ray in tracking
    "tracking_stratified_16": {"tracking": {"n_stratified": 16}},
    "tracking_stratified_8": {"tracking": {"n_stratified": 8}},
    "mapping_stratified_24": {"mapping": {"n_stratified": 24}},  # ... in mapping and BA
    "mapping_stratified_16": {"mapping": {"n_stratified": 16}},
    "color_where_weighted": {"renderer": {"init_args": {"color_min_weight": 1e-4}}},  # colour where weight >= 1e-4
    "color_everywhere": {"renderer": {"init_args": {"color_min_weight": 0.0}}},  # colour at every sample
    "far_bounds": {"_top": {"submaps": {"depth_factor": 1.2}}},  # sub-map boxes over the rays' far bounds
    "surface_points": {"_top": {"submaps": {"depth_factor": 1.0}}},  # ... over the surface points (the paper)
    "observed_rays": {"tracking": {"observed_voxel": 0.05}},  # tracking's rays into space a keyframe observed
    "every_pixel": {"tracking": {"observed_voxel": 0.0}},  # ... from every pixel (the paper)
    "current_refined": {"mapping": {"optimise_current": True}},  # mapping refines the current frame's pose (the paper)
    # both as the paper: the demo config before 2026-12-24's observed rays
    "paper_rays_current": {"tracking": {"observed_voxel": 0.0}, "mapping": {"optimise_current": True}},
    "mapping_iters_20": {"mapping": {"iters": 20}},  # the reference code's TUM budget (tum, replica, synthetic configs)
    "mapping_iters_10": {"mapping": {"iters": 10}},  # half of it (suites/mapping_budgets.yaml: a trade-off)
    # the first frame's mapping: colour at every sample in all its iterations, or in the first 20 only
    "first_color_all": {"mapping": {"first_color_iters": None}},
    "first_color_20": {"mapping": {"first_color_iters": 20}},
}

# Op categories of the profile, by op-name fragment (first match wins), self CPU time.
CATEGORIES = [
    ("encoder backward", ("_HashGridFunctionBackward",)),
    ("encoder forward", ("_HashGridFunction",)),
    ("optimiser step", ("_fused_adam", "Optimizer.step", "adam")),
    ("decoders (linear, activations)", ("addmm", "aten::mm", "linear", "relu", "threshold_backward", "AddmmBackward",
                                        "MmBackward", "softplus", "sigmoid_backward")),
    ("indexing and copies", ("index", "gather", "scatter", "copy_", "cat", "stack", "nonzero", "masked", "where",
                             "clone", "contiguous", "zero_", "fill_", "empty")),
]


class PhaseTimer(SLAMHooks):
    """Each run of a phase (frame index, phase, seconds, iterations), from the results the loop hands to the
    end hooks: totals per phase, and the growth report's split by window."""

    PHASES = ("tracking", "mapping", "bundle adjustment", "loop closure")

    def __init__(self) -> None:
        self.records: list[tuple[int, str, float, int]] = []

    @property
    def seconds(self) -> dict[str, float]:
        return {phase: sum(s for _, name, s, _ in self.records if name == phase) for phase in self.PHASES}

    def _add(self, frame, phase: str, result: PhaseResult) -> None:
        self.records.append((frame.index, phase, result.seconds, result.iterations))

    def on_tracking_end(self, frame, result: TrackingResult) -> None:
        self._add(frame, "tracking", result)

    def on_mapping_end(self, frame, result: PhaseResult) -> None:
        self._add(frame, "mapping", result)

    def on_bundle_adjustment_end(self, frame, result: PhaseResult) -> None:
        self._add(frame, "bundle adjustment", result)

    def on_loop_closed(self, frame, result: PhaseResult) -> None:
        self._add(frame, "loop closure", result)  # pose graph and settling BA; the loop search is in "rest"

    def window(self, frames: range) -> dict[str, tuple[float, float]]:
        """Per phase over ``frames``: (seconds per frame, milliseconds per iteration): does a phase grow by
        running more iterations or by each iteration costing more?"""
        out = {}
        for phase in self.PHASES:
            runs = [(s, n) for index, name, s, n in self.records if name == phase and index in frames]
            seconds, iterations = sum(s for s, _ in runs), sum(n for _, n in runs)
            out[phase] = (seconds / len(frames), 1000 * seconds / iterations if iterations else float("nan"))
        return out


def merge(base: dict, overrides: dict) -> dict:
    out = copy.deepcopy(base)
    for key, value in overrides.items():
        out[key] = merge(out.get(key) or {}, value) if isinstance(value, dict) else value
    return out


def read_config(path: Path, root: str | None = None, max_frames: int | None = None) -> dict:
    """The config at ``path`` with its data section's root and frame count overridden where given."""
    config = yaml.safe_load(path.read_text())
    data = config["data"].setdefault("init_args", {})
    if max_frames:
        data["max_frames"] = max_frames
    if root:
        data["root"] = root
    return config


def variant_config(config: dict, variant: dict) -> dict:
    """The config with a variant's overrides merged into ``model`` (and its ``_top`` ones at the top level, where
    the ``submaps:`` and ``keyframes:`` sections are)."""
    return merge(config, {"model": {k: v for k, v in variant.items() if not k.startswith("_")},
                          **variant.get("_top", {})})


def apply_switches(variant: dict) -> None:
    """The process-wide switches a variant sets outside the config (``_shared_lookup``: SubMap.shared_lookup,
    ``_one_pass``: MultiMap.one_pass, ``_onednn``: MLPDecoder.onednn)."""
    SubMap.shared_lookup = variant.get("_shared_lookup", True)
    MultiMap.one_pass = variant.get("_one_pass", False)
    MLPDecoder.onednn = variant.get("_onednn", False)


def build(config: dict, variant: dict):
    apply_switches(variant)
    model, data = instantiate(variant_config(config, variant), with_data=True)
    return model, data.dataset


def reset_peak_memory() -> None:
    Path("/proc/self/clear_refs").write_text("5")  # Linux: resets VmHWM, the peak resident set


def peak_memory_mb() -> float:
    for line in Path("/proc/self/status").read_text().splitlines():
        if line.startswith("VmHWM:"):
            return int(line.split()[1]) / 1024
    return resource.getrusage(resource.RUSAGE_SELF).ru_maxrss / 1024


def run(config: dict, variant: dict, profile: bool = False, growth: int = 0) -> dict:
    torch.manual_seed(0)
    system, dataset = build(config, variant)
    timer = PhaseTimer()
    reset_peak_memory()
    profiler = torch.profiler.profile(activities=[torch.profiler.ProfilerActivity.CPU]) if profile else None
    start = time.perf_counter()
    if profiler:
        profiler.__enter__()
    for index in range(len(dataset)):
        system.step(dataset[index], timer)
    system.slam_loop.close()  # a mapping worker finishes its queue
    if profiler:
        profiler.__exit__(None, None, None)
    wall = time.perf_counter() - start
    seconds = system.slam_loop.frame_seconds
    state = system.state
    try:
        ate = trajectory_ate(state.trajectory).rmse
    except TooFewPairs:
        ate = float("nan")
    frames = len(seconds)
    phases = {name: s / frames for name, s in timer.seconds.items()}
    rest = sum(seconds) / frames - sum(phases.values())
    phases["allocation, keyframing, odometry, place features, loop search, rest"] = rest
    result = {"frames": frames, "s_per_frame": sum(seconds) / frames, "median": statistics.median(seconds),
              "after_first": statistics.mean(seconds[1:]) if frames > 1 else float("nan"),
              "wall": wall, "phases": phases, "ate_cm": ate * 100, "peak_mb": peak_memory_mb(),
              "iterations": system.slam_loop.tracking.progress.iterations, "submaps": len(state.scene.multimap)}
    if growth and frames > 2 * growth:  # the first window starts after frame 0 (its 100 mapping iterations)
        result["first_window"] = statistics.mean(seconds[1:growth + 1])
        result["last_window"] = statistics.mean(seconds[-growth:])
        result["growth"] = result["last_window"] / result["first_window"]
        result["windows"] = (timer.window(range(1, growth + 1)), timer.window(range(frames - growth, frames)))
    if profiler:
        result["ops"] = op_shares(profiler)
    return result


def median_times(runs: list[dict]) -> dict:
    """The first run's result with each time replaced by its median over ``runs`` (the rest is deterministic
    for a thread count: ATE, iterations, sub-maps)."""
    result = dict(runs[0])
    for key in ("s_per_frame", "median", "after_first", "wall", "first_window", "last_window", "growth"):
        if key in result:
            result[key] = statistics.median(r[key] for r in runs)
    result["phases"] = {phase: statistics.median(r["phases"][phase] for r in runs) for phase in runs[0]["phases"]}
    return result


def op_shares(profiler) -> dict[str, float]:
    totals = {name: 0.0 for name, _ in CATEGORIES}
    totals["other (renderer, losses, ...)"] = 0.0
    for event in profiler.key_averages():
        for name, fragments in CATEGORIES:
            if any(f.lower() in event.key.lower() for f in fragments):
                totals[name] += event.self_cpu_time_total
                break
        else:
            totals["other (renderer, losses, ...)"] += event.self_cpu_time_total
    whole = sum(totals.values()) or 1.0
    return {name: value / whole for name, value in totals.items()}


def main() -> None:
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--config", type=Path, default=REPO / "configs" / "synthetic.yaml")
    parser.add_argument("--root", help="--data.root for the config")
    parser.add_argument("--frames", type=int, default=30, help="frames to run (default 30)")
    parser.add_argument("--variants", nargs="+", default=list(VARIANTS), choices=list(VARIANTS))
    parser.add_argument("--threads", type=int, default=torch.get_num_threads())
    parser.add_argument("--rounds", type=int, default=1,
                        help="run the variants this many times in turn (A B A B ...) and report each one's median "
                             "times: on a noisy machine one slow stretch then does not decide a comparison")
    parser.add_argument("--no-profile", action="store_true", help="skip the profiled pass")
    parser.add_argument("--growth", type=int, default=0, metavar="N",
                        help="also report s/frame over frames 1..N and over the last N frames, and their ratio "
                             "(does the frame time stay flat as the map grows?)")
    args = parser.parse_args()
    torch.set_num_threads(args.threads)
    config = read_config(args.config, args.root, args.frames)
    print(f"{args.config.name}, {args.frames} frames, {torch.get_num_threads()} threads")
    cpp_kernel.load()  # a first build (about 30 s) must not count as frame 0, as in fit's on_fit_start
    rounds = [{name: run(config, VARIANTS[name], growth=args.growth) for name in args.variants}
              for _ in range(max(1, args.rounds))]
    results = {name: median_times([r[name] for r in rounds]) for name in args.variants}
    if len(rounds) > 1:
        print(f"times: median of {len(rounds)} rounds; s/frame per round: " + "; ".join(
            f"{name} " + " ".join(f"{r[name]['s_per_frame']:.3f}" for r in rounds) for name in args.variants))

    names = list(results)
    width = max(18, *(len(n) + 2 for n in names))
    print(f"\n{'':36s}" + "".join(f"{n:>{width}s}" for n in names))
    rows = [("s/frame (mean)", "s_per_frame", "{:.3f}"), ("s/frame (median)", "median", "{:.3f}"),
            ("s/frame after frame 0", "after_first", "{:.3f}"),
            ("ATE RMSE cm", "ate_cm", "{:.2f}"), ("peak resident MB", "peak_mb", "{:.0f}"),
            ("tracking iterations", "iterations", "{:d}"), ("sub-maps", "submaps", "{:d}")]
    if "growth" in results[names[0]]:
        rows += [(f"s/frame frames 1-{args.growth}", "first_window", "{:.3f}"),
                 (f"s/frame last {args.growth} frames", "last_window", "{:.3f}"),
                 ("  last / first", "growth", "{:.2f}")]
    for label, key, fmt in rows:
        print(f"{label:36s}" + "".join(f"{fmt.format(results[n][key]):>{width}s}" for n in names))
    for phase in results[names[0]]["phases"]:
        label = f"  {phase} s/frame"
        print(f"{label:36s}" + "".join(f"{results[n]['phases'][phase]:{width}.3f}" for n in names))
    if "windows" in results[names[0]]:
        print(f"\nby phase, frames 1-{args.growth} -> last {args.growth} frames: s/frame, ms per iteration")
        for phase in results[names[0]]["windows"][0]:
            cells = []
            for n in names:
                (s0, i0), (s1, i1) = (w[phase] for w in results[n]["windows"])
                cells.append(f"{s0:.3f} -> {s1:.3f}, {i0:.0f} -> {i1:.0f} ms")
            print(f"  {phase:34s}" + "".join(f"{c:>{max(width, 32)}s}" for c in cells))
    if not args.no_profile:
        ops = run(config, VARIANTS[names[0]], profile=True)["ops"]
        print(f"\nops of '{names[0]}' (profiled pass, share of self CPU time):")
        for name, share in ops.items():
            print(f"  {name:34s} {100 * share:5.1f} %")
    print(f"seconds per frame: {results[names[0]]['s_per_frame']:.3f}")


if __name__ == "__main__":
    main()
