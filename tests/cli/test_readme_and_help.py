"""The README and the command line agree: every command line the README shows names options its
command has, every such command's --help works, and a mistyped option is refused with what it most
likely meant (not argparse's "--trial is required")."""

import argparse
import re
import shlex
from pathlib import Path

import pytest

from backhand.cli import build_parser, main, misspelt_option

README = (Path(__file__).resolve().parents[2] / "README.md").read_text()


def _readme_commands() -> list[str]:
    lines = re.findall(r"`(backhand [^`]+)`", README)
    for block in re.findall(r"```bash\n(.*?)```", README, re.S):
        for line in block.splitlines():
            for part in line.split("#")[0].split("&&"):
                if part.strip().startswith("backhand "):
                    lines.append(part.strip())
    return list(dict.fromkeys(lines))


def _command(parser: argparse.ArgumentParser, words: list[str]):
    """The (sub)command parser the words choose, and the words left."""
    while words:
        choices = next((a.choices for a in parser._actions if isinstance(a, argparse._SubParsersAction)), {})
        if words[0] not in choices:
            break
        parser = choices[words.pop(0)]
    return parser, words


COMMANDS = _readme_commands()


def test_the_readme_shows_many_commands():
    assert len(COMMANDS) > 20


@pytest.mark.parametrize("line", COMMANDS)
def test_every_option_the_readme_shows_exists(line):
    command, rest = _command(build_parser(), shlex.split(line)[1:])
    known = {s for action in command._actions for s in action.option_strings}
    shown = [word.split("=", 1)[0] for word in rest if word.startswith("--")]
    assert not [name for name in shown if name not in known], line


def _help_words(lines: list[str]) -> list[str]:
    """The command words of each README line (one parser for them all: collection builds little)."""
    parser = build_parser()
    return sorted({" ".join(_command(parser, shlex.split(line)[1:])[0].prog.split()[1:]) for line in lines})


@pytest.mark.parametrize("words", _help_words(COMMANDS))
def test_each_readme_command_has_help(words, capsys):
    with pytest.raises(SystemExit) as stop:
        build_parser().parse_args([*words.split(), "--help"])
    assert stop.value.code == 0
    out = capsys.readouterr().out
    assert out.startswith("usage: backhand")
    # every option of the command has a line of help
    command, _ = _command(build_parser(), words.split())
    for action in command._actions:
        if action.option_strings and action.help != argparse.SUPPRESS:
            assert action.help, f"{words}: {action.option_strings} has no help"


def test_the_top_level_help_says_what_the_tool_does_with_examples(capsys):
    with pytest.raises(SystemExit):
        build_parser().parse_args(["--help"])
    out = capsys.readouterr().out
    assert "elbow" in out and out.count("\n  backhand ") >= 3


@pytest.mark.parametrize("argv, typo, meant", [
    (["simulate", "--trail", "36"], "--trail", "--trial"),
    (["simulate", "--trial", "36", "--pont", "0,-1"], "--pont", "--point"),
    (["study", "impact-location", "--grp", "tight"], "--grp", "--grip"),
    (["bench", "--jsn"], "--jsn", "--json"),
])
def test_a_mistyped_option_is_refused_with_what_it_meant(argv, typo, meant, capsys):
    with pytest.raises(SystemExit) as stop:
        main(argv)
    assert stop.value.code == 2
    err = capsys.readouterr().err
    assert f"unknown option {typo} (did you mean {meant}" in err


def test_options_argparse_accepts_are_not_called_misspelt():
    parser = build_parser()
    for argv in (["simulate", "--tri", "36"], ["simulate", "--trial", "36", "--set=options.ball=false"],
                 ["simulate", "--trial=36", "--point=-1,0"], ["sweep", "spec.toml", "--", "--odd"]):
        assert misspelt_option(parser, argv) is None, argv


def test_the_terminal_summary_reads_like_the_report():
    from backhand.cli.simulate import REQUIRED_KEYS, summary_lines
    from backhand.report.html import thesis_values

    summary = {key: 1.5 for key in REQUIRED_KEYS} | {"mijf_n": float("nan"), "sign_convention": "chain"}
    lines = summary_lines(summary, thesis_values(36))
    mfet = next(line for line in lines if "(mfet_nm)" in line)
    assert "MFET" in mfet and "1.5 N m" in mfet and "thesis -75.2" in mfet and "flexion positive" in mfet
    assert "undefined" in next(line for line in lines if "(mijf_n)" in line)
    assert not any("forced_wrist_flexion_deg" in line for line in lines)  # an angle-driven run has none
    torque_driven = summary_lines(summary | {"arm": "torque-driven", "forced_wrist_flexion_deg": 3.0}, None)
    assert any("3 deg" in line and "forced_wrist_flexion_deg" in line for line in torque_driven)
    assert not any(re.search(r"thesis -?\d", line) for line in torque_driven)  # a user's trial: no thesis value
