"""Lazy build-and-load of mute-slam's C++ extensions (``torch.utils.cpp_extension``), with a cache.

Nothing compiles at import. The first use of an extension builds it (about 40 s each on 2 cores) into a
folder keyed by its source and the torch version, under ``$MUTE_SLAM_CACHE`` or ``~/.cache/mute_slam``; later
processes load it in a fraction of a second. ``python -m mute_slam.native`` (which ``make install`` runs)
builds every extension at once, in parallel, so that no run or test pays for it. Where one cannot be built (no
compiler, ``MUTE_SLAM_NO_CPP=1``), callers get None and the reason, and fall back to pure PyTorch.
"""

from __future__ import annotations

import concurrent.futures
import fcntl
import hashlib
import os
import sys
from pathlib import Path
from types import ModuleType

import torch

_loaded: dict[Path, ModuleType | None] = {}
_failures: dict[Path, str] = {}


def build_name(source: Path) -> str:
    digest = hashlib.sha1(source.read_bytes() + torch.__version__.encode()).hexdigest()[:12]
    return f"mute_slam_{source.stem}_{digest}"


def cache_root() -> Path:
    """mute-slam's cache folder: ``$MUTE_SLAM_CACHE`` or ``~/.cache/mute_slam`` (kernels, synthetic data)."""
    return Path(os.environ.get("MUTE_SLAM_CACHE", Path.home() / ".cache" / "mute_slam"))


def cache_dir(source: Path) -> Path:
    return cache_root() / "kernels" / build_name(source)


def load_extension(source: Path) -> ModuleType | None:
    """The compiled module for ``source`` (a .cpp file), or None when it cannot be built."""
    if source in _loaded:
        return _loaded[source]
    module = None
    if os.environ.get("MUTE_SLAM_NO_CPP"):
        _failures[source] = "disabled by MUTE_SLAM_NO_CPP"
    else:
        try:
            from torch.utils import cpp_extension

            # The ninja that pip installs lives beside the interpreter, which may not be on PATH.
            bin_dir = str(Path(sys.executable).parent)
            if bin_dir not in os.environ.get("PATH", "").split(os.pathsep):
                os.environ["PATH"] = bin_dir + os.pathsep + os.environ.get("PATH", "")
            build = cache_dir(source)
            build.mkdir(parents=True, exist_ok=True)
            # torch takes a lock file in the build folder for every load; a process killed meanwhile (Ctrl-C
            # while a run starts) leaves it behind and every later load waits on it forever. Processes take
            # turns on this flock instead, which the OS releases when its holder dies, and the holder clears
            # torch's lock: nobody else can be building there.
            with open(build / ".mute_slam.lock", "w") as turn:
                fcntl.flock(turn, fcntl.LOCK_EX)
                (build / "lock").unlink(missing_ok=True)
                module = cpp_extension.load(
                    name=build_name(source),
                    sources=[str(source)],
                    extra_cflags=["-O3", "-march=native", "-fopenmp"],
                    extra_ldflags=["-fopenmp"],
                    build_directory=str(build),
                    verbose=False,
                )
        except Exception as error:  # noqa: BLE001 - any build failure means "use the fallback"
            lines = str(error).strip().splitlines()
            _failures[source] = f"{type(error).__name__}: {lines[-1] if lines else ''}"
    _loaded[source] = module
    return module


def failure(source: Path) -> str | None:
    """Why ``source`` is unavailable (None when it loaded or was never tried)."""
    return _failures.get(source)


def sources() -> list[Path]:
    """Every C++ extension source of the package."""
    return sorted(Path(__file__).parent.rglob("*.cpp"))


def _build(source: Path) -> str | None:
    _loaded.pop(source, None)  # a forked worker inherits its parent's loads; this one must try for itself
    load_extension(source)
    return failure(source)


def build_all() -> dict[Path, str | None]:
    """Build every source, one process each, at most one per core; the reason per source that could not be
    built (None: built or loaded)."""
    paths = sources()
    workers = max(1, min(len(paths), os.cpu_count() or 1))
    with concurrent.futures.ProcessPoolExecutor(workers) as pool:
        return dict(zip(paths, pool.map(_build, paths)))


def main() -> int:
    """Build every extension ahead of the first run; one line per source. Exit 0 even where one fails:
    mute-slam falls back to PyTorch."""
    for source, reason in build_all().items():
        name = source.relative_to(Path(__file__).parent)
        print(f"mute-slam: {name}: " + (f"not built ({reason}); the PyTorch fallback runs instead" if reason
                                         else f"built in {cache_dir(source)}"))
    return 0


if __name__ == "__main__":
    sys.exit(main())
