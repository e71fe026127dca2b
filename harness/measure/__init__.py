"""Functions of a Result or a System that run nothing: metrics, mu-slip curves, fitting, plots, tables."""
