# configs/replica.yaml tracking at the reference code's weights against mapping's weights (shipped since
# 2026-12-24), on the synthetic room written in the Replica layout at 640x480 without noise (as the Replica renders)
# and with it; about 18 minutes a run on a slow slot, one thread, two at a time. Write the data first:
#   mute-slam synth --scene room --frames 200 --out DATA/replica_room
#   mute-slam synth --scene room --frames 200 --noise off --out DATA/replica_room_exact
#   mute-slam benchmark suites/replica_weights.yaml --out bench/replica_weights --data-dir DATA
name: replica_weights
description: >-
  configs/replica.yaml tracking at the reference code's weights or at mapping's weights.
threads: 1
seeds: [0, 1]
configs:
  - name: reference weights
    config: ../configs/ablations/tracking_reference_weights.yaml
  - name: mapping's weights
    config: ../configs/ablations/tracking_mapping_weights.yaml
rows:
  - name: Replica-layout room, noise off
    config: ../configs/replica.yaml
    root: replica_room_exact
  - name: Replica-layout room
    config: ../configs/replica.yaml
    root: replica_room
