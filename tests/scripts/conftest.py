from __future__ import annotations

import sys
from pathlib import Path

# make the repository's ``scripts`` package importable however pytest is started
ROOT = str(Path(__file__).resolve().parents[2])
if ROOT not in sys.path:
    sys.path.insert(0, ROOT)
