"""The map optimiser: one Adam over the shared decoders and one parameter group per sub-map."""

from __future__ import annotations

from typing import Callable

import torch

from mute_slam.map.lazy_adam import LazyAdam, load_kernel
from mute_slam.map.scene import Scene
from mute_slam.runtime import make_adam


class MapOptimiser:
    """Adam over the scene's decoders (group ``decoders``) and each sub-map's tables (group ``submapK``).

    It is a :class:`LazyAdam`: tables whose encoders give row-sparse gradients (``mapping.sparse_tables``) have
    only their touched rows updated; everything else takes Adam's step.

    A sub-map's group joins when the sub-map is created, so its tables are trained from the next step on.
    ``backward`` and ``step`` can be routed through a trainer's wrappers (:meth:`route_through`); by
    default they are ``loss.backward()`` and Adam's step.

    Args:
        scene: the scene whose parameters are optimised.
        lr_decoder: learning rate of the decoders (and beta).
        lr_tables: learning rate of the hash tables.
    """

    def __init__(self, scene: Scene, lr_decoder: float, lr_tables: float) -> None:
        self.scene, self.lr_tables = scene, lr_tables
        groups = [{"params": scene.decoder_parameters(), "lr": lr_decoder, "name": "decoders"}]
        groups += [self._submap_group(k) for k in range(len(scene.multimap))]
        self.optimizer = make_adam(groups, LazyAdam)
        if scene.multimap.sparse_grad:
            load_kernel()  # built now, not inside the first frame
        self._backward: Callable[[torch.Tensor], None] = torch.Tensor.backward
        self._step: Callable[[], object] = self.optimizer.step

    def _submap_group(self, index: int) -> dict:
        return {"params": list(self.scene.multimap.submaps[index].parameters()), "lr": self.lr_tables,
                "name": f"submap{index}"}

    def route_through(self, backward: Callable[[torch.Tensor], None], step: Callable[[], object]) -> None:
        """Run backward passes and steps through these callables (Lightning's manual optimisation counts
        steps in its own ``step``)."""
        self._backward, self._step = backward, step

    def add_submap(self, index: int) -> None:
        self.optimizer.add_param_group(self._submap_group(index))

    def scale_lr(self, factor: float) -> None:
        for group in self.optimizer.param_groups:
            group["lr"] *= factor

    def zero_grad(self) -> None:
        self.optimizer.zero_grad(set_to_none=True)

    def backward(self, loss: torch.Tensor) -> None:
        self._backward(loss)

    def step(self) -> None:
        self._step()

    @property
    def group_names(self) -> list[str]:
        return [group["name"] for group in self.optimizer.param_groups]
