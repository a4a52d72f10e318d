# MUTE-SLAM on the embedded synthetic room (the default data; generated on first use, cached).
# Budgets: tracking 10 x 1000 rays (the paper's Replica budget), mapping 20 x 2000 rays every 5 frames (twice
# the paper's 10 iterations: with 10 the map is still under-fitted where tracking needs it and biases the pose;
# measured over 200 frames, one thread, seed 0: ATE RMSE 4.9 cm with 10, 1.5 cm with 20, ~23 % more time).
# Mapping and BA refine poses at 2e-4, not the reference code's 1e-3: Adam moves every pose coordinate by about
# its learning rate per step whatever the gradient, so 1e-3 jostles good keyframe poses by millimetres at
# every mapping run (synthetic apartment, ATE over the first 200 frames: 1.3-1.6 cm with 1e-3 in four runs
# with other changes, 0.85 cm with 2e-4; on this room no measurable difference, 1.53 vs 1.59 cm).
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
    init_args: {save_dir: runs, name: synthetic}
  callbacks:
    - class_path: mute_slam.callbacks.FrameProgressBar
    # The final mesh at 1 cm, the reference code's Replica resolution: exact depth, seeds 0-3 (suites/odometry.yaml,
    # far bounds, meshed again): Depth L1 4.40 -> 4.08 cm, 2.51 -> 1.99 over observed ground truth; meshing 8 -> 14 s.
    - class_path: mute_slam.callbacks.MeshCheckpoint
      init_args: {every: 0, voxel: 0.01}
    - class_path: mute_slam.callbacks.FrameCheckpoint
      init_args: {every: 10}
    - class_path: mute_slam.callbacks.TensorBoardMonitor
      init_args: {image_every: 10}
# Tracking renders 16 free-space samples per ray instead of the renderer's 32 (mapping keeps 32): the pose
# gradient comes from the samples near the surface. Room, 200 frames, 2 seeds, one thread: ATE 1.46 +- 0.09 cm
# with 32, 1.44 +- 0.00 with 16, 1.86 +- 0.32 with 8 (suites/tracking_samples.yaml); tracking 0.305 -> ~0.2 s/frame.
model:
  encoder:
    class_path: mute_slam.components.TriPlaneHashEncoder
    init_args: {n_levels: 16, base_resolution: 16, features_per_level: 2, resolution_factor: 50.0}
  renderer:
    class_path: mute_slam.components.TSDFRenderer
    # beta starts at 25, not the reference code's 10: at CPU iteration budgets beta 10 leaves a 2 cm
    # rendered-depth bias (measured on the synthetic room) that tracking inherits.
    # Colour only at samples with compositing weight >= 1e-4 (the first frame's mapping at every sample):
    # 200 frames, one thread, seeds 0-3 (suites/color_samples.yaml): ATE 1.66 -> 1.65 cm mean, mesh unchanged
    # (acc / comp 2.64 / 2.22 -> 2.62 / 2.23 cm); 40 frames on 2 threads (frame_time.py) 0.80 -> 0.71 s/frame.
    init_args: {n_stratified: 32, n_surface: 8, truncation: 0.06, beta: 25.0, color_min_weight: 1.0e-4}
  # Tracking starts from the constant-velocity guess refined by ICP of the last keyframe's depth onto the frame's
  # (tracking.odometry; beyond the paper): the paper's guess extrapolates the last poses' errors, and where one wall
  # fills the view ten small Adam steps hardly move along the sideways shift + yaw it leaves free, so the error grew
  # by up to 5 mm a frame. Room 200 frames, seeds 0-3, one thread per run (suites/odometry.yaml): ATE 1.45 -> 0.85 cm
  # mean (better on every seed), mesh accuracy / completion 2.55 / 2.16 -> 2.39 / 1.97 cm, Depth L1 6.00 -> 5.35 cm;
  # with exact depth 1.85 -> 0.89 cm.
  # Tracking's rays only from pixels that look into space a keyframe observed (5 cm cells; tracking.observed_voxel,
  # beyond the paper), and mapping keeps the current frame at its tracked pose (mapping.optimise_current false, as
  # Co-SLAM's optim_cur off): rays into space the map has not learned, in tracking and in mapping's refinement of
  # the current frame, pulled each pose back toward the last keyframes' view, so the camera lagged its motion.
  # Room 200 frames, seeds 0-3, one thread per run (suites/observed_rays.yaml): ATE 0.84 -> 0.71 cm, mesh accuracy /
  # completion 1.38 / 1.56 -> 0.99 / 1.05 cm, Depth L1 6.82 -> 4.35 cm; with exact depth 0.86 -> 0.41 cm, 1.19 /
  # 1.25 -> 0.88 / 0.93 cm. Either change alone: ATE 0.84 / 0.92 cm with noise, 0.80 / 0.63 without.
  tracking: {iters: 10, rays: 1000, n_stratified: 16, odometry: true, observed_voxel: 0.05}
  # Tracking at mapping's weights (RGB 5, depth 0.1, free space 5, TSDF 200 / 10), not the reference code's tracking
  # weights (depth 1, free space 10, TSDF tail 50): the pose asks of the field what mapping fitted it to. Room
  # 200 frames, seeds 0-3, one thread per run (suites/tracking_weights.yaml): ATE 2.02 +- 0.32 -> 1.45 +- 0.42 cm,
  # mesh accuracy / completion 2.71 / 2.24 -> 2.55 / 2.16 cm, Depth L1 6.33 -> 6.00 cm; with exact depth 1.82 ->
  # 1.85 cm; on the apartment (one seed) 2.41 -> 2.73 cm, so configs/synthetic_apartment.yaml keeps the reference's.
  tracking_losses:
    - class_path: mute_slam.components.RGBLoss
      init_args: {weight: 5.0}
    - class_path: mute_slam.components.DepthLoss
      init_args: {weight: 0.1}
    - class_path: mute_slam.components.FreeSpaceLoss
      init_args: {weight: 5.0}
    - class_path: mute_slam.components.TSDFLoss
      init_args: {mid_weight: 200.0, tail_weight: 10.0}
  mapping: {every: 5, iters: 20, rays: 2000, window: 20, first_iters: 100, lr_pose: 2.0e-4, optimise_current: false}
  bundle_adjustment: {enabled: true, every: 20, keyframes: 40, iters: 10, rays: 4000}
# Sub-map boxes over the rays' far bounds (1.2 x depth; the paper counts surface points): a wall on a box's face
# otherwise has its rays dropped by the ray filter and its TSDF band outside every box, so it is never learned and
# meshes as a hole. Seeds 0-3, one thread (suites/odometry.yaml, depth odometry, meshes at 2 cm): exact depth ATE
# 0.89 -> 0.83 cm, completion 1.74 -> 1.41 cm, ratio 95.8 -> 97.4 %, Depth L1 7.20 -> 4.40 cm; with noise
# 0.85 -> 0.90 cm, 1.51 -> 1.55 cm, 97.0 -> 97.0 %, 5.12 -> 5.02 cm (even); 0.884 -> 0.898 s/frame.
submaps: {threshold: 0.25, expand: 1.5, depth_factor: 1.2}
keyframes: {every: 5}
data:
  class_path: mute_slam.data.SyntheticDataModule
  init_args: {scene: room, frames: 200, width: 320, height: 240, seed: 0, noise: true}
