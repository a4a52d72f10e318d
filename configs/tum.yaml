# MUTE-SLAM on TUM RGB-D (original layout: rgb.txt, depth.txt, groundtruth.txt), the paper's TUM
# hyper-parameters (P 0.25, l 3 m, N_d 8, tracking 20 x 2000, mapping 20 x 2000 every 5 frames, BA every 20).
# Images are undistorted (fr1/fr2), resized to 512x384 and cropped by 8 px as the peers do (496x368).
# mute-slam fit --config configs/tum.yaml --data.root /path/to/rgbd_dataset_freiburg1_desk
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
    init_args: {save_dir: runs, name: tum}
  callbacks:
    - class_path: mute_slam.callbacks.FrameProgressBar
    - class_path: mute_slam.callbacks.MeshCheckpoint
      init_args: {every: 0, voxel: 0.02}
    - class_path: mute_slam.callbacks.FrameCheckpoint
      init_args: {every: 10}
    - class_path: mute_slam.callbacks.TensorBoardMonitor
      init_args: {image_every: 10}
# Tracking renders 16 free-space samples per ray instead of the renderer's 32 (mapping keeps 32): the pose
# gradient comes from the samples near the surface. fr1/xyz sample, 2 seeds: ATE 1.26 +- 0.11 cm with 32,
# 1.06 +- 0.15 with 16 (suites/tracking_samples.yaml); tracking 2.03 -> 1.14 s/frame (benchmarks/frame_time.py).
# Colour only at samples with compositing weight >= 1e-4 (color_min_weight; the first frame's mapping at every
# sample), as configs/synthetic.yaml and configs/7scenes.yaml. With the tracking below (odometry, observed rays,
# depth only), seeds 0-3, one thread per run, two at a time (suites/color_samples.yaml): ATE 0.52 / 0.56 / 0.52 /
# 0.58 cm (mean 0.545) against 0.55 / 0.54 / 0.56 / 0.56 (0.553) with colour at every sample, 4.56 against 5.02
# s/frame, peak RSS 896 against 998 MB. Before those options, over six seeds, 1.14 against 1.10 cm, so it was off.
model:
  renderer:
    class_path: mute_slam.components.TSDFRenderer
    init_args: {n_stratified: 32, n_surface: 8, truncation: 0.06, beta: 25.0, color_min_weight: 1.0e-4}
  # The initial pose is refined by ICP of the last keyframe's depth (tracking.odometry; configs/synthetic.yaml says
  # why): fr1/xyz sample, seeds 0-3, one thread per run (suites/odometry.yaml): ATE 0.72 -> 0.58 cm mean, better on
  # every seed.
  # Tracking's rays from observed space and the current frame kept at its tracked pose in mapping, as
  # configs/synthetic.yaml: seeds 0-3, one thread per run, two at a time (suites/observed_rays.yaml), ATE 0.58 /
  # 0.57 / 0.57 / 0.59 -> 0.55 / 0.54 / 0.56 / 0.57 cm, better on every seed (observed rays alone, seeds 0 / 1:
  # 0.58 / 0.58).
  tracking: {iters: 20, rays: 2000, border: 20, lr_translation: 0.01, lr_rotation: 0.002, n_stratified: 16,
             odometry: true, observed_voxel: 0.05}
  # Tracking on depth alone (the reference weights without the colour term), as configs/7scenes.yaml: on the
  # fr1/xyz sample (32 frames), seeds 0 / 1, one thread per run, two at a time: colour weight 5 (the reference)
  # 1.12 / 1.21 cm, 1 0.92 / 0.98, 0 0.76 / 0.96. Kinect v1 colour is registered to depth only approximately and
  # has rolling shutter and auto exposure; which of these the colour term suffers from is not established.
  # Nor the free-space term: on a map from ground-truth poses it lifts every tracked frame (docs/measurements.md,
  # "Why the room's trajectory drifts up"); here seeds 0 / 1, one thread per run, two at a time: 0.80 / 0.89 cm
  # with it, 0.71 / 0.72 without (7-Scenes: 3.67 / 3.40 against 3.49 / 3.56, so configs/7scenes.yaml keeps it).
  tracking_losses:
    - class_path: mute_slam.components.DepthLoss
      init_args: {weight: 1.0}
    - class_path: mute_slam.components.TSDFLoss
      init_args: {mid_weight: 200.0, tail_weight: 50.0}
  mapping: {every: 5, iters: 20, rays: 2000, window: 20, first_iters: 100, optimise_current: false}
  bundle_adjustment: {enabled: true, every: 20, keyframes: 40, iters: 10, rays: 4000}
submaps: {threshold: 0.25, expand: 3.0}
keyframes: {every: 5}
data:
  class_path: mute_slam.data.TUMDataModule
  init_args: {root: data/TUM_RGBD/rgbd_dataset_freiburg1_desk, sensor: auto, resize: [512, 384], crop_edge: 8}
