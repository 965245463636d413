# Sweeps of the camera difficulty knobs on pets-s7 (the busiest scenario), whole scenario
# (2,501 frames): its events need the bag set down in view and the 30 s after the owner
# leaves, and the pipeline learns its background from a clip's first 500 frames, so an
# event clip cannot start late. Short tracking-only clips (clip: [start, end]) are in
# validity.yaml.
name: stress
description: difficulty sweeps (crowd, lighting, noise, camera height, clutter) on pets-s7
scenarios: [pets-s7]
seeds: [3]
cameras: [cam3]  # the paper's camera (the pipeline's default); PETS scenes have cam1-cam4
variants:
  - {name: default}
  - {name: crowd-4, knobs: {crowd: 4}}
  - {name: crowd-8, knobs: {crowd: 8}}
  - {name: crowd-16, knobs: {crowd: 16}}
  - {name: light-0.6, knobs: {lighting: 0.6}}
  - {name: light-1.4, knobs: {lighting: 1.4}}
  - {name: noise-6, knobs: {noise_sigma: 6}}
  - {name: noise-12, knobs: {noise_sigma: 12}}
  - {name: cam-3.5m, knobs: {camera_height: 3.5}}
  - {name: cam-8m, knobs: {camera_height: 8.0}}
  - {name: clutter-4, knobs: {clutter: 4}}
  - {name: clutter-8, knobs: {clutter: 8}}
pipelines:
  - {name: default}
