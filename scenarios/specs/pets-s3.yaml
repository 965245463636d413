extends: _concourse.yaml
name: pets-s3
description: "PETS S3: a person sets a briefcase down for a while, picks it up again and leaves"
duration: 90
targets: {source: "PETS 2006 ground truth, Table 1 of the left-luggage paper",
          warning_frame: null, alarm_frame: null, luggage_xy: [0.86, -0.54], persons: 1, luggage: 1}
luggage:
  - {id: 101, kind: briefcase}
actors:
  - id: 1
    role: owner
    carries: [101]
    timeline:
      - enter: {point: [11.5, 2.5], at: 4.0, heading_deg: 180}
      - walk: {to: [[6.0, 0.5], [1.36, -0.54]], speed: 1.2}
      - set_down: {luggage: 101, point: [0.86, -0.54]}
      - stand: {duration: 12}
      - walk: {to: [[1.9, 0.3]], speed: 0.5}
      - stand: {duration: 14, face: [0.86, -0.54]}
      - walk: {to: [[1.3, -0.6]], speed: 0.5}
      - pick_up: {luggage: 101}
      - leave: {via: [[-3.0, -2.0], [-11.5, -3.0]], speed: 1.25}
  - id: 11
    role: background
    timeline:
      - enter: {point: [-11.5, 8.5], at: 10.0}
      - leave: {via: [[11.5, 8.7]], speed: 1.3}
  - id: 12
    role: background
    timeline:
      - enter: {point: [11.5, 7.5], at: 35.0}
      - leave: {via: [[-11.5, 7.9]], speed: 1.4}
