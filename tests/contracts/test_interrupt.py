"""contracts.interrupt: a recorded Ctrl-C / SIGTERM stops the tick loop even when the
KeyboardInterrupt of the signal itself was swallowed (raised inside a C callback)."""

from __future__ import annotations

import signal
from pathlib import Path

import pytest

from contracts import interrupt
from scenarios.spec import load_spec


@pytest.fixture(autouse=True)
def _clean():
    interrupt.clear()
    yield
    interrupt.clear()


def test_check_raises_only_after_a_request() -> None:
    interrupt.check()  # nothing requested: no-op
    assert interrupt.requested() is None
    interrupt.request(signal.SIGTERM)
    assert interrupt.requested() == signal.SIGTERM
    with pytest.raises(KeyboardInterrupt, match="SIGTERM received"):
        interrupt.check()
    interrupt.clear()
    interrupt.check()


def test_generate_stops_at_the_next_tick_and_leaves_nothing(write_spec, base_spec, tmp_path):
    from sim.generate import generate

    spec = load_spec(write_spec(base_spec))
    out = tmp_path / "ds"
    seen: list[int] = []

    def progress(done: int, total: int) -> None:
        seen.append(done)
        if done == 3:  # the signal's own exception was lost; only the request remains
            interrupt.request(signal.SIGINT)

    with pytest.raises(KeyboardInterrupt, match="SIGINT received"):
        generate(spec, out, render=False, progress=progress)
    assert seen == [1, 2, 3]
    assert sorted(p.name for p in Path(tmp_path).iterdir()) == ["spec.yaml"]
