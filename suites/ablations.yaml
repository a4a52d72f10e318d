# The paper's Table 7 (ablations on Replica and ScanNet): the full system against w/o multi-map, w/o
# tri-plane (a 3-D hash grid with 3x the table size) and w/o global BA, on every scene of both data sets.
#   mute-slam benchmark suites/ablations.yaml --out bench/ablations --data-dir /path/to/Datasets
name: ablations
description: MUTE-SLAM and its three ablations on the Replica and ScanNet scenes of the paper, one seed.
seeds: [0]
configs:
  - name: MUTE-SLAM
  - name: w/o multi-map
    config: ../configs/ablations/single_map.yaml
  - name: w/o tri-plane
    config: ../configs/ablations/no_triplane.yaml
  - name: w/o global BA
    config: ../configs/ablations/no_ba.yaml
rows:
  - {name: Replica room0, config: ../configs/replica.yaml, root: Replica/room0}
  - {name: Replica room1, config: ../configs/replica.yaml, root: Replica/room1}
  - {name: Replica room2, config: ../configs/replica.yaml, root: Replica/room2}
  - {name: Replica office0, config: ../configs/replica.yaml, root: Replica/office0}
  - {name: Replica office1, config: ../configs/replica.yaml, root: Replica/office1}
  - {name: Replica office2, config: ../configs/replica.yaml, root: Replica/office2}
  - {name: Replica office3, config: ../configs/replica.yaml, root: Replica/office3}
  - {name: Replica office4, config: ../configs/replica.yaml, root: Replica/office4}
  - {name: ScanNet 0000, config: ../configs/scannet.yaml, root: scannet/scene0000_00}
  - {name: ScanNet 0059, config: ../configs/scannet.yaml, root: scannet/scene0059_00}
  - {name: ScanNet 0106, config: ../configs/scannet.yaml, root: scannet/scene0106_00}
  - {name: ScanNet 0169, config: ../configs/scannet.yaml, root: scannet/scene0169_00}
  - {name: ScanNet 0181, config: ../configs/scannet.yaml, root: scannet/scene0181_00}
  - {name: ScanNet 0207, config: ../configs/scannet.yaml, root: scannet/scene0207_00}
