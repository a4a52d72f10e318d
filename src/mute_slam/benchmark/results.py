"""The sweep's tables: one row per run and one per (row, config) with mean and standard deviation over
seeds, written as ``results.csv``, ``results.json`` and ``results.md`` (the paper's layout, best in bold)."""

from __future__ import annotations

import csv
import io
import statistics
import time
from dataclasses import dataclass
from pathlib import Path

from mute_slam.atomic import atomic_write_json, atomic_write_text
from mute_slam.benchmark.suite import RunSpec, Suite


@dataclass(frozen=True)
class Column:
    key: str  # in the tables
    label: str  # in results.md
    source: str  # key in the run's metrics.json / eval.json
    scale: float = 1.0
    better: str | None = "lower"  # which way is best (None: not ranked)
    digits: int = 2


COLUMNS = [
    Column("ate_rmse_cm", "ATE RMSE [cm]", "ate_rmse_m", 100),
    Column("accuracy_cm", "Acc. [cm]", "accuracy_m", 100),
    Column("completion_cm", "Comp. [cm]", "completion_m", 100),
    Column("completion_ratio_5cm_pct", "Comp. ratio <5cm [%]", "completion_ratio_5cm", 100, "higher"),
    Column("completion_ratio_1cm_pct", "Comp. ratio <1cm [%]", "completion_ratio_1cm", 100, "higher"),
    Column("depth_l1_cm", "Depth L1 [cm]", "depth_l1_m", 100),
    Column("seconds_per_frame", "s/frame", "seconds_per_frame", 1, "lower", 3),
    Column("peak_rss_mb", "peak RSS [MB]", "peak_rss_mb", 1, "lower", 0),
    Column("parameters", "parameters", "parameters", 1, None, 0),
    Column("submaps", "sub-maps", "submaps", 1, None, 0),
    Column("frames", "frames", "frames", 1, None, 0),
]
KEYS = [c.key for c in COLUMNS]


def run_row(spec: RunSpec, record: dict, out: Path) -> dict:
    """One run's line: its identity, status and the metric columns (None where the run has no value)."""
    values = {**record.get("metrics", {}), **record.get("eval", {})}
    row = {"row": spec.row, "config": spec.config, "seed": spec.seed, "status": record["status"],
           "error": record.get("error", ""), "folder": str(spec.folder(out).relative_to(out)),
           "threads": spec.threads, "wall_s": record.get("wall_s")}
    for c in COLUMNS:
        value = values.get(c.source)
        row[c.key] = None if value is None else float(value) * c.scale
    return row


def summary_rows(suite: Suite, runs: list[dict]) -> list[dict]:
    """Per (row, config): mean and sample standard deviation over its finished seeds."""
    out = []
    for row_name, config in suite.pairs:
        mine = [r for r in runs if r["row"] == row_name and r["config"] == config]
        ok = [r for r in mine if r["status"] in ("finished", "cached")]
        line = {"row": row_name, "config": config, "seeds": len(mine), "finished": len(ok),
                "failed": [f"seed {r['seed']}: {r['error'] or r['status']}" for r in mine if r not in ok]}
        for key in KEYS:
            values = [r[key] for r in ok if r[key] is not None]
            line[key] = statistics.fmean(values) if values else None
            line[key + "_std"] = statistics.stdev(values) if len(values) > 1 else (0.0 if values else None)
        out.append(line)
    return out


def write_results(suite: Suite, runs: list[dict], out: Path) -> dict:
    """Write the three result files into ``out``; returns what results.json holds."""
    summary = summary_rows(suite, runs)
    data = {"suite": suite.name, "suite_file": str(suite.path), "written": time.strftime("%Y-%m-%d %H:%M:%S"),
            "columns": {c.key: c.label for c in COLUMNS}, "summary": summary, "runs": runs}
    atomic_write_json(out / "results.json", data)
    atomic_write_text(out / "results.csv", _csv(summary, runs))
    atomic_write_text(out / "results.md", markdown(suite, summary, runs))
    return data


def _csv(summary: list[dict], runs: list[dict]) -> str:
    """Run lines (``seed`` = the seed) then one line per (row, config) (``seed`` = ``mean``, with ``*_std``)."""
    fields = ["row", "config", "seed", "status", *KEYS, *(k + "_std" for k in KEYS), "threads", "wall_s",
              "folder", "error"]
    buffer = io.StringIO()
    writer = csv.DictWriter(buffer, fields, extrasaction="ignore", lineterminator="\n")
    writer.writeheader()
    writer.writerows(runs)
    for line in summary:
        status = f"{line['finished']}/{line['seeds']} finished"
        writer.writerow({**line, "seed": "mean", "status": status, "error": "; ".join(line["failed"])})
    return buffer.getvalue()


def _best(summary: list[dict], column: Column) -> set[int]:
    """Indices of the best line per data row, among that row's configs (only where there are several)."""
    best = set()
    for row_name in dict.fromkeys(line["row"] for line in summary):
        ranked = [(i, line[column.key]) for i, line in enumerate(summary)
                  if line["row"] == row_name and line[column.key] is not None]
        if column.better is None or len(ranked) < 2:
            continue
        pick = min if column.better == "lower" else max
        target = pick(value for _, value in ranked)
        best |= {i for i, value in ranked if round(value, column.digits) == round(target, column.digits)}
    return best


def _cell(value, std, column: Column, bold: bool, seeds: int) -> str:
    if value is None:
        return "-"
    text = f"{value:,.{column.digits}f}"
    text = f"**{text}**" if bold else text
    return text + (f" ± {std:,.{column.digits}f}" if seeds > 1 and column.better else "")


def markdown(suite: Suite, summary: list[dict], runs: list[dict]) -> str:
    shown = [c for c in COLUMNS if any(line[c.key] is not None for line in summary)]
    best = {c.key: _best(summary, c) for c in shown}
    lines = [f"# {suite.name}", ""]
    if suite.description:
        lines += [suite.description.strip(), ""]
    lines += [f"Suite `{suite.path}`; mean ± standard deviation over seeds; best of each data row in bold.", "",
              "| data | config | seeds | " + " | ".join(c.label for c in shown) + " |",
              "|---|---|---|" + "---|" * len(shown)]
    for i, line in enumerate(summary):
        cells = [_cell(line[c.key], line[c.key + "_std"], c, i in best[c.key], line["finished"]) for c in shown]
        lines.append(f"| {line['row']} | {line['config']} | {line['finished']}/{line['seeds']} | " + " | ".join(cells)
                     + " |")
    failed = [r for r in runs if r["status"] not in ("finished", "cached")]
    if failed:
        lines += ["", "Not finished:", ""]
        lines += [f"- {r['row']} / {r['config']} / seed {r['seed']}: {r['status']}: {r['error']}" for r in failed]
    lines += ["", "| run | status | ATE RMSE [cm] | s/frame | wall [s] | folder |", "|---|---|---|---|---|---|"]
    for r in runs:
        ate = "-" if r["ate_rmse_cm"] is None else f"{r['ate_rmse_cm']:.2f}"
        spf = "-" if r["seconds_per_frame"] is None else f"{r['seconds_per_frame']:.3f}"
        wall = "-" if r["wall_s"] is None else f"{r['wall_s']:.0f}"
        lines.append(f"| {r['row']} / {r['config']} / seed {r['seed']} | {r['status']} | {ate} | {spf} | {wall} | "
                     f"`{r['folder']}` |")
    return "\n".join(lines) + "\n"
