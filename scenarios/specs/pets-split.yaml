extends: _concourse.yaml
name: pets-split
description: "Group split: three people walk in together and go separate ways in the middle of the concourse"
duration: 40
# Truth facts (canonical seed 0): actors 2 and 3 walk together with leader 1 (offsets
# 0.75 m left and right) from about 3 s; the group splits when the leader reaches
# (0.0, 0.5) at about 11.5 s (walking_together intervals end there); 1 goes on east,
# 2 north-east, 3 south-east.
targets: {source: "scripted group split (issue 15): no PETS reference", persons: 0, luggage: 0}
actors:
  - id: 1
    role: leader
    timeline:
      - enter: {point: [-11.5, 1.0], at: 2.0, heading_deg: 0}
      - walk: {to: [[0.0, 0.5], [6.0, 0.3]], speed: 1.25}
      - leave: {via: [[11.5, 0.0]], speed: 1.25}
  - id: 2
    role: companion
    timeline:
      - enter: {point: [-11.5, 1.75], at: 2.0, heading_deg: 0}
      - walk_with: {actor: 1, offset: [0.0, 0.75], until_at: [0.0, 0.5], radius: 1.0}
      - walk: {to: [[3.0, 3.2]], speed: 1.3}
      - leave: {via: [[11.5, 4.0]], speed: 1.3}
  - id: 3
    role: companion
    timeline:
      - enter: {point: [-11.5, 0.25], at: 2.0, heading_deg: 0}
      - walk_with: {actor: 1, offset: [0.0, -0.75], until_at: [0.0, 0.5], radius: 1.0}
      - walk: {to: [[2.0, -3.5]], speed: 1.2}
      - leave: {via: [[11.5, -6.5]], speed: 1.2}
  - id: 11
    role: background
    timeline:
      - enter: {point: [11.5, 8.4], at: 6.0}
      - leave: {via: [[-11.5, 8.6]], speed: 1.3}
