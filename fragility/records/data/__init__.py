"""Tables of the records package (JSON), shipped as package data."""
