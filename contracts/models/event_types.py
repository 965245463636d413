"""The event-type file (``pipeline/events/models/<type>.yaml``): an event-model file plus
its subject, decision and rule.

The Bayesian part (evidence, hypotheses, priors, conditional distributions, ``kind``,
``negation``) is the event-model file format of :mod:`pipeline.events.model_file`,
which validates the distribution blocks; these models fix the top level and the blocks
an event type adds (:mod:`pipeline.events.event_types` reads them).
"""

from __future__ import annotations

from typing import Annotated, Literal

from pydantic import Field

from contracts.models.base import Closed, Finite

#: what one evaluation of an event type is about
Subject = Literal["person", "person_pair", "luggage_person"]
#: the rules of contracts.event_rules an event type can name
RuleName = Literal["loitering", "theft", "bag_swap", "meeting", "group_split"]


class EventEvidence(Closed):
    """One evidence variable of an event type: what it is and which feature measures it
    (person: present, stay_s; person_pair: distance, both_present; luggage_person:
    luggage_present, distance, person_speed)."""

    description: str = ""
    units: str = ""
    feature: Annotated[str, Field(min_length=1)] = Field(description="engine feature name")
    lag_s: Annotated[float, Field(ge=0.0, allow_inf_nan=False)] = Field(
        0.0, description="the value this long ago, s (missing before the recording)"
    )


class DecisionBlock(Closed):
    """``decision``: a frame is in the hypothesis's state when P(H | E) exceeds this."""

    posterior_threshold: Annotated[float, Field(gt=0.0, lt=1.0, allow_inf_nan=False)]


class RuleBlock(Closed):
    """``rule``: the rule of ``contracts/event_rules.py`` that turns the per-frame states
    into events, with exactly that rule's parameters (s, m)."""

    name: RuleName
    params: dict[str, Finite] = Field(default_factory=dict)


class EventTypeExtra(Closed):
    """The blocks an event type adds to an event-model file."""

    subject: Subject
    decision: DecisionBlock
    rule: RuleBlock


class EventTypeFile(Closed):
    """An event-type file. A distribution parameter may be ``$name``: the rule parameter
    ``name``. ``hypotheses[i]``: ``{name, prior, description?, evidence: {E: distribution
    block}}``; ``negation``: ``{name?, evidence?}`` (kind single); distribution blocks as
    in event-model files (``distribution``: constant, threshold, histogram, uniform,
    gaussian, rayleigh, maxwell, with that family's parameters)."""

    name: Annotated[str, Field(min_length=1)]
    description: str = ""
    kind: Literal["competing", "single"]
    subject: Subject
    evidence: dict[str, EventEvidence]
    hypotheses: Annotated[list[dict[str, object]], Field(min_length=1)]
    negation: dict[str, object] | None = None
    decision: DecisionBlock
    rule: RuleBlock
