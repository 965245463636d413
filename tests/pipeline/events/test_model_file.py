"""Event-model files: loading, validation messages, inference, dumping and ML fitting."""

from __future__ import annotations

import copy
from pathlib import Path
from typing import Any

import numpy as np
import pytest
import yaml

from pipeline.events.distributions import Constant, Gaussian, Rayleigh, Threshold
from pipeline.events.model_file import (
    EventModel,
    EventModelError,
    dump_event_model,
    fit_model,
    load_event_model,
    parse_event_model,
)
from pipeline.events.models import model_path

BASE: dict[str, Any] = {
    "name": "speed",
    "kind": "competing",
    "evidence": {"E1": {"units": "m/s"}, "E2": {"units": "m"}},
    "hypotheses": [
        {
            "name": "walk",
            "prior": 0.5,
            "evidence": {
                "E1": {"distribution": "rayleigh", "sigma": 1.0},
                "E2": {"distribution": "gaussian", "mu": 0.0, "sigma": 1.0},
            },
        },
        {
            "name": "run",
            "prior": 0.5,
            "evidence": {
                "E1": {"distribution": "rayleigh", "sigma": 3.0},
                "E2": {"distribution": "gaussian", "mu": 2.0, "sigma": 1.0},
            },
        },
    ],
}


def write(tmp_path: Path, doc: Any, name: str = "model.yaml") -> Path:
    path = tmp_path / name
    path.write_text(yaml.safe_dump(doc) if not isinstance(doc, str) else doc)
    return path


def broken(edit) -> dict[str, Any]:
    doc = copy.deepcopy(BASE)
    edit(doc)
    return doc


def test_load_shipped_zone_model() -> None:
    model = load_event_model(model_path("zone"))
    assert model.hypotheses == ("outside", "entering", "inside", "exiting")
    assert model.priors == (0.25, 0.25, 0.25, 0.25)
    assert model.conditionals["entering"]["E2"] == Threshold(0.0, 0.0)
    with pytest.raises(FileNotFoundError, match="zone"):
        model_path("no-such-model")


def test_competing_posterior_closed_form(tmp_path: Path) -> None:
    model = load_event_model(write(tmp_path, BASE))
    post = model.posterior({"E1": [1.0], "E2": [1.0]})
    # Rayleigh(1) at 1: e^-0.5 ; Rayleigh(3) at 1: e^(-1/18)/9 ; Gaussians at 1 are equal
    walk = np.exp(-0.5)
    run = np.exp(-1 / 18) / 9
    assert post["walk"][0] == pytest.approx(walk / (walk + run))
    assert post["walk"][0] + post["run"][0] == pytest.approx(1.0)


