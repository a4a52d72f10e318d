"""``mute-slam benchmark`` end to end on suites/smoke.yaml (tiny fits; 6 of its 10 runs: two configs of one row,
and a row with one config): the local pool, a local Ray cluster (the same table), a second call that runs
nothing, a killed sweep that resumes, and a failing row."""

from __future__ import annotations

import json
import os
import secrets
import signal
import socket
import subprocess
import sys
import time
from pathlib import Path

import psutil
import pytest

from conftest import REPO, default_sigint

SMOKE = REPO / "suites" / "smoke.yaml"
# Columns that depend only on the computation (single-thread runs are deterministic), not on timing.
EXACT = ["ate_rmse_cm", "accuracy_cm", "completion_cm", "completion_ratio_5cm_pct", "completion_ratio_1cm_pct",
         "depth_l1_cm", "parameters", "submaps", "frames"]
LOCAL_SUBSET = ["--only", "room/MUTE-SLAM", "room/w/o tri-plane", "apartment/*"]  # each run costs 15-20 s
RAY_SUBSET = ["--only", "apartment/*"]  # one run per worker


def benchmark(*args, check=True, env=None) -> subprocess.CompletedProcess:
    result = subprocess.run([sys.executable, "-m", "mute_slam.cli", "benchmark", *map(str, args)],
                            capture_output=True, text=True, env=env, timeout=600)
    if check and result.returncode != 0:
        raise AssertionError(f"exit {result.returncode}\n{result.stdout[-3000:]}\n{result.stderr[-3000:]}")
    return result


def results(out: Path) -> dict:
    return json.loads((out / "results.json").read_text())


def logs(out: Path) -> dict[str, str]:
    return {str(p.relative_to(out)): p.read_text() for p in sorted(out.glob("runs/*/*/*/log.txt"))}


@pytest.fixture(scope="module")
def local_sweep(tmp_path_factory) -> Path:
    out = tmp_path_factory.mktemp("bench_local")
    benchmark(SMOKE, "--out", out, "--workers", 2, *LOCAL_SUBSET)
    return out


def test_local_sweep_writes_the_tables_from_its_run_folders(local_sweep):
    data = results(local_sweep)
    assert len(data["runs"]) == 6 and {r["status"] for r in data["runs"]} == {"finished"}
    for run in data["runs"]:
        folder = local_sweep / run["folder"]
        [version] = folder.glob("version_*")
        evaluation = json.loads((version / "eval.json").read_text())
        metrics = json.loads((version / "metrics.json").read_text())
        assert run["ate_rmse_cm"] == pytest.approx(100 * evaluation["ate_rmse_m"])
        assert run["completion_ratio_5cm_pct"] == pytest.approx(100 * evaluation["completion_ratio_5cm"])
        assert run["frames"] == metrics["frames"] == 8 and run["peak_rss_mb"] == pytest.approx(metrics["peak_rss_mb"])
        assert 100 < run["peak_rss_mb"] < 8000
        assert run["ate_rmse_cm"] < 20  # tiny budgets, but tracked: the camera moves more than that
    for line in data["summary"]:
        mine = [r["ate_rmse_cm"] for r in data["runs"] if (r["row"], r["config"]) == (line["row"], line["config"])]
        assert line["finished"] == 2 and line["ate_rmse_cm"] == pytest.approx(sum(mine) / 2)
    table = (local_sweep / "results.md").read_text()
    assert "| room | w/o tri-plane | 2/2 |" in table and "**" in table
    assert len((local_sweep / "results.csv").read_text().splitlines()) == 1 + 6 + 3


def test_a_second_call_runs_nothing(local_sweep):
    before = logs(local_sweep)
    result = benchmark(SMOKE, "--out", local_sweep, "--workers", 2, *LOCAL_SUBSET)
    assert logs(local_sweep) == before  # no run started again
    assert "6 of 6 runs done, 0 failed" in result.stdout
    assert {r["status"] for r in results(local_sweep)["runs"]} == {"cached"}


def _free_port() -> int:
    with socket.socket() as s:
        s.bind(("127.0.0.1", 0))
        return s.getsockname()[1]


