# MUTE-SLAM on Replica (NICE-SLAM render layout): the paper's Replica hyper-parameters
# (P 0.2, l 1 m, N_d 8, tracking 10 x 1000, mapping 10 x 2000 every 5 frames, BA every 20 frames, G 40).
# mute-slam fit --config configs/replica.yaml --data.root /path/to/Replica/room0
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
    init_args: {save_dir: runs, name: replica}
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
    init_args: {n_stratified: 32, n_surface: 8, truncation: 0.06, beta: 25.0}
  tracking: {iters: 10, rays: 1000, border: 20, lr_translation: 0.002, lr_rotation: 0.001}
  mapping: {every: 5, iters: 10, rays: 2000, window: 20, first_iters: 100}
  bundle_adjustment: {enabled: true, every: 20, keyframes: 40, iters: 10, rays: 4000}
submaps: {threshold: 0.2, expand: 1.0}
keyframes: {every: 5}
data:
  class_path: mute_slam.data.ReplicaDataModule
  init_args: {root: data/Replica/room0}  # depth scale: cam_params.json (else 6553.5)
