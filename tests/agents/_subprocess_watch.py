"""What the signal tests watch of a real ``ship-landing`` command: its progress bar
(episodes done so far, read from stderr in a thread) and its child processes (from
``/proc``, Linux only). ``conftest.py`` puts this folder on ``sys.path``."""

from __future__ import annotations

import re
import subprocess
import threading
from pathlib import Path
from typing import IO

EPISODES = 1000
"""Episodes the watched commands are started with: far more than can finish before
the signal."""


class Progress:
    """Reads the command's output while it runs: the progress bar on stderr (episodes
    done so far) and stdout, each in a thread of its own.

    Both pipes are read here and nowhere else: ``Popen.communicate`` would read
    stderr too, and whichever reader got a chunk first would keep it, so the last
    lines (the one-line note a test looks for) could land in either."""

    def __init__(self, proc: subprocess.Popen[bytes], total: int = EPISODES) -> None:
        assert proc.stdout is not None and proc.stderr is not None
        self.text = b""
        self.out = b""
        self.done = 0
        self.first = threading.Event()
        self._proc = proc
        self._total = total
        self._threads = [
            threading.Thread(target=self._read, args=(proc.stderr,), daemon=True),
            threading.Thread(target=self._read_out, args=(proc.stdout,), daemon=True),
        ]
        for thread in self._threads:
            thread.start()

    def _read(self, stream: IO[bytes]) -> None:
        while chunk := stream.read1(4096):  # type: ignore[attr-defined]
            self.text += chunk
            counts = re.findall(rb"\| *(\d+)/%d " % self._total, self.text)
            if counts:
                self.done = int(counts[-1])
            if self.done >= 1:
                self.first.set()

    def _read_out(self, stream: IO[bytes]) -> None:
        while chunk := stream.read1(4096):  # type: ignore[attr-defined]
            self.out += chunk

    def wait(self, timeout: float) -> bytes:
        """Wait for the command to end (``subprocess.TimeoutExpired`` after
        ``timeout`` s) and return its stdout."""
        self._proc.wait(timeout)
        self._threads[1].join(5)
        return self.out

    def stderr(self) -> str:
        self._threads[0].join(5)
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
