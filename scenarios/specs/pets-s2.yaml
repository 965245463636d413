extends: _concourse.yaml
name: pets-s2
description: "PETS S2: two people enter from opposite sides; one leaves a suitcase and both leave together"
duration: 98
targets: {source: "PETS 2006 ground truth, Table 1 of the left-luggage paper",
          warning_frame: 2280, alarm_frame: 2296, luggage_xy: [0.34, -0.52], persons: 2, luggage: 1}
luggage:
  - {id: 101, kind: suitcase}
actors:
  - id: 1
    role: owner
    carries: [101]
    timeline:
      - enter: {point: [-11.5, -1.5], at: 3.0, heading_deg: 0}
      - walk: {to: [[-6.0, -2.2], [-1.5, -1.2], [-0.06, -0.22]], speed: 1.2}
      - set_down: {luggage: 101, point: [0.34, -0.52]}
      - stand: {until: 60.22}
      - leave: {via: [[-4.46, 3.08], [-11.5, 5.6]], speed: 1.5625}
  - id: 2
    role: companion
    timeline:
      - enter: {point: [11.5, 1.0], at: 20.0, heading_deg: 180}
      - walk: {to: [[5.0, 0.2], [1.5, 1.0]], speed: 1.15}
      - meet: {actor: 1, distance: 1.1, speed: 1.0}
      - walk_with: {actor: 1, offset: [0.0, 0.75], at: 60.22}
  - id: 11
    role: background
    timeline:
      - enter: {point: [11.5, 8.8], at: 4.0}
      - leave: {via: [[-11.5, 8.5]], speed: 1.3}
  - id: 12
    role: background
    timeline:
      - enter: {point: [-11.5, 7.6], at: 40.0}
      - leave: {via: [[11.5, 7.2]], speed: 1.25}
