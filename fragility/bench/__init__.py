"""The speed benchmark behind ``fragility bench``: :mod:`.suite` (the matrix of runs and its
table) and :mod:`.worker` (one timed batch in a fresh process)."""
