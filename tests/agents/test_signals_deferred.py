"""agents.evaluation.workers.SignalsDeferred: Ctrl-C and SIGTERM during the local pool's
loop are handled at the loop's own check, never in the middle of other code, by the
handler that was in force before; the handlers are put back."""

from __future__ import annotations

import os
import signal
import sys
import threading

import pytest

from agents.evaluation.ends import Terminated, sigterm_interrupts
from agents.evaluation.workers import SignalsDeferred

pytestmark = pytest.mark.skipif(sys.platform.startswith("win"), reason="POSIX signals")


def test_ctrl_c_waits_for_the_check_and_the_handler_comes_back() -> None:
    before = signal.getsignal(signal.SIGINT)
    with pytest.raises(KeyboardInterrupt):
        with SignalsDeferred() as signals:
            os.kill(os.getpid(), signal.SIGINT)
            reached = True  # not interrupted here
            assert signal.getsignal(signal.SIGINT) is not before
            signals.check()
            reached = False  # pragma: no cover - check raised
    assert reached
    assert signal.getsignal(signal.SIGINT) is before


def test_sigterm_goes_to_the_handler_in_force_before() -> None:
    with sigterm_interrupts():
        with pytest.raises(Terminated):
            with SignalsDeferred():
                os.kill(os.getpid(), signal.SIGTERM)
                done = True  # raised when the block ends, not here
        assert done


def test_no_signal_no_exception_and_other_threads_are_left_alone() -> None:
    before = signal.getsignal(signal.SIGINT)
    with SignalsDeferred() as signals:
        signals.check()
    seen: list[object] = []

    def in_thread() -> None:
        with SignalsDeferred() as s:
            seen.append(signal.getsignal(signal.SIGINT))
            s.check()

    t = threading.Thread(target=in_thread)
    t.start()
    t.join()
    assert seen == [before] and signal.getsignal(signal.SIGINT) is before
