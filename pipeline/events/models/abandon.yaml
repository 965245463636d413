# Abandon of a luggage item at the alarm distance d = 3 m (left-luggage paper §3.2),
# Eq. 4 against ¬A; the warning model is the same with d = 2 m. The attendance
# distance is the owner-luggage distance, or 0 while a second party attends.
# pipeline.events.left_luggage.abandon_model builds it from LeftLuggageConfig.
name: abandon
description: The owner leaves the luggage unattended (spatial rule).
kind: single
evidence:
  E1: {description: attendance distance 0.1 s ago (true when <= d), units: m}
  E2: {description: attendance distance now (true when > d), units: m}
hypotheses:
  - name: abandon
    prior: 0.5
    evidence:
      E1: {distribution: threshold, threshold: 3.0, p_above: 0.01}
      E2: {distribution: threshold, threshold: 3.0, p_above: 0.99}
negation:
  name: not_abandon
