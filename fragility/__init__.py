"""Seismic running-safety fragility workbench: the Python side (files, tables, config, CLI).

Nothing in this package imports Taichi at module level; the kernels live in the sibling
package ``kernels`` and are imported lazily by the commands that run them.
"""

__version__ = "0.1.0"
