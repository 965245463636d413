"""Interaction detection (symmetric KL + entropy ranking) and next-interaction prediction."""

import numpy as np
import pytest

from pipeline.activity.distributions import entropy, witten_bell
from pipeline.activity.interactions import (
    ActivitySegment,
    align_activity_sequences,
    detect_interactions,
    evaluate_interaction_prediction,
    predict_interaction,
)
from pipeline.activity.markov import fit_markov_model

PINGPONG = witten_bell([20, 12, 3, 15, 10, 11, 4, 14, 11])
SITTING = witten_bell([95, 1, 0, 0, 1, 0, 0, 1, 0])
WALK_EAST = witten_bell([2, 60, 8, 0, 0, 0, 0, 0, 5])


def test_detect_and_rank_by_entropy():
    segs = [
        ActivitySegment("a", 0, 60, PINGPONG),
        ActivitySegment("b", 5, 70, witten_bell([18, 14, 4, 13, 11, 10, 5, 12, 13])),
        ActivitySegment("c", 0, 100, SITTING),
        ActivitySegment("d", 10, 90, witten_bell([97, 0, 1, 0, 0, 0, 1, 0, 0])),
        ActivitySegment("e", 0, 100, WALK_EAST),
        ActivitySegment("f", 200, 260, PINGPONG),  # similar to a, b but not concurrent
        ActivitySegment("a", 60, 100, PINGPONG),  # same person as the first
    ]
    cands = detect_interactions(segs, threshold_bits=1.0)
    pairs = [{c.first.person_id, c.second.person_id} for c in cands]
    assert pairs[0] == {"a", "b"}
    assert {"c", "d"} in pairs
    assert {"a", "e"} not in pairs and {"a", "f"} not in pairs and {"b", "f"} not in pairs
    assert all(x.symmetric_kl_bits < 1.0 for x in cands)
    ent = [c.entropy_bits for c in cands]
    assert ent == sorted(ent, reverse=True)
    ab = cands[0]
    expected_h = 0.5 * (entropy(ab.first.distribution) + entropy(ab.second.distribution))
    assert ab.entropy_bits == pytest.approx(expected_h)
    assert ab.overlap_s == pytest.approx(55.0)
    assert detect_interactions(segs, threshold_bits=1.0, min_overlap_s=70.0) == [
        c for c in cands if c.overlap_s > 70.0
    ]


def test_align_activity_sequences():
    a = [ActivitySegment(1, 0, 10, SITTING, 0), ActivitySegment(1, 10, 20, SITTING, 1)]
    b = [ActivitySegment(2, 0, 5, SITTING, 2), ActivitySegment(2, 5, 20, SITTING, 3)]
    assert align_activity_sequences(a, b) == ([0, 0, 1], [2, 3, 3])
    with pytest.raises(ValueError):
        align_activity_sequences([ActivitySegment(1, 0, 1, SITTING)], b)


def _models():
    return [fit_markov_model([s], 4) for s in ([0, 1, 0, 1, 0, 1], [2, 3, 2, 3, 2, 3])]


def test_predict_interaction():
    models = _models()
    p = predict_interaction(models, [0, 1, 0], [0, 1, 0])
    assert p.predicted and p.next_first == p.next_second == 1 and p.models == (0, 0)
    q1 = models[0].next_state_distribution([0])
    assert p.p_same == pytest.approx(float(np.dot(q1[:4], q1[:4])))
    p = predict_interaction(models, [0, 1, 0], [2, 3, 2])
    assert not p.predicted and p.models == (0, 1)
    assert predict_interaction(models, [0, 1, 0], [2, 3, 2], threshold=0.0).predicted


def test_recall_precision_hand_counted():
    models = _models()
    alt = [0, 1] * 5
    pairs = [
        (alt, alt),  # 7 true positives
        (alt, [1, 0] * 5),  # 7 true negatives
        ([0, 1] * 4 + [0, 2], alt),  # 6 TP, then predicted 1 = 1 but truth 2 != 1: FP
        (alt, [2, 3] * 4 + [2, 1]),  # 6 TN, then predicted 1 vs 3 but truth 1 == 1: FN
    ]
    (score,) = evaluate_interaction_prediction(models, pairs, history_lengths=[3])
    assert (score.tp, score.fp, score.fn, score.tn) == (13, 1, 1, 13)
    assert score.recall == pytest.approx(13 / 14)
    assert score.precision == pytest.approx(13 / 14)
    scores = evaluate_interaction_prediction(models, pairs)
    assert [s.history_length for s in scores] == list(range(7, 14))
    assert np.isnan(scores[-1].recall)  # h = 13 leaves no position in length-10 sequences


def test_models_with_no_clear_next_state_predict_no_interaction():
    # both histories end in a state their models never left: uniform rows, whose argmax
    # (label 0) would otherwise "agree"
    models = [fit_markov_model([[1, 1]], 3), fit_markov_model([[2, 2]], 3)]
    p = predict_interaction(models, [0], [0])
    assert p.next_first == p.next_second == 0 and not p.predicted


def test_alignment_merges_changes_closer_than_min_interval():
    def segs(pid, cuts, labels):
        edges = [0.0, *cuts, 100.0]
        return [
            ActivitySegment(pid, a, b, np.ones(9) / 9, lab)
            for a, b, lab in zip(edges[:-1], edges[1:], labels, strict=True)
        ]

    a = segs(1, [30.0, 60.0], [0, 1, 0])
    b = segs(2, [32.0, 61.0], [0, 1, 0])  # the same changes, 2 s and 1 s later
    assert align_activity_sequences(a, b) == ([0, 1, 1, 0, 0], [0, 0, 1, 1, 0])
    assert align_activity_sequences(a, b, min_interval_s=5.0) == ([0, 1, 0], [0, 1, 0])
