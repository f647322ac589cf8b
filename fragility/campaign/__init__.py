"""From a campaign file to a results store: the campaign, its case table, the simulation bridge
to :mod:`kernels`, the batch runner and the store it fills (see ARCHITECTURE.md).

Modules: :mod:`.config` (campaign TOML -> :class:`~.config.Campaign`), :mod:`.cases` (case table
and batches), :mod:`.params` (vehicle and track parameter files), :mod:`.irregularity` (track
irregularity samples), :mod:`.simulation` (the one module that calls the kernels),
:mod:`.static_cache`, :mod:`.runner` (batches -> store, resume) and :mod:`.store` with its
:mod:`.schema`. Nothing here imports Taichi at import time.
"""
