# Group split: two people who were together go separate ways (contracts.event_rules).
# Evaluated on every pair of person tracks; the model decides per frame whether the
# pair is together: E1 = their distance now (true when <= together_m), E2 = both
# tracks exist. Eq. 4 with P(E | not H) = 0.5: both true 0.99^2 / (0.99^2 + 0.25)
# = 0.797; one false <= 0.04; the threshold 0.5 needs both. The rule then keeps the
# episodes of at least min_together_s (breaks <= gap_s bridged) followed by apart_min_s
# of both present and apart after it, and fires at the first frame after the episode.
name: group_split
description: Two persons who were together go separate ways, both staying in the scene.
kind: single
subject: person_pair
evidence:
  E1: {description: distance between the two persons (true when <= together_m), units: m, feature: distance}
  E2: {description: "1 if both person tracks exist, else 0", units: "1", feature: both_present}
hypotheses:
  - name: together
    prior: 0.5
    evidence:
      E1: {distribution: threshold, threshold: $together_m, p_above: 0.01}
      E2: {distribution: threshold, threshold: 0.5, p_above: 0.99}
negation:
  name: apart
decision: {posterior_threshold: 0.5}
rule:
  name: group_split
  params: {together_m: 1.5, min_together_s: 5.0, gap_s: 1.0, apart_min_s: 1.0}
