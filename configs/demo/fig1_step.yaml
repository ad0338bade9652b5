# Aliasing along the rays: each of the main job's five panels at its step (0.5) against the
# same view at step 1/8 (scripts/run_main.sh).
experiment: step
title: "Figure 1 panels at step 0.5 against step 1/8"
base: fig1_phantom.yaml
variants:
  A: {caption: DVR, set: {compositing.mode: dvr}}
  B: {caption: Max intensity, set: {compositing.weights: {max_intensity: 1.0}}}
  C: {caption: Max gradient, set: {compositing.weights: {max_gradient: 1.0}}}
  D: {caption: MIP, set: {compositing.mode: mip}}
  E: {caption: MGMP, set: {compositing.mode: mgmp}}
reference: {set: {sampling.step: 0.125}}
metrics: [psnr, ssim, max_abs_error]
montage: {enabled: false}
