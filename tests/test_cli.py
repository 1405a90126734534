"""The CLI shell: every command is registered, usage errors and closed pipes stay one-liners."""

from maapf_mj.cli import COMMAND_MODULES, build_parser, main


def test_every_command_module_registers_its_commands():
    choices = build_parser()._subparsers._group_actions[0].choices
    assert {"plan", "planners", "movingai", "run", "scene", "bench", "predictors"} <= set(choices)
    assert len(COMMAND_MODULES) == len(set(COMMAND_MODULES))


def test_usage_error_is_one_line_and_exit_2(capsys):
    try:
        main(["plan"])
    except SystemExit as exc:
        assert exc.code == 2
    err = capsys.readouterr().err
    assert err.count("\n") == 1 and err.startswith("maapf plan: error: ")


def test_closed_stdout_ends_quietly(monkeypatch, capfd):
    import argparse

    def func(args):
        raise BrokenPipeError(32, "Broken pipe")

    parser = argparse.ArgumentParser()
    parser.set_defaults(func=func)
    monkeypatch.setattr("maapf_mj.cli.build_parser", lambda: parser)
    assert main([]) == 141
    assert capfd.readouterr().err == ""
