# The zone example of the left-luggage paper (§3.1): four competing hypotheses
# about a moving object A and a zone B, two pieces of evidence, equal priors and
# deterministic threshold conditionals
#   P(E1 = 0 | H_i) = {0, 0, 1, 1},  P(E1 > 0 | H_i) = {1, 1, 0, 0}
#   P(E2 = 0 | H_i) = {0, 1, 1, 0},  P(E2 > 0 | H_i) = {1, 0, 0, 1}
# The threshold distribution gives p_above for E > threshold and 1 - p_above
# for E <= threshold (distances are >= 0, so "<= 0" means "= 0").
name: zone
description: Position of a moving object relative to a zone (outside / entering / inside / exiting).
kind: competing
evidence:
  E1: {description: distance between the object and the zone 0.5 s ago, units: m}
  E2: {description: distance between the object and the zone now, units: m}
hypotheses:
  - name: outside
    prior: 0.25
    evidence:
      E1: {distribution: threshold, threshold: 0.0, p_above: 1.0}
      E2: {distribution: threshold, threshold: 0.0, p_above: 1.0}
  - name: entering
    prior: 0.25
    evidence:
      E1: {distribution: threshold, threshold: 0.0, p_above: 1.0}
      E2: {distribution: threshold, threshold: 0.0, p_above: 0.0}
  - name: inside
    prior: 0.25
    evidence:
      E1: {distribution: threshold, threshold: 0.0, p_above: 0.0}
      E2: {distribution: threshold, threshold: 0.0, p_above: 0.0}
  - name: exiting
    prior: 0.25
    evidence:
      E1: {distribution: threshold, threshold: 0.0, p_above: 0.0}
      E2: {distribution: threshold, threshold: 0.0, p_above: 1.0}
