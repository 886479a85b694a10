"""``cosim.interrupts`` on its own: deferral, delivery after the block, ignored signals, threads."""

import os
import pickle
import signal
import threading

import pytest

from cosim import interrupts
from cosim.interrupts import Interrupted


@pytest.fixture
def outer():
    """An outer handler for both signals that records what reaches it."""
    received = []
    previous = {s: signal.signal(s, lambda signum, frame: received.append(signum)) for s in interrupts.SIGNALS}
    yield received
    for signum, handler in previous.items():
        signal.signal(signum, handler)


def test_a_deferred_signal_is_recorded_and_raised_at_the_check(outer):
    with pytest.raises(Interrupted) as info:
        with interrupts.deferred() as stop:
            os.kill(os.getpid(), signal.SIGTERM)
            assert stop.signum == signal.SIGTERM and outer == []  # recorded, nothing raised
            stop.check()
    assert info.value.signum == signal.SIGTERM and info.value.exit_status == 143
    assert str(info.value) == "interrupted (SIGTERM)" and info.value.landed_in.startswith("master ")
    assert outer == []  # consumed by the check: not delivered again


def test_an_unchecked_signal_is_delivered_after_the_block(outer):
    with interrupts.deferred():
        os.kill(os.getpid(), signal.SIGINT)
    assert outer == [signal.SIGINT]
    with interrupts.deferred(deliver=False):
        os.kill(os.getpid(), signal.SIGINT)
    assert outer == [signal.SIGINT]
    assert signal.getsignal(signal.SIGINT) is not signal.default_int_handler  # the outer handler is back


def test_stop_on_signals_raises_at_once_and_restores(outer):
    with pytest.raises(Interrupted) as info:
        with interrupts.stop_on_signals():
            os.kill(os.getpid(), signal.SIGINT)
            for _ in range(1000):  # the handler runs at a bytecode boundary
                pass
    assert info.value.exit_status == 130 and isinstance(info.value, KeyboardInterrupt)
    os.kill(os.getpid(), signal.SIGINT)
    assert outer == [signal.SIGINT]


def test_an_ignored_signal_stays_ignored():
    previous = signal.signal(signal.SIGTERM, signal.SIG_IGN)
    try:
        with interrupts.deferred() as stop:
            assert signal.getsignal(signal.SIGTERM) is signal.SIG_IGN
            os.kill(os.getpid(), signal.SIGTERM)
            stop.check()
        assert signal.getsignal(signal.SIGTERM) is signal.SIG_IGN
    finally:
        signal.signal(signal.SIGTERM, previous)


def test_off_the_main_thread_nothing_is_installed(outer):
    mine, seen = signal.getsignal(signal.SIGINT), []

    def body():
        with interrupts.deferred() as stop:
            seen.append(signal.getsignal(signal.SIGINT))
            stop.check()

    thread = threading.Thread(target=body)
    thread.start()
    thread.join()
    assert seen == [mine] and outer == []


def test_interrupted_survives_pickling_with_its_signal():
    exc = pickle.loads(pickle.dumps(Interrupted(signal.SIGTERM, "FMU x.py:do_step")))
    assert (exc.signum, exc.landed_in, exc.signal_name) == (signal.SIGTERM, "FMU x.py:do_step", "SIGTERM")
