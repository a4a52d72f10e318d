"""A benchmark suite (YAML): data rows x configs x seeds, expanded into one :class:`RunSpec` per fit.

A row is a data set (config files + data root + overrides), a config a column of the table (an ablation:
more config files + overrides), and each pair runs once per seed. Config files are read into the spec, so a
run carries everything it needs (to a Ray node too) and its key changes when any file it reads changes.
"""

from __future__ import annotations

import fnmatch
import hashlib
import json
from dataclasses import asdict, dataclass, field
from pathlib import Path

import mute_slam
from mute_slam.errors import DataError
from mute_slam.run_config import read_yaml

SUITE_KEYS = {"name", "description", "threads", "seeds", "data_dir", "eval", "configs", "rows"}
ROW_KEYS = {"name", "config", "root", "args", "configs", "seeds"}
CONFIG_KEYS = {"name", "config", "args"}
EVAL_KEYS = {"samples", "depth_views", "cull_every", "no_cull", "align"}


@dataclass(frozen=True)
class RunSpec:
    """One fit of a suite: everything the worker needs, and the key that says whether it already ran."""

    row: str
    config: str
    seed: int
    threads: int
    configs: list[tuple[str, str]]  # (file name, text) in the order they are given to fit
    args: list[str]  # overrides, as fit's command line (--name=value)
    root: str | None  # data root, absolute (None: the config's own)
    eval: dict = field(default_factory=dict)

    @property
    def name(self) -> str:
        return f"{self.row} / {self.config} / seed {self.seed}"

    @property
    def key(self) -> str:
        """A hash of what the run reads: config texts, overrides, root, seed, threads, eval options, version."""
        payload = asdict(self)
        payload.pop("row"), payload.pop("config")
        payload["configs"] = [text for _, text in self.configs]
        payload["version"] = mute_slam.__version__
        return hashlib.sha256(json.dumps(payload, sort_keys=True).encode()).hexdigest()[:12]

    def folder(self, out: Path) -> Path:
        """``OUT/runs/<row>/<config>/seed<S>-<key>``: a changed config gets a new folder, the old one stays."""
        return Path(out) / "runs" / slug(self.row) / slug(self.config) / f"seed{self.seed}-{self.key}"

    def to_dict(self) -> dict:
        return asdict(self)

    @classmethod
    def from_dict(cls, data: dict) -> RunSpec:
        return cls(**{**data, "configs": [tuple(pair) for pair in data["configs"]]})


@dataclass
class Suite:
    name: str
    path: Path
    runs: list[RunSpec]
    description: str = ""
    missing: dict[str, str] = field(default_factory=dict)  # row name -> data root that does not exist

    @property
    def pairs(self) -> list[tuple[str, str]]:
        """(row, config) in suite order, once each."""
        return list(dict.fromkeys((run.row, run.config) for run in self.runs))

    def select(self, patterns: list[str]) -> Suite:
        """The runs whose ``row/config`` matches one of the shell patterns (e.g. ``room/*``)."""
        chosen = [r for r in self.runs if any(fnmatch.fnmatchcase(f"{r.row}/{r.config}", p) for p in patterns)]
        if not chosen:
            raise DataError(f"--only {' '.join(patterns)}: no run of {self.path} matches (rows/configs: "
                            f"{', '.join(f'{r}/{c}' for r, c in self.pairs)})")
        return Suite(self.name, self.path, chosen, self.description, self.missing)


def slug(name: str) -> str:
    """A folder name for a row or config name ("w/o global BA" -> "w-o_global_BA")."""
    out = "".join(c if c.isalnum() or c in "-_." else ("-" if c == "/" else "_") for c in name.strip())
    return out or "_"


