"""Activity modelling from person trajectories (laser paper §4–6).

Data flow, one module per step (trajectories are ``t (N,)`` seconds and ``xy (N, 2)``
ground-plane metres in the world frame):

* :mod:`.resample` — fixed 0.5 s resampling with 3-point least-squares lines;
* :mod:`.symbols` — nine canonical displacements (stationary + eight 45° sectors);
* :mod:`.distributions` — ML / Witten–Bell distributions, entropy, KL, JS (bits);
* :mod:`.split_profile` — vectorised JS divergence of every split point;
* :mod:`.bernaola_galvan` — significance of the best split, Monte Carlo calibration
  (constants for k = 9 in ``bg_constants_k9.json``);
* :mod:`.segmentation` — recursive and sliding-window JS segmentation;
* :mod:`.clustering` — hierarchical clustering (symmetric KL indoors, mean point
  distance of 20-point spline resamples outdoors);
* :mod:`.markov` — Markov models of activity sequences with start/end states;
* :mod:`.interactions` — interaction detection, ranking and prediction;
* :mod:`.anomaly` — Poisson frequency models and anomalous-window flagging.
"""
