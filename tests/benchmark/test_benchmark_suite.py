"""Suite files, the result tables and --compare, on hand-made inputs with known answers (no fit runs)."""

from __future__ import annotations

import csv
import io
import json
from pathlib import Path

import pytest

from conftest import REPO
from mute_slam.benchmark.backends import local_workers, pack, unpack
from mute_slam.benchmark.compare import compare, format_comparison, read_results
from mute_slam.benchmark.execute import last_error
from mute_slam.benchmark.results import markdown, run_row, summary_rows, write_results
from mute_slam.benchmark.suite import load_suite, slug
from mute_slam.benchmark.worker import eval_argv, resumable
from mute_slam.errors import DataError

SUITES = REPO / "suites"


def test_smoke_suite_expands_rows_configs_and_seeds():
    suite = load_suite(SUITES / "smoke.yaml")
    assert suite.pairs == [("room", "MUTE-SLAM"), ("room", "w/o global BA"), ("room", "w/o tri-plane"),
                           ("room", "w/o multi-map"), ("apartment", "MUTE-SLAM")]
    assert len(suite.runs) == 10 and {r.seed for r in suite.runs} == {0, 1}
    no_ba = next(r for r in suite.runs if r.config == "w/o global BA")
    assert [name for name, _ in no_ba.configs] == ["synthetic.yaml", "tiny.yaml", "no_ba.yaml"]
    assert no_ba.configs[2][1] == (REPO / "configs/ablations/no_ba.yaml").read_text()
    assert len({r.key for r in suite.runs}) == 10  # seeds and configs all differ
    assert no_ba.folder(Path("/out")).parent == Path("/out/runs/room/w-o_global_BA")


def test_every_shipped_suite_loads():
    for path in sorted(SUITES.glob("*.yaml")):
        if path.name != "tiny.yaml":  # a config overlay, not a suite
            assert load_suite(path, data_dir="/nowhere").runs, path


def _suite(tmp_path, text: str, config_text: str = "model: {tracking: {iters: 3}}\n") -> Path:
    (tmp_path / "base.yaml").write_text(config_text)
    (tmp_path / "suite.yaml").write_text(text)
    return tmp_path / "suite.yaml"


def test_key_follows_what_the_run_reads(tmp_path):
    text = "seeds: [3]\nrows:\n  - {name: a, config: base.yaml, args: {model.tracking.rays: 10}}\n"
    key = load_suite(_suite(tmp_path, text)).runs[0].key
    assert load_suite(_suite(tmp_path, text)).runs[0].key == key
    assert load_suite(_suite(tmp_path, text.replace("name: a", "name: b"))).runs[0].key == key  # names: folder only
    assert load_suite(_suite(tmp_path, text, "model: {tracking: {iters: 4}}\n")).runs[0].key != key
    assert load_suite(_suite(tmp_path, text.replace("10}", "11}"))).runs[0].key != key
    assert load_suite(_suite(tmp_path, text), threads=2).runs[0].key != key
    run = load_suite(_suite(tmp_path, text)).runs[0]
    assert run.args == ["--model.tracking.rays=10"] and run.seed == 3
    rows = load_suite(_suite(tmp_path, text + "  - {name: c, seeds: [0, 1]}\n")).runs  # a row's own seeds
    assert [(r.row, r.seed) for r in rows] == [("a", 3), ("c", 0), ("c", 1)]
    aligned = load_suite(_suite(tmp_path, "eval: {align: icp, no_cull: true}\n" + text)).runs[0]
    assert aligned.key != key and eval_argv(aligned, Path("r")) == ["eval", "r", "--align", "icp", "--no-cull"]


@pytest.mark.parametrize("text, says", [
    ("rows: []\n", "non-empty list 'rows'"),
    ("rows: [{name: a}]\nworkers: 3\n", "unknown key(s) workers"),
    ("rows: [{name: a, config: nothere.yaml}]\n", "not found"),
    ("rows: [{name: a, configs: [x]}]\n", "unknown config(s) ['x']"),
    ("seeds: 1\nrows: [{name: a}]\n", "'seeds' must be a list"),
    ("rows: [{name: a, seeds: [x]}]\n", "row 'a': 'seeds' must be a list"),
    ("rows: [{name: a}, {name: a}]\n", "two rows are named 'a'"),
    ("rows: [{name: a, args: {x: 1}, cores: 2}]\n", "unknown key(s) cores in row 'a'"),
])
def test_bad_suites_name_the_file_and_the_problem(tmp_path, text, says):
    path = _suite(tmp_path, text)
    with pytest.raises(DataError, match=str(path).replace(".", r"\.")) as error:
        load_suite(path)
    assert says in str(error.value)


