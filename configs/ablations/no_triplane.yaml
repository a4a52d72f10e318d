# Ablation "w/o tri-plane": a 3-D hash grid per sub-map with 3x larger tables. Use on top of a data config:
# mute-slam fit --config configs/synthetic.yaml --config configs/ablations/no_triplane.yaml
model:
  encoder:
    class_path: mute_slam.components.GridHashEncoder
    init_args: {n_levels: 16, base_resolution: 16, features_per_level: 2, resolution_factor: 50.0, table_factor: 3}
