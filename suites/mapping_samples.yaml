# Mapping and global BA with fewer free-space samples per ray (mapping.n_stratified) against the renderer's
# 32, on the demo room (all 200 frames, two seeds) and the TUM fr1/xyz sample in ../shared/data; tracking keeps
# the configs' 16; one thread per run.
#   mute-slam benchmark suites/mapping_samples.yaml --out bench/mapping_samples
name: mapping_samples
description: >-
  Free-space samples per mapping and BA ray: 32 (the renderer's, the paper's N_g), 24 and 16.
threads: 1
seeds: [0, 1]
eval: {samples: 50000, depth_views: 20}
configs:
  - name: N_g 32
  - name: mapping N_g 24
    args: {model.mapping.n_stratified: 24}
  - name: mapping N_g 16
    args: {model.mapping.n_stratified: 16}
rows:
  - name: room
    config: ../configs/synthetic.yaml
  - name: TUM fr1/xyz 37
    config: ../configs/tum.yaml
    root: ../../shared/data/tum_fr1_xyz_37
