"""The report of a results store: :mod:`.builder` (figures, tables, ``report.json``, publish),
:mod:`.plots` (the Matplotlib figures) and :mod:`.html` (``index.html``). No module here imports
:mod:`kernels`; contact snapshots come through :mod:`fragility.campaign.simulation`."""
