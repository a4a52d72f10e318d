"""mute-slam callbacks (installed as ``mute_slam.callbacks``).

Import core code as ``from mute_slam... import ...`` here, never ``import callbacks``: a second copy of the
classes under another name would break isinstance checks.
"""

from mute_slam.callbacks.frame_checkpoint import FrameCheckpoint
from mute_slam.callbacks.keyframing import Keyframing
from mute_slam.callbacks.mesh_checkpoint import MeshCheckpoint
from mute_slam.callbacks.progress import FrameProgressBar
from mute_slam.callbacks.slam_callback import SLAMCallback
from mute_slam.callbacks.submap_allocation import SubmapAllocation
from mute_slam.callbacks.tensorboard_monitor import TensorBoardMonitor

__all__ = ["FrameCheckpoint", "FrameProgressBar", "Keyframing", "MeshCheckpoint", "SLAMCallback", "SubmapAllocation", "TensorBoardMonitor"]
