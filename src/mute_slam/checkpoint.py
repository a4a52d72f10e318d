"""Reading a mute-slam checkpoint, with one clear error for a missing, truncated or foreign file."""

from __future__ import annotations

from pathlib import Path

from mute_slam.errors import DataError


def read_checkpoint(path: str | Path) -> dict:
    """The checkpoint dictionary of ``path`` (a Lightning checkpoint with mute-slam's ``mute_slam`` entry)."""
    import torch

    path = Path(path)
    if not path.is_file():
        raise DataError(f"checkpoint not found: {path}")
    try:
        checkpoint = torch.load(path, map_location="cpu", weights_only=False)
    except Exception as error:  # torch raises RuntimeError, EOFError, UnpicklingError, ValueError, ...
        reason = (str(error).strip().splitlines() or [type(error).__name__])[0].split(". ")[0]
        raise DataError(f"{path}: not a readable checkpoint, truncated or not one ({reason})") from None
    if not isinstance(checkpoint, dict) or "mute_slam" not in checkpoint or "state_dict" not in checkpoint:
        raise DataError(f"{path}: a PyTorch file but not a mute-slam checkpoint (no mute_slam entry)")
    return checkpoint


def frames_done(checkpoint: dict) -> int:
    """How many frames the checkpointed run had processed: the index of the frame a resumed run starts at."""
    return int(checkpoint["mute_slam"]["loop"]["frames_done"])


def at_end(checkpoint: dict, max_epochs: int = 1) -> bool:
    """Saved after the last frame (Lightning counts the pass over the frames done): a fit resumed from it has
    nothing left to run, and Lightning would return at once without the end-of-run outputs."""
    return int(checkpoint.get("epoch", 0)) >= max_epochs


def restore_system(config: dict, checkpoint: dict):
    """A :class:`mute_slam.system.MuteSLAM` built from run-config sections (:func:`mute_slam.run_config.read_run_config`)
    with the checkpoint's sub-maps, decoders, poses and keyframes loaded (the optimiser's state is the caller's)."""
    from mute_slam.run_config import instantiate

    system, _ = instantiate(config)
    system.on_load_checkpoint(checkpoint)
    system.load_state_dict(checkpoint["state_dict"])
    return system
