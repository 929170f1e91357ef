"""The ``beetdem`` command line describes itself: a version, and a whole sentence per command."""

import argparse

import pytest

import beetdem
from beetdem.cli import COMMAND_MODULES, build_parser, main


def _commands():
    parser = build_parser()
    sub = next(a for a in parser._actions if isinstance(a, argparse._SubParsersAction))
    return sub.choices


def test_version_is_the_package_version(capsys):
    with pytest.raises(SystemExit) as stop:
        main(["--version"])
    assert stop.value.code == 0
    assert capsys.readouterr().out.strip() == f"beetdem {beetdem.__version__}"


def test_every_command_module_registers_one_command():
    assert len(_commands()) == len(COMMAND_MODULES)


@pytest.mark.parametrize("name", sorted(_commands()))
def test_every_command_description_is_a_whole_sentence(name):
    """A description taken from a docstring's first line must not stop mid-sentence."""
    text = _commands()[name].description
    assert text and text.rstrip().endswith((".", ")")), (name, text)
