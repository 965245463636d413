extends: courtyard.yaml
name: courtyard-legs
description: >-
  The courtyard with both lasers at leg level (0.3 m): each person shows two legs (track
  them with the laser pipeline's `tracker_model: legs`).
sensors:
  laser_caster: analytic
  lasers:
    - {name: laser1, position: [-4.85, -4.85], height: 0.3, yaw_deg: 45}
    - {name: laser2, position: [4.85, 4.85], height: 0.3, yaw_deg: -135}
