"""The Taichi side of the workbench: pure computation over arrays.

NumPy arrays in, NumPy arrays out; this package never imports pandas, ``fragility`` or files
of the CLI. ``ti.init`` is called in exactly one place, :func:`kernels.runtime.init`.
"""
