"""The per-model READMEs carry the current variable tables (regenerate: python -m abs_cosim.apps.readme)."""

from abs_cosim.apps import readme as docs
from abs_cosim.build.builder import FMU_SRC, discover_models


def test_model_readmes_are_current():
    for model in discover_models():
        text = (FMU_SRC / model / "README.md").read_text()
        assert docs.render(model, text) == text, f"{model}/README.md is stale: run python -m abs_cosim.apps.readme"
