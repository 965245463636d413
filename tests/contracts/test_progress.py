"""contracts.progress: silent unless configured, plain lines by period and 10 %, rich bars on
a terminal, a final line only for tasks that lasted, nothing after an exception."""

from __future__ import annotations

import io
import re

import pytest

from contracts import progress
from contracts.errors import VigilError


class FakeClock:
    """``time.monotonic`` replacement: advanced by hand (s)."""

    def __init__(self) -> None:
        self.now = 1000.0

    def monotonic(self) -> float:
        return self.now


class Tty(io.StringIO):
    def isatty(self) -> bool:
        return True


@pytest.fixture(autouse=True)
def clean(monkeypatch):
    monkeypatch.delenv("VIGIL_PROGRESS", raising=False)
    monkeypatch.delenv("VIGIL_PROGRESS_PERIOD", raising=False)
    progress._reset()
    yield
    progress._reset()


@pytest.fixture
def clock(monkeypatch):
    c = FakeClock()
    monkeypatch.setattr(progress, "time", c)
    return c


def lines(buf: io.StringIO) -> list[str]:
    return buf.getvalue().splitlines()


def test_unconfigured_is_silent(capsys):
    with progress.group("g"), progress.task("t", 10, "frame") as p:
        for _ in range(10):
            p.advance()
    assert p.completed == 10
    assert capsys.readouterr() == ("", "")
    assert progress.mode() == "off"


def test_plain_lines_every_period_and_ten_percent(clock):
    buf = io.StringIO()
    assert progress.configure("plain", stream=buf, period=5.0) == "plain"
    with progress.group("generate pets-s1"), progress.task("render cam3", 100, "frame") as p:
        for _ in range(100):
            clock.now += 1.0  # 1 frame/s: 5 s pass before 10 % → the 10 % rule is rarer
            p.advance()
    out = lines(buf)
    # lines at 10, 20, …, 90 frames (100 % is left to the final line), then the final line
    assert len(out) == 10, out
    assert out[0] == "generate pets-s1: render cam3 10/100 frames (10 %) 1.0 frames/s ETA 90 s"
    assert out[4].startswith("generate pets-s1: render cam3 50/100 frames (50 %)")
    assert out[-1] == "generate pets-s1: render cam3 done: 100 frames in 100.0 s (1.0 frames/s)"


def test_period_rarer_than_ten_percent(clock):
    buf = io.StringIO()
    progress.configure("plain", stream=buf, period=5.0)
    with progress.task("run", 1000, "frame") as p:
        for _ in range(1000):
            clock.now += 0.1  # 10 frames/s: 10 % takes 10 s, 5 s would come sooner
            p.advance()
    counts = [int(m.group(1)) for m in map(re.compile(r"run (\d+)/1000").match, lines(buf)) if m]
    assert counts == list(range(100, 1000, 100))


def test_unknown_total_by_period_only(clock):
    buf = io.StringIO()
    progress.configure("plain", stream=buf, period=2.0)
    with progress.task("scan", None, "scan") as p:
        for _ in range(10):
            clock.now += 1.0
            p.advance()
    out = lines(buf)
    assert out[:5] == [f"scan {n} scans 1.0 scans/s" for n in (2, 4, 6, 8, 10)]
    assert out[5] == "scan done: 10 scans in 10.0 s (1.0 scans/s)"


def test_short_task_prints_nothing_and_exception_no_final_line(clock):
    buf = io.StringIO()
    progress.configure("plain", stream=buf, period=5.0)
    with progress.task("quick", 3) as p:
        clock.now += 1.0  # shorter than 2 s: no final line
        p.advance(3)
    with pytest.raises(RuntimeError), progress.task("long", 3) as p:
        clock.now += 30.0
        raise RuntimeError("boom")
    assert buf.getvalue() == ""


