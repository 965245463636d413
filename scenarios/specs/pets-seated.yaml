extends: _concourse.yaml
name: pets-seated
description: "Seated owner: a person sits on a bench beside their suitcase for 90 s, then takes it and leaves (no alarm)"
duration: 120
# Truth facts (canonical seed 0): bag 101 (owner 1) is on the floor about 0.8 m from
# the seated owner from about 12 s to 106 s; the owner never goes farther than 2 m:
# no left-luggage warning or alarm. Passers-by 11–13 stay far from the bag.
targets: {source: "scripted seated owner (issue 15): no PETS reference", warning_frame: null,
          alarm_frame: null, luggage_xy: [2.4, 3.9], persons: 1, luggage: 1}
luggage:
  - {id: 101, kind: suitcase}
actors:
  - id: 1
    role: owner
    carries: [101]
    timeline:
      - enter: {point: [11.5, 2.0], at: 2.0, heading_deg: 180}
      - walk: {to: [[5.0, 3.2], [2.3, 4.6]], speed: 1.2}
      - set_down: {luggage: 101, point: [2.4, 3.9]}
      - walk: {to: [[1.95, 4.6]], speed: 0.6}
      - sit: {duration: 90, face: [6.0, 4.6], fidget_m: 0.04, fidget_s: 10}
      - walk: {to: [[2.6, 4.5]], speed: 0.8}
      - pick_up: {luggage: 101}
      - leave: {via: [[5.0, 3.0], [11.5, 2.5]], speed: 1.25}
  - id: 11
    role: background
    timeline:
      - enter: {point: [-11.5, -3.0], at: 10.0, heading_deg: 0}
      - leave: {via: [[11.5, -3.5]], speed: 1.3}
  - id: 12
    role: background
    timeline:
      - enter: {point: [11.5, 8.4], at: 40.0}
      - leave: {via: [[-11.5, 8.6]], speed: 1.3}
  - id: 13
    role: background
    timeline:
      - enter: {point: [-11.5, 0.5], at: 75.0, heading_deg: 0}
      - leave: {via: [[-3.0, 0.2], [11.5, -1.0]], speed: 1.35}