def test_missing_data_root_is_known_before_running(tmp_path):
    (tmp_path / "there").mkdir()
    path = _suite(tmp_path, "rows:\n  - {name: a, root: there}\n  - {name: b, root: gone}\n")
    suite = load_suite(path, data_dir=tmp_path)
    assert suite.missing == {"b": str(tmp_path / "gone")}
    assert suite.runs[0].root == str(tmp_path / "there")


def test_slug_makes_folder_names():
    assert slug("w/o global BA") == "w-o_global_BA" and slug("fr1/desk") == "fr1-desk" and slug("  ") == "_"


def _records():
    """Two configs x two seeds with known metrics, one run failed."""
    def record(ate, ratio, status="finished"):
        return {"status": status, "error": "" if status == "finished" else "boom", "wall_s": 10.0,
                "metrics": {"ate_rmse_m": ate, "seconds_per_frame": 1.0, "frames": 8, "submaps": 1},
                "eval": {"completion_ratio_5cm": ratio} if status == "finished" else {}}
    return [record(0.010, 0.90), record(0.014, 0.94), record(0.020, 0.97), record(0.0, 0.0, "failed")]


def _suite_with_two_configs(tmp_path):
    path = _suite(tmp_path, "seeds: [0, 1]\nconfigs: [{name: A}, {name: B}]\nrows: [{name: r}]\n")
    return load_suite(path)


def test_summary_means_and_standard_deviations(tmp_path):
    suite = _suite_with_two_configs(tmp_path)
    runs = [run_row(spec, rec, tmp_path) for spec, rec in zip(suite.runs, _records())]
    a, b = summary_rows(suite, runs)
    assert a["ate_rmse_cm"] == pytest.approx(1.2) and a["ate_rmse_cm_std"] == pytest.approx(0.2 * 2 ** 0.5)
    assert a["completion_ratio_5cm_pct"] == pytest.approx(92.0)
    assert b["finished"] == 1 and b["ate_rmse_cm"] == pytest.approx(2.0) and b["ate_rmse_cm_std"] == 0.0
    assert b["failed"] == ["seed 1: boom"]
    text = markdown(suite, [a, b], runs)
    assert "| r | A | 2/2 | **1.20** ± 0.28 |" in text  # lower ATE is better: A
    assert "| r | B | 1/2 | 2.00 | **97.00** |" in text  # higher completion ratio is better: B
    assert "- r / B / seed 1: failed: boom" in text


def test_result_files(tmp_path):
    suite = _suite_with_two_configs(tmp_path)
    runs = [run_row(spec, rec, tmp_path) for spec, rec in zip(suite.runs, _records())]
    data = write_results(suite, runs, tmp_path)
    assert json.loads((tmp_path / "results.json").read_text())["summary"] == json.loads(json.dumps(data["summary"]))
    lines = list(csv.DictReader(io.StringIO((tmp_path / "results.csv").read_text())))
    assert [line["seed"] for line in lines] == ["0", "1", "0", "1", "mean", "mean"]
    assert float(lines[4]["ate_rmse_cm"]) == pytest.approx(1.2) and lines[5]["status"] == "1/2 finished"
    assert (tmp_path / "results.md").read_text().startswith("# ")


def test_compare_reports_differences(tmp_path):
    a = [{"row": "room", "config": "MUTE-SLAM", "ate_rmse_cm": 2.0, "completion_ratio_5cm_pct": 90.0}]
    b = [{"row": "room", "config": "MUTE-SLAM", "ate_rmse_cm": 1.5, "completion_ratio_5cm_pct": 88.0},
         {"row": "office", "config": "MUTE-SLAM", "ate_rmse_cm": 9.0}]
    lines = compare(a, b)
    assert [(x["metric"], x["difference"], x["percent"]) for x in lines] == [
        ("ATE RMSE [cm]", -0.5, -25.0), ("Comp. ratio <5cm [%]", -2.0, pytest.approx(-2.2222, abs=1e-4))]
    text = format_comparison(lines, "before", "after")
    assert "better" in text.splitlines()[3] and "worse" in text.splitlines()[4]
    peer = [{"row": "room", "config": "ESLAM", "ate_rmse_cm": 1.0}]
    assert compare(a, peer) == [] and compare(a, peer, by="row")[0]["config"] == "MUTE-SLAM -> ESLAM"
    (tmp_path / "bad.json").write_text("{}")
    with pytest.raises(DataError, match="bad.json has no 'summary'"):
        read_results(tmp_path / "bad.json")


