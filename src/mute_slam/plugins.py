"""Components from other packages: the ``mute_slam.components`` entry-point group."""

from __future__ import annotations

import warnings
from importlib.metadata import entry_points

ENTRY_POINT_GROUP = "mute_slam.components"


def load_plugins() -> list[str]:
    """Import every module advertised in the ``mute_slam.components`` entry-point group, so their
    components can be named by short class name; a broken one gives one warning and is skipped."""
    loaded = []
    for entry in entry_points(group=ENTRY_POINT_GROUP):
        try:
            entry.load()
            loaded.append(entry.name)
        except Exception as error:  # noqa: BLE001 - a broken plugin must not stop the run
            warnings.warn(f"mute-slam: cannot load plugin {entry.name!r} ({entry.value}): {error}", stacklevel=2)
    return loaded
