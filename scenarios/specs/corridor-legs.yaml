extends: corridor.yaml
name: corridor-legs
description: >-
  The corridor with both lasers at leg level (0.3 m): each person shows two legs, as ROS
  leg trackers expect (export with `vigil export DIR --format rosbag2`).
sensors:
  laser_caster: analytic
  lasers:
    - {name: laser1, position: [-13.45, 0.0], height: 0.3, yaw_deg: 0}
    - {name: laser2, position: [13.45, 0.0], height: 0.3, yaw_deg: 180}
