extends: _concourse.yaml
name: pets-seated
description: "Seated owner: a person sits on a bench beside their suitcase for 90 s, then takes it and leaves (no alarm)"
duration: 120
# Truth facts (canonical seed 0): bag 101 (owner 1) is on the floor about 0.9 m from
# the seated owner from about 12 s to 106 s; the owner never goes farther than 2 m:
# no left-luggage warning or alarm. Passers-by 11–13 stay far from the bag.
# The bench is an extra one in the open, in cam3's view (the concourse's own benches are
# behind a pillar or outside the view), so the seated owner and the bag stay visible.
targets: {source: "scripted seated owner (issue 15): no PETS reference", warning_frame: null,
          alarm_frame: null, luggage_xy: [0.4, 1.9], persons: 1, luggage: 1}
environment:
  props:
    - {kind: pillar, center: [3.5, 1.5], size: [0.7, 0.7, 4.5], color: [196, 190, 182]}
    - {kind: pillar, center: [-5.0, -1.0], size: [0.7, 0.7, 4.5], color: [196, 190, 182]}
    - {kind: pillar, center: [-2.0, 7.0], size: [0.7, 0.7, 4.5], color: [196, 190, 182]}
    - {kind: pillar, center: [6.0, 6.0], size: [0.7, 0.7, 4.5], color: [196, 190, 182]}
    - {kind: bench, center: [-3.0, -4.5], size: [2.0, 0.5, 0.45], color: [92, 70, 52]}
    - {kind: bench, center: [1.5, 4.5], size: [2.0, 0.5, 0.45], yaw_deg: 90, color: [92, 70, 52]}
    - {kind: bench, center: [-0.5, 2.5], size: [2.0, 0.5, 0.45], color: [92, 70, 52]}
    - {kind: kiosk, center: [-8.0, 7.5], size: [1.0, 0.6, 1.8], color: [60, 80, 140]}
    - {kind: kiosk, center: [8.5, 8.0], size: [2.4, 1.2, 2.4], color: [150, 52, 48]}
luggage:
  - {id: 101, kind: suitcase}
actors:
  - id: 1
    role: owner
    carries: [101]
    timeline:
      - enter: {point: [11.5, 2.0], at: 2.0, heading_deg: 180}
      - walk: {to: [[5.0, 2.6], [0.6, 2.0]], speed: 1.2}
      - set_down: {luggage: 101, point: [0.4, 1.9]}
      - walk: {to: [[-0.5, 2.05]], speed: 0.6}
      - sit: {duration: 90, face: [-0.5, -3.0], fidget_m: 0.04, fidget_s: 10}
      - walk: {to: [[0.2, 1.6]], speed: 0.8}
      - pick_up: {luggage: 101}
      - leave: {via: [[5.0, 2.6], [11.5, 2.5]], speed: 1.25}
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
      - enter: {point: [-11.5, -1.5], at: 75.0, heading_deg: 0}
      - leave: {via: [[-3.0, -2.0], [11.5, -2.5]], speed: 1.35}
