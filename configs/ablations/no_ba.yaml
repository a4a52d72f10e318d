# Ablation "w/o global BA". mute-slam fit --config configs/synthetic.yaml --config configs/ablations/no_ba.yaml
model:
  bundle_adjustment: {enabled: false}
