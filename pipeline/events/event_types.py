"""Event-type files: a Bayesian event model plus what it is evaluated on and the rule.

An event-type file is an event-model file (:mod:`pipeline.events.model_file`: evidence,
hypotheses with priors and conditional distributions, ``kind``, ``negation``) with
three more blocks (schema: :mod:`contracts.models.event_types`, docs/formats.md), so
that adding an event type is adding a file:

* ``subject`` — what one evaluation is about: ``person`` (one person track),
  ``person_pair`` (two person tracks) or ``luggage_person`` (a luggage track and a
  person track);
* every evidence variable names the ``feature`` the engine measures for it (the
  vocabulary of its subject, :data:`pipeline.events.scene.FEATURES`) and optionally
  ``lag_s``, how long ago (s; the value ``lag_s`` before the frame, missing before the
  recording starts);
* ``decision: {posterior_threshold: p}`` — a frame is in the hypothesis's state when
  P(H | E) > p (Eq. 3 for ``competing`` models: the first hypothesis; Eq. 4 for
  ``single``);
* ``rule: {name, params}`` — the rule of :mod:`contracts.event_rules` that turns the
  per-frame states into events (``name``: an event type of
  :data:`contracts.event_rules.SCENE_TYPES`), with its parameters, which must be
  exactly the rule's (:data:`contracts.event_rules.RULE_DEFAULTS`).

A distribution parameter may be written ``$name`` to take the value of the rule
parameter ``name`` (e.g. ``threshold: $together_m``), so each number is stated once.

Example (shipped ``models/loitering.yaml``)::

    name: loitering
    kind: single
    subject: person
    evidence:
      E1: {description: time in the scene so far, units: s, feature: stay_s}
    hypotheses:
      - name: loitering
        prior: 0.5
        evidence:
          E1: {distribution: threshold, threshold: $loiter_s, p_above: 0.99}
    decision: {posterior_threshold: 0.8}
    rule: {name: loitering, params: {loiter_s: 60.0, gap_s: 2.0}}

Errors are :class:`~pipeline.events.model_file.EventModelError`, one line per problem
``<file>: <field path>: <problem>``.
"""

from __future__ import annotations

from collections.abc import Mapping
from dataclasses import dataclass
from pathlib import Path
from typing import Any

import yaml

from contracts.event_rules import RULE_DEFAULTS, SCENE_TYPES
from contracts.models.event_types import EventTypeFile
from pipeline.events.model_file import (
    EventModel,
    EventModelError,
    parse_event_model,
    validate_document,
)

__all__ = [
    "SUBJECTS",
    "EventType",
    "load_event_type",
    "parse_event_type",
    "shipped_event_types",
]

#: the subjects an event type can be evaluated on
SUBJECTS: tuple[str, ...] = ("person", "person_pair", "luggage_person")
#: the features the engine measures, per subject (the units are the file's to state)
SUBJECT_FEATURES: dict[str, tuple[str, ...]] = {
    "person": ("present", "stay_s"),
    "person_pair": ("distance", "both_present"),
    "luggage_person": ("luggage_present", "distance", "person_speed"),
}
#: the subject each rule works on
RULE_SUBJECT: dict[str, str] = {
    "loitering": "person",
    "meeting": "person_pair",
    "group_split": "person_pair",
    "theft": "luggage_person",
    "bag_swap": "luggage_person",
}

_EXTRA_KEYS = ("subject", "decision", "rule")


@dataclass(frozen=True)
class EventType:
    """A validated event type: ``model`` (its hypothesis first), ``subject``,
    ``features[e] = (feature name, lag_s)`` per evidence name, the posterior
    ``threshold``, the ``rule`` name and its ``params``."""

    name: str
    subject: str
    model: EventModel
    features: Mapping[str, tuple[str, float]]
    threshold: float
    rule: str
    params: Mapping[str, float]


def _substitute(node: Any, params: Mapping[str, Any], path: str, problems: list) -> Any:
    """``node`` with every ``$name`` string replaced by ``params[name]``."""
    if isinstance(node, str) and node.startswith("$"):
        key = node[1:]
        if key not in params:
            problems.append((path, f"{node!r} names no rule parameter (have: {', '.join(params)})"))
            return node
        return params[key]
    if isinstance(node, Mapping):
        return {k: _substitute(v, params, f"{path}.{k}" if path else str(k), problems)
                for k, v in node.items()}  # fmt: skip
    if isinstance(node, list):
        return [_substitute(v, params, f"{path}[{i}]", problems) for i, v in enumerate(node)]
    return node


def parse_event_type(data: Any, source: str = "<dict>") -> EventType:
    """Validate an already-parsed event-type document; ``source`` names it in errors."""
    extra = validate_document(EventTypeFile, data, source)
    problems: list[tuple[str, str]] = []
    rule = extra.rule.name
    want = RULE_DEFAULTS[rule]
    missing = sorted(set(want) - set(extra.rule.params))
    unknown = sorted(set(extra.rule.params) - set(want))
    if missing:
        problems.append(("rule.params", f"missing parameters {', '.join(missing)}"))
    if unknown:
        problems.append(("rule.params", f"unknown parameters {', '.join(unknown)} "
                                        f"(rule {rule!r} has {', '.join(want)})"))  # fmt: skip
    if RULE_SUBJECT[rule] != extra.subject:
        problems.append(("subject", f"rule {rule!r} works on {RULE_SUBJECT[rule]!r}, "
                                    f"not {extra.subject!r}"))  # fmt: skip
    body = {k: v for k, v in data.items() if k not in _EXTRA_KEYS}
    body = _substitute(body, extra.rule.params, "", problems)
    if problems:
        raise EventModelError(source, problems)
    model = parse_event_model(body, source)
    vocab = SUBJECT_FEATURES[extra.subject]
    features: dict[str, tuple[str, float]] = {}
    for e in model.evidence:
        info = model.evidence_info.get(e, {})
        feat = info.get("feature")
        if feat is None:
            problems.append((f"evidence.{e}.feature", "an event type needs a feature per evidence"))
        elif feat not in vocab:
            msg = f"unknown feature {feat!r} for {extra.subject!r} (have: {', '.join(vocab)})"
            problems.append((f"evidence.{e}.feature", msg))
        else:
            features[e] = (str(feat), float(info.get("lag_s", 0.0)))
    if problems:
        raise EventModelError(source, problems)
    return EventType(
        name=model.name,
        subject=extra.subject,
        model=model,
        features=features,
        threshold=extra.decision.posterior_threshold,
        rule=rule,
        params=dict(extra.rule.params),
    )


def load_event_type(path: str | Path) -> EventType:
    """Read and validate an event-type YAML file; raises ``EventModelError``."""
    path = Path(path)
    try:
        data = yaml.safe_load(path.read_text(encoding="utf-8"))
    except OSError as exc:
        raise EventModelError(str(path), [("<file>", f"cannot read: {exc.strerror}")]) from None
    except yaml.YAMLError as exc:
        mark = getattr(exc, "problem_mark", None)
        where = f"line {mark.line + 1}, column {mark.column + 1}" if mark else "<yaml>"
        problem = getattr(exc, "problem", None) or str(exc)
        raise EventModelError(str(path), [(where, f"invalid YAML: {problem}")]) from None
    return parse_event_type(data, source=str(path))


def shipped_event_types() -> list[EventType]:
    """The event types shipped in ``pipeline/events/models`` (one file per type of
    :data:`contracts.event_rules.SCENE_TYPES`, in that order)."""
    from pipeline.events.models import model_path

    return [load_event_type(model_path(name)) for name in SCENE_TYPES]
