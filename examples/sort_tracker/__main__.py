"""``python -m sort_tracker DATASET OUT`` (run from ``examples/``)."""

from __future__ import annotations

import sys
from pathlib import Path

from . import run

if __name__ == "__main__":
    if len(sys.argv) != 3:
        raise SystemExit("usage: python -m sort_tracker DATASET OUT")
    run(Path(sys.argv[1]), Path(sys.argv[2]))
