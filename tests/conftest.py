"""Shared test helpers: where the real data samples live, and one skip helper for data needs."""

from __future__ import annotations

from pathlib import Path

import pytest

REPO = Path(__file__).resolve().parents[1]
SHARED_DATA = REPO.parent / "shared" / "data"


def require_data(name: str) -> Path:
    """Path of a real sample under ../shared/data, or skip with the reason when it is absent."""
    path = SHARED_DATA / name
    if not path.is_dir():
        pytest.skip(f"real data sample {name} not found at {path} (it comes with the shared/ folder)")
    return path
