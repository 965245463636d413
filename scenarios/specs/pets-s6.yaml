extends: _concourse.yaml
name: pets-s6
description: "PETS S6: two people enter together; one sets a rucksack down and both leave together without it"
duration: 102
targets: {source: "PETS 2006 ground truth, Table 1 of the left-luggage paper",
          warning_frame: 2403, alarm_frame: 2422, luggage_xy: [0.80, -0.78], persons: 2, luggage: 1}
luggage:
  - {id: 101, kind: rucksack}
actors:
  - id: 1
    role: owner
    carries: [101]
    timeline:
      - enter: {point: [-11.5, -4.0], at: 4.0, heading_deg: 0}
      - walk: {to: [[-6.0, -3.2], [-1.0, -1.5], [1.2903, -0.6819]], speed: 1.15}
      - stand: {duration: 20}
      - set_down: {luggage: 101, point: [0.80, -0.78]}
      - stand: {until: 64.96}
      - leave: {via: [[6.683, 0.397], [11.5, 1.2]], speed: 1.3157895}
  - id: 2
    role: companion
    timeline:
      - enter: {point: [-11.5, -3.3], at: 4.0, heading_deg: 0}
      - walk_with: {actor: 1, offset: [0.0, 0.75]}
  - id: 11
    role: background
    timeline:
      - enter: {point: [11.5, 8.5], at: 10.0}
      - leave: {via: [[-11.5, 8.1]], speed: 1.35}
  - id: 12
    role: background
    timeline:
      - enter: {point: [-11.5, 7.3], at: 45.0}
      - leave: {via: [[11.5, 7.7]], speed: 1.2}
