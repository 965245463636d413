extends: _concourse.yaml
name: pets-meet
description: "Meeting: two people come from opposite sides, meet in the middle, talk for 25 s and leave together"
duration: 60
# Truth facts (canonical seed 0): actor 1 (from the west) waits at (-0.8, 0.3); actor 2
# (from the east) walks up to 1.2 m of it; they talk (conversation interaction) for 25 s
# from the moment 2 arrives, then leave together west (walking_together 2 → 1).
targets: {source: "scripted meeting (issue 15): no PETS reference", persons: 0, luggage: 0}
actors:
  - id: 1
    role: person
    timeline:
      - enter: {point: [-11.5, 1.5], at: 3.0, heading_deg: 0}
      - walk: {to: [[-6.5, 0.5], [-0.8, 0.3]], speed: 1.3}
      - talk: {partners: [2], duration: 25, face: [1.0, 0.5], after: {actor: 2, step: 2}}
      - leave: {via: [[-6.0, 3.0], [-11.5, 3.5]], speed: 1.2}
  - id: 2
    role: person
    timeline:
      - enter: {point: [11.5, 2.5], at: 4.0, heading_deg: 180}
      - walk: {to: [[6.0, 3.0], [2.5, 0.8]], speed: 1.2}
      - meet: {actor: 1, distance: 1.2, speed: 1.0, after: {actor: 1, step: 1}}
      - talk: {partners: [1], duration: 24, face: [-0.8, 0.3]}
      - walk_with: {actor: 1, offset: [0.0, -0.7], after: {actor: 1, step: 2}}
  - id: 11
    role: background
    timeline:
      - enter: {point: [-11.5, 8.6], at: 10.0}
      - leave: {via: [[11.5, 8.9]], speed: 1.35}
  - id: 12
    role: background
    timeline:
      - enter: {point: [11.5, -5.0], at: 25.0, heading_deg: 180}
      - leave: {via: [[-11.5, -5.5]], speed: 1.3}
