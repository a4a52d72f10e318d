# The real samples shipped beside the repository (../shared/data in the development checkout): TUM fr1/xyz
# (37 frames), 7-Scenes redkitchen 600-999 (400 Kinect frames) and Replica office0 (4 frames + mesh).
#   mute-slam benchmark suites/samples.yaml --out bench/samples --data-dir ../shared/data --threads 2 --workers 1
name: samples
description: MUTE-SLAM on the real-data samples (TUM fr1/xyz 37 frames, 7-Scenes redkitchen 600-999).
seeds: [0]
rows:
  - {name: TUM fr1/xyz (37), config: ../configs/tum.yaml, root: tum_fr1_xyz_37}
  - {name: 7-Scenes redkitchen 600-999, config: ../configs/7scenes.yaml, root: 7scenes_redkitchen_600_999}
