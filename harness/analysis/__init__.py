"""Studies built on simulate: controller comparisons."""