def test_last_error_line_of_a_run_log(tmp_path):
    log = tmp_path / "log.txt"
    log.write_text("Frames: 3/8\nmute-slam fit: error: --data.root: not a folder: /x\n")
    assert last_error(log, 2) == "mute-slam fit: error: --data.root: not a folder: /x"
    log.write_text("Frames: 3/8\n")
    assert last_error(log, -9) == "killed by signal SIGKILL"
    assert last_error(log, 1) == "exit status 1: Frames: 3/8"


def test_pack_and_unpack_replace_a_folder(tmp_path):
    source = tmp_path / "a"
    (source / "version_0").mkdir(parents=True)
    (source / "version_0" / "metrics.json").write_text("{}")
    target = tmp_path / "b"
    (target / "old").mkdir(parents=True)
    unpack(pack(source), target)
    assert sorted(p.relative_to(target).as_posix() for p in target.rglob("*")) == ["version_0",
                                                                                  "version_0/metrics.json"]
    assert pack(tmp_path / "none") == b""


def test_workers_never_oversubscribe_the_cores():
    assert local_workers(None, 1) >= 1
    with pytest.raises(DataError, match="--workers 1000"):
        local_workers(1000, 1)


def test_progress_counts_and_eta(tmp_path):
    from mute_slam.benchmark.progress import SweepProgress

    runs = load_suite(_suite(tmp_path, "seeds: [0, 1, 2, 3, 4]\nrows: [{name: r}]\n")).runs
    stream = io.StringIO()
    progress = SweepProgress(total=5, slots=2, stream=stream)
    progress.skipped(runs[0], "done earlier")
    progress.skipped(runs[1], "no data")
    progress.start(runs[2])
    progress.start(runs[3])
    progress.end(runs[2], {"status": "finished", "wall_s": 60.0, "metrics": {"ate_rmse_m": 0.0123}})
    progress.end(runs[3], {"status": "failed", "error": "mute-slam fit: error: x"})
    lines = stream.getvalue().splitlines()
    assert lines[0].startswith("[1/5 done, 0 running, 0 failed, 4 to go, ETA ?] done earlier: r / MUTE-SLAM / seed 0")
    assert "1 without data" in lines[1]
    # one run left, one running: 2 x 60 s over 2 slots
    assert lines[4] == ("[2/5 done, 1 running, 0 failed, 1 to go, 1 without data, ETA 1m00s] done: "
                        "r / MUTE-SLAM / seed 2 (ATE 1.23 cm, 0.00 s/frame, 1m00s)")
    assert lines[5].endswith("FAILED: r / MUTE-SLAM / seed 3: mute-slam fit: error: x")
    assert progress.summary().startswith("2 of 5 runs done, 1 failed, 1 without data")


def test_execute_retries_a_crash_but_not_an_input_error(tmp_path, monkeypatch):
    from mute_slam.benchmark import execute as execute_module
    from mute_slam.benchmark.worker import RESULT

    spec = load_suite(_suite(tmp_path, "rows: [{name: r}]\n")).runs[0]
    calls = []

    def crash_then_finish(spec, folder, attempt):
        calls.append(attempt)
        (folder / "log.txt").write_text(f"attempt {attempt}\n")
        if attempt == 1:
            return -9
        (folder / RESULT).write_text(json.dumps({"key": spec.key, "metrics": {}, "eval": {}}))
        return 0

    monkeypatch.setattr(execute_module, "_run_worker", crash_then_finish)
    record = execute_module.execute(spec, tmp_path / "run", retries=1)
    assert calls == [1, 2] and record["status"] == "finished" and record["attempts"] == 2
    assert execute_module.done_result(spec, tmp_path / "run")["attempts"] == 2

    def input_error(spec, folder, attempt):
        calls.append(attempt)
        (folder / "log.txt").write_text("mute-slam fit: error: unknown option\n")
        return 2

    calls.clear()
    monkeypatch.setattr(execute_module, "_run_worker", input_error)
    record = execute_module.execute(spec, tmp_path / "other", retries=3)
    assert calls == [1] and record["status"] == "failed"
    assert record["error"] == "mute-slam fit: error: unknown option"


def test_a_run_resumes_only_from_a_checkpoint_saved_mid_fit(tmp_path):
    """One saved at the end (the fit failed after its last frame) has nothing left to run: the retry starts
    anew. A truncated one is resumed, so that fit names the broken file."""
    import torch

    folder = tmp_path / "run"
    assert not resumable(folder)
    ckpt = folder / "version_0" / "checkpoints" / "last.ckpt"
    ckpt.parent.mkdir(parents=True)
    for epoch, expected in ((0, True), (1, False)):
        torch.save({"epoch": epoch, "state_dict": {}, "mute_slam": {"loop": {"frames_done": 8}}}, ckpt)
        assert resumable(folder) is expected
    ckpt.write_bytes(b"PK\x03\x04truncated zip")
    assert resumable(folder)
