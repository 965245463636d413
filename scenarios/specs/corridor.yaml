name: corridor
description: >-
  Corridor (27 x 1.5 m) with three doors and a laser at each end: people walking both ways,
  pairs side by side, pairs following each other, someone waiting by a door.
duration: 10800
tick_hz: 20
environment:
  name: corridor
  floor: {x_min: -13.5, y_min: -0.75, x_max: 13.5, y_max: 0.75, tile_m: 0.5,
          colors: [[160, 150, 140], [140, 132, 124]]}
  wall_height: 2.7
  wall_color: [220, 216, 205]
  props:
    - {kind: door, center: [-6.0, 0.72], size: [1.0, 0.06, 2.1], solid: false, color: [120, 90, 60]}
    - {kind: door, center: [3.0, -0.72], size: [1.0, 0.06, 2.1], solid: false, color: [120, 90, 60]}
    - {kind: door, center: [9.0, 0.72], size: [1.0, 0.06, 2.1], solid: false, color: [120, 90, 60]}
sensors:
  laser_caster: analytic
  lasers:
    - {name: laser1, position: [-13.45, 0.0], height: 0.9, yaw_deg: 0}
    - {name: laser2, position: [13.45, 0.0], height: 0.9, yaw_deg: 180}
crowd: {enabled: true}
population:
  - kind: poisson_routes
    lateral_m: 0.08
    group_prob: 0.15
    group_size: [2, 2]
    follow_prob: 0.15
    follow_m: [1.2, 2.5]
    routes:
      - {name: west-east, path: [[-13.1, -0.3], [13.1, -0.3]], rate_per_min: 1.2}
      - {name: east-west, path: [[13.1, 0.3], [-13.1, 0.3]], rate_per_min: 1.2}
      - {name: west-door1, path: [[-13.1, -0.2], [-6.6, 0.1], [-6.0, 0.62]], rate_per_min: 0.2,
         wait_s: [20, 90]}
      - {name: door2-west, path: [[3.0, -0.62], [2.5, -0.1], [-13.1, 0.3]], rate_per_min: 0.3}
      - {name: east-door3, path: [[13.1, 0.2], [9.6, 0.1], [9.0, 0.62]], rate_per_min: 0.2,
         wait_s: [10, 60]}
      - {name: door3-east, path: [[9.0, 0.62], [9.5, 0.0], [13.1, -0.3]], rate_per_min: 0.2}
