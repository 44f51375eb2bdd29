"""``walking_demo --commands``: a command sequence from the command line."""

import pytest

from h7_bringup.walking_demo import (COMMANDS_STAND, COMMANDS_STOP, main,
                                        scenario_from_commands)


def test_commands_become_segments_between_standing_and_stopping():
    sc = scenario_from_commands("10:0.10,0.04,-0.20; 8:-0.06,0,0.2,1.2")
    assert [s.duration for s in sc] == [COMMANDS_STAND, 10.0, 8.0, COMMANDS_STOP]
    assert sc[1].command()[:4] == (0.10, 0.04, -0.20, 1.0)   # the default cycle
    assert sc[2].command()[:4] == (-0.06, 0.0, 0.2, 1.2)
    assert (sc[0].vx, sc[-1].vx, sc[-1].wz) == (0.0, 0.0, 0.0)


@pytest.mark.parametrize("text, what", [
    ("", "no DURATION"),
    ("10:0.1,0", "item 1"),
    ("5:0.1,0,0;x:0.1,0,0", "item 2"),
    ("-1:0.1,0,0", "> 0"),
    ("5:nan,0,0", "finite"),
    ("5:0.1,0,0,0", "> 0"),
])
def test_bad_commands_are_refused_with_the_item(text, what):
    with pytest.raises(ValueError, match=what):
        scenario_from_commands(text)


def test_the_cli_reports_bad_commands_without_starting_anything(capsys):
    with pytest.raises(SystemExit) as exc:
        main(["--commands", "5:0.1,zero,0", "--no-record"])
    assert exc.value.code == 2
    assert "item 1" in capsys.readouterr().err


def test_node_parameters_are_read_per_node():
    from h7_bringup.walking_demo import node_param
    assert node_param("footprint_planner:tracking.tracking_time=1.5") == (
        "footprint_planner", "tracking.tracking_time", 1.5)
    assert node_param("h7_sim_bridge:gui=true") == ("h7_sim_bridge", "gui", True)


@pytest.mark.parametrize("text", ["tracking.tracking_time=1", "nobody:x=1",
                                  "footprint_planner:=1", "footprint_planner:x"])
def test_the_cli_refuses_a_parameter_without_a_known_node(capsys, text):
    with pytest.raises(SystemExit) as exc:
        main(["--param", text, "--no-record"])
    assert exc.value.code == 2
    assert "NAME=VALUE" in capsys.readouterr().err
