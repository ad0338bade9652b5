# A of step, config hash fnv1a64:4af4dddc44d00741
volume:
  generator: head_phantom
  window: [0.25, 1]
  size: 256
  blur: 0
  noise: 0
  noise_seed: 1
  output: intensity
  gradients: auto
  spacing: [1, 1, 1]
  origin: [0, 0, 0]
camera:
  type: orbit
  axis: +z
  azimuth: -30
  elevation: 10
  projection: orthographic
  fov: 30
  zoom: 1.6000000000000001
  roll: 0
  width: 256
  height: 256
sampling:
  step: 0.5
  offset: 0.5
  jitter: false
  seed: 0
  precision: float
  skipping: true
transfer_function:
  preset: ramp
  opacity_scale: 1
  thresholds:
    intensity: [0, 1]
    gradient: [0, 1]
shading:
  enabled: true
  ambient: 0.29999999999999999
  diffuse: 0.69999999999999996
  specular: 0.20000000000000001
  shininess: 20
compositing:
  mode: dvr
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
