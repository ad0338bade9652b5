# The main job's Figure 1 (scripts/run_main.sh): the five panels on the head phantom and
# the caption's claim measured. The reference of every panel is the footprint of the air
# cavities inside the skull (the phantom's sinus label as a 0/1 mask, its MIP from the
# same view); boundary_contrast is the Michelson contrast across that footprint's outline
# (experiments/claims/boundary_contrast.h): how clearly the panel shows the cavities.
experiment: panels
title: "Figure 1 on the head phantom: A DVR, B max intensity, C max gradient, D MIP, E MGMP"
base: fig1_phantom.yaml
variants:
  A: {caption: Direct volume rendering, set: {compositing.mode: dvr}}
  B: {caption: Max intensity (MIDA), set: {compositing.weights: {max_intensity: 1.0}}}
  C: {caption: Max gradient, set: {compositing.weights: {max_gradient: 1.0}}}
  D: {caption: MIP, set: {compositing.mode: mip}}
  E: {caption: MGMP, set: {compositing.mode: mgmp}}
reference:
  set:
    volume: {generator: head_phantom, size: 256, output: mask, structures: [sinus], window: [0, 1]}
    compositing.mode: mip
    tonemap: {brightness: 1.0, contrast: 1.0, gamma: 1.0}
metrics: [boundary_contrast, mean_brightness, coverage]
montage: {columns: 5, panel_width: 256}
