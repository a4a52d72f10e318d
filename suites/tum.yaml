# The paper's Table 4 (ATE RMSE on TUM RGB-D fr1/desk, fr2/xyz, fr3/office, five runs each). Data: the
# original TUM folders under DATA_DIR/TUM_RGBD.
#   mute-slam benchmark suites/tum.yaml --out bench/tum --data-dir /path/to/Datasets
name: tum
description: MUTE-SLAM on the three TUM RGB-D sequences of the paper, five seeds each.
seeds: [0, 1, 2, 3, 4]
rows:
  - {name: fr1/desk, config: ../configs/tum.yaml, root: TUM_RGBD/rgbd_dataset_freiburg1_desk}
  - {name: fr2/xyz, config: ../configs/tum.yaml, root: TUM_RGBD/rgbd_dataset_freiburg2_xyz}
  - {name: fr3/office, config: ../configs/tum.yaml, root: TUM_RGBD/rgbd_dataset_freiburg3_long_office_household}
