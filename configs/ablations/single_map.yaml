# Ablation "w/o multi-map": one sub-map only, its box grown generously around the first view.
# mute-slam fit --config configs/synthetic.yaml --config configs/ablations/single_map.yaml
submaps: {threshold: 0.999, expand: 4.0}
