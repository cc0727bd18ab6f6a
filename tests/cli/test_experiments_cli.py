from __future__ import annotations

import pytest
import yaml

from ltlx.cli.app import main


def test_list_and_show_resolved(capsys) -> None:
    assert main(["experiments"]) == 0
    out = capsys.readouterr().out
    assert "zones" in out and "avoidance" in out
    assert main(["experiments", "zones", "--set", "seed=7", "--set", "env.num_envs=2"]) == 0
    shown = yaml.safe_load(capsys.readouterr().out)
    assert shown["seed"] == 7 and shown["env"]["num_envs"] == 2 and shown["task_graph"]["goal_space"] == "full"


@pytest.mark.parametrize(
    ("argv", "message"),
    [
        (["experiments", "nope"], "unknown experiment or suite 'nope'"),
        (["experiments", "zones", "--set", "seed=abc"], "seed: expected an integer, got 'abc'"),
        (["experiments", "zones", "--set", "env.colour=red"], "unknown key 'colour'"),
        (["experiments", "zones", "--set", "noequals"], "expected KEY=VALUE"),
    ],
)
def test_bad_input(capsys, argv: list[str], message: str) -> None:
    assert main(argv) == 2
    err = capsys.readouterr().err
    assert err.count("error:") == 1 and message in err


def test_bad_yaml_in_the_registry_is_one_line(capsys, tmp_path, monkeypatch) -> None:
    (tmp_path / "broken.yaml").write_text("experiments:\n  e1: {description: d\n")
    monkeypatch.setenv("LTLX_EXPERIMENTS", str(tmp_path))
    assert main(["experiments"]) == 2
    err = capsys.readouterr().err
    assert err.count("\n") == 1 and "broken.yaml" in err and "invalid YAML" in err


def test_ctrl_c_in_a_command_exits_130_with_one_line(capsys, monkeypatch) -> None:
    import ltlx.cli.experiments_cmd as experiments_cmd

    def interrupted(*args, **kwargs):
        raise KeyboardInterrupt

    monkeypatch.setattr(experiments_cmd, "load_registry", interrupted)
    assert main(["experiments"]) == 130
    err = capsys.readouterr().err
    assert err.strip().splitlines()[-1] == "error: interrupted" and "Traceback" not in err
