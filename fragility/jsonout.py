"""Printing one JSON object on stdout: NumPy scalars and arrays become plain JSON, NaN becomes null."""

from __future__ import annotations

import json
import math
import sys
from typing import Any


def to_jsonable(value: Any) -> Any:
    """Recursively convert NumPy types, tuples and non-finite floats into JSON-ready values."""
    if isinstance(value, dict):
        return {str(k): to_jsonable(v) for k, v in value.items()}
    if isinstance(value, (list, tuple)):
        return [to_jsonable(v) for v in value]
    if hasattr(value, "tolist") and not isinstance(value, (str, bytes)):
        return to_jsonable(value.tolist())
    if isinstance(value, bool) or value is None or isinstance(value, (int, str)):
        return value
    if isinstance(value, float):
        return value if math.isfinite(value) else None
    return value


def print_json(obj: Any, stream=None) -> None:
    """Write ``obj`` as one JSON object (one line) followed by a newline."""
    stream = stream or sys.stdout
    stream.write(json.dumps(to_jsonable(obj), allow_nan=False) + "\n")
    stream.flush()
