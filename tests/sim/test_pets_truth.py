"""The seven PETS scripts reproduce Table 1's ground truth, and every scenario is deterministic."""

from __future__ import annotations

import hashlib
import json
from pathlib import Path

import pytest

from scenarios.registry import registered, resolve
from sim.generate import generate

REFERENCE = json.loads(
    (
        Path(__file__).resolve().parents[2] / "bench" / "reference" / "pets2006_table1.json"
    ).read_text()
)


@pytest.mark.parametrize("n", range(1, 8))
def test_pets_truth_matches_table1(n, tmp_path):
    spec, _ = resolve(f"pets-s{n}")
    _, summary = generate(spec, tmp_path / "ds", seed=0, render=False)
    ev = summary["events"]
    gt = REFERENCE["ground_truth"][f"S{n}"]
    frames = {e["type"]: e["frame"] for e in ev["events"]}
    for kind in ("warning", "alarm"):
        want = gt[f"{kind}_frame"]
        if want is None:
            assert kind not in frames
        else:
            assert abs(frames[kind] - want) <= 1, (kind, frames, want)
    assert len(ev["luggage"]) == gt["luggage"]
    x, y = ev["luggage"][0]["xy"]
    assert abs(x - gt["luggage_xy"][0]) <= 0.05 and abs(y - gt["luggage_xy"][1]) <= 0.05
    assert ev["persons_involved"] == gt["persons"]
    assert ev["reference_check"]["matches_reference"]


def _digest(path: Path) -> dict[str, str]:
    return {
        p.relative_to(path).as_posix(): hashlib.sha256(p.read_bytes()).hexdigest()
        for p in sorted(path.rglob("*"))
        if p.is_file() and p.name != "manifest.json"
    }


@pytest.mark.parametrize("name", sorted(registered()))
def test_same_seed_same_truth_bytes(name, tmp_path):
    spec, _ = resolve(name)
    a, _ = generate(spec, tmp_path / "a", seed=3, render=False, duration=min(spec.duration, 60))
    b, _ = generate(spec, tmp_path / "b", seed=3, render=False, duration=min(spec.duration, 60))
    assert _digest(a) == _digest(b)


def test_other_seed_varies_and_says_so(tmp_path):
    spec, _ = resolve("pets-s1")
    a, _sa = generate(spec, tmp_path / "a", seed=0, render=False)
    b, sb = generate(spec, tmp_path / "b", seed=5, render=False)
    assert _digest(a)["truth/trajectories.parquet"] != _digest(b)["truth/trajectories.parquet"]
    check = sb["events"]["reference_check"]
    # the jittered seed reports its deviation from Table 1 explicitly, never silently
    if check["matches_reference"]:
        assert check["deviations"] == []
    else:
        assert check["deviations"]
    assert check["warning_frame"]["error_frames"] is not None


def test_rendered_mode_does_not_move_the_bag():
    """Posing people for rendering (pybullet bodies) must not change the physics truth:
    people never push bags, so a rendered dataset has the same truth as --no-render."""
    from sim.simulate import Simulation

    spec, _ = resolve("pets-s6")
    ends = []
    for pose in (False, True):
        last = None
        for st in Simulation(spec, seed=0, pose_people=pose).ticks():
            for lg in st.luggage:
                if lg.carried_by is None:
                    last = lg.pose[:3, 3].copy()
        ends.append(last)
    assert ends[0] is not None
    assert ends[0].tobytes() == ends[1].tobytes()
