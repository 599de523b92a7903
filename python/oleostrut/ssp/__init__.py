"""The airframe co-simulation as SSP 1.0 packages: the coupled system and its scenarios as plain
data (system), and the package writer and validator (build, ``oleostrut ssp``)."""