def load_suite(path: str | Path, data_dir: str | Path | None = None, threads: int | None = None) -> Suite:
    """Read and expand a suite file. Relative config paths are relative to the suite file, relative data
    roots to ``data_dir`` (default: the suite's ``data_dir``, else ``data``, from the current folder)."""
    path = Path(path)
    suite = read_yaml(path, f"suite file not found: {path}")
    if not isinstance(suite, dict) or not isinstance(suite.get("rows"), list) or not suite["rows"]:
        raise DataError(f"{path}: a suite needs a non-empty list 'rows'")
    _check_keys(suite, SUITE_KEYS, path, "the suite")
    _check_keys(suite.get("eval") or {}, EVAL_KEYS, path, "eval")
    threads = int(threads or suite.get("threads") or 1)
    seeds = _seeds(suite.get("seeds", [0]), path, "'seeds'")
    data_dir = Path(data_dir or suite.get("data_dir") or "data")
    configs = [_entry(c, CONFIG_KEYS, path, "config") for c in suite.get("configs") or [{"name": "MUTE-SLAM"}]]
    by_name = {c["name"]: c for c in configs}
    if len(by_name) != len(configs):
        raise DataError(f"{path}: two configs share a name")
    runs, missing, rows = [], {}, set()
    for row in suite["rows"]:
        row = _entry(row, ROW_KEYS, path, "row")
        if row["name"] in rows:
            raise DataError(f"{path}: two rows are named {row['name']!r}")
        rows.add(row["name"])
        row_seeds = _seeds(row["seeds"], path, f"row {row['name']!r}: 'seeds'") if "seeds" in row else seeds
        root = None
        if row.get("root") is not None:
            root = Path(row["root"]).expanduser()
            root = str((root if root.is_absolute() else data_dir / root).resolve())
            if not Path(root).exists():
                missing[row["name"]] = root
        for config in _row_configs(row, by_name, path):
            files = _read_configs(row, path) + _read_configs(config, path)
            args = _overrides(row.get("args")) + _overrides(config.get("args"))
            for seed in row_seeds:
                runs.append(RunSpec(row["name"], config["name"], seed, threads, files, args, root,
                                    dict(suite.get("eval") or {})))
    return Suite(str(suite.get("name") or path.stem), path, runs, str(suite.get("description") or ""), missing)


def _seeds(seeds, path: Path, what: str) -> list[int]:
    if not isinstance(seeds, list) or not seeds or not all(isinstance(s, int) for s in seeds):
        raise DataError(f"{path}: {what} must be a list of integers, got {seeds!r}")
    return seeds


def _check_keys(entry: dict, allowed: set[str], path: Path, what: str) -> None:
    unknown = set(entry) - allowed
    if unknown:
        raise DataError(f"{path}: unknown key(s) {', '.join(sorted(unknown))} in {what} (allowed: "
                        f"{', '.join(sorted(allowed))})")


def _entry(entry, allowed: set[str], path: Path, what: str) -> dict:
    if isinstance(entry, str):
        entry = {"name": entry}
    if not isinstance(entry, dict) or not entry.get("name"):
        raise DataError(f"{path}: every {what} needs a 'name', got {entry!r}")
    _check_keys(entry, allowed, path, f"{what} {entry['name']!r}")
    entry["name"] = str(entry["name"])
    return entry


def _row_configs(row: dict, by_name: dict, path: Path) -> list[dict]:
    names = row.get("configs")
    if names is None:
        return list(by_name.values())
    unknown = [n for n in names if n not in by_name]
    if unknown:
        raise DataError(f"{path}: row {row['name']!r} names unknown config(s) {unknown} (defined: {list(by_name)})")
    return [by_name[n] for n in names]


def _read_configs(entry: dict, suite_path: Path) -> list[tuple[str, str]]:
    files = entry.get("config") or []
    files = [files] if isinstance(files, str) else files
    out = []
    for name in files:
        file = Path(name).expanduser()
        file = file if file.is_absolute() else suite_path.parent / file
        if not file.is_file():
            raise DataError(f"{suite_path}: config file of {entry['name']!r} not found: {file}")
        out.append((file.name, file.read_text()))
    return out


def _overrides(args: dict | None) -> list[str]:
    """``{model.tracking.iters: 5}`` -> ``["--model.tracking.iters=5"]`` (lists and dicts as JSON)."""
    out = []
    for key, value in (args or {}).items():
        text = value if isinstance(value, str) else json.dumps(value)
        out.append(f"--{key}={text}")
    return out
