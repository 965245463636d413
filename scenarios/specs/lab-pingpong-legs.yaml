extends: lab-pingpong.yaml
name: lab-pingpong-legs
description: >-
  The ping-pong lab with its three lasers at leg level (0.3 m): each person shows two legs
  (track them with the laser pipeline's `tracker_model: legs`); desk, chair and table legs
  are in the scan plane, part of the static background.
sensors:
  laser_caster: analytic
  lasers:
    - {name: laser1, position: [-3.85, 0.3], height: 0.3, yaw_deg: 0}
    - {name: laser2, position: [3.85, -0.3], height: 0.3, yaw_deg: 180}
    - {name: laser3, position: [-1.25, -3.85], height: 0.3, yaw_deg: 90}
