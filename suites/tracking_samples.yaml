# Tracking with fewer free-space samples per ray (tracking.n_stratified) against the renderer's 32, on the
# demo room (all 200 frames, two seeds) and the TUM fr1/xyz sample in ../shared/data; one thread per run.
#   mute-slam benchmark suites/tracking_samples.yaml --out bench/tracking_samples
name: tracking_samples
description: >-
  Free-space samples per tracking ray: 32 (the renderer's, the paper's N_g), 16 and 8; mapping keeps 32.
threads: 1
seeds: [0, 1]
eval: {samples: 50000, depth_views: 20}
configs:
  - name: N_g 32
  - name: tracking N_g 16
    args: {model.tracking.n_stratified: 16}
  - name: tracking N_g 8
    args: {model.tracking.n_stratified: 8}
rows:
  - name: room
    config: ../configs/synthetic.yaml
  - name: TUM fr1/xyz 37
    config: ../configs/tum.yaml
    root: ../../shared/data/tum_fr1_xyz_37
