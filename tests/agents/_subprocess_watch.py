"""What the signal tests watch of a real ``ship-landing`` command: its progress bar
(episodes done so far, read from stderr in a thread) and its child processes (from
``/proc``, Linux only). ``conftest.py`` puts this folder on ``sys.path``."""

from __future__ import annotations

import re
import threading
from pathlib import Path
from typing import IO

EPISODES = 1000
"""Episodes the watched commands are started with: far more than can finish before
the signal."""


class Progress:
    """Reads the progress bar from the command's stderr: episodes done so far."""

    def __init__(self, stream: IO[bytes], total: int = EPISODES) -> None:
        self.text = b""
        self.done = 0
        self.first = threading.Event()
        self._total = total
        self._thread = threading.Thread(target=self._read, args=(stream,), daemon=True)
        self._thread.start()

    def _read(self, stream: IO[bytes]) -> None:
        while chunk := stream.read1(4096):  # type: ignore[attr-defined]
            self.text += chunk
            counts = re.findall(rb"\| *(\d+)/%d " % self._total, self.text)
            if counts:
                self.done = int(counts[-1])
            if self.done >= 1:
                self.first.set()

    def stderr(self) -> str:
        self._thread.join(5)
        return self.text.decode(errors="replace")


def children(pid: int) -> dict[int, str]:
    """Child processes of ``pid`` and their command lines (one that ended while being
    read is left out)."""
    kids = {}
    for task in Path(f"/proc/{pid}/task").iterdir():
        for child in (task / "children").read_text().split():
            try:
                cmdline = Path(f"/proc/{child}/cmdline").read_bytes().replace(b"\0", b" ")
            except FileNotFoundError:
                continue
            kids[int(child)] = cmdline.decode(errors="replace")
    return kids


def running(pid: int) -> bool:
    """Whether ``pid`` is alive (a zombie awaiting its reaper is not)."""
    try:
        stat = Path(f"/proc/{pid}/stat").read_text()
    except (FileNotFoundError, ProcessLookupError):
        return False
    return stat.rsplit(")", 1)[1].split()[0] != "Z"