def test_quiet_and_off_print_nothing(clock):
    buf = io.StringIO()
    for mode in ("quiet", "off"):
        assert progress.configure(mode, stream=buf, period=0.0) == "off"
        with progress.task("t", 10) as p:
            clock.now += 10
            p.advance(5)
    assert buf.getvalue() == ""


def test_auto_is_plain_without_a_terminal_and_rich_on_one(clock):
    assert progress.configure("auto", stream=io.StringIO()) == "plain"
    progress._reset()
    tty = Tty()
    assert progress.configure("auto", stream=tty) == "rich"
    with progress.task("render cam3", 40, "frame") as p:
        for _ in range(40):
            p.advance()
    text = tty.getvalue()
    assert "render cam3" in text and "40/40 frames" in text and "ETA" in text


def test_environment_overrides(monkeypatch):
    monkeypatch.setenv("VIGIL_PROGRESS", "plain")
    assert progress.configure("auto", stream=Tty()) == "plain"
    assert progress.configure("quiet") == "off"  # --quiet wins over the environment
    monkeypatch.setenv("VIGIL_PROGRESS", "loud")
    with pytest.raises(VigilError, match="VIGIL_PROGRESS"):
        progress.configure("auto")
    monkeypatch.delenv("VIGIL_PROGRESS")
    monkeypatch.setenv("VIGIL_PROGRESS_PERIOD", "soon")
    with pytest.raises(VigilError, match="VIGIL_PROGRESS_PERIOD"):
        progress.configure("plain")
    monkeypatch.setenv("VIGIL_PROGRESS_PERIOD", "0.5")
    progress.configure("plain")
    assert progress._period == 0.5
    with pytest.raises(VigilError, match="progress mode"):
        progress.configure("verbose")


def test_iterate_counts_and_ends_with_the_loop(clock):
    buf = io.StringIO()
    progress.configure("plain", stream=buf, period=0.0)
    seen = []
    for x in progress.iterate(range(4), "items", 4, "item"):
        clock.now += 1
        seen.append(x)
    assert seen == [0, 1, 2, 3]
    assert lines(buf)[-1] == "items done: 4 items in 4.0 s (1.0 items/s)"
    # a loop left early ends the task without a final line
    buf.truncate(0), buf.seek(0)
    for x in progress.iterate(range(4), "broken", 4):
        clock.now += 10
        if x == 1:
            break
    assert not any("done" in ln for ln in lines(buf)) and progress._open == []


def test_group_prefix_and_leftover_tasks_closed(clock):
    buf = io.StringIO()
    progress.configure("plain", stream=buf, period=0.0)
    with pytest.raises(ValueError), progress.group("cell a"), progress.group("run video"):
        t = progress.task("track cam3", 10, "frame")
        clock.now += 3
        t.advance(2)
        raise ValueError
    assert progress._open == [] and progress._groups == []
    assert lines(buf) == ["cell a: run video: track cam3 2/10 frames (20 %) 0.67 frames/s ETA 12 s"]


def test_note_and_format_eta():
    t = progress.Task("bench smoke", 4, "cell", "")
    t.note = "1 failed"
    assert t.line().startswith("bench smoke 0/4 cells (0 %) [1 failed]")
    assert progress.format_eta(61.6) == "62 s"
    assert progress.format_eta(252) == "4 min 12 s"
    assert progress.format_eta(7500) == "2 h 05 min"


def test_final_line_rate_is_the_mean_over_the_whole_task(clock):
    """2 cells in 25 s, the first after 23.8 s: the final line says 0.08 cells/s (the
    running rate since the first count would say 1.0)."""
    buf = io.StringIO()
    progress.configure("plain", stream=buf, period=5.0)
    with progress.task("bench smoke", 2, "cell") as p:
        clock.now += 23.8
        p.advance()
        clock.now += 1.2
        p.advance()
    assert lines(buf)[-1] == "bench smoke done: 2 cells in 25.0 s (0.08 cells/s)"
