"""OleoStrut studies: the landing, bump and transmissibility studies of Lee, Lee & Kim (ICSV15
2008), run on OleoStrut.fmu through FMPy for the single- and the double-stage strut
(docs/oleostrut.md §8, §9).

Modules: config (the study grids), scenarios (the cases), runner (parallel runs), conclusions,
plots, report, crosscheck, cli (``oleostrut report``). The configurations, roads, FMU driver and
metrics are the package's own (oleostrut.configurations, .roads, .fmu, .metrics).
"""
