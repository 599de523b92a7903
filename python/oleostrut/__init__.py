"""OleoStrut's Python side: drive the built OleoStrut.fmu through FMPy, compute the figures of the
scenarios (docs/oleostrut.md §8), run the paper's studies, write the SSP packages of the airframe
co-simulation and run them on Ecos and on an FMPy master.

Modules: paths (the repository's folders), configurations (the single- and double-stage charges,
parameter values), fmu (the FMPy driver), roads (bump, sine, step), metrics, landing, reference,
studies (the paper's studies and their report), ssp (the SSP packages), cosim (the masters), cli
(the ``oleostrut`` command).
"""

__version__ = "0.1.0"
