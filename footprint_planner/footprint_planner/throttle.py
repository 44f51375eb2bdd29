"""Rate limiting of log messages by kind (ROS-free, so the nodes share one tested rule)."""


class LogThrottle:
    """Lets one message per ``key`` through every ``period`` [s]; counts what it suppressed.

    ``now`` is any monotonic time [s] (the nodes use a steady clock, so logging keeps working
    when sim time stalls).
    """

    def __init__(self, period):
        self.period = float(period)
        self._last = {}
        self._suppressed = {}

    def check(self, key, now):
        """(emit, suppressed_since_last): whether to log ``key`` now and how many were dropped."""
        last = self._last.get(key)
        if last is not None and now - last < self.period:
            self._suppressed[key] = self._suppressed.get(key, 0) + 1
            return False, 0
        self._last[key] = now
        return True, self._suppressed.pop(key, 0)


def message_kind(message):
    """A key grouping messages of one kind: the text before the first digit, bracket or quote."""
    for i, ch in enumerate(message):
        if ch.isdigit() or ch in "([{'\"":
            return message[:i].strip()
    return message.strip()
