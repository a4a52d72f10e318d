# MUTE-SLAM and its three ablations on the embedded synthetic scenes: needs no data (the sequences are
# rendered on first use). Two seeds per run, one thread per run.
#   mute-slam benchmark suites/synthetic.yaml --out bench/synthetic            # local, cores // threads at once
#   mute-slam benchmark suites/synthetic.yaml --out bench/synthetic --backend ray
# The room runs its first 100 of 200 frames and the apartment its first 300 of 650 (two of its three
# rooms), so that the whole suite takes about 35 minutes on two cores; drop max_frames for the full ones.
name: synthetic
description: >-
  MUTE-SLAM and the ablations of the paper's Table 7 on the synthetic room (first 100 frames) and the
  synthetic apartment (first 300 frames), two seeds, one thread per run.
threads: 1
seeds: [0, 1]
eval: {samples: 100000, depth_views: 50}
configs:
  - name: MUTE-SLAM
  - name: w/o global BA
    config: ../configs/ablations/no_ba.yaml
  - name: w/o tri-plane
    config: ../configs/ablations/no_triplane.yaml
  - name: w/o multi-map
    config: ../configs/ablations/single_map.yaml
rows:
  - name: room
    config: ../configs/synthetic.yaml
    args: {data.init_args.max_frames: 100}
  - name: apartment
    config: ../configs/synthetic_apartment.yaml
    args: {data.init_args.max_frames: 300}
    configs: [MUTE-SLAM]
