extends: _concourse.yaml
name: pets-swap
description: "Bag swap: two people set their bags down side by side, then each walks off with the other's"
duration: 50
# Truth facts (canonical seed 0): bag 101 (owner 1) and bag 102 (owner 2) are set down
# about 1 m apart; 1 picks up 102 and 2 picks up 101 once both are down (each bag left
# for less than 30 s: no left-luggage warning or alarm); they leave on opposite sides.
targets: {source: "scripted bag swap (issue 15): no PETS reference", warning_frame: null,
          alarm_frame: null, persons: 2, luggage: 2}
luggage:
  - {id: 101, kind: briefcase}
  - {id: 102, kind: backpack}
actors:
  - id: 1
    role: owner
    carries: [101]
    timeline:
      - enter: {point: [-11.5, 0.5], at: 2.0, heading_deg: 0}
      - walk: {to: [[-6.0, 0.2], [-0.7, 0.1]], speed: 1.25}
      - set_down: {luggage: 101, point: [-0.35, -0.3]}
      - stand: {duration: 3.0, face: [1.0, 0.0]}
      - walk: {to: [[0.0, 0.5], [0.65, 0.1]], speed: 1.0}
      - pick_up: {luggage: 102, after: {luggage: 102, event: set_down, delay: 2.0}}
      - leave: {via: [[4.5, -0.5], [11.5, -2.0]], speed: 1.35}
  - id: 2
    role: owner
    carries: [102]
    timeline:
      # from the far side (a door in the back wall), in view of cam3 all the way
      - enter: {point: [-1.0, 9.5], at: 3.0, heading_deg: -80}
      - walk: {to: [[0.2, 4.0], [1.0, -0.1]], speed: 1.25}
      - set_down: {luggage: 102, point: [0.65, -0.3]}
      - stand: {duration: 2.0, face: [-1.0, 0.0]}
      - walk: {to: [[0.3, -1.0], [-0.35, -0.7]], speed: 1.0}
      - pick_up: {luggage: 101, after: {luggage: 101, event: set_down, delay: 2.0}}
      - leave: {via: [[-3.0, 3.5], [-11.5, 5.5]], speed: 1.35}
  - id: 11
    role: background
    timeline:
      - enter: {point: [-11.5, 8.4], at: 8.0}
      - leave: {via: [[11.5, 8.8]], speed: 1.3}
