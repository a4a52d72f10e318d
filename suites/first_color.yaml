# The first frame's 100 mapping iterations query colour at every sample (the renderer's color_min_weight skips the
# low-weight ones everywhere else); here only their first 20 do (mapping.first_color_iters 20), on the configs
# that ship color_min_weight 1e-4. One thread per run, two at a time. Write the data:
#   ln -s /path/to/shared/data/tum_fr1_xyz_37 /path/to/shared/data/7scenes_redkitchen_600_999 DATA/
#   mute-slam benchmark suites/first_color.yaml --out bench/first_color --data-dir DATA
name: first_color
description: >-
  Colour at every sample in all of the first frame's mapping iterations against in its first 20 only.
threads: 1
seeds: [0, 1]
eval: {samples: 50000, depth_views: 20}
configs:
  - name: first frame colour everywhere
    args: {}
  - name: first 20 iterations only
    args: {model.mapping.first_color_iters: 20}
rows:
  - name: TUM fr1/xyz 37
    config: ../configs/tum.yaml
    root: tum_fr1_xyz_37
    seeds: [0, 1, 2, 3]
  - name: room
    config: ../configs/synthetic.yaml
  - name: 7-Scenes redkitchen 600-999
    config: ../configs/7scenes.yaml
    root: 7scenes_redkitchen_600_999
