# The Slurm tests' sweep: 40 tiny renders (32², a generated 24³ volume), 5 × 8 weights,
# metrics against the DVR corner. Seconds on one core.
experiment: sweep40
title: "Slurm test sweep: 5 x 8 weights"
base:
  volume: {generator: marschner_lobb, size: 24}
  camera: {type: orbit, width: 32, height: 32}
  shading: {enabled: true}
  compositing: {mode: ibatm, weights: {}}
variants:
  atm: {caption: ATM}
sweep:
  grid:
    compositing.weights.max_intensity: {linspace: [0, 1, 5]}
    compositing.weights.max_gradient: {linspace: [0, 3, 8]}
reference: atm+max_intensity=0,max_gradient=0
metrics: [ssim, psnr, mean_brightness, coverage]
montage:
  panel_width: 32
  grid: {x: compositing.weights.max_intensity, y: compositing.weights.max_gradient}