def _ray_listening_addresses() -> set[str]:
    addresses = set()
    for process in psutil.process_iter(["name", "cmdline"]):
        try:
            text = " ".join([process.info["name"] or "", *(process.info["cmdline"] or [])])
            if "ray" in text and ("gcs_server" in text or "raylet" in text or "ray::" in text or "ray/" in text):
                for c in process.net_connections(kind="inet"):
                    if c.status == psutil.CONN_LISTEN:
                        addresses.add(c.laddr.ip)
        except (psutil.NoSuchProcess, psutil.AccessDenied):
            continue
    return addresses


def _start_ray_head(ray: Path, env: dict) -> int:
    """Start a Ray head node on 127.0.0.1 and return its port. A second try on another port if the first fails
    (a port free when chosen can be taken before Ray binds it; seen once in CI, without the error, which is
    why the failure message now carries Ray's own)."""
    for _ in range(2):
        port = _free_port()
        started = subprocess.run([ray, "start", "--head", "--node-ip-address=127.0.0.1", f"--port={port}",
                                  "--num-cpus=2", "--include-dashboard=false", "--disable-usage-stats"], env=env,
                                 capture_output=True, text=True, timeout=120)
        if started.returncode == 0:
            return port
        subprocess.run([ray, "stop", "--force"], env=env, capture_output=True, timeout=120)
    pytest.fail(f"ray start failed twice; the last time: {(started.stdout + started.stderr)[-3000:]}")


def test_ray_cluster_gives_the_same_table(local_sweep, tmp_path):
    # Ray's clusters take a token by default (ray-project/ray#64755): without one `ray start --head` refuses on a
    # machine that never made one. The head and the client get this test's own.
    env = dict(os.environ, RAY_USAGE_STATS_ENABLED="0", RAY_ENABLE_WINDOWS_OR_OSX_CLUSTER="0",
               RAY_AUTH_TOKEN=secrets.token_hex(32))
    ray = Path(sys.executable).with_name("ray")
    port = _start_ray_head(ray, env)
    try:
        assert _ray_listening_addresses() <= {"127.0.0.1", "::ffff:127.0.0.1"}, "Ray listens beyond 127.0.0.1"
        out = tmp_path / "bench_ray"
        benchmark(SMOKE, "--out", out, "--backend", "ray", "--address", f"127.0.0.1:{port}", *RAY_SUBSET, env=env)
    finally:
        subprocess.run([ray, "stop"], env=env, capture_output=True, timeout=120)
    local, remote = results(local_sweep), results(out)
    assert len(remote["runs"]) == 2 and {r["status"] for r in remote["runs"]} == {"finished"}
    pairs = [(b["row"], b["config"]) for b in remote["summary"]]
    assert pairs == [("apartment", "MUTE-SLAM")]
    for b in remote["summary"]:
        [a] = [a for a in local["summary"] if (a["row"], a["config"]) == (b["row"], b["config"])]
        for key in EXACT:
            assert b[key] == pytest.approx(a[key], rel=1e-9), (a["row"], a["config"], key)
    for run in remote["runs"]:  # gathered back: every run folder is under --out
        assert (out / run["folder"] / "result.json").is_file()
        assert list((out / run["folder"]).glob("version_*/mesh/final.ply"))


def test_ray_without_address_starts_a_private_cluster_and_redoes_only_what_is_missing(local_sweep):
    target = next(local_sweep.glob("runs/room/MUTE-SLAM/seed1-*"))
    (target / "result.json").unlink()  # as if the sweep had died between the fit and its result
    before = logs(local_sweep)
    benchmark(SMOKE, "--out", local_sweep, "--backend", "ray", "--only", "room/MUTE-SLAM")
    after = logs(local_sweep)
    changed = [name for name in after if after[name] != before[name]]
    assert changed == [str((target / "log.txt").relative_to(local_sweep))]
    assert "finished earlier; evaluating it" in after[changed[0]]  # the fit was not run again
    runs = {(r["row"], r["config"], r["seed"]): r["status"] for r in results(local_sweep)["runs"]}
    assert runs == {("room", "MUTE-SLAM", 0): "cached", ("room", "MUTE-SLAM", 1): "finished"}


