# Laser difficulty knobs on a 20-minute lab session: range noise and number of lasers.
name: laser-stress
description: laser noise and laser count sweeps on lab-pingpong
scenarios:
  - {name: lab-pingpong, duration: 1200}
seeds: [3]
render: false
variants:
  - {name: default}
  - {name: noise-3cm, knobs: {laser_noise: 0.03}}
  - {name: noise-8cm, knobs: {laser_noise: 0.08}}
  - {name: lasers-2, knobs: {n_lasers: 2}}
  - {name: lasers-1, knobs: {n_lasers: 1}}
pipelines:
  - {name: default}
