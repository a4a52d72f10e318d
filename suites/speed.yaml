# The paper's Table 6 (frame processing time and parameters on a small, a mid-size and a large scene):
# Replica room0, ScanNet 0000 and the Apartment; the table's s/frame, peak RSS and parameters columns.
# Give each run the cores it will have in use (--threads) and run one at a time (--workers 1).
#   mute-slam benchmark suites/speed.yaml --out bench/speed --data-dir /path/to/Datasets --threads 2 --workers 1
name: speed
description: Seconds per frame, peak resident memory and parameters of MUTE-SLAM on three scene sizes.
seeds: [0]
rows:
  - {name: Replica room0, config: ../configs/replica.yaml, root: Replica/room0}
  - {name: ScanNet 0000, config: ../configs/scannet.yaml, root: scannet/scene0000_00}
  - {name: Apartment, config: ../configs/apartment.yaml, root: Apartment}