@pytest.mark.parametrize("how", [signal.SIGINT, signal.SIGKILL], ids=["ctrl-c", "kill-9"])
def test_stopped_sweep_resumes_without_rerunning_finished_runs(tmp_path, how):
    """Ctrl-C ends the running fits (exit 130, their checkpoints kept); kill -9 takes them along too."""
    out = tmp_path / "bench_killed"
    only = ["--only", "room/MUTE-SLAM", "--workers", "1"]  # seed 0, then seed 1
    command = [sys.executable, "-m", "mute_slam.cli", "benchmark", str(SMOKE), "--out", str(out), *only]
    sweep = subprocess.Popen(command, stdout=subprocess.DEVNULL, stderr=subprocess.PIPE, text=True,
                             preexec_fn=default_sigint)

    def second_run_has_a_checkpoint() -> bool:
        return bool(list(out.glob("runs/*/*/*/result.json"))) and any(
            not (p.parents[2] / "result.json").is_file() for p in out.glob("runs/*/*/*/version_*/checkpoints/last.ckpt"))

    deadline = time.monotonic() + 300
    while time.monotonic() < deadline and not second_run_has_a_checkpoint():
        time.sleep(0.05)
    assert sweep.poll() is None, "the sweep ended before it could be killed"
    sweep.send_signal(how)
    _, said = sweep.communicate(timeout=60)
    if how == signal.SIGINT:
        assert sweep.returncode == 130 and "mute-slam benchmark: error: interrupted: 1 of 2 runs done" in said
    else:
        assert sweep.returncode == -signal.SIGKILL
    time.sleep(1.0)
    workers = [p for p in psutil.process_iter(["cmdline"]) if str(out) in " ".join(p.info["cmdline"] or [])]
    assert not workers, "runs outlived the killed sweep"
    finished = {p.parent for p in out.glob("runs/*/*/*/result.json")}
    interrupted = {p.parent for p in out.glob("runs/*/*/*/log.txt")} - finished
    assert finished and interrupted
    [killed] = interrupted
    fit_done = (killed / "fit.json").is_file()  # killed in eval, after the fit
    before = logs(out)
    result = benchmark(SMOKE, "--out", out, *only)
    after = logs(out)
    for folder in finished:
        name = str((folder / "log.txt").relative_to(out))
        assert after[name] == before[name]
    second = after[str((killed / "log.txt").relative_to(out))].split("=== attempt")[-1]
    # continued from its last checkpoint in the same run folder (or only evaluated, if the fit had finished)
    assert ("finished earlier; evaluating it" if fit_done else "--ckpt_path last") in second
    assert [p.name for p in killed.glob("version_*")] == ["version_0"]
    data = results(out)
    assert [r["status"] for r in data["runs"]] == ["cached", "finished"]
    assert [r["frames"] for r in data["runs"]] == [8, 8]  # the resumed fit went on to the end
    assert "done earlier: room / MUTE-SLAM / seed 0" in result.stderr


def test_failing_row_is_reported_and_the_others_finish(tmp_path):
    suite = tmp_path / "suite.yaml"
    suite.write_text(
        "seeds: [0]\nthreads: 1\neval: {samples: 20000, depth_views: 10}\n"
        "configs: [{name: ok}, {name: broken, args: {model.no_such_option: 1}}]\n"
        f"rows: [{{name: room, config: [{REPO}/configs/synthetic.yaml, {REPO}/suites/tiny.yaml]}}]\n")
    out = tmp_path / "bench"
    result = benchmark(suite, "--out", out, check=False)
    assert result.returncode == 1
    runs = {r["config"]: r for r in results(out)["runs"]}
    assert runs["ok"]["status"] == "finished" and runs["ok"]["ate_rmse_cm"] is not None
    assert runs["broken"]["status"] == "failed" and "no_such_option" in runs["broken"]["error"]
    assert "FAILED: room / broken / seed 0" in result.stderr
    assert "- room / broken / seed 0: failed:" in (out / "results.md").read_text()
