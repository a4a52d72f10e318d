# MUTE-SLAM on the embedded synthetic room, loop path: a figure eight about the middle that crosses itself and
# comes back to its start after one lap (460 frames at seed 0; test data for loop closure). Otherwise the demo config.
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
    init_args: {save_dir: runs, name: synthetic_loop}
  callbacks:
    - class_path: mute_slam.callbacks.FrameProgressBar
    - class_path: mute_slam.callbacks.MeshCheckpoint
      init_args: {every: 0, voxel: 0.02}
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
    init_args: {n_stratified: 32, n_surface: 8, truncation: 0.06, beta: 25.0}
  # Tracking starts from the constant-velocity guess refined by depth odometry (as configs/synthetic.yaml): one thread,
  # loop closure on, seeds 0 / 1 / 2: ATE 2.81 / 4.83 / 2.49 -> 1.32 / 0.95 / 0.86 cm (loops closed 1 / 1 / 1 ->
  # 1 / 1 / 0). With the drift gone, loop closure has little left to correct on this path.
  # Tracking's rays from observed space and the current frame kept at its tracked pose in mapping, as
  # configs/synthetic.yaml (its comment has the room's figures over 4 seeds): on this path, one thread, seed 0
  # (suites/observed_rays.yaml), ATE 1.00 -> 0.84 cm (loops closed 1 -> 0), mesh accuracy / completion 1.57 / 2.09
  # -> 1.16 / 1.56 cm, Depth L1 6.27 -> 3.78 cm.
  tracking: {iters: 10, rays: 1000, n_stratified: 16, odometry: true, observed_voxel: 0.05}
  # Tracking at mapping's weights, as configs/synthetic.yaml (its comment has the room's figures): on this path,
  # one thread, seed 0 (suites/tracking_weights.yaml), ATE 4.37 -> 2.81 cm, mesh accuracy / completion 3.30 / 3.41
  # -> 3.11 / 3.07 cm (the reference weights' run closed its loop, this one none).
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
submaps: {threshold: 0.25, expand: 1.5}
keyframes: {every: 5}
data:
  class_path: mute_slam.data.SyntheticDataModule
  init_args: {scene: room, path: loop, frames: 460, width: 320, height: 240, seed: 0, noise: true}
