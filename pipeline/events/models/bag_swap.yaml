# Bag swap: two people exchange bags -- each picks up the bag the other brought, the
# two pick-ups at most swap_window_s apart (contracts.event_rules).
# Evaluated on every luggage-person pair; the model is the pick-up, the mirror of
# drop_off.yaml: E1 = the luggage track existed lag_s ago, E2 = it exists now (false:
# it is gone), E3 = the person's distance to the luggage lag_s ago (true when <= 1.5 m).
# E4 = the person's speed lag_s ago: picking a bag up takes a stop, so P(E4 > 0.5 m/s
# | H) = 0.4 (and 0.5 under not H). P(E1..3 | H) = 0.99, P(E | not H) = 0.5, P(H) = 0.5:
# E1-E3 true 0.903 (standing) / 0.861 (walking); one of them false <= 0.78; the
# threshold 0.8 needs all three. Per luggage the first such frame is the pick-up and
# the candidate with the highest posterior (then the closest) the picker; the owner is
# the drop-off model's. The
# rule (contracts.event_rules.removal_events) pairs the pick-ups by non-owners whose
# pickers own each other's bag, within swap_window_s; it fires at the later pick-up.
name: bag_swap
description: Two persons exchange their bags.
kind: single
subject: luggage_person
evidence:
  E1: {description: "1 if the luggage track existed lag_s ago, else 0", units: "1", feature: luggage_present, lag_s: 0.1}
  E2: {description: "1 if the luggage track exists now, else 0 (true when 0)", units: "1", feature: luggage_present}
  E3: {description: person-luggage distance lag_s ago (true when <= 1.5 m), units: m, feature: distance, lag_s: 0.1}
  E4: {description: the person's speed lag_s ago, units: m/s, feature: person_speed, lag_s: 0.1}
hypotheses:
  - name: pick_up
    prior: 0.5
    evidence:
      E1: {distribution: threshold, threshold: 0.5, p_above: 0.99}
      E2: {distribution: threshold, threshold: 0.5, p_above: 0.01}
      E3: {distribution: threshold, threshold: 1.5, p_above: 0.01}
      E4: {distribution: threshold, threshold: 0.5, p_above: 0.4}
negation:
  name: no_pick_up
decision: {posterior_threshold: 0.8}
rule:
  name: bag_swap
  params: {swap_window_s: 30.0}
