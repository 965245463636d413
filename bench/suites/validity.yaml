# Benchmark validity (issue 14, item 6): one knob or scenario per failure mode reported
# on real video, each on the built-in pipeline and on a simple baseline, so that the
# benchmark shows the condition even where vigil's own pipeline survives it.
#   a  two people merged in one blob from the start   merge_offset on pets-s1
#   b  detector misses at large tilt                  camera_height on the pets-s7 clip
#   c  the S7 group of three hides a person           the pets-s7 clip itself
#   d  shadows taken for foreground                   shadow_strength on the pets-s7 clip
#   e  S4's second person taken for the owner         meet_distance on pets-s4 (events):
#                                                     in the full suite below, commented
#                                                     out (2 x 2,751 frames; see README)
#   f  a seated owner beside the bag: false alarm     seated_owner on pets-seated (events)
#   g, h (laser)                                      not in this suite yet (README)
# Tracking cells are 20-22 s clips (clip: [start, end], s into the scenario; frame 0 at
# start, truth shifted, sim/clip.py); the event cells start at 0 s, because the pipeline
# learns its background from a clip's first 500 frames and the bag must be set down in
# view. Baselines: the example SORT tracker (examples/sort_tracker, no events) on the
# tracking cells; vigil's pipeline without its plausibility stage on the event cells.
# Seed 3 is held out (tuning used seeds 1-2). README "Benchmark validity" has the table.
name: validity
description: one knob per failure mode (a-f of issue 14), built-in pipeline vs. baselines
scenarios:
  - {name: pets-s1, clip: [6, 26]}
  - {name: pets-s7, clip: [64, 86]}
  # - {name: pets-s4}
  - {name: pets-seated, clip: [0, 55]}
seeds: [3]
variants:
  - {name: default}
  - {name: merge-0.45, knobs: {merge_offset: 0.45}, scenarios: [pets-s1]}
  - {name: merge-0.8, knobs: {merge_offset: 0.8}, scenarios: [pets-s1]}
  - {name: cam-12m, knobs: {camera_height: 12.0}, scenarios: [pets-s7]}
  - {name: cam-20m, knobs: {camera_height: 20.0}, scenarios: [pets-s7]}
  - {name: shadow-0.7, knobs: {shadow_strength: 0.7}, scenarios: [pets-s7]}
  - {name: shadow-0.85, knobs: {shadow_strength: 0.85}, scenarios: [pets-s7]}
  # - {name: crowd-45, knobs: {crowd: 45}, scenarios: [pets-s7]}
  # - {name: meet-0.6, knobs: {meet_distance: 0.6}, scenarios: [pets-s4]}
  - {name: seated-1.6, knobs: {seated_owner: 1.6}, scenarios: [pets-seated]}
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
    scenarios: [pets-seated]  # and pets-s4
    config: {plausibility: {enabled: false}}
