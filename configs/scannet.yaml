# MUTE-SLAM on ScanNet (SensReader export: color/, depth/, pose/, intrinsic/), the paper's ScanNet
# hyper-parameters (P 0.25, l 1.5 m, N_d 12, tracking 10 x 1000, mapping 10 x 2000 every 5 frames, BA every 20).
# Colour is resized to the 640x480 depth and 10 px are cropped from each border, as the peers do.
# mute-slam fit --config configs/scannet.yaml --data.root /path/to/scannet/scene0000_00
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
    init_args: {save_dir: runs, name: scannet}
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
  tracking: {iters: 10, rays: 1000, border: 20, lr_translation: 0.0015, lr_rotation: 0.0025}
  mapping: {every: 5, iters: 10, rays: 2000, window: 20, first_iters: 100}
  bundle_adjustment: {enabled: true, every: 20, keyframes: 40, iters: 10, rays: 4000}
submaps: {threshold: 0.25, expand: 1.5}
keyframes: {every: 5}
data:
  class_path: mute_slam.data.ScanNetDataModule
  init_args: {root: data/scannet/scene0000_00, crop_edge: 10}
