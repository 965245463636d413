# Benchmark validity (issue 14, item 6): one knob or scenario per failure mode reported
# on real video, each on the built-in pipeline and on a simple baseline, so that the
# benchmark shows the condition even where vigil's own pipeline survives it.
#   a  two people merged in one blob from the start   merge_offset on pets-s1
#   b  detector misses at large tilt                  camera_height on the pets-s7 clip
#   c  the S7 group of three hides a person           the pets-s7 clip itself
#      (c2: the same clip at PETS density)            crowd 45 on the pets-s7 clip
#   d  shadows taken for foreground                   shadow_strength on the pets-s7 clip
#   e  S4's second person taken for the owner         companion_at_drop on pets-s4 (events;
#                                                     the full 110 s: the alarm is at 104 s)
#   f  a seated owner beside the bag: false alarm     seated_owner on pets-seated (events)
#   g  stationary laser pairs flagged as interacting  lab-pingpong, 900 s: the interaction
#                                                     ranking with and without its
#                                                     stationary filter
#   h  bicycles taken for people (courtyard lasers)   bicycles on courtyard, 900 s (the knob
#                                                     counts bicycles over the spec's 3.5 h:
#                                                     100 and 200 put 7 and 14 in 900 s)
# Tracking cells are 20-22 s clips (clip: [start, end], s into the scenario; frame 0 at
# start, truth shifted, sim/clip.py); the event cells start at 0 s, because the pipeline
# learns its background from a clip's first 500 frames and the bag must be set down in
# view; laser scenes take a shorter duration (a laser clip cannot start at an offset).
# Baselines: the example SORT tracker (examples/sort_tracker, no events) on the tracking
# clips; vigil's pipeline without its plausibility stage on the event cells; the laser
# pipeline without the stationary filter of its interaction ranking (g: the paper's
# method) and without its 3 m/s person speed limit (h). Seed 3 is held out (tuning used
# seeds 1-2). README "Benchmark validity" has the table.
name: validity
description: one knob per failure mode (a-h of issue 14), built-in pipeline vs. baselines
scenarios:
  - {name: pets-s1, clip: [6, 26]}
  - {name: pets-s7, clip: [64, 86]}
  - {name: pets-s4}
  - {name: pets-seated, clip: [0, 55]}
  - {name: lab-pingpong, duration: 900}
  - {name: courtyard, duration: 900}
seeds: [3]
cameras: [cam3]  # the paper's camera (the pipeline's default); PETS scenes have cam1-cam4
variants:
  - {name: default}
  - {name: merge-0.45, knobs: {merge_offset: 0.45}, scenarios: [pets-s1]}
  - {name: merge-0.8, knobs: {merge_offset: 0.8}, scenarios: [pets-s1]}
  - {name: cam-12m, knobs: {camera_height: 12.0}, scenarios: [pets-s7]}
  - {name: cam-20m, knobs: {camera_height: 20.0}, scenarios: [pets-s7]}
  - {name: shadow-0.7, knobs: {shadow_strength: 0.7}, scenarios: [pets-s7]}
  - {name: shadow-0.85, knobs: {shadow_strength: 0.85}, scenarios: [pets-s7]}
  - {name: crowd-45, knobs: {crowd: 45}, scenarios: [pets-s7]}
  - {name: companion-0.3, knobs: {companion_at_drop: 0.3}, scenarios: [pets-s4]}
  - {name: seated-1.6, knobs: {seated_owner: 1.6}, scenarios: [pets-seated]}
  - {name: bikes-100, knobs: {bicycles: 100}, scenarios: [courtyard]}
  - {name: bikes-200, knobs: {bicycles: 200}, scenarios: [courtyard]}
pipelines:
  - {name: vigil}
  - name: sort
    scenarios: [pets-s1, pets-s7]
    command: >-
      {python} -c "import sys, pathlib; sys.path.insert(0, '../../examples');
      import sort_tracker as s; s.run(pathlib.Path(sys.argv[1]), pathlib.Path(sys.argv[2]))"
      {dataset} {out}
    timeout: 1800
  - name: no-plausibility
    scenarios: [pets-seated, pets-s4]
    config: {plausibility: {enabled: false}}
  - name: no-stationary-filter
    scenarios: [lab-pingpong]
    config: {activity_config: {interactions: {stationary_filter: false}}}
  - name: no-speed-limit
    scenarios: [courtyard]
    config: {tracker: {max_speed: 10.0}}
