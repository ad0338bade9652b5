# Aliasing of the volume: each of the main job's five panels of the head phantom at 128³
# against the same view of it at 256³ (scripts/run_main.sh). Issue 19's target: the MIP
# agrees to PSNR ≥ 34 dB (the voxelised Shepp–Logan gives 26.6 dB there).
experiment: size
title: "Figure 1 panels of the phantom at 128^3 against 256^3"
base: fig1_phantom.yaml
variants:
  A: {caption: DVR, set: {compositing.mode: dvr, volume.size: 128}}
  B: {caption: Max intensity, set: {compositing.weights: {max_intensity: 1.0}, volume.size: 128}}
  C: {caption: Max gradient, set: {compositing.weights: {max_gradient: 1.0}, volume.size: 128}}
  D: {caption: MIP, set: {compositing.mode: mip, volume.size: 128}}
  E: {caption: MGMP, set: {compositing.mode: mgmp, volume.size: 128}}
reference: {set: {volume.size: 256}}
metrics: [psnr, ssim, max_abs_error]
montage: {enabled: false}
