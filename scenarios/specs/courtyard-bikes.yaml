extends: courtyard.yaml
name: courtyard-bikes
description: >-
  The courtyard (10 min) with cyclists: 20 bicycles ridden at 3-6 m/s along the walkers'
  routes among the usual crossing people (the laser paper: "large bicycles are not always
  distinguishable from people"); failure mode h, scored as tracks_on_movers.
duration: 600
population:
  - kind: poisson_routes
    lateral_m: 0.25
    group_prob: 0.2
    group_size: [2, 3]
    talk_prob: 0.15
    talk_s: [30, 150]
    routes:
      - {name: hall-south, path: [[-1.0, 4.85], [0.0, 0.0], [1.5, -4.85]], rate_per_min: 0.8}
      - {name: south-hall, path: [[1.5, -4.85], [0.0, 0.0], [-1.0, 4.85]], rate_per_min: 0.8}
      - {name: hall-west, path: [[-1.0, 4.85], [-2.5, 2.0], [-4.85, 1.0]], rate_per_min: 0.5}
      - {name: west-east, path: [[-4.85, 1.0], [0.0, 0.5], [4.85, -0.5]], rate_per_min: 0.7}
      - {name: east-west, path: [[4.85, -0.5], [0.0, 0.5], [-4.85, 1.0]], rate_per_min: 0.7}
      - {name: sw-hall, path: [[-3.5, -4.85], [-1.5, 0.0], [-1.0, 4.85]], rate_per_min: 0.5}
      - {name: east-sw, path: [[4.85, -0.5], [0.5, -2.5], [-3.5, -4.85]], rate_per_min: 0.4}
      - {name: hall-east, path: [[-1.0, 4.85], [2.0, 1.5], [4.85, -0.5]], rate_per_min: 0.4}
  # cyclists on the same routes (taken from the poisson_routes block above)
  - {kind: movers, bicycles: 20}
