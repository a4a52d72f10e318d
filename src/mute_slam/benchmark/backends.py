"""Where the runs of a sweep execute: a pool on this machine, or tasks on a Ray cluster.

Each backend takes the runs still to do and calls ``progress.start``/``progress.end`` as they go; a record
per run comes back (see :func:`mute_slam.benchmark.execute.execute`). Run folders end up under ``out``
either way: Ray ships a run's folder to its node (to continue from a checkpoint) and back.
"""

from __future__ import annotations

import io
import os
import shutil
import tarfile
import tempfile
from concurrent.futures import ThreadPoolExecutor
from pathlib import Path

from mute_slam.benchmark.execute import execute, stop_all, unfinished
from mute_slam.benchmark.progress import SweepProgress
from mute_slam.benchmark.suite import RunSpec
from mute_slam.errors import DataError


def cores() -> int:
    return len(os.sched_getaffinity(0)) if hasattr(os, "sched_getaffinity") else os.cpu_count() or 1


def local_workers(workers: int | None, threads: int) -> int:
    """Runs at once on this machine: ``--workers`` (default: as many as fit), never more threads than cores."""
    available = cores()
    if workers is None:
        return max(1, available // threads)
    if workers < 1 or workers * threads > available:
        raise DataError(f"--workers {workers}: {workers} x {threads} thread(s) per run is more than this "
                        f"machine's {available} cores (use --workers {max(1, available // threads)})")
    return workers


def run_local(specs: list[RunSpec], out: Path, retries: int, workers: int, progress: SweepProgress) -> list[dict]:
    """A pool of ``workers`` threads, each running one worker process at a time (the thread only waits)."""

    def one(spec: RunSpec) -> dict:
        progress.start(spec)
        record = execute(spec, spec.folder(out), retries)
        progress.end(spec, record)
        return record

    with ThreadPoolExecutor(max_workers=workers, thread_name_prefix="benchmark-run") as pool:
        futures = [pool.submit(one, spec) for spec in specs]
        try:
            return [future.result() for future in futures]
        except KeyboardInterrupt:
            stop_all()  # before the pool waits for its threads, which wait for their runs
            raise


# ---- Ray ----------------------------------------------------------------------------------------------

def start_ray(address: str | None, num_cpus: int):
    """Connect to the cluster at ``address`` (``auto``, ``HOST:PORT``), or start a private one here: bound to
    127.0.0.1 only, no dashboard, no usage statistics."""
    os.environ.setdefault("RAY_USAGE_STATS_ENABLED", "0")
    if address is None:
        # Ray resolves a loopback node address to the machine's public one (so that other nodes can reach
        # it) unless clusters are off; off, every server of the local instance binds to 127.0.0.1.
        os.environ["RAY_ENABLE_WINDOWS_OR_OSX_CLUSTER"] = "0"
    try:
        import ray
    except ImportError:
        raise DataError("--backend ray needs Ray: pip install 'mute-slam[ray]'") from None
    if address is None:
        ray.init(num_cpus=num_cpus, _node_ip_address="127.0.0.1", include_dashboard=False, log_to_driver=False,
                 configure_logging=False)
    else:
        try:
            ray.init(address=address, log_to_driver=False, configure_logging=False)
        except (ConnectionError, ValueError, RuntimeError) as error:
            raise DataError(f"--address {address}: cannot connect to a Ray cluster ({error})") from None
    return ray


def run_ray(specs: list[RunSpec], out: Path, retries: int, address: str | None, num_cpus: int,
            progress: SweepProgress) -> list[dict]:
    """Each run a Ray task with ``num_cpus`` = its threads; its folder travels as a tar archive."""
    ray = start_ray(address, num_cpus)
    try:
        threads = max(spec.threads for spec in specs)
        progress.slots = max(1, int(ray.cluster_resources().get("CPU", num_cpus)) // threads)
        task = ray.remote(_ray_task)
        pending = {}
        for index, spec in enumerate(specs):
            folder = spec.folder(out)
            ref = task.options(num_cpus=spec.threads, max_retries=0).remote(spec.to_dict(), pack(folder), retries)
            pending[ref] = index
            progress.start(spec)
        records: list[dict | None] = [None] * len(specs)
        while pending:
            [ref], _ = ray.wait(list(pending), num_returns=1)
            index = pending.pop(ref)
            spec = specs[index]
            try:
                record, archive = ray.get(ref)
                unpack(archive, spec.folder(out))
            except ray.exceptions.RayError as error:  # the node or worker died: the run is not done
                record = unfinished(spec, "failed", f"Ray task failed: {str(error).splitlines()[0]}", 1, None)
            records[index] = record
            progress.end(spec, record)
        return records
    finally:
        ray.shutdown()


def _ray_task(spec: dict, archive: bytes, retries: int) -> tuple[dict, bytes]:
    """On a Ray worker: unpack the run folder in a scratch folder, run, pack it up again."""
    spec = RunSpec.from_dict(spec)
    with tempfile.TemporaryDirectory(prefix="mute-slam-bench-") as scratch:
        folder = Path(scratch) / spec.folder(Path(".")).name
        unpack(archive, folder)
        record = execute(spec, folder, retries)
        return record, pack(folder)


def pack(folder: Path) -> bytes:
    """The folder as a gzip'd tar (empty bytes when it does not exist)."""
    if not folder.is_dir():
        return b""
    buffer = io.BytesIO()
    with tarfile.open(fileobj=buffer, mode="w:gz", compresslevel=1) as tar:
        tar.add(folder, arcname=".")
    return buffer.getvalue()


def unpack(archive: bytes, folder: Path) -> None:
    """Replace ``folder`` with the archive's contents, completely or not at all."""
    if not archive:
        return
    folder.parent.mkdir(parents=True, exist_ok=True)
    staging = Path(tempfile.mkdtemp(prefix=f".{folder.name}.", dir=folder.parent))
    with tarfile.open(fileobj=io.BytesIO(archive), mode="r:gz") as tar:
        tar.extractall(staging, filter="data")
    old = folder.with_name(f".{folder.name}.old")
    if folder.exists():
        folder.rename(old)
    staging.rename(folder)
    shutil.rmtree(old, ignore_errors=True)
