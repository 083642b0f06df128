"""Experiments: the headless lock-step mission simulator, mission metrics and run logs, campaigns (local pool or
Dask), result extraction to the paper's CSV, analysis (tables, plots, reports) and configuration search."""
