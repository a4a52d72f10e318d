"""``mute-slam fit --help``: mute-slam's own options, read from the data modules' and policies' signatures and
docstrings (so it stays true), instead of LightningCLI's page of Trainer flags (``--help-all`` shows that)."""

from __future__ import annotations

import dataclasses
import inspect
import textwrap

WIDTH = 110
RUN_OPTIONS = [
    ("--config FILE", "a YAML config, e.g. configs/tum.yaml; repeat it to layer one config over another"),
    ("--ckpt_path last|FILE", "continue the newest run (or this checkpoint) in its own run folder"),
    ("--trainer.logger.init_args.save_dir DIR", "where run folders go: DIR/<name>/version_N (configs: runs)"),
    ("--seed_everything N", "seed of everything random"),
    ("--print_config", "print the configuration the options resolve to, and exit"),
]


def _first_sentence(text: str) -> str:
    text = " ".join(text.replace("``", "").split())
    end = text.find(". ")
    return text if end < 0 else text[: end + 1]


def _described(cls) -> dict[str, str]:
    """Argument descriptions of a class's Google-style docstring (``a, b: text`` documents both)."""
    import docstring_parser

    described = {}
    for param in docstring_parser.parse(cls.__doc__ or "").params:
        for name in param.arg_name.split(","):
            described[name.strip()] = _first_sentence(param.description or "")
    return described


def _options(cls, prefix: str) -> list[tuple[str, str]]:
    """(``--prefix.name default``, description) of a class's constructor arguments or a dataclass's fields."""
    described = _described(cls)
    if dataclasses.is_dataclass(cls):
        params = [(f.name, f.default) for f in dataclasses.fields(cls)]
    else:
        params = [(p.name, p.default) for p in inspect.signature(cls.__init__).parameters.values()
                  if p.name != "self" and p.kind not in (p.VAR_KEYWORD, p.VAR_POSITIONAL)]
    shown = {None: "null", True: "true", False: "false"}
    return [(f"--{prefix}.{name} {shown.get(default, default)}", described.get(name, "")) for name, default in params]


def _rows(rows, indent: int = 2, column: int = 44) -> list[str]:
    """Flags at ``indent``, their text wrapped at ``column`` (on the next line after a long flag)."""
    lines = []
    for flag, text in rows:
        head = " " * indent + flag
        wrapped = textwrap.wrap(text, WIDTH - column)
        if len(head) + 2 > column or not wrapped:
            lines.append(head)
            head = ""
        lines += [(head if n == 0 else "").ljust(column) + part for n, part in enumerate(wrapped)]
    return lines


def _data_modules():
    from mute_slam.data import FrameDataModule

    found, todo = [], list(FrameDataModule.__subclasses__())
    while todo:
        cls = todo.pop(0)
        found.append(cls)
        todo += cls.__subclasses__()
    return found


def fit_help() -> str:
    from mute_slam.data import FrameDataModule
    from mute_slam.keyframing import Keyframing
    from mute_slam.loops import BundleAdjustmentConfig, ConcurrencyConfig, MappingConfig, TrackingConfig
    from mute_slam.map.allocation import SubmapAllocation

    lines = ["usage: mute-slam fit --config FILE [--config FILE ...] [--SECTION.OPTION VALUE ...]", "",
             "Run MUTE-SLAM on an RGB-D sequence. Options override the config files; later ones win.", "",
             "run:", *_rows(RUN_OPTIONS), "",
             "data: --data CLASS picks the data set (the configs do), then --data.OPTION VALUE", "  every data set:",
             *_rows(_options(FrameDataModule, "data"), 4)]
    for cls in _data_modules():
        lines += ["", f"  {cls.__name__}: {_first_sentence(cls.__doc__ or '')}", *_rows(_options(cls, "data"), 4)]
    lines += ["", "model phases (defaults: the paper's Replica settings; the configs set each data set's):"]
    for section, cls in (("tracking", TrackingConfig), ("mapping", MappingConfig),
                         ("bundle_adjustment", BundleAdjustmentConfig), ("concurrency", ConcurrencyConfig)):
        lines += _rows([(f"--model.{section}.OPTION", ", ".join(f.name for f in dataclasses.fields(cls)))])
    lines += ["", "policies:", *_rows(_options(SubmapAllocation, "submaps") + _options(Keyframing, "keyframes")),
              "", *textwrap.wrap("components: --model.encoder, --model.tsdf_decoder, --model.color_decoder, "
                                 "--model.renderer, --model.tracking_losses and --model.mapping_losses take a class "
                                 "path with init_args (README: plug in your own)", WIDTH),
              "every option, Lightning's Trainer included: mute-slam fit --help-all",
              "one data set's options as LightningCLI sees them: mute-slam fit --data.help TUMDataModule"]
    return "\n".join(lines)
