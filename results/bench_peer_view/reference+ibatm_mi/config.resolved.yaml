# reference+ibatm_mi of bench_peer_view, config hash fnv1a64:8a67b7122abe9df3
volume:
  generator: marschner_lobb
  size: 256
  spacing: [1, 1, 1]
  origin: [0, 0, 0]
camera:
  type: orbit
  axis: +z
  azimuth: 34.992020198558663
  elevation: 18.143595793043954
  projection: orthographic
  fov: 30
  zoom: 0.98149545762236368
  roll: 0
  width: 512
  height: 512
sampling:
  step: 1
  offset: 0
  jitter: false
  seed: 0
  precision: double
  skipping: false
transfer_function:
  preset: ramp
  opacity_scale: 0.01
  thresholds:
    intensity: [0, 1]
    gradient: [0, 1]
shading:
  enabled: false
  ambient: 0
  diffuse: 0
  specular: 0
  shininess: 20
compositing:
  mode: ibatm
  gamma: 0
  mida_blend: post
  attenuation: 0.050000000000000003
  weights:
    max_intensity: 1
  measures:
    max_intensity:
      {}
tonemap:
  brightness: 1
  contrast: 1
  gamma: 1
plugins:
  []
