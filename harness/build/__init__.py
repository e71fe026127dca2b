"""Building our FMUs: pythonfmu + shim (builder), modelDescription completion, documentation pages, the exercise run."""
