"""The co-simulation masters of the SSP packages: Ecos (ecos, PyPI ``ecospy``), an FMPy master
(master), and the example that runs and compares them (example, ``oleostrut cosim``)."""
