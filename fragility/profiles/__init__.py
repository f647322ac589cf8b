"""Wheel and rail profiles as files: :mod:`.files` (reading and writing coordinate tables) and
:mod:`.static_contact` (the static contact of a profile pair, behind ``fragility profiles``)."""
