"""Subcommands of ``agas``: one module each, with ``add_parser(subparsers)``.

A subcommand's handler takes the parsed arguments and returns an exit code; it raises
:class:`agas_tools.cli.CliError` for bad input (one line on stderr, exit code 2).
"""
