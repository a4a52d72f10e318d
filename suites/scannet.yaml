# The paper's Table 3 (ATE RMSE on six ScanNet scenes, five runs each). Data: SensReader exports under
# DATA_DIR/scannet/<scene> (color/, depth/, pose/, intrinsic/).
#   mute-slam benchmark suites/scannet.yaml --out bench/scannet --data-dir /path/to/Datasets
name: scannet
description: MUTE-SLAM on the six ScanNet scenes of the paper, five seeds per scene.
seeds: [0, 1, 2, 3, 4]
rows:
  - {name: "0000", config: ../configs/scannet.yaml, root: scannet/scene0000_00}
  - {name: "0059", config: ../configs/scannet.yaml, root: scannet/scene0059_00}
  - {name: "0106", config: ../configs/scannet.yaml, root: scannet/scene0106_00}
  - {name: "0169", config: ../configs/scannet.yaml, root: scannet/scene0169_00}
  - {name: "0181", config: ../configs/scannet.yaml, root: scannet/scene0181_00}
  - {name: "0207", config: ../configs/scannet.yaml, root: scannet/scene0207_00}
