"""The design and certification workbench: ``oleostrut certify`` (the drop-test envelope of
14 CFR / CS 29.725 and 29.727 over a case matrix) and ``oleostrut optimise`` (charge and orifice
design), both run as Dask tasks.

Modules: ``temperature`` (the gas charge against temperature, docs/oleostrut.md §17), ``cases``
(the case matrix file), ``drops`` (one drop on a reused FMU instance, the 29.725/29.727 figures),
``execution`` (Dask cluster, batches, Parquet parts, resume, progress), ``certify`` and
``optimise`` (the commands) and ``report`` (tables, plots, Markdown and HTML).
"""
