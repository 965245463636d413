"""Raw irregular trajectory -> resample -> symbols -> segmentation -> clustering -> Markov."""

import numpy as np

from pipeline.activity.clustering import cluster_distributions
from pipeline.activity.markov import fit_markov_model
from pipeline.activity.resample import resample_trajectory
from pipeline.activity.segmentation import segment
from pipeline.activity.symbols import trajectory_symbols


def _stand_walk_stand(rng: np.random.Generator) -> tuple[np.ndarray, np.ndarray]:
    t = np.cumsum(rng.uniform(0.05, 0.15, size=1400))
    heading = np.radians(20.0)
    v = 1.0 * np.array([np.cos(heading), np.sin(heading)])  # m/s
    walk_s = np.clip(t - t[0] - 60.0, 0.0, 20.0)  # stand 60 s, walk 20 s, stand
    xy = np.array([1.0, 1.0]) + walk_s[:, None] * v + rng.normal(0, 0.03, (t.size, 2))
    return t, xy


def test_pipeline_recovers_stand_walk_stand():
    rng = np.random.default_rng(99)
    t, xy = _stand_walk_stand(rng)
    tr, pr = resample_trajectory(t, xy)
    sym = trajectory_symbols(pr)
    seg = segment(sym, min_len=10)
    # Changes at 60 s and 80 s after the first sample = symbols 120 and 160.
    assert seg.n_segments == 3
    np.testing.assert_allclose(seg.change_points, [120, 160], atol=2)
    assert np.argmax(seg.distributions[1]) == 1  # walking at 20 deg: sector 1
    assert np.argmax(seg.distributions[0]) == np.argmax(seg.distributions[2]) == 0
    cl = cluster_distributions(seg.distributions, n_clusters=2)
    assert cl.labels[0] == cl.labels[2] != cl.labels[1]
    model = fit_markov_model([cl.labels], cl.n_clusters)
    assert model.predict_next([cl.labels[1]]) == cl.labels[2]  # after walking: stand
    assert tr.size == sym.size + 1