@pytest.mark.parametrize(
    ("edit", "path", "problem"),
    [
        (
            lambda d: d["hypotheses"][1]["evidence"]["E2"].update(sigma=0.0),
            "hypotheses[1].evidence.E2.sigma",
            "greater than 0",
        ),
        (
            lambda d: d["hypotheses"][0]["evidence"]["E2"].update(mean=1.0),
            "hypotheses[0].evidence.E2.mean",
            "Extra inputs are not permitted",
        ),
        (lambda d: d.update(priors=[0.5, 0.5]), "priors", "Extra inputs are not permitted"),
        (
            lambda d: d["hypotheses"][0]["evidence"]["E1"].update(distribution="poisson"),
            "hypotheses[0].evidence.E1",
            "'poisson'",
        ),
        (
            lambda d: d["hypotheses"][0]["evidence"]["E1"].pop("distribution"),
            "hypotheses[0].evidence.E1",
            "discriminator 'distribution'",
        ),
        (
            lambda d: d["hypotheses"][1]["evidence"].pop("E2"),
            "hypotheses[1].evidence",
            "missing conditional distribution for evidence 'E2'",
        ),
        (
            lambda d: d["hypotheses"][0]["evidence"].update(E9={"distribution": "constant"}),
            "hypotheses[0].evidence.E9",
            "not declared",
        ),
        (lambda d: d["hypotheses"][1].update(prior=0.7), "hypotheses", "priors must sum to 1"),
        (
            lambda d: d["hypotheses"][1].update(prior=-0.1),
            "hypotheses[1].prior",
            "greater than or equal to 0",
        ),
        (
            lambda d: d["hypotheses"][1].update(name="walk"),
            "hypotheses[1].name",
            "duplicate hypothesis name 'walk'",
        ),
        (
            lambda d: d["hypotheses"][0]["evidence"].update(
                E1={"distribution": "uniform", "low": 2.0, "high": 1.0}
            ),
            "hypotheses[0].evidence.E1",
            "low (2.0) must be less than high (1.0)",
        ),
        (
            lambda d: d["hypotheses"][0]["evidence"].update(
                E1={"distribution": "histogram", "edges": [0, 1], "probs": [0.5, 0.5]}
            ),
            "hypotheses[0].evidence.E1",
            "probs needs len(edges) - 1 = 1 values",
        ),
        (
            lambda d: d["hypotheses"][0]["evidence"].update(
                E1={"distribution": "threshold", "threshold": 1.0, "p_above": 2}
            ),
            "hypotheses[0].evidence.E1.p_above",
            "less than or equal to 1",
        ),
        (lambda d: d.update(kind="mixture"), "kind", "'competing' or 'single'"),
        (lambda d: d.pop("name"), "name", "Field required"),
        (lambda d: d.update(kind="single"), "hypotheses", "exactly 1 hypothesis"),
        (lambda d: d.update(negation={"name": "x"}), "negation", "only allowed when kind"),
    ],
)
def test_validation_messages(tmp_path: Path, edit, path: str, problem: str) -> None:
    file = write(tmp_path, broken(edit), "bad_model.yaml")
    with pytest.raises(EventModelError) as info:
        load_event_model(file)
    message = str(info.value)
    line = next((ln for ln in message.splitlines() if f": {path}: " in ln), None)
    assert line is not None, message
    assert line.startswith(f"{file}: {path}: ")
    assert problem in line
    assert (path, line.split(f": {path}: ", 1)[1]) in info.value.problems


def test_all_problems_reported_together(tmp_path: Path) -> None:
    def edit(d: dict[str, Any]) -> None:
        d["hypotheses"][0]["evidence"]["E1"]["sigma"] = -1
        d["hypotheses"][1]["evidence"]["E2"]["sigma"] = 0

    with pytest.raises(EventModelError) as info:
        load_event_model(write(tmp_path, broken(edit)))
    paths = [p for p, _ in info.value.problems]
    assert paths == ["hypotheses[0].evidence.E1.sigma", "hypotheses[1].evidence.E2.sigma"]


@pytest.mark.parametrize(
    ("text", "fragment"),
    [
        ("name: [unclosed\n", "line 2"),
        ("- just\n- a list\n", "expected a mapping at the top level"),
    ],
)
def test_bad_documents(tmp_path: Path, text: str, fragment: str) -> None:
    file = write(tmp_path, text)
    with pytest.raises(EventModelError, match=fragment) as info:
        load_event_model(file)
    assert str(file) in str(info.value)


def test_missing_file(tmp_path: Path) -> None:
    with pytest.raises(EventModelError, match="cannot read"):
        load_event_model(tmp_path / "absent.yaml")


