"""Screenshots of a recording in the real rerun viewer, headless, at given frames.

Spawns ``rerun`` in headless mode (no window, no X server: rendering goes through Vulkan,
e.g. Mesa's software ``lavapipe`` from Debian's ``mesa-vulkan-drivers``), opens the
recording, and for each frame moves the time cursor there (paused) and saves a PNG of the
whole viewer (1920×1080, the default blueprint). Uses ``rerun.experimental.ViewerClient``
(rerun 0.41; experimental API).
"""

from __future__ import annotations

import contextlib
import glob
import os
import shutil
import socket
import sys
import tempfile
import time
from collections.abc import Iterator, Sequence
from pathlib import Path
from typing import Any

from contracts import progress
from contracts.errors import VigilError

__all__ = ["check_screenshot_targets", "has_vulkan", "rerun_executable", "screenshots"]

#: the first bytes of a PNG file
PNG_MAGIC = b"\x89PNG\r\n\x1a\n"

#: where Vulkan loaders look for installable client drivers (ICDs)
_ICD_DIRS = ("/usr/share/vulkan/icd.d", "/etc/vulkan/icd.d", "/usr/local/share/vulkan/icd.d")


def has_vulkan() -> bool:
    """True if a Vulkan driver is installed (an ICD manifest in the loader's directories)."""
    return any(glob.glob(f"{d}/*.json") for d in _ICD_DIRS)


def rerun_executable() -> str | None:
    """The ``rerun`` viewer binary: on PATH, else beside this Python (a venv's ``bin``)."""
    exe = shutil.which("rerun")
    if exe:
        return exe
    local = Path(sys.executable).parent / "rerun"
    return str(local) if local.is_file() else None


def _is_png(path: Path) -> bool:
    from contracts.safe_open import open_dataset_file

    try:
        with open_dataset_file(path) as f:
            return f.read(8) == PNG_MAGIC
    except (OSError, VigilError):
        return False


def check_screenshot_targets(rrd: Path, frames: Sequence[int]) -> list[Path]:
    """Before any work: the viewer and a Vulkan driver exist, every frame is ≥ 0, and each
    ``<rrd stem>_<frame>.png`` beside ``rrd`` can be written (an existing file only if it
    is a PNG). Returns the PNG paths.

    Raises:
        VigilError: one line (exit status 2).
    """
    from contracts.outputs import check_output

    _check_tools()
    bad = [f for f in frames if f < 0]
    if bad:
        raise VigilError(f"frames are 0 or more (got {bad[0]})", field="--screenshot-at")
    return [
        check_output(rrd.parent / f"{rrd.stem}_{int(f)}.png", "file", accept_file=_is_png)
        for f in frames
    ]


def _check_tools() -> str:
    exe = rerun_executable()
    if exe is None:
        raise VigilError("the rerun viewer binary is not installed (pip install rerun-sdk)")
    if not has_vulkan():
        raise VigilError(
            "no Vulkan driver for the headless viewer (Debian: apt-get install mesa-vulkan-drivers)"
        )
    return exe


@contextlib.contextmanager
def _quiet_child_env() -> Iterator[None]:
    """The viewer inherits our environment: only its errors on stderr (``RUST_LOG``), and
    a private runtime directory when none is set (else it complains on every start)."""
    saved = {k: os.environ.get(k) for k in ("RUST_LOG", "XDG_RUNTIME_DIR")}
    os.environ["RUST_LOG"] = "error"
    tmp = None
    if not saved["XDG_RUNTIME_DIR"]:
        tmp = tempfile.mkdtemp(prefix="vigil-xdg-")
        os.chmod(tmp, 0o700)
        os.environ["XDG_RUNTIME_DIR"] = tmp
    try:
        yield
    finally:
        for k, v in saved.items():
            if v is None:
                os.environ.pop(k, None)
            else:
                os.environ[k] = v
        if tmp is not None:
            shutil.rmtree(tmp, ignore_errors=True)


def _wait_loaded(viewer: Any, timeout_s: float) -> None:
    """Poll the viewer until it has loaded everything it opened (``ViewerState.loading``
    empty), at most ``timeout_s``: a screenshot taken earlier misses chunks still arriving
    (a 150-MB recording takes tens of seconds on a loaded machine)."""
    end = time.monotonic() + timeout_s
    while time.monotonic() < end:
        try:
            if not viewer.get_state().loading:
                return
        except (RuntimeError, TimeoutError):
            pass
        time.sleep(1.0)


def _pixels(png: Path) -> Any:
    import numpy as np
    from PIL import Image

    with Image.open(png) as im:
        return np.asarray(im.convert("RGB"))


def _stable_screenshot(viewer: Any, png: Path, tries: int, pause_s: float) -> None:
    """Save screenshots of the viewer to ``png`` until two in a row are the same image
    (at most ``tries`` + 1): the viewer fetches a recording's chunks on demand, so the
    first picture after a seek can miss data still arriving."""
    last = None
    for k in range(tries + 1):
        try:
            viewer.save_screenshot(str(png.resolve()))
        except (RuntimeError, TimeoutError, ConnectionError) as exc:
            if k == tries:
                raise VigilError(f"screenshot failed ({exc})", file=png) from None
            time.sleep(2.0)
            continue
        now = _pixels(png)
        if last is not None and now.shape == last.shape and (now == last).all():
            return
        last = now
        time.sleep(pause_s)


def _free_port() -> int:
    with socket.socket() as s:
        s.bind(("127.0.0.1", 0))
        return int(s.getsockname()[1])


def screenshots(
    rrd: str | Path,
    frames: Sequence[int],
    out_dir: str | Path,
    timeline: str = "frame",
    settle_s: float = 6.0,
    tries: int = 10,
) -> list[Path]:
    """Save ``<out_dir>/<rrd stem>_<frame>.png`` for each of ``frames``.

    Args:
        settle_s: wait after opening (the viewer's start-up notices fade) and after each
            seek (a software rasteriser on a loaded machine is slow).
        tries: screenshots per frame until two in a row agree (the viewer's render can
            time out, and it fetches chunks on demand).

    Raises:
        VigilError: no viewer binary or no Vulkan driver (one line), or the viewer failed.
    """
    exe = _check_tools()
    from rerun.experimental import ViewerClient

    rrd = Path(rrd).resolve()
    out = Path(out_dir)
    paths: list[Path] = []
    with _quiet_child_env():
        viewer = ViewerClient.spawn(
            headless=True, port=_free_port(), hide_welcome_screen=True, executable_path=exe
        )
        try:
            for _ in range(30):
                try:
                    viewer.open(str(rrd))
                    break
                except (RuntimeError, TimeoutError, ConnectionError):
                    time.sleep(1.0)
            else:
                raise VigilError("the headless viewer did not open the recording", file=rrd)
            _wait_loaded(viewer, timeout_s=120.0)
            time.sleep(settle_s)
            for frame in progress.iterate(frames, "view: screenshots", len(frames), "frame"):
                viewer.set_time(timeline, sequence=int(frame), play_state="paused")
                time.sleep(settle_s / 2)
                png = out / f"{rrd.stem}_{int(frame)}.png"
                _stable_screenshot(viewer, png, tries, max(1.0, settle_s / 2))
                paths.append(png)
        finally:
            viewer.quit()
    return paths
