extends: _concourse.yaml
name: pets-loiter
description: "Loitering: a person without luggage hangs about the concourse for 80 s while others pass through"
duration: 100
# Truth facts (canonical seed 0): actor 1 is in the scene from 2.0 s to about 93 s
# (loitering from 62.0 s on, the 60-s mark); passers-by 11–15 each stay under 25 s.
targets: {source: "scripted loitering (issue 15): no PETS reference", persons: 0, luggage: 0}
actors:
  - id: 1
    role: loiterer
    timeline:
      - enter: {point: [-11.5, 0.0], at: 2.0, heading_deg: 0}
      - walk: {to: [[-3.0, 0.2]], speed: 1.1}
      - wander: {area: [-3.5, -3.0, 2.5, 2.5], duration: 50, speed: 0.6, pause_s: 3.0}
      - stand: {duration: 12, face: [7.0, -7.0]}
      - wander: {area: [-2.0, -2.5, 2.5, 1.0], duration: 10, speed: 0.6, pause_s: 2.0}
      - leave: {via: [[-6.0, 3.5], [-11.5, 4.0]], speed: 1.2}
  - id: 11
    role: background
    timeline:
      - enter: {point: [-11.5, 8.6], at: 5.0}
      - leave: {via: [[11.5, 8.9]], speed: 1.35}
  - id: 12
    role: background
    timeline:
      - enter: {point: [11.5, -4.0], at: 20.0, heading_deg: 180}
      - leave: {via: [[4.0, -2.5], [-11.5, -5.5]], speed: 1.3}
  - id: 13
    role: background
    timeline:
      - enter: {point: [11.5, 7.4], at: 38.0}
      - leave: {via: [[2.0, 8.2], [-11.5, 8.4]], speed: 1.2}
  - id: 14
    role: background
    timeline:
      - enter: {point: [-11.5, -6.0], at: 55.0, heading_deg: 0}
      - leave: {via: [[0.0, -6.5], [11.5, -6.0]], speed: 1.4}
  - id: 15
    role: background
    timeline:
      - enter: {point: [11.5, 3.0], at: 70.0, heading_deg: 180}
      - leave: {via: [[6.0, 3.5], [-1.0, 4.8], [-11.5, 3.5]], speed: 1.3}
