"""What runs a System: the one simulate entry point, our master, the monolithic reference, SSP export, other importers."""
