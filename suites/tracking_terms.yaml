# Tracking with the reference code's four terms at its tracking weights (configs/ablations/
# tracking_reference_weights.yaml: the room's configs track at mapping's weights since 2026-12-21) and without the
# free-space term (configs/ablations/tracking_no_free_space.yaml), on the demo room with and without sensor noise
# and on the apartment; one thread per run. The apartment's runs take about 22 minutes each, two at a time.
#   mute-slam benchmark suites/tracking_terms.yaml --out bench/tracking_terms [--only 'room*/*']
name: tracking_terms
description: >-
  Tracking objective: the reference code's colour, depth, free-space and TSDF terms against the three without
  free space.
threads: 1
seeds: [0, 1]
eval: {samples: 50000, depth_views: 20}
configs:
  - name: four terms
    config: ../configs/ablations/tracking_reference_weights.yaml
  - name: without free space
    config: ../configs/ablations/tracking_no_free_space.yaml
rows:
  - name: room
    config: ../configs/synthetic.yaml
  - name: room, noise off
    config: ../configs/synthetic.yaml
    args: {data.init_args.noise: false}
  - name: apartment
    config: ../configs/synthetic_apartment.yaml
