# MUTE-SLAM on Microsoft 7-Scenes (frame-XXXXXX.{color,depth,pose} in a seq-XX folder). The paper has no
# 7-Scenes setting; these are its ScanNet values (the same Kinect-v1 indoor regime).
# mute-slam fit --config configs/7scenes.yaml --data.root /path/to/7scenes/chess/seq-01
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
    init_args: {save_dir: runs, name: 7scenes}
  callbacks:
    - class_path: mute_slam.callbacks.FrameProgressBar
    - class_path: mute_slam.callbacks.MeshCheckpoint
      init_args: {every: 0, voxel: 0.02}
    - class_path: mute_slam.callbacks.FrameCheckpoint
      init_args: {every: 10}
    - class_path: mute_slam.callbacks.TensorBoardMonitor
      init_args: {image_every: 10}
# Tracking renders 16 free-space samples per ray instead of the renderer's 32 (mapping keeps 32): the pose
# gradient comes from the samples near the surface. redkitchen 600-699 (benchmarks/frame_time.py, 2 threads):
# ATE 1.40 -> 1.41 cm, tracking 0.331 -> 0.218 s/frame.
# Colour (tables + decoder) only at samples with compositing weight >= 1e-4 (the first frame's mapping at every
# sample): redkitchen 600-999, two seeds, one thread per run, two at a time (suites/color_samples.yaml):
# ATE 4.32 +- 0.12 -> 4.21 +- 0.05 cm, 1.40 -> 1.03 s/frame, peak RSS 1385 -> 1083 MB.
model:
  renderer:
    class_path: mute_slam.components.TSDFRenderer
    init_args: {n_stratified: 32, n_surface: 12, truncation: 0.06, beta: 25.0, color_min_weight: 1.0e-4}
  # Tracking starts from the paper's constant-velocity guess: refined by ICP of the last keyframe's depth
  # (tracking.odometry, which configs/synthetic.yaml and configs/tum.yaml take) it tracked worse on every seed here,
  # seeds 0-3, one thread: ATE 3.16 -> 3.77 cm (suites/odometry.yaml).
  # Tracking's rays only from pixels that look into space a keyframe observed (5 cm cells, tracking.observed_voxel,
  # beyond the paper): seeds 0-3, one thread per run, two at a time (suites/observed_rays.yaml), ATE 3.31 / 3.06 /
  # 3.22 / 3.05 -> 2.95 / 3.19 / 2.96 / 2.90 cm, mean 3.16 -> 3.00. Keeping the current frame at its tracked pose in
  # mapping as well (as configs/synthetic.yaml) went the other way on seed 0 (3.42 cm), so mapping refines it here.
  tracking: {iters: 10, rays: 1000, border: 20, n_stratified: 16, observed_voxel: 0.05}
  # Tracking on depth alone (the reference weights without the colour term): 7-Scenes' colour comes from a
  # second camera that the data set does not register to depth, so the colour loss pulls the pose toward a
  # misaligned image. redkitchen 600-999, seeds 0 / 1, one thread per run, two at a time: colour weight 5 (the
  # reference) 3.87 / 4.23 cm, 1 3.62 / 3.70, 0 3.33 / 3.39 (Open3D's dense SLAM: 4.18). Mapping keeps colour.
  # The free-space set starts 2 truncations in front of the measured depth, not 1 (FreeSpaceLoss.margin): along a
  # slanted ray a sample just beyond the band is nearer the surface than the truncation, and on a map from
  # ground-truth poses (the room, exact depth; benchmarks/tracking_oracle.py) the margin halves these weights' pose
  # bias (0.48 -> 0.26 mm a frame). Seeds 0-3, one thread per run, two at a time (suites/real_tracking_weights.yaml):
  # ATE 3.52 +- 0.12 -> 3.16 +- 0.13 cm, better on every seed; mapping's weights instead gave 3.26 +- 0.21 cm. On 2
  # threads, seed 0 (a fifth trajectory) it went the other way: 3.27 cm (one loop closed) -> 3.47 cm.
  tracking_losses:
    - class_path: mute_slam.components.DepthLoss
      init_args: {weight: 1.0}
    - class_path: mute_slam.components.FreeSpaceLoss
      init_args: {weight: 10.0, margin: 2.0}
    - class_path: mute_slam.components.TSDFLoss
      init_args: {mid_weight: 200.0, tail_weight: 50.0}
  mapping: {every: 5, iters: 10, rays: 2000, window: 20, first_iters: 100}
  bundle_adjustment: {enabled: true, every: 20, keyframes: 40, iters: 10, rays: 4000}
submaps: {threshold: 0.25, expand: 1.5}
keyframes: {every: 5}
data:
  class_path: mute_slam.data.SevenScenesDataModule
  init_args: {root: data/7scenes/chess/seq-01}
