extends: _concourse.yaml
name: pets-s5
description: "PETS S5: a person with a ski gear carrier loiters, then leaves it unattended"
duration: 116
targets: {source: "PETS 2006 ground truth, Table 1 of the left-luggage paper",
          warning_frame: 2749, alarm_frame: 2764, luggage_xy: [0.34, -0.56], persons: 1, luggage: 1}
luggage:
  - {id: 101, kind: ski_gear_carrier}
actors:
  - id: 1
    role: owner
    carries: [101]
    timeline:
      - enter: {point: [11.5, -2.0], at: 3.0, heading_deg: 180}
      - walk: {to: [[6.0, -2.5], [2.0, -2.0]], speed: 1.2}
      - wander: {area: [-2.5, -3.0, 2.5, 0.8], duration: 38, speed: 0.6}
      - walk: {to: [[0.04, -0.16]], speed: 0.9}
      - set_down: {luggage: 101, point: [0.34, -0.56]}
      - stand: {until: 79.04}
      - leave: {via: [[-3.26, 4.24], [-11.5, 6.3]], speed: 1.6666667}
  - id: 11
    role: background
    timeline:
      - enter: {point: [-11.5, 8.2], at: 12.0}
      - leave: {via: [[11.5, 8.6]], speed: 1.3}
  - id: 12
    role: background
    timeline:
      - enter: {point: [11.5, 7.0], at: 60.0}
      - leave: {via: [[-11.5, 7.8]], speed: 1.25}
