"""The keyframes' places, and which of them look like a query."""

from __future__ import annotations

import torch

from mute_slam.place.features import PlaceFeatures


class PlaceIndex:
    """Keyframes' :class:`PlaceFeatures` in insertion order; a query is compared with all of them by the
    normalised cross-correlation of thumbnails (one matrix-vector product)."""

    def __init__(self) -> None:
        self.places: list[PlaceFeatures] = []

    def __len__(self) -> int:
        return len(self.places)

    def add(self, features: PlaceFeatures) -> None:
        self.places.append(features)

    def candidates(self, query: PlaceFeatures, count: int, before: int | None = None) -> list[tuple[PlaceFeatures, float]]:
        """Up to ``count`` places most like ``query`` with their NCC, best first; ``before``: only frames with
        a smaller index (a loop's candidates lie far back in time)."""
        places = [p for p in list(self.places) if before is None or p.index < before]
        if not places:
            return []
        scores = torch.stack([p.thumbnail for p in places]) @ query.thumbnail
        best = torch.topk(scores, min(count, len(places))).indices.tolist()
        return [(places[i], float(scores[i])) for i in best]

    def state_dict(self) -> dict:
        return {"places": [p.state() for p in self.places]}

    def load_state_dict(self, state: dict) -> None:
        self.places = [PlaceFeatures.from_state(s) for s in state["places"]]
