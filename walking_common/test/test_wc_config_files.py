"""config_files: a package's config is found from its source tree; a missing one is None and
leaves argv alone; the params file goes before the user's ROS arguments so they override it."""

import os

from walking_common.config_files import package_config, with_params_file

ROOT = os.path.dirname(os.path.dirname(os.path.dirname(os.path.abspath(__file__))))


def test_a_package_config_is_found_next_to_its_source():
    path = package_config("footprint_planner", "footprint_planner.yaml")
    assert path == os.path.join(ROOT, "footprint_planner", "config", "footprint_planner.yaml")


def test_a_missing_config_is_none_and_argv_is_unchanged():
    assert package_config("footprint_planner", "no_such.yaml") is None
    assert package_config("no_such_package_anywhere", "x.yaml") is None
    argv = ["node", "--ros-args", "-p", "a:=1"]
    assert with_params_file(argv, "footprint_planner", "no_such.yaml") == argv


def test_the_params_file_comes_before_the_users_arguments():
    argv = ["node", "--ros-args", "-p", "a:=1"]
    out = with_params_file(argv, "pattern_generator", "pattern_generator.yaml")
    path = os.path.join(ROOT, "pattern_generator", "config", "pattern_generator.yaml")
    assert out == ["node", "--ros-args", "--params-file", path, "--", "--ros-args", "-p", "a:=1"]


def test_a_plain_pip_install_is_found_under_sys_prefix_share(tmp_path, monkeypatch):
    # A package with no source tree here and no ament index entry: only its data files.
    cfg = tmp_path / "share" / "no_such_walking_package" / "config"
    cfg.mkdir(parents=True)
    (cfg / "node.yaml").write_text("x: 1\n")
    monkeypatch.setattr("sys.prefix", str(tmp_path))
    assert package_config("no_such_walking_package", "node.yaml") == str(cfg / "node.yaml")
    assert package_config("no_such_walking_package", "other.yaml") is None
