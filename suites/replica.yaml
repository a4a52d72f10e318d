# The paper's Tables 1 and 2 (reconstruction on the 8 Replica scenes),
# five runs per scene as in the paper. Data: NICE-SLAM's Replica renders under DATA_DIR/Replica/<scene>
# (with <scene>_mesh.ply beside each folder for the reconstruction metrics).
#   mute-slam benchmark suites/replica.yaml --out bench/replica --data-dir /path/to/Datasets
name: replica
description: MUTE-SLAM on the 8 Replica scenes (NICE-SLAM renders), five seeds per scene.
seeds: [0, 1, 2, 3, 4]
rows:
  - {name: room0, config: ../configs/replica.yaml, root: Replica/room0}
  - {name: room1, config: ../configs/replica.yaml, root: Replica/room1}
  - {name: room2, config: ../configs/replica.yaml, root: Replica/room2}
  - {name: office0, config: ../configs/replica.yaml, root: Replica/office0}
  - {name: office1, config: ../configs/replica.yaml, root: Replica/office1}
  - {name: office2, config: ../configs/replica.yaml, root: Replica/office2}
  - {name: office3, config: ../configs/replica.yaml, root: Replica/office3}
  - {name: office4, config: ../configs/replica.yaml, root: Replica/office4}
