"""The Taichi side of the workbench: pure computation over arrays.

NumPy arrays in, NumPy arrays out; this package never imports pandas, ``fragility`` or files
of the CLI. ``ti.init`` is called in exactly one place, :func:`kernels.runtime.init`.
"""

import os as _os

# Taichi prints a banner on stdout when imported; commands print JSON there, so keep it quiet.
_os.environ.setdefault("ENABLE_TAICHI_HEADER_PRINT", "0")
_os.environ.setdefault("TI_LOG_LEVEL", "warn")
