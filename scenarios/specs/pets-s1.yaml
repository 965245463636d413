extends: _concourse.yaml
name: pets-s1
description: "PETS S1: a person with a 25-litre rucksack loiters, then leaves it unattended"
duration: 120
targets: {source: "PETS 2006 ground truth, Table 1 of the left-luggage paper",
          warning_frame: 2825, alarm_frame: 2843, luggage_xy: [0.22, -0.44], persons: 1, luggage: 1}
luggage:
  - {id: 101, kind: rucksack}
actors:
  - id: 1
    role: owner
    carries: [101]
    timeline:
      - enter: {point: [-11.5, 2.0], at: 2.0, heading_deg: 0}
      - walk: {to: [[-6.5, 1.0], [-2.5, -1.0]], speed: 1.25}
      - wander: {area: [-3.5, -3.0, 2.5, 1.0], duration: 35, speed: 0.7}
      - walk: {to: [[0.52, -0.04]], speed: 1.0}
      - set_down: {luggage: 101, point: [0.22, -0.44]}
      - stand: {until: 81.9}
      - leave: {via: [[3.82, 4.36], [9.0, 9.5]], speed: 1.3888889}
  - id: 11
    role: background
    timeline:
      - enter: {point: [-11.5, 8.6], at: 6.0}
      - leave: {via: [[11.5, 8.9]], speed: 1.35}
  - id: 12
    role: background
    timeline:
      - enter: {point: [11.5, 7.4], at: 48.0}
      - leave: {via: [[2.0, 8.2], [-11.5, 8.4]], speed: 1.2}
