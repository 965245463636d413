"""A whole report from a tiny bench: figures beside it, rebuilt byte-identical, and opened in
headless Chromium (skipped without ``chromium``): every image loads, no console error."""

from __future__ import annotations

import re
import shutil

import pytest

from bench.report import write_report
from bench.report.browser import check_page
from bench.suite import Suite, run_suite


@pytest.fixture(scope="module")
def bench(tmp_path_factory):
    """A 3-s rendered pets-s3 clip, default and noisier variant, truth-fed event layer."""
    suite = Suite(
        name="tiny-report",
        description="tiny bench of the report tests",
        scenarios=["pets-s3"],
        seeds=[0],
        duration=3.0,
        render=True,
        cameras=["cam3"],
        variants=[{"name": "default"}, {"name": "noise-9", "knobs": {"noise_sigma": 9}}],
        pipelines=[{"name": "oracle", "from_truth": True}],
    )
    out = tmp_path_factory.mktemp("bench")
    res = run_suite(suite, out)
    assert not res.failures
    write_report(out)
    return out


def _images(md: str) -> list[str]:
    return re.findall(r"!\[[^\]]*\]\(([^)]+)\)", md)


def test_figures_are_files_beside_the_report_and_rebuild_identically(bench):
    md = (bench / "report.md").read_text()
    imgs = _images(md)
    assert imgs and all(i.startswith("figures/") and (bench / i).is_file() for i in imgs)
    assert "degradation_noise_sigma" in md  # default (the spec's noise) and 9: a curve
    assert "## Camera scenarios" in md and "trajectories" in md
    # too little data: a 3-s clip has no event, so the timeline is a sentence
    assert "neither the truth nor the pipeline has an event" in md
    assert "| paper |" not in md  # no clip contains the paper's frames
    before = {p.name: p.read_bytes() for p in (bench / "figures").glob("*.png")}
    write_report(bench)
    after = {p.name: p.read_bytes() for p in (bench / "figures").glob("*.png")}
    assert before == after and (bench / "report.md").read_text() == md
    gen = [ln for ln in md.splitlines() if ln.startswith("| pets-s3")][-1]
    assert "—" not in gen.split("|")[2]  # the recorded generation time, not a lookup


@pytest.mark.skipif(shutil.which("chromium") is None, reason="chromium is not installed")
def test_report_opens_in_headless_chromium(bench, tmp_path):
    chk = check_page(bench / "report.html")
    n = len(_images((bench / "report.md").read_text()))
    assert len(chk.images) == n and chk.broken_images == [] and chk.errors == []
    assert chk.png.startswith(b"\x89PNG") and chk.size[1] > 900
    # the check can fail: the same report with one figure missing
    copy = tmp_path / "copy"
    shutil.copytree(bench, copy, ignore=shutil.ignore_patterns("datasets", "cells"))
    victim = next((copy / "figures").glob("*.png"))
    victim.unlink()
    bad = check_page(copy / "report.html")
    assert bad.broken_images == [f"figures/{victim.name}"]
    assert any("Failed to load resource" in e for e in bad.errors)
