"""``mute-slam benchmark --compare A/results.json B/results.json``: B against A, per (row, config) and metric.

A results file needs only ``{"summary": [{"row": ..., "config": ..., "ate_rmse_cm": ...}, ...]}``, so a
peer's published numbers can be typed in and compared like a run of ours. With ``--by row`` lines are
matched on the data row alone (e.g. mute-slam's "MUTE-SLAM" against a peer's "ESLAM").
"""

from __future__ import annotations

import json
from pathlib import Path

from mute_slam.benchmark.results import COLUMNS
from mute_slam.errors import DataError


def read_results(path: str | Path) -> list[dict]:
    path = Path(path)
    if path.is_dir():
        path = path / "results.json"
    if not path.is_file():
        raise DataError(f"--compare: results file not found: {path}")
    try:
        summary = json.loads(path.read_text()).get("summary")
    except (json.JSONDecodeError, AttributeError):
        summary = None
    if not isinstance(summary, list) or not all(isinstance(s, dict) and "row" in s for s in summary):
        raise DataError(f"--compare: {path} has no 'summary' list of {{row, config, metrics}} (a results.json)")
    return summary


def compare(a: list[dict], b: list[dict], by: str = "row+config") -> list[dict]:
    """Lines ``{row, config, metric, a, b, difference, percent}`` for every metric both sides have."""
    def key(line):
        return line["row"] if by == "row" else (line["row"], line.get("config", ""))

    b_lines = {key(line): line for line in b}
    out = []
    for line in a:
        other = b_lines.get(key(line))
        if other is None:
            continue
        for c in COLUMNS:
            x, y = line.get(c.key), other.get(c.key)
            if x is None or y is None:
                continue
            out.append({"row": line["row"], "config": line.get("config", "") if by != "row" else
                        f"{line.get('config', '')} -> {other.get('config', '')}", "metric": c.label, "a": x, "b": y,
                        "difference": y - x, "percent": 100.0 * (y - x) / abs(x) if x else None,
                        "better": c.better})
    return out


def format_comparison(lines: list[dict], a_name: str, b_name: str) -> str:
    if not lines:
        return f"nothing to compare: {a_name} and {b_name} share no (row, config) with a metric on both sides"
    rows = [("data", "config", "metric", "A", "B", "B - A", "%", "")]
    for line in lines:
        verdict = ""
        if line["better"] and line["difference"]:
            improved = (line["difference"] < 0) == (line["better"] == "lower")
            verdict = "better" if improved else "worse"
        percent = "" if line["percent"] is None else f"{line['percent']:+.1f}"
        rows.append((line["row"], line["config"], line["metric"], f"{line['a']:.4g}", f"{line['b']:.4g}",
                     f"{line['difference']:+.4g}", percent, verdict))
    widths = [max(len(r[i]) for r in rows) for i in range(len(rows[0]))]
    text = [f"A = {a_name}", f"B = {b_name}"]
    text += ["  ".join(cell.ljust(w) for cell, w in zip(r, widths)).rstrip() for r in rows]
    return "\n".join(text)
