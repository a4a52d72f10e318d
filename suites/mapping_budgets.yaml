# The paper's mapping budget (20 iterations x 2000 rays every 5 frames, 100 on the first frame: the reference code's
# TUM setting, which configs/tum.yaml, synthetic.yaml and replica.yaml ship) against less of it: on the TUM sample
# what it costs in ATE, on the two rooms with a ground-truth mesh what it costs in the reconstruction. One thread per
# run, two at a time; about 1 minute a TUM run in a fast slot, 3 a room run, 7 a Replica-layout run. Write the data:
#   ln -s /path/to/shared/data/tum_fr1_xyz_37 DATA/
#   mute-slam synth --scene room --frames 200 --out DATA/replica_room
#   mute-slam benchmark suites/mapping_budgets.yaml --out bench/mapping_budgets --data-dir DATA
name: mapping_budgets
description: >-
  The paper's mapping budget against fewer iterations per mapping run, per BA, and on the first frame.
threads: 1
seeds: [0, 1, 2, 3]
configs:
  - name: paper budget
    args: {}
  - name: mapping 10 iterations
    args: {model.mapping.iters: 10}
  - name: mapping 10, first frame 50
    args: {model.mapping.iters: 10, model.mapping.first_iters: 50}
  - name: mapping 5 iterations
    args: {model.mapping.iters: 5}
  - name: mapping 10, BA 5 iterations
    args: {model.mapping.iters: 10, model.bundle_adjustment.iters: 5}
rows:
  - name: TUM fr1/xyz 37
    config: ../configs/tum.yaml
    root: tum_fr1_xyz_37
  - name: room
    config: ../configs/synthetic.yaml
    configs: [paper budget, mapping 10 iterations]
    seeds: [0, 1]
  - name: Replica-layout room
    config: ../configs/replica.yaml
    root: replica_room
    configs: [paper budget, mapping 10 iterations]
    seeds: [0, 1]
