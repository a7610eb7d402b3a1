"""One owner of Ctrl-C during a mission: a request the runner reads between cycles, never an exception."""
import signal
import threading

from labsim.mission.interrupt import ARMED_LINE, ctrl_c


class _Runner:
    def __init__(self):
        self.interrupted = 0

    def interrupt(self):
        self.interrupted += 1


def test_sigint_is_a_request_to_every_watched_runner_and_the_previous_handler_comes_back():
    before = signal.getsignal(signal.SIGINT)
    early, late = _Runner(), _Runner()
    with ctrl_c() as request:
        assert signal.getsignal(signal.SIGINT) is not before
        with request.watching(early):
            signal.raise_signal(signal.SIGINT)             # no KeyboardInterrupt
            assert request.seen and early.interrupted == 1
        with ctrl_c() as joined, joined.watching(late):    # a runner made after the signal stops at once
            assert joined is request and late.interrupted == 1
        signal.raise_signal(signal.SIGINT)
        assert early.interrupted == 1 and late.interrupted == 1    # no longer watched
    assert signal.getsignal(signal.SIGINT) is before


def test_outside_the_main_thread_nothing_is_armed():
    seen = []

    def body():
        with ctrl_c() as request:
            seen.append((request.seen, signal.getsignal(signal.SIGINT)))
    before = signal.getsignal(signal.SIGINT)
    thread = threading.Thread(target=body)
    thread.start()
    thread.join()
    assert seen == [(False, before)]


def test_the_armed_line_is_said_only_when_asked(monkeypatch, capsys):
    with ctrl_c():
        pass
    assert capsys.readouterr().err == ""
    monkeypatch.setenv("ENTROMAP_SAY_CTRL_C", "1")
    with ctrl_c(), ctrl_c():                               # armed once, joined once
        pass
    assert capsys.readouterr().err == ARMED_LINE + "\n"
