# Loitering (PETS 2007): a person in the scene for more than 60 s.
# Evaluated on every person track; E1 is the time the track has been in the scene by
# the end of the frame, (f - start + 1) / fps, with gaps of at most 2 s bridged
# (contracts.event_rules.stay_seconds). Eq. 4 against the default P(E | not H) = 0.5:
# E1 true gives 0.99 / (0.99 + 0.5) = 0.664, false 0.01 / 0.51 = 0.0196; the decision
# threshold 0.5 takes E1 true. The rule fires at the first such frame, once per track.
name: loitering
description: A person stays in the scene for more than loiter_s seconds.
kind: single
subject: person
evidence:
  E1: {description: time in the scene so far (true when > loiter_s), units: s, feature: stay_s}
hypotheses:
  - name: loitering
    prior: 0.5
    evidence:
      E1: {distribution: threshold, threshold: $loiter_s, p_above: 0.99}
negation:
  name: not_loitering
decision: {posterior_threshold: 0.5}
rule:
  name: loitering
  params: {loiter_s: 60.0, gap_s: 2.0}
