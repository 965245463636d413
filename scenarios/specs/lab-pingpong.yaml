name: lab-pingpong
description: >-
  Open-plan laboratory (8 x 8 m): desks along the walls, a ping-pong table in the middle, two
  doors, three waist-height lasers; desk workers come and go, two people play ping-pong in
  games (one now and then fetches the ball while the other waits; between games both rest
  beside the table and change ends), a third sits at a desk next to a player (0-7 people).
duration: 10800
tick_hz: 20
environment:
  name: laboratory
  floor: {x_min: -4.0, y_min: -4.0, x_max: 4.0, y_max: 4.0, tile_m: 0.5,
          colors: [[170, 172, 168], [150, 152, 150]]}
  wall_height: 3.0
  wall_color: [214, 212, 204]
  props:
    # desks: 0.75 m tops on legs (a 0.85 m laser passes over them)
    - {kind: desk, center: [-2.5, 3.6], size: [1.4, 0.7, 0.75], legs: true, color: [150, 115, 80]}
    - {kind: desk, center: [0.0, 3.6], size: [1.4, 0.7, 0.75], legs: true, color: [150, 115, 80]}
    - {kind: desk, center: [2.5, 3.6], size: [1.4, 0.7, 0.75], legs: true, color: [150, 115, 80]}
    - {kind: desk, center: [0.0, -3.6], size: [1.4, 0.7, 0.75], legs: true, color: [150, 115, 80]}
    - {kind: desk, center: [2.5, -3.6], size: [1.4, 0.7, 0.75], legs: true, color: [150, 115, 80]}
    - {kind: desk, center: [-3.6, -2.4], size: [0.7, 1.4, 0.75], legs: true, color: [150, 115, 80]}
    # chairs: 0.45 m seats with 0.45 m backrests; the sitter faces local +x (the desk)
    - {kind: chair, center: [-2.5, 2.95], size: [0.45, 0.45, 0.45], yaw_deg: 90, legs: true,
       backrest_m: 0.45, solid: false, color: [40, 40, 48]}
    - {kind: chair, center: [0.0, 2.95], size: [0.45, 0.45, 0.45], yaw_deg: 90, legs: true,
       backrest_m: 0.45, solid: false, color: [40, 40, 48]}
    - {kind: chair, center: [2.5, 2.95], size: [0.45, 0.45, 0.45], yaw_deg: 90, legs: true,
       backrest_m: 0.45, solid: false, color: [40, 40, 48]}
    - {kind: chair, center: [0.0, -2.95], size: [0.45, 0.45, 0.45], yaw_deg: -90, legs: true,
       backrest_m: 0.45, solid: false, color: [40, 40, 48]}
    - {kind: chair, center: [2.5, -2.95], size: [0.45, 0.45, 0.45], yaw_deg: -90, legs: true,
       backrest_m: 0.45, solid: false, color: [40, 40, 48]}
    - {kind: chair, center: [-2.95, -2.4], size: [0.45, 0.45, 0.45], yaw_deg: 180, legs: true,
       backrest_m: 0.45, solid: false, color: [40, 40, 48]}
    # ITTF table: 2.74 x 1.525 m, top at 0.76 m, net posts and tape up to 0.9125 m
    - {kind: pingpong_table, center: [0.0, 0.0], size: [2.74, 1.525, 0.76], top_m: 0.025,
       leg_m: 0.06, color: [30, 90, 60]}
    - {kind: cabinet, center: [3.7, 1.2], size: [0.5, 1.2, 1.8], color: [190, 190, 195]}
    - {kind: door, center: [-3.97, 1.7], size: [0.05, 0.9, 2.1], solid: false, color: [120, 90, 60]}
    - {kind: door, center: [3.97, -1.7], size: [0.05, 0.9, 2.1], solid: false, color: [120, 90, 60]}
sensors:
  laser_caster: analytic
  lasers:
    - {name: laser1, position: [-3.85, 0.3], height: 0.85, yaw_deg: 0}
    - {name: laser2, position: [3.85, -0.3], height: 0.85, yaw_deg: 180}
    - {name: laser3, position: [-1.25, -3.85], height: 0.85, yaw_deg: 90}
crowd: {enabled: true}
population:
  - kind: pingpong
    table: [0.0, 0.0]
    areas: [[-2.7, -0.8, -1.6, 0.8], [1.6, -0.8, 2.7, 0.8]]
    doors: [[-3.85, 1.7], [3.85, -1.7]]
    aisle: &aisle [[-3.2, 1.95], [-2.5, 1.95], [0.0, 1.95], [2.5, 1.95], [3.2, 1.95], [3.2, 0.0],
                   [3.2, -1.95], [2.5, -1.95], [0.0, -1.95], [-1.25, -1.95], [-3.2, -1.95],
                   [-3.2, 0.0]]
    t_start: 20
    # games of 2-4 stretches of play; between them the ball may fly 3.5-6 m away and
    # one player fetches it while the other waits; after a game both rest beside their
    # end of the table for 15-40 s and change ends
    rally_s: [30, 120]
    rallies_per_game: [2, 4]
    fetch_prob: 0.6
    fetch_m: [3.5, 6.0]
    fetch_speed: 1.0
    fetch_pause_s: [1.0, 2.5]
    rest_spots: [[-1.0, 1.35], [1.0, -1.35]]
    rest_s: [15, 40]
    spectator_seat: {point: [-2.95, -2.4], face: [-3.6, -2.4]}
  - kind: desk_workers
    count: 4
    seats:
      - {point: [-2.5, 2.95], face: [-2.5, 3.6]}
      - {point: [0.0, 2.95], face: [0.0, 3.6]}
      - {point: [2.5, 2.95], face: [2.5, 3.6]}
      - {point: [0.0, -2.95], face: [0.0, -3.6]}
      - {point: [2.5, -2.95], face: [2.5, -3.6]}
    doors: [[-3.85, 1.7], [3.85, -1.7]]
    aisle: *aisle
    first_arrival_s: 240
    stay_s: 1500
    away_s: 900
