# reference+engine_ibatm2 of bench_skipping_ct, config hash fnv1a64:3cd5b7913f3fedc1
volume:
  path: ../shared/data/engine_256x256x128_uint8.nhdr
  spacing: [1, 1, 1]
  origin: [0, 0, 0]
camera:
  type: orbit
  axis: +z
  azimuth: 30
  elevation: 20
  projection: orthographic
  fov: 30
  zoom: 1
  roll: 0
  width: 512
  height: 512
sampling:
  step: 1
  offset: 0.5
  jitter: false
  seed: 0
  precision: double
  skipping: false
transfer_function:
  preset: ramp
  opacity_scale: 1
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
    max_gradient: 1
  measures:
    max_intensity:
      {}
    max_gradient:
      {}
tonemap:
  brightness: 1
  contrast: 1
  gamma: 1
plugins:
  []
