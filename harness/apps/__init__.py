"""The applications: command line, demo, report, README tables, progress, machine description."""
