# §7's view dependence on real data: a full turn (72 frames, 5° apart) of the LIDC2 chest CT (256 x 256 x 133)
# for DVR and each of the six measures alone, the dataset's own noise only; flicker as in
# turntable_phantom.yaml (normalised by DVR's turn). Needs the shared data (--data-root).
experiment: turntable_chest
title: "Turntable of the LIDC2 chest CT (256 x 256 x 133): flicker of every measure"
base: ../base/lidc2_chest.yaml
fallback: {generator: head_phantom, size: 128}
variants:
  dvr: {caption: DVR, set: {compositing.mode: dvr}}
  max_intensity: {caption: max intensity, set: {compositing: {mode: ibatm, weights: {max_intensity: 1.0}}}}
  max_gradient: {caption: max gradient, set: {compositing: {mode: ibatm, weights: {max_gradient: 1.0}}}}
  gradient_increase: {caption: gradient increase, set: {compositing: {mode: ibatm, weights: {gradient_increase: 1.0}}}}
  intensity_increase: {caption: intensity increase, set: {compositing: {mode: ibatm, weights: {intensity_increase: 1.0}}}}
  intensity_difference: {caption: intensity difference, set: {compositing: {mode: ibatm, weights: {intensity_difference: 1.0}}}}
  depth: {caption: depth, set: {compositing: {mode: ibatm, weights: {depth: 1.0}}}}
sweep:
  grid: {camera.azimuth: {linspace: [0, 355, 72]}, camera.width: [128], camera.height: [128]}
sequence: {key: camera.azimuth, video: turntable.mp4, fps: 24, normalise_by: dvr}
metrics: [flicker, flicker_raw, mean_brightness]
montage: {enabled: false}
plots:
  - {name: flicker, kind: curves, x: camera.azimuth, y: [flicker], series: group}
