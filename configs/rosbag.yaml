# MUTE-SLAM on an RGB-D ROS bag (ROS 1 .bag, or a ROS 2 bag folder: sqlite3 or mcap), read with the
# pure-Python rosbags package (no ROS install). Topic defaults are the TUM RGB-D benchmark's published bags;
# `mute-slam bag-info BAG` lists a bag's topics. The TUM hyper-parameters (the bags are Kinect v1 sequences).
# mute-slam fit --config configs/rosbag.yaml --data.root rgbd_dataset_freiburg1_xyz.bag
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
    init_args: {save_dir: runs, name: rosbag}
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
  tracking: {iters: 20, rays: 2000, border: 20, lr_translation: 0.01, lr_rotation: 0.002}
  mapping: {every: 5, iters: 20, rays: 2000, window: 20, first_iters: 100}
  bundle_adjustment: {enabled: true, every: 20, keyframes: 40, iters: 10, rays: 4000}
submaps: {threshold: 0.25, expand: 3.0}
keyframes: {every: 5}
data:
  class_path: mute_slam.data.RosbagDataModule
  init_args:
    root: data/rgbd_dataset_freiburg1_xyz.bag
    color_topic: /camera/rgb/image_color
    depth_topic: /camera/depth/image
    camera_info_topic: /camera/rgb/camera_info
    tf_parent: /world
    tf_child: /kinect
    resize: [512, 384]
    crop_edge: 8
