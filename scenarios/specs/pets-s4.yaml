extends: _concourse.yaml
name: pets-s4
description: "PETS S4: a person sets a suitcase down, a second person joins them and stays, the owner leaves"
duration: 110
targets: {source: "PETS 2006 ground truth, Table 1 of the left-luggage paper",
          warning_frame: 2585, alarm_frame: 2602, luggage_xy: [0.24, -0.27], persons: 2, luggage: 1}
luggage:
  - {id: 101, kind: suitcase}
actors:
  - id: 1
    role: owner
    carries: [101]
    timeline:
      - enter: {point: [-11.5, -3.0], at: 2.0, heading_deg: 0}
      - walk: {to: [[-6.0, -2.5], [-1.0, -1.6], [0.74, -0.27]], speed: 1.2}
      - set_down: {luggage: 101, point: [0.24, -0.27]}
      - stand: {until: 72.36}
      - leave: {via: [[6.24, -0.27], [11.5, -1.2]], speed: 1.4705882}
  - id: 2
    role: companion
    timeline:
      - enter: {point: [-1.0, 9.5], at: 22.0, heading_deg: -90}
      - walk: {to: [[0.2, 4.0]], speed: 1.1}
      - meet: {actor: 1, distance: 1.3, speed: 0.9}
      - stand: {until: 104.0}
      - wander: {area: [-0.5, 1.0, 2.0, 2.5], duration: 6, speed: 0.5}
  - id: 11
    role: background
    timeline:
      - enter: {point: [11.5, 8.4], at: 8.0}
      - leave: {via: [[-11.5, 8.8]], speed: 1.3}
  - id: 12
    role: background
    timeline:
      - enter: {point: [-11.5, 7.2], at: 55.0}
      - leave: {via: [[11.5, 7.6]], speed: 1.2}
