# The resubmit test's sweep: 40 renders over 20 sampling steps × 2 weights, so that a
# shard's renders are several walks (renders of one step share a walk, core/batch_render.h)
# whose records land one walk after another: the task can be killed midway.
experiment: sweep_steps
title: "Slurm test sweep: 20 steps x 2 weights"
base:
  volume: {generator: marschner_lobb, size: 24}
  camera: {type: orbit, width: 128, height: 128}
  shading: {enabled: true}
  compositing: {mode: ibatm, weights: {}}
variants:
  atm: {caption: ATM}
sweep:
  grid:
    sampling.step: {linspace: [0.1, 0.29, 20]}
    compositing.weights.max_intensity: {linspace: [0, 1, 2]}
reference: atm+step=0.1,max_intensity=0
metrics: [ssim, psnr, mean_brightness]
montage:
  panel_width: 32
  grid: {x: sampling.step, y: compositing.weights.max_intensity}
