# Ablation (c): run time against error. Steps from 4 voxels down to 1/8, the float fast
# path and the float64 reference path, against a step-1/32 float64 render of the same
# mode: four times finer than the finest point, so every point, the step-1/8 float64 one
# too, is an error against something it is not. One curve per mode (solid float, dashed
# double). Compared on the HDR EXR, so tone mapping cannot hide an error.
experiment: time_error
title: "Ablation (c): run time against error (headsq CT, 128 x 128)"
base:  # configs/base/headsq.yaml at 128 x 128
  volume: {path: "data:headsq_ct_64x64x93_int16.nhdr", window: [0, 3000]}
  camera: {type: orbit, azimuth: 60, elevation: 10, roll: 180, zoom: 1.45, width: 128, height: 128}
  transfer_function: {preset: ramp, opacity_scale: 1.0}
  shading: {enabled: true}
  tonemap: {brightness: 1.4}
variants:
  dvr: {caption: DVR, set: {compositing.mode: dvr}}
  max_intensity: {caption: ATM max_intensity, set: {compositing.mode: ibatm, compositing.weights: {max_intensity: 1}}}
  max_gradient: {caption: ATM max_gradient, set: {compositing.mode: ibatm, compositing.weights: {max_gradient: 3}}}
  depth: {caption: ATM depth, set: {compositing.mode: ibatm, compositing.weights: {depth: 50}}}
  mida: {caption: MIDA, set: {compositing.mode: mida}}
  mip: {caption: MIP, set: {compositing.mode: mip}}
sweep:
  grid:
    sampling.precision: [float, double]
    sampling.step: {geomspace: [4, 0.125, 6]}
reference: {caption: "step 1/32, float64", set: {sampling.step: 0.03125, sampling.precision: double}}
compare: hdr
metrics: [rmse, max_abs_error, psnr]
montage: {enabled: false}
plots:
  - {name: time_error, kind: curves, x: render_ms, y: [rmse, max_abs_error], series: group,
     style: sampling.precision, label: sampling.step, sort: sampling.step, log_x: true, log_y: true,
     title: "error against the step-1/32 float64 render (HDR) vs render time"}
