# MUTE-SLAM on the synthetic three-room apartment (about 9.5 x 8 m: needs several sub-maps).
# Mapping 20 iterations every 5 frames and pose learning rate 2e-4, as the room config and for the same
# reasons (see synthetic.yaml); a keyframe every 5 frames and a window of 20, as the room (Replica) config.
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
    init_args: {save_dir: runs, name: synthetic_apartment}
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
  # Tracking from depth odometry, its rays from observed space, and the current frame kept at its tracked pose in
  # mapping, as configs/synthetic.yaml (its comments say why). Seeds 0 / 1, one thread per run, two at a time
  # (suites/apartment_tracking.yaml): ATE 2.41 / 3.01 -> 2.40 / 2.42 cm, mesh accuracy / completion 3.55 / 6.18 ->
  # 2.60 / 4.23 cm mean, completion ratio (5 cm) 56.6 -> 70.5 %, Depth L1 27.1 -> 16.3 cm.
  tracking: {iters: 10, rays: 1000, odometry: true, observed_voxel: 0.05}
  mapping: {every: 5, iters: 20, rays: 2000, window: 20, first_iters: 100, lr_pose: 2.0e-4, optimise_current: false}
  bundle_adjustment: {enabled: true, every: 20, keyframes: 40, iters: 10, rays: 4000}
submaps: {threshold: 0.25, expand: 1.0}
keyframes: {every: 5}
data:
  class_path: mute_slam.data.SyntheticDataModule
  init_args: {scene: apartment, frames: 650, width: 320, height: 240, seed: 0, noise: true}
