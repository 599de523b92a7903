"""OleoStrut studies: the landing, bump and transmissibility studies of Lee, Lee & Kim (ICSV15 2008),
run on OleoStrut.fmu through FMPy for the single- and the double-stage strut (MODEL.md §8, §9).

Modules: config (configurations and grids), scenarios (roads and cases), fmu (the FMPy driver),
metrics, runner (parallel runs), conclusions, plots, report, crosscheck, cli.
"""

__version__ = "0.1.0"
