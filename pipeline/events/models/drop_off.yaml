# Drop-off of a luggage item (left-luggage paper §3.2), Eq. 4 against ¬D.
# E1, E2 are indicators coded 0/1 (threshold 0.5); E3 is a distance in metres.
# P(E_i true | D) = 0.99, P(E_i | ¬D) = 0.5 (the negation block is left to the
# default), P(D) = 0.5. pipeline.events.left_luggage.drop_off_model builds the
# same model from LeftLuggageConfig (tests check they agree).
name: drop_off
description: A person drops off a luggage item.
kind: single
evidence:
  E1: {description: "1 if the luggage track did not exist 0.1 s ago, else 0", units: "1"}
  E2: {description: "1 if the luggage track exists now, else 0", units: "1"}
  E3: {description: person-luggage distance now (true when <= d_dropoff = 1.5 m), units: m}
hypotheses:
  - name: drop_off
    prior: 0.5
    evidence:
      E1: {distribution: threshold, threshold: 0.5, p_above: 0.99}
      E2: {distribution: threshold, threshold: 0.5, p_above: 0.99}
      E3: {distribution: threshold, threshold: 1.5, p_above: 0.01}
negation:
  name: not_drop_off
