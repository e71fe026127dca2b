"""Progress on stderr: a bar on a terminal, a plain line every few seconds in a log (CI)."""

import io

from abs_cosim.apps.progress import PLAIN_INTERVAL, Progress


class Clock:
    def __init__(self):
        self.now = 100.0

    def __call__(self):
        return self.now


class Terminal(io.StringIO):
    def isatty(self):
        return True


def test_a_log_gets_a_line_every_interval_and_at_the_end():
    log, clock = io.StringIO(), Clock()
    progress = Progress("thesis-pi (cosim)", stream=log, clock=clock)
    for done in range(1, 101):  # 100 calls, 0.25 s apart: 25 s of work
        clock.now += 0.25
        progress(done, 100)
    progress.close()
    lines = log.getvalue().splitlines()
    assert PLAIN_INTERVAL == 5.0
    assert lines == ["thesis-pi (cosim): 20/100 (20%), 5.0 s", "thesis-pi (cosim): 40/100 (40%), 10.0 s",
                     "thesis-pi (cosim): 60/100 (60%), 15.0 s", "thesis-pi (cosim): 80/100 (80%), 20.0 s",
                     "thesis-pi (cosim): 100/100 (100%), 25.0 s"]
    assert "\r" not in log.getvalue()


def test_short_interval_and_silence_when_disabled():
    log, clock = io.StringIO(), Clock()
    progress = Progress("sweep", stream=log, clock=clock, interval=1.0)
    clock.now += 1.5
    progress(1, 3)
    clock.now += 0.5
    progress(2, 3)  # 0.5 s after the last line: none
    assert log.getvalue() == "sweep: 1/3 (33%), 1.5 s\n"
    quiet = io.StringIO()
    silent = Progress("x", stream=quiet, enabled=False, clock=clock)
    clock.now += 10
    silent(1, 2)
    silent(2, 2)
    assert quiet.getvalue() == ""


def test_a_terminal_gets_the_bar():
    tty, clock = Terminal(), Clock()
    progress = Progress("run", stream=tty, clock=clock, width=10)
    clock.now += 1.0
    progress(5, 10)
    clock.now += 1.0
    progress(10, 10)
    progress.close()
    assert tty.getvalue() == "\rrun [#####.....]  50%    1.0 s\rrun [##########] 100%    2.0 s\n"
