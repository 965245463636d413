"""The event record shared by ``truth/events.json`` and a run's ``events.json``.

One record per event, whatever its type (:data:`contracts.event_rules.EVENT_FIELDS`):
``type`` and ``frame`` always; the id fields of its type; ``xy`` where the event
happened. The left-luggage ``warning``/``alarm`` records are unchanged from format 1
(``luggage_id`` required, ``owner_id``); a reader that knows only some types skips the
others by ``type``.
"""

from __future__ import annotations

from typing import Annotated, Literal

from pydantic import Field, ValidationInfo, field_validator

from contracts.event_rules import EVENT_FIELDS
from contracts.models.base import Count, Finite, Open

XY = Annotated[list[Finite], Field(min_length=2, max_length=2)]
PAIR = Annotated[list[int], Field(min_length=2, max_length=2)]

#: every event type (left luggage first)
EventType = Literal["warning", "alarm", "loitering", "theft", "bag_swap", "meeting", "group_split"]


class EventRecord(Open):
    """One event: ``type``, ``frame`` and the id fields of its type
    (warning, alarm: luggage_id, owner_id; loitering: person_id, start_frame; theft:
    luggage_id, owner_id, person_id = the taker; bag_swap: luggage_ids, person_ids;
    meeting, group_split: person_ids)."""

    type: EventType = Field(description="event type")
    frame: Count = Field(description="0-based frame at which the event fires")
    luggage_id: int | None = Field(
        None, validate_default=True, description="the bag (warning, alarm, theft)"
    )
    owner_id: int | None = Field(None, description="the bag's owner (first carrier)")
    person_id: int | None = Field(
        None, validate_default=True, description="loitering person; theft: the taker"
    )
    start_frame: Count | None = Field(None, description="loitering: first frame of the stay")
    luggage_ids: PAIR | None = Field(
        None, validate_default=True, description="bag_swap: the two bags"
    )
    person_ids: PAIR | None = Field(
        None,
        validate_default=True,
        description="bag_swap: the two takers (of luggage_ids[0], [1]); meeting, "
        "group_split: the pair",
    )
    xy: XY | None = Field(None, description="where it happened, world m")

    @field_validator("luggage_id", "person_id", "luggage_ids", "person_ids")
    @classmethod
    def _needed_by_type(cls, value: object, info: ValidationInfo) -> object:
        kind = info.data.get("type")
        if value is None and kind in EVENT_FIELDS and info.field_name in EVENT_FIELDS[kind]:
            raise ValueError(f"Field required (a {kind!r} event)")
        return value
