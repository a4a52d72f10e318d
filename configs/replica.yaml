# MUTE-SLAM on Replica (NICE-SLAM render layout): the paper's Replica hyper-parameters
# (P 0.2, l 1 m, N_d 8, tracking 10 x 1000, mapping 2000 rays every 5 frames, BA every 20 frames, G 40), but
# 20 mapping iterations instead of 10, allocation over the rays' far bounds and the synthetic config's tracking
# (depth odometry, observed rays, mapping's loss weights; all below).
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
    # The final mesh at 1 cm, the reference code's Replica resolution (eval_recon's protocol).
    - class_path: mute_slam.callbacks.MeshCheckpoint
      init_args: {every: 0, voxel: 0.01}
    - class_path: mute_slam.callbacks.FrameCheckpoint
      init_args: {every: 10}
    - class_path: mute_slam.callbacks.TensorBoardMonitor
      init_args: {image_every: 10}
model:
  renderer:
    class_path: mute_slam.components.TSDFRenderer
    init_args: {n_stratified: 32, n_surface: 8, truncation: 0.06, beta: 25.0}
  # Tracking as configs/synthetic.yaml (beyond the paper): the initial pose refined by depth odometry, rays only from
  # pixels that look into space a keyframe observed, and (below) mapping keeps the current frame at its tracked pose.
  # The room in this layout, 200 frames, seeds 0 / 1, one thread, two runs at a time (suites/replica_tracking.yaml):
  # with sensor noise ATE 1.83 / 1.61 -> 0.91 / 1.60 cm, mesh accuracy / completion 2.12 / 2.17 -> 1.87 / 1.92 cm,
  # Depth L1 5.87 -> 5.05 cm; without noise (as the Replica renders) ATE 1.58 / 1.55 -> 0.63 / 1.00 cm, accuracy /
  # completion 1.92 / 2.00 -> 1.58 / 1.64 cm, completion ratio 98.0 -> 99.5 %; 2.5 -> 1.9 s/frame (with noise).
  # Since the lost-camera watch stopped flagging frames 61-65 (docs/measurements.md, "The lost-camera watch without
  # the free-space term"), the runs part from there: the options now give 1.02 / 1.88 and 0.77 / 0.93 cm.
  tracking: {iters: 10, rays: 1000, border: 20, lr_translation: 0.002, lr_rotation: 0.001, odometry: true,
             observed_voxel: 0.05}
  # Tracking on the four terms at mapping's weights (RGB 5, depth 0.1, free space 5, TSDF 200 / 10), as
  # configs/synthetic.yaml, instead of the reference code's tracking weights (depth 1, free space 10, TSDF tail 50):
  # the pose asks of the field what mapping fitted it to (docs/measurements.md, "Tracking at mapping's weights").
  # The room in this layout without noise (as the Replica renders), seeds 0 / 1, one thread, two at a time
  # (suites/replica_weights.yaml, its noise-off row): ATE 0.67 / 1.17 -> 0.51 / 0.74 cm, accuracy / completion
  # 1.24 / 1.28 and 1.95 / 2.00 -> 0.92 / 1.01 and 1.45 / 1.50 cm, Depth L1 4.77 / 5.18 -> 4.04 / 4.39 cm,
  # completion ratio 99.79 / 99.36 -> 99.49 / 99.70 %, 4.9 -> 4.4 s/frame. With noise (its other row): ATE
  # 1.02 / 1.88 -> 0.86 / 1.20 cm, accuracy / completion 2.08 / 2.16 and 2.52 / 2.58 -> 1.36 / 1.41 and 1.75 / 1.80
  # cm, completion ratio 97.3 / 88.6 -> 99.6 / 99.2 %, Depth L1 5.66 / 6.14 -> 4.21 / 4.77 cm.
  tracking_losses:
    - class_path: mute_slam.components.RGBLoss
      init_args: {weight: 5.0}
    - class_path: mute_slam.components.DepthLoss
      init_args: {weight: 0.1}
    - class_path: mute_slam.components.FreeSpaceLoss
      init_args: {weight: 5.0}
    - class_path: mute_slam.components.TSDFLoss
      init_args: {mid_weight: 200.0, tail_weight: 10.0}
  # Mapping runs 20 iterations, not the paper's 10: at CPU budgets 10 leave the map under-fitted where tracking
  # needs it (as configs/synthetic.yaml found). The synthetic room in this layout (mute-slam synth --scene room
  # --frames 200, 640x480, noise on), seeds 0 / 1, one thread: ATE 6.88 / 4.05 cm with 10, 1.73 / 2.34 with 20,
  # 1.2 -> 1.45 s/frame; the other difference from the synthetic config, pose rate 2e-4 in mapping, gave 5.18 cm
  # alone (seed 0) and 2.73 with 20 iterations, so it stays at the reference 1e-3.
  # Mapping keeps the far-bound ray filter (mapping.ray_end far, the default), and allocation counts the rays' far
  # bounds (submaps.depth_factor 1.2, the renderer's far_factor; the paper counts surface points), so that no wall
  # near a box's face is left without a sub-map holding its rays' far bounds, which the filter then drops and the
  # map never learns. The room in this layout, 200 frames, 2 threads (docs/measurements.md, "Holes at
  # sub-map faces"), seeds 0 / 1 / 2: ATE 2.40 / 3.41 / 2.46 -> 1.39 / 1.57 / 1.93 cm, completion ratio 92.5 / 59.8 /
  # 82.1 -> 98.3 / 98.1 / 94.5 %, Depth L1 18.2 / 22.4 / 24.2 -> 5.1 / 5.2 / 7.8 cm, 5 sub-maps instead of 4, about
  # 1.25x the time per frame. Keeping rays by their surface (ray_end surface) or their TSDF band (band) instead
  # tracked far worse on one seed of two.
  mapping: {every: 5, iters: 20, rays: 2000, window: 20, first_iters: 100, optimise_current: false}
  bundle_adjustment: {enabled: true, every: 20, keyframes: 40, iters: 10, rays: 4000}
submaps: {threshold: 0.2, expand: 1.0, depth_factor: 1.2}
keyframes: {every: 5}
data:
  class_path: mute_slam.data.ReplicaDataModule
  init_args: {root: data/Replica/room0}  # depth scale: cam_params.json (else 6553.5)
