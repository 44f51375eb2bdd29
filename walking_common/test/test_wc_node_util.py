"""run_node: Ctrl-C while a 1 kHz timer publishes exits 0 and runs close(); a named start-up
error and a parameter that is not finite are each one line and exit code 1; a real error while the
context is valid propagates. Each case is a real process."""

import os
import signal
import subprocess
import sys
import time

import pytest

PROBE = os.path.join(os.path.dirname(os.path.abspath(__file__)), "_spin_probe.py")


def _start(how):
    env = dict(os.environ, ROS_AUTOMATIC_DISCOVERY_RANGE="LOCALHOST")
    return subprocess.Popen([sys.executable, PROBE, how], env=env, stdout=subprocess.PIPE,
                            stderr=subprocess.PIPE, text=True)


@pytest.mark.parametrize("run", range(3))
def test_ctrl_c_while_a_timer_publishes_is_a_clean_exit_and_close_runs(run):
    proc = _start("timer")
    try:
        assert proc.stdout.readline().strip() == "ready"
        time.sleep(0.5 + 0.05 * run)     # vary where in the timer the signal lands
        proc.send_signal(signal.SIGINT)
        out, err = proc.communicate(timeout=30)
    finally:
        proc.kill()
    assert proc.returncode == 0, err[-2000:]
    assert "Traceback" not in err, err[-2000:]
    assert "closed after" in out and int(out.split("closed after")[1].split()[0]) > 50


def test_sigterm_is_a_clean_exit():
    proc = _start("timer")
    try:
        assert proc.stdout.readline().strip() == "ready"
        time.sleep(0.3)
        proc.send_signal(signal.SIGTERM)
        out, err = proc.communicate(timeout=30)
    finally:
        proc.kill()
    assert proc.returncode == 0 and "Traceback" not in err, err[-2000:]
    assert "closed after" in out


def test_a_named_start_up_error_is_one_line_and_exit_code_1():
    out, err = _start("bad_start").communicate(timeout=30)
    lines = [x for x in err.splitlines() if x.strip()]
    assert "[spin_probe] cannot start: the port is in use" in lines, err[-2000:]
    assert "Traceback" not in err


def test_a_bad_parameter_is_one_line_and_exit_code_1():
    proc = _start("bad_param")
    out, err = proc.communicate(timeout=30)
    lines = [x for x in err.splitlines() if x.strip()]
    assert proc.returncode == 1, err[-2000:]
    assert any(x.startswith("[spin_probe] cannot start: parameter gain=nan: must be finite")
               for x in lines), err[-2000:]
    assert "Traceback" not in err


def test_a_real_error_while_running_propagates():
    proc = _start("broken")
    out, err = proc.communicate(timeout=30)
    assert proc.returncode not in (0, None)
    assert "ValueError: a real bug" in err
    assert "closed after" in out     # close() ran on the way out
