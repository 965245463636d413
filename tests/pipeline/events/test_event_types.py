"""Event-type files: the shipped ones agree with the rules; malformed ones fail in one line
per problem naming the file and the field."""

from __future__ import annotations

from pathlib import Path

import pytest
import yaml

from contracts.event_rules import RULE_DEFAULTS, SCENE_TYPES
from pipeline.events.event_types import load_event_type, parse_event_type, shipped_event_types
from pipeline.events.model_file import EventModelError
from pipeline.events.models import model_path


def test_shipped_types_use_the_rule_parameters() -> None:
    types = shipped_event_types()
    assert [t.name for t in types] == list(SCENE_TYPES)
    for t in types:
        assert dict(t.params) == RULE_DEFAULTS[t.rule]


def test_dollar_parameters_are_substituted() -> None:
    t = load_event_type(model_path("loitering"))
    assert t.model.conditionals["loitering"]["E1"].threshold == 60.0
    m = load_event_type(model_path("meeting"))
    assert m.model.conditionals["together"]["E1"].threshold == 1.5


def _doc(name: str = "meeting") -> dict:
    return yaml.safe_load(model_path(name).read_text())


@pytest.mark.parametrize(
    ("edit", "where"),
    [
        (lambda d: d["evidence"]["E1"].update(feature="speed"), "evidence.E1.feature"),
        (lambda d: d["hypotheses"][0]["evidence"]["E1"].update(threshold="$nope"),
         "hypotheses[0].evidence.E1.threshold"),
        (lambda d: d["rule"]["params"].pop("gap_s"), "rule.params"),
        (lambda d: d["rule"]["params"].update(extra=1.0), "rule.params"),
        (lambda d: d.update(subject="person"), "subject"),
        (lambda d: d["decision"].update(posterior_threshold=1.5), "decision.posterior_threshold"),
        (lambda d: d["evidence"]["E1"].pop("feature"), "evidence.E1.feature"),
        (lambda d: d["hypotheses"][0]["evidence"]["E1"].update(sigma=1.0),
         "hypotheses[0].evidence.E1.sigma"),
    ],
)  # fmt: skip
def test_bad_files_name_file_and_field(tmp_path: Path, edit, where: str) -> None:
    doc = _doc()
    edit(doc)
    path = tmp_path / "bad.yaml"
    path.write_text(yaml.safe_dump(doc))
    with pytest.raises(EventModelError) as exc:
        load_event_type(path)
    assert any(line.startswith(f"{path}: {where}") for line in str(exc.value).splitlines()), str(
        exc.value
    )


def test_a_new_type_is_a_file() -> None:
    """A variant (a shorter loitering time) needs only data."""
    doc = _doc("loitering")
    doc["name"] = "loitering_30"
    doc["rule"]["params"]["loiter_s"] = 30.0
    t = parse_event_type(doc, "loitering_30.yaml")
    assert t.model.conditionals["loitering"]["E1"].threshold == 30.0
