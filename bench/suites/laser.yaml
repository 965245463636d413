# The laser paper's three environments: laser tracking, segmentation, interactions,
# anomaly detection. Seeds 1-2 were used for tuning; seed 3 is held out.
name: laser
description: lab-pingpong, corridor and the 3.5-h courtyard through the laser pipeline
scenarios:
  - {name: lab-pingpong, duration: 3600}
  - {name: corridor, duration: 1800}
  - {name: courtyard, duration: 12600}
seeds: [3]
render: false
variants:
  - {name: default}
pipelines:
  - {name: default}
