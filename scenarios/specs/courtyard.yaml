name: courtyard
description: >-
  Courtyard (10 x 10 m) outside a lecture hall, two lasers at the corners: people cross
  between entrances (Poisson arrivals per route), small groups, groups that stop to talk;
  at 4850 s a class lets out (45 people within 3 minutes).
duration: 12600
tick_hz: 20
environment:
  name: courtyard
  floor: {x_min: -5.0, y_min: -5.0, x_max: 5.0, y_max: 5.0, tile_m: 1.0,
          colors: [[176, 170, 158], [160, 154, 144]]}
  wall_height: 6.0
  wall_color: [200, 190, 172]
  props:
    - {kind: door, center: [-1.0, 4.97], size: [1.8, 0.06, 2.4], solid: false, color: [90, 70, 50]}
    - {kind: box, center: [0.25, 0.0], size: [1.6, 9.8, 0.01], solid: false, color: [196, 190, 180]}
    - {kind: pillar, center: [2.5, 2.5], size: [0.3, 0.3, 3.5], color: [90, 70, 50]}
    - {kind: pillar, center: [-3.0, -1.2], size: [0.3, 0.3, 3.5], color: [90, 70, 50]}
    - {kind: bench, center: [3.5, 3.6], size: [1.5, 0.5, 0.45], color: [120, 100, 80]}
    - {kind: bench, center: [-3.6, 3.3], size: [1.5, 0.5, 0.45], color: [120, 100, 80]}
sensors:
  laser_caster: analytic
  lasers:
    - {name: laser1, position: [-4.85, -4.85], height: 0.9, yaw_deg: 45}
    - {name: laser2, position: [4.85, 4.85], height: 0.9, yaw_deg: -135}
crowd: {enabled: true}
population:
  - kind: poisson_routes
    lateral_m: 0.25
    group_prob: 0.2
    group_size: [2, 3]
    talk_prob: 0.15
    talk_s: [30, 150]
    routes: &routes
      - {name: hall-south, path: [[-1.0, 4.85], [0.0, 0.0], [1.5, -4.85]], rate_per_min: 0.8}
      - {name: south-hall, path: [[1.5, -4.85], [0.0, 0.0], [-1.0, 4.85]], rate_per_min: 0.8}
      - {name: hall-west, path: [[-1.0, 4.85], [-2.5, 2.0], [-4.85, 1.0]], rate_per_min: 0.5}
      - {name: west-east, path: [[-4.85, 1.0], [0.0, 0.5], [4.85, -0.5]], rate_per_min: 0.7}
      - {name: east-west, path: [[4.85, -0.5], [0.0, 0.5], [-4.85, 1.0]], rate_per_min: 0.7}
      - {name: sw-hall, path: [[-3.5, -4.85], [-1.5, 0.0], [-1.0, 4.85]], rate_per_min: 0.5}
      - {name: east-sw, path: [[4.85, -0.5], [0.5, -2.5], [-3.5, -4.85]], rate_per_min: 0.4}
      - {name: hall-east, path: [[-1.0, 4.85], [2.0, 1.5], [4.85, -0.5]], rate_per_min: 0.4}
  # the class lets out: 45 students leave the hall within 3 minutes, often in small
  # groups, most of them toward the main walkway (the paper's Fig. 8: up to 30
  # activities of one cluster in the 5-minute window at t = 4850 s)
  - kind: burst
    label: class lets out
    at: 4850
    duration: 180
    count: 45
    group_prob: 0.35
    routes:
      - {name: hall-south, path: [[-1.0, 4.85], [0.0, 0.0], [1.5, -4.85]], rate_per_min: 4}
      - {name: hall-west, path: [[-1.0, 4.85], [-2.5, 2.0], [-4.85, 1.0]], rate_per_min: 2}
      - {name: hall-east, path: [[-1.0, 4.85], [2.0, 1.5], [4.85, -0.5]], rate_per_min: 2}
      - {name: hall-sw, path: [[-1.0, 4.85], [-1.5, 0.0], [-3.5, -4.85]], rate_per_min: 1}
