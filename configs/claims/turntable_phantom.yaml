# §7 of Wan & Hansen 2010: "some importance measures lead to visual artifacts when the
# user is rotating the datasets ... rarely observed ... except for highly noisy data".
# A full turn (72 frames, 5° apart) of the head phantom for DVR and each of the six
# measures alone, at four levels of added Gaussian noise (standard deviation in units of
# the [0, 1] intensity: bone 0.8, soft tissue 0.3). flicker is each frame's mean absolute
# second temporal difference, normalised by DVR's mean over the same turn at the same
# noise (experiments/claims/sequence_report.h). results/claims/README.md has the table.
experiment: turntable_phantom
title: "Turntable of the head phantom with noise: flicker of every measure"
base:
  volume: {generator: head_phantom, size: 128, window: [0.25, 1.0], noise_seed: 7}
  camera: {type: orbit, elevation: 10, projection: orthographic, zoom: 1.6, width: 128, height: 128}
  sampling: {step: 0.5}
  transfer_function: {preset: ramp, opacity_scale: 1.0}
  shading: {enabled: true}
  compositing: {mode: ibatm, weights: {max_intensity: 1.0}}
variants:
  dvr: {caption: DVR, set: {compositing.mode: dvr}}
  max_intensity: {caption: max intensity, set: {compositing.weights: {max_intensity: 1.0}}}
  max_gradient: {caption: max gradient, set: {compositing.weights: {max_gradient: 1.0}}}
  gradient_increase: {caption: gradient increase, set: {compositing.weights: {gradient_increase: 1.0}}}
  intensity_increase: {caption: intensity increase, set: {compositing.weights: {intensity_increase: 1.0}}}
  intensity_difference: {caption: intensity difference, set: {compositing.weights: {intensity_difference: 1.0}}}
  depth: {caption: depth, set: {compositing.weights: {depth: 1.0}}}
sweep:
  grid: {camera.azimuth: {linspace: [0, 355, 72]}, volume.noise: [0, 0.03, 0.1, 0.2]}
sequence: {key: camera.azimuth, video: turntable.mp4, fps: 24, normalise_by: dvr}
metrics: [flicker, flicker_raw, mean_brightness]
montage: {enabled: false}
plots:
  - {name: flicker, kind: curves, x: camera.azimuth, y: [flicker], series: group, panels: volume.noise}
