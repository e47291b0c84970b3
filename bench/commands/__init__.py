"""Subcommands of ``bench``: every module here with an ``add_subparser(subparsers)`` is one command."""
