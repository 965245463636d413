extends: _concourse.yaml
name: pets-busy
description: "PETS S7 in a busy concourse: the S7 script plus 60 station passengers who cross, pass the bag and the camera's sight line to it, wait, loiter, sit and walk in groups"
# The S7 script unchanged (same actors, same seeds → same scripted tracks, same warning
# and alarm frames) plus a `concourse` population at PETS density (S7 had 45 people):
# generated passengers keep 1.5 m from the bag (never attend it) and give way to the
# scripted actors (crowd.steer: generated), see scenarios/concourse.py. More people come
# within 3 m of the bag than in S7, so `persons` is not a target here.
duration: 100
targets: {source: "PETS 2006 ground truth, Table 1 of the left-luggage paper",
          warning_frame: 2317, alarm_frame: 2349, luggage_xy: [0.35, -0.58], luggage: 1}
luggage:
  - {id: 101, kind: suitcase, carry: pull}
actors:
  - id: 1
    role: owner
    carries: [101]
    timeline:
      - enter: {point: [-11.5, 0.5], at: 2.0, heading_deg: 0}
      - walk: {to: [[-6.5, 0.2], [-2.0, -1.5]], speed: 1.2}
      - wander: {area: [-3.0, -3.0, 2.0, 0.6], duration: 25, speed: 0.6}
      - walk: {to: [[0.35, -0.08]], speed: 0.9}
      - set_down: {luggage: 101, point: [0.35, -0.58]}
      - stand: {until: 60.74}
      - leave: {via: [[0.35, 5.42], [0.35, 9.5]], speed: 0.78125}
  - id: 2
    role: passerby
    timeline:
      - enter: {point: [-11.5, -2.1], at: 66.0, heading_deg: 0}
      - leave: {via: [[11.5, -1.9]], speed: 1.3}
  - id: 3
    role: passerby
    timeline:
      - enter: {point: [11.5, 1.3], at: 70.0, heading_deg: 180}
      - leave: {via: [[-11.5, 1.1]], speed: 1.2}
  - id: 4
    role: passerby
    timeline:
      - enter: {point: [11.5, 0.55], at: 70.0, heading_deg: 180}
      - walk_with: {actor: 3, offset: [0.0, 0.75]}
  - id: 5
    role: passerby
    timeline:
      - enter: {point: [11.5, 2.05], at: 70.0, heading_deg: 180}
      - walk_with: {actor: 3, offset: [0.0, -0.75]}
  - id: 6
    role: passerby
    timeline:
      - enter: {point: [-0.55, 9.5], at: 76.0, heading_deg: -90}
      - leave: {via: [[-0.55, -9.5]], speed: 1.3}
  - id: 11
    role: background
    timeline:
      - enter: {point: [11.5, 8.8], at: 5.0}
      - leave: {via: [[-11.5, 8.6]], speed: 1.3}
  - id: 12
    role: background
    timeline:
      - enter: {point: [-11.5, 7.8], at: 30.0}
      - leave: {via: [[11.5, 7.5]], speed: 1.2}
population:
  - {kind: concourse, people: 60}
  # non-person movers (scenarios/movers.py): people pushing luggage trolleys and
  # pushchairs across the hall, 2 m or more from the bag (truth classes trolley, pushchair)
  - kind: movers
    trolleys: 4
    pushchairs: 3
    lateral_m: 0.2
    routes:
      - {name: north-west-east, path: [[-11.5, 4.0], [0.0, 3.6], [11.5, 4.2]]}
      - {name: north-east-west, path: [[11.5, 3.2], [0.0, 3.0], [-11.5, 3.4]]}
      - {name: south-west-east, path: [[-11.5, -5.5], [0.0, -5.8], [11.5, -5.2]]}
      - {name: west-south-north, path: [[-7.5, -9.5], [-7.5, 0.0], [-7.0, 9.5]]}
      - {name: east-north-south, path: [[9.0, 9.5], [9.5, 0.0], [9.0, -9.5]]}
crowd: {steer: generated}
# The varied look (opt-in: the other PETS scenarios keep the plain one byte for byte)
appearance: {style: varied}
scene: {dressing: pets, camera_jitter_px: 1.5}
lighting:
  drift: {exposure: 0.08, white_balance: 0.04, period_s: 40}
  sun_patches:
    - {area: [-9.0, -1.5, -6.0, 0.0], strength: 0.5, flicker: 0.6, period_s: 25}
    - {area: [-5.0, 5.8, -2.0, 7.0], strength: 0.4, flicker: 0.5, period_s: 31}
