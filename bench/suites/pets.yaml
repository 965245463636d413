# The seven PETS 2006 scenarios, full length, on the canonical seed (Table 1) and on
# held-out seeds (jittered timing, paths and appearance).
name: pets
description: PETS S1-S7 x seeds, video pipeline and truth-fed upper bound
scenarios: [pets-s1, pets-s2, pets-s3, pets-s4, pets-s5, pets-s6, pets-s7]
seeds: [0, 3]
cameras: [cam3]  # the paper's camera (the pipeline's default); PETS scenes have cam1-cam4
variants:
  - {name: default}
pipelines:
  - {name: default}
  - {name: oracle, from_truth: true}
