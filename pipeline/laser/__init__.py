"""Laser-rangefinder people tracking (laser paper §3).

One module per step (world frame = ground plane, metres; laser frames: x along the
central beam, CCW bearings in radians):

* :mod:`.scans` — reading a dataset's laser metadata and ranges (never its per-beam
  truth), 2-D poses;
* :mod:`.background` — per-beam background ranges and the foreground test;
* :mod:`.registration` — relative laser poses from the static background (multi-start
  point-to-line ICP with a free-space check, robust relaxation), compared with the
  stored poses;
* :mod:`.blobs` — foreground readings of all lasers grouped at 10 cm, centre estimates;
* :mod:`.tracker` — one particle filter per person, greedy association, birth/death,
  ``LaserTracker.update(t, blobs) -> list[Track]``;
* :mod:`.run` — ``run_laser(DATASET, RUNDIR, config)``: tracks, registration, activity.
"""
