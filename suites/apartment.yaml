# The paper's Table 5 (NICE-SLAM's Apartment, ATE RMSE). Data: DATA_DIR/Apartment (color/, depth/,
# scene/trajectory.log).
#   mute-slam benchmark suites/apartment.yaml --out bench/apartment --data-dir /path/to/Datasets
name: apartment
description: MUTE-SLAM on NICE-SLAM's Apartment, five seeds.
seeds: [0, 1, 2, 3, 4]
rows:
  - {name: Apartment, config: ../configs/apartment.yaml, root: Apartment}
