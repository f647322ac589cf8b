"""One module per ``fragility`` subcommand (see :mod:`fragility.cli`)."""
