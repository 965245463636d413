"""The registry: a registered spec's source is recorded checkout-independently."""

from __future__ import annotations

from pathlib import Path

from scenarios.registry import SPEC_DIR, portable_source, registered


def test_registered_spec_source_is_repository_relative():
    for name, path in registered().items():
        assert portable_source(str(path)) == f"scenarios/specs/{name}.yaml"
        assert portable_source(str(path.resolve())) == f"scenarios/specs/{name}.yaml"


def test_other_spec_files_keep_their_path(tmp_path: Path):
    own = tmp_path / "mine.yaml"
    assert portable_source(str(own)) == str(own)
    assert portable_source("") == ""
    assert portable_source(str(SPEC_DIR.parent / "x.yaml")) == str(SPEC_DIR.parent / "x.yaml")


def test_manifest_records_the_portable_source(tmp_path: Path):
    from scenarios.registry import resolve
    from sim.generate import generate

    spec, src = resolve("pets-s1")
    path, _ = generate(spec, tmp_path / "d", seed=0, duration=1.0, render=False,
                       spec_source=str(src), lasers=False)  # fmt: skip
    import json

    manifest = json.loads((path / "manifest.json").read_text())
    assert manifest["spec_source"] == "scenarios/specs/pets-s1.yaml"
