"""mute-slam callbacks (installed as ``mute_slam.callbacks``).

Import core code as ``from mute_slam... import ...`` here, never ``import callbacks``: a second copy of the
classes under another name would break isinstance checks.
"""

from mute_slam.callbacks.frame_checkpoint import FrameCheckpoint
from mute_slam.callbacks.mesh_checkpoint import MeshCheckpoint
from mute_slam.callbacks.progress import FrameProgressBar
from mute_slam.callbacks.rerun_viewer import RerunViewer
from mute_slam.callbacks.slam_callback import CallbackHooks, SLAMCallback
from mute_slam.callbacks.tensorboard_monitor import TensorBoardMonitor

__all__ = ["CallbackHooks", "FrameCheckpoint", "FrameProgressBar", "MeshCheckpoint", "RerunViewer", "SLAMCallback",
           "TensorBoardMonitor"]
