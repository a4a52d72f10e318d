# Tracking from the constant-velocity guess (the paper) against the same guess refined by ICP of the last keyframe's
# depth (tracking.odometry; configs/synthetic.yaml and configs/tum.yaml ship it on since 2026-12-23), on the demo
# room with and without sensor noise (about 4-7 minutes a run), the TUM sample (about 2) and the 7-Scenes frames
# (about 5-10); one thread per run, two at a time. The first two configs place sub-map boxes as the paper does
# (surface points); the third over the rays' far bounds (configs/synthetic.yaml since 2026-12-24); the last two
# add a colour term to the ICP.
#   mute-slam benchmark suites/odometry.yaml --out bench/odometry
name: odometry
description: >-
  Tracking's initial pose from the constant-velocity model, or refined by depth odometry.
threads: 1
seeds: [0, 1, 2, 3]
configs:
  - name: constant velocity
    args: {model.tracking.odometry: false, submaps.depth_factor: 1.0}
  - name: depth odometry
    args: {model.tracking.odometry: true, submaps.depth_factor: 1.0}
  # Sub-map boxes over the rays' far bounds (1.2 x depth) rather than the surface points: a wall on a box's face
  # has its TSDF band outside every box, so its rays are filtered out and marching cubes leaves a hole there.
  - name: depth odometry, far bounds
    args: {model.tracking.odometry: true, submaps.depth_factor: 1.2}
  # ICP with a colour term (Open3D's hybrid RGB-D odometry's share, 0.032): a wall-filling view leaves a sideways
  # shift free to depth alone.
  - name: colour odometry
    args: {model.tracking.odometry: true, model.tracking.odometry_colour: 0.032, submaps.depth_factor: 1.0}
  - name: colour odometry, far bounds
    args: {model.tracking.odometry: true, model.tracking.odometry_colour: 0.032, submaps.depth_factor: 1.2}
rows:
  - name: room
    config: ../configs/synthetic.yaml
  - name: room, noise off
    config: ../configs/synthetic.yaml
    args: {data.init_args.noise: false}
  - name: TUM fr1/xyz 37
    config: ../configs/tum.yaml
    root: ../../shared/data/tum_fr1_xyz_37
  - name: 7-Scenes redkitchen 600-999
    config: ../configs/7scenes.yaml
    root: ../../shared/data/7scenes_redkitchen_600_999
