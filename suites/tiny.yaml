# Shrinks a synthetic config to 8 frames of 80x60 with small budgets, for suites/smoke.yaml: a run takes
# seconds and exercises everything a real one does (tracking, mapping, BA, checkpoints, mesh, eval); its
# numbers say nothing about MUTE-SLAM's accuracy.
trainer:
  callbacks:
    - class_path: mute_slam.callbacks.FrameProgressBar
    - class_path: mute_slam.callbacks.MeshCheckpoint
      init_args: {every: 0, voxel: 0.04}
    - class_path: mute_slam.callbacks.FrameCheckpoint
      init_args: {every: 2}
model:
  tracking: {iters: 5, rays: 300}
  mapping: {iters: 5, rays: 500, first_iters: 30}
  bundle_adjustment: {every: 4, iters: 3, rays: 500, min_keyframes: 2}
keyframes: {every: 2}
# The paper's boxes (surface points), not configs/synthetic.yaml's far bounds: over the larger far-bound box the
# w/o tri-plane map of seed 1 learns no surface in 8 frames at these budgets (no negative TSDF: an empty mesh).
submaps: {depth_factor: 1.0}
data:
  init_args: {frames: 8, width: 80, height: 60}
