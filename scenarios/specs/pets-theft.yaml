extends: _concourse.yaml
name: pets-theft
description: "Theft: an owner sets a suitcase down and talks with a friend 3 m away; a stranger takes it and runs off"
duration: 60
# Truth facts (canonical seed 0): bag 101 (owner 1) set down at 13.7 s, picked up by
# actor 3 at 28.9 s (15.2 s later: no left-luggage warning or alarm) while the owner
# stands 3.2 m from it talking with actor 2 (conversation 16.5–41.5 s); actor 3 (in view
# of cam3 from 17.7 s) runs off.
targets: {source: "scripted theft (issue 15): no PETS reference", warning_frame: null,
          alarm_frame: null, luggage_xy: [0.5, -0.5], persons: 2, luggage: 1}
luggage:
  - {id: 101, kind: suitcase}
actors:
  - id: 1
    role: owner
    carries: [101]
    timeline:
      - enter: {point: [-11.5, -1.5], at: 3.0, heading_deg: 0}
      - walk: {to: [[-6.0, -2.2], [-1.5, -1.2], [0.2, -0.2]], speed: 1.25}
      - set_down: {luggage: 101, point: [0.5, -0.5]}
      - walk: {to: [[-2.3, 1.0]], speed: 1.0}
      - talk: {partners: [2], duration: 25, face: [-3.3, 1.9]}
      - walk: {to: [[0.3, -0.1]], speed: 1.2}
      - stand: {duration: 4}
      - leave: {via: [[-11.5, 3.0]], speed: 1.3}
  - id: 2
    role: friend
    timeline:
      - enter: {point: [-11.5, 4.5], at: 4.0, heading_deg: 0}
      - walk: {to: [[-3.3, 1.9]], speed: 1.2}
      - talk: {partners: [1], duration: 25, face: [-2.3, 1.0], after: {actor: 1, step: 3}}
      - leave: {via: [[-11.5, 5.0]], speed: 1.3}
  - id: 3
    role: thief
    timeline:
      # from the far side, in view of cam3 all the way (3 m from the talkers), back the
      # same side running
      - enter: {point: [-11.5, 8.0], heading_deg: 0,
                after: {luggage: 101, event: set_down, delay: 4.0}}
      - walk: {to: [[-3.0, 5.0], [0.55, -0.1]], speed: 1.5}
      - pick_up: {luggage: 101}
      - run: {to: [[0.2, 5.0], [-0.5, 9.0]], speed: 3.0}
      - leave: {via: [[-11.5, 9.2]], speed: 3.0}
  - id: 11
    role: background
    timeline:
      - enter: {point: [11.5, 8.6], at: 6.0}
      - leave: {via: [[-11.5, 8.4]], speed: 1.3}
