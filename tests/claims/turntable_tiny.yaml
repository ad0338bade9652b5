# ctest claims.turntable_tiny: a 6-frame turn at 32² of a 32³ head phantom, DVR and one
# measure, two noise levels; check_turntable.py checks the videos, previews and flicker.
experiment: turntable_tiny
base:
  volume: {generator: head_phantom, size: 32, window: [0.25, 1.0]}
  camera: {type: orbit, elevation: 10, zoom: 1.6, width: 32, height: 32}
  sampling: {step: 1.0}
  compositing: {mode: ibatm, weights: {max_gradient: 1.0}}
variants:
  dvr: {set: {compositing.mode: dvr}}
  max_gradient: {}
sweep: {grid: {camera.azimuth: {linspace: [0, 300, 6]}, volume.noise: [0, 0.1]}}
sequence: {key: camera.azimuth, video: turntable.mp4, fps: 6, normalise_by: dvr}
metrics: [flicker, flicker_raw]
montage: {enabled: false}
