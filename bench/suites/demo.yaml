# The README's main job (vigil demo): one camera and one laser scenario end to end.
name: demo
description: pets-s1 (rendered, full length) and a 10-minute lab-pingpong laser session
scenarios:
  - pets-s1
  - {name: lab-pingpong, duration: 600}
seeds: [0]
cameras: [cam3]  # the paper's camera (the pipeline's default); PETS scenes have cam1-cam4
variants:
  - {name: default}
pipelines:
  - {name: default}