def test_single_model_defaults_negation_to_one_half() -> None:
    doc = {
        "name": "drop_off",
        "kind": "single",
        "evidence": {"E1": None, "E2": None},
        "hypotheses": [
            {
                "name": "drop_off",
                "prior": 0.5,
                "evidence": {
                    "E1": {"distribution": "threshold", "threshold": 0.5, "p_above": 0.99},
                    "E2": {"distribution": "threshold", "threshold": 1.5, "p_above": 0.01},
                },
            }
        ],
        "negation": {"evidence": {"E2": {"distribution": "constant", "p": 0.25}}},
    }
    model = parse_event_model(doc)
    assert model.hypotheses == ("drop_off", "not_drop_off")
    assert model.conditionals["not_drop_off"]["E1"] == Constant(0.5)
    post = model.posterior({"E1": [1.0, 0.0], "E2": [1.0, 1.0]})["drop_off"]
    np.testing.assert_allclose(
        post,
        [0.99 * 0.99 / (0.99 * 0.99 + 0.5 * 0.25), 0.01 * 0.99 / (0.01 * 0.99 + 0.5 * 0.25)],
    )


def test_dump_round_trip(tmp_path: Path) -> None:
    model = load_event_model(write(tmp_path, BASE))
    dump_event_model(model, tmp_path / "out.yaml")
    again = load_event_model(tmp_path / "out.yaml")
    assert again.conditionals == model.conditionals
    assert again.priors == model.priors
    single = EventModel.single("h", {"E1": Gaussian(0, 1)}, prior=0.3)
    dump_event_model(single, tmp_path / "single.yaml")
    back = load_event_model(tmp_path / "single.yaml")
    assert back.conditionals == single.conditionals and back.priors == single.priors


def test_fit_model_is_maximum_likelihood(tmp_path: Path) -> None:
    rng = np.random.default_rng(3)
    n_walk, n_run = 300, 100
    e1 = np.concatenate([rng.rayleigh(0.8, n_walk), rng.rayleigh(2.5, n_run)])
    e2 = np.concatenate([rng.normal(0.1, 0.5, n_walk), rng.normal(3.0, 0.7, n_run)])
    labels = np.array(["walk"] * n_walk + ["run"] * n_run)
    model = fit_model(
        load_event_model(write(tmp_path, BASE)), {"E1": e1, "E2": e2}, labels, learn_priors=True
    )
    walk = model.conditionals["walk"]
    assert walk["E1"] == Rayleigh(float(np.sqrt(np.mean(e1[:n_walk] ** 2) / 2)))
    assert walk["E2"].mu == pytest.approx(e2[:n_walk].mean())
    assert walk["E2"].sigma == pytest.approx(e2[:n_walk].std())
    assert model.conditionals["run"]["E1"].sigma == pytest.approx(2.5, rel=0.15)
    assert model.priors == (0.75, 0.25)
    # the fitted model separates the two classes on its own training data
    post = model.posterior_array({"E1": e1, "E2": e2})
    accuracy = np.mean(np.array(model.hypotheses)[post.argmax(axis=0)] == labels)
    assert accuracy > 0.95


def test_fit_model_errors(tmp_path: Path) -> None:
    model = load_event_model(write(tmp_path, BASE))
    ev = {"E1": np.ones(3), "E2": np.array([0.0, 1.0, 2.0])}
    with pytest.raises(ValueError, match="not hypotheses"):
        fit_model(model, ev, ["walk", "jog", "run"])
    with pytest.raises(ValueError, match="no training samples labelled 'run'"):
        fit_model(model, ev, ["walk"] * 3)
    with pytest.raises(ValueError, match="shape"):
        fit_model(model, {"E1": np.ones(2), "E2": np.ones(3)}, ["walk"] * 3)


def test_evidence_names_are_checked(tmp_path: Path) -> None:
    model = load_event_model(write(tmp_path, BASE))
    with pytest.raises(ValueError, match="needs evidence"):
        model.posterior({"E1": [1.0]})
    with pytest.raises(ValueError, match="no evidence named"):
        model.posterior({"E1": [1.0], "E2": [1.0], "E3": [0.0]})


def test_degenerate_fit_names_the_conditional(tmp_path: Path) -> None:
    model = load_event_model(write(tmp_path, BASE))
    with pytest.raises(ValueError, match=r"fitting P\(E2 \| walk\): sigma must be > 0"):
        fit_model(model, {"E1": np.ones(4), "E2": np.ones(4)}, ["walk", "walk", "run", "run"])
