# MUTE-SLAM live on an Intel RealSense camera (D400 series: colour and depth, depth aligned to colour).
# Needs the realsense extra: pip install 'mute-slam[realsense]'. The camera does not wait for SLAM: frames
# that arrive while one is processed are dropped (the progress bar and metrics.json count them). Stop with
# Ctrl-C: the trajectory, mesh, metrics and checkpoint are written as at the end of a sequence.
# The ScanNet hyper-parameters (handheld indoor RGB-D); a RealSense has no ground truth, so no ATE.
# mute-slam fit --config configs/realsense.yaml [--data.width 848 --data.height 480 --data.fps 30]
seed_everything: 0
trainer:
  accelerator: cpu
  devices: 1
  max_epochs: 1
  num_sanity_val_steps: 0
  enable_checkpointing: false
  enable_model_summary: false
  log_every_n_steps: 1
  logger:
    class_path: lightning.pytorch.loggers.TensorBoardLogger
    init_args: {save_dir: runs, name: realsense}
  callbacks:
    - class_path: mute_slam.callbacks.FrameProgressBar
    - class_path: mute_slam.callbacks.MeshCheckpoint
      init_args: {every: 0, voxel: 0.02}
    - class_path: mute_slam.callbacks.FrameCheckpoint
      init_args: {every: 10}
    - class_path: mute_slam.callbacks.TensorBoardMonitor
      init_args: {image_every: 10}
model:
  renderer:
    class_path: mute_slam.components.TSDFRenderer
    init_args: {n_stratified: 32, n_surface: 12, truncation: 0.06, beta: 25.0}
  tracking: {iters: 10, rays: 1000, border: 20}
  mapping: {every: 5, iters: 10, rays: 2000, window: 20, first_iters: 100}
  bundle_adjustment: {enabled: true, every: 20, keyframes: 40, iters: 10, rays: 4000}
submaps: {threshold: 0.25, expand: 1.5}
keyframes: {every: 5}
data:
  class_path: mute_slam.data.RealSenseDataModule
  init_args: {width: 640, height: 480, fps: 30}
