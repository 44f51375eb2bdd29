"""ProgressLine: one line rewritten in place on a terminal, nothing otherwise."""

import io

from h7_bringup.progress import ProgressLine


class Clock:
    def __init__(self):
        self.t = 100.0

    def __call__(self):
        return self.t


def test_quiet_when_not_a_terminal():
    out = io.StringIO()  # isatty() is False, as in CI or with the output in a file
    p = ProgressLine("demo", 56.0, stream=out)
    assert not p.enabled and not p.due()
    p.update(10.0, 5, 0)
    p.close()
    assert out.getvalue() == ""
    assert p.line.startswith("demo   10.0 / 56.0 s sim")  # still formatted for callers


def test_line_rewritten_at_most_every_period_with_the_real_time_factor():
    out, clock = io.StringIO(), Clock()
    p = ProgressLine("soak", 20.0, stream=out, enabled=True, period=0.5, monotonic=clock)
    assert p.due()
    p.update(0.0)
    clock.t += 0.2
    assert not p.due()
    p.update(0.1, 1, 0)              # too soon: not written
    clock.t += 0.8                   # 1 s wall since the start, 0.4 s sim
    p.update(0.4, 2, 1)
    p.close()
    text = out.getvalue()
    assert text.count("\r") == 2 and text.endswith("\n")
    last = text.split("\r")[-1].strip()
    assert last == "soak    0.4 / 20.0 s sim    2 %  RTF 0.40  2 steps  1 falls"
