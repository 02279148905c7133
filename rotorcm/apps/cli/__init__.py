"""The ``rotorcm`` command line: one module per subcommand.

Each subcommand module defines ``HELP`` (one line), ``add_arguments(parser)``,
``validate(args) -> str | None`` (an error message or None) and
``run(args) -> int`` (exit status). A user error prints ``ERROR: ...`` and
exits 1 with no traceback; a subcommand that is not available yet exits 2.
"""
