"""vigil's contracts: the formats, errors and validated models that every package shares.

``sim`` (the simulator writing datasets), ``pipeline`` (reading them), ``scenarios`` (specs) and
``bench`` (scoring, export, suites) all import from here; this package imports none of them.
"""
