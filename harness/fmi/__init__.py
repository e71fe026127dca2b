"""FMI 2.0 seen from Python: an FMU and its instances (fmu), port conventions (ports), value <-> text (values)."""
