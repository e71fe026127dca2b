"""Presets: each names its source; Table 3.1 as printed is refused (erratum 8); the correction is a fit."""

import pytest

from abs_cosim.measure import fitting
from abs_physics.errors import ParameterError
from abs_physics.lugre_steady import braking_mu
from abs_physics.peak import peak
from abs_physics.presets import LUGRE_PRESETS, MAGIC_FORMULA_PRESETS, lugre_params


@pytest.mark.parametrize("preset", [*LUGRE_PRESETS.values(), *MAGIC_FORMULA_PRESETS.values()], ids=lambda p: p.name)
def test_every_preset_cites_its_source(preset):
    assert "Table" in preset.source or "Appendix" in preset.source


def test_table_3_1_as_printed_is_refused_and_absurd():
    values = LUGRE_PRESETS["table-3.1-as-printed"].values
    with pytest.raises(ParameterError, match=r"mu_c = 0\.9 is out of range: allowed \(0, mu_s\] = \(0, 0\.5\]"):
        lugre_params(values).validated()
    _, mu = peak(lambda s, v: braking_mu(s, v, 1.0, lugre_params(values), 2), 20.0)
    assert mu == pytest.approx(9.778, abs=1e-3)  # "mu far above 1"
    assert fitting.rms_against_magic_formula("table-3.1-as-printed") > 5.0


def test_corrected_table_3_1_is_the_least_squares_fit():
    fit = fitting.fit_table_3_1()
    preset = LUGRE_PRESETS["table-3.1-corrected"].values
    assert (preset["mu_c"], preset["mu_s"]) == (0.5, 0.9)
    assert float(f"{fit['sigma0']:.3g}") == preset["sigma0"]
    assert float(f"{fit['sigma1']:.3g}") == preset["sigma1"]
    assert fit["rms"] == pytest.approx(0.0292, abs=1e-4)
    assert fitting.rms_against_magic_formula("table-3.1-corrected") < 0.03
    lugre_params(preset).validated()
