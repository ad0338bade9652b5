# Figure 1 of Wan & Hansen 2010 on the built-in head phantom (core/head_phantom.h): the
# same grey ramp and linear opacity ramp for every panel, only the mode or the measure
# changes. scripts/run_main.sh renders the five panels through configs/demo/fig1_panels.yaml:
#   A dvr, B ibatm max_intensity, C ibatm max_gradient, D mip, E mgmp.
# The window starts at soft tissue's value (0.3), so the scalp is faint and the MIP shows the
# bone's densities (vault 0.8, skull base 0.88, petrous ridges 0.95) instead of a flat disc.
volume: {generator: head_phantom, size: 256, window: [0.25, 1.0]}
camera:
  type: orbit
  azimuth: -30
  elevation: 10
  projection: orthographic
  zoom: 1.6
  width: 256
  height: 256
sampling: {step: 0.5}
transfer_function:
  preset: ramp
  opacity_scale: 1.0
shading: {enabled: true}
compositing:
  mode: ibatm
  weights: {max_intensity: 1.0}
tonemap: {brightness: 1.0, contrast: 1.0, gamma: 1.0}
output: {hdr: fig1_phantom.exr, ldr: fig1_phantom.png}
