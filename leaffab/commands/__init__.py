"""One module per ``leaffab`` subcommand; see :mod:`leaffab.cli`."""
