"""The lambda* tables a model-based controller FMU ships, so that it runs without numpy (issue 12, item 6).

PIController and SlidingModeController look lambda*(v) up in a table of their own steady LuGre curve
(``abs_physics.lugre_steady.peak_table``). Computing one takes numpy; the build computes the table of every
preset (the parameters at their start values, as the slave applies a preset) and writes them to
resources/peak-tables.json, which the model file registers when it loads. Other values are computed as
before where numpy is installed.
"""

from __future__ import annotations

import json

from abs_physics.lugre_steady import PEAK_TABLES_FILE
from abs_physics.presets import apply_preset


def peak_tables_file(slave_class) -> dict[str, bytes]:
    """{PEAK_TABLES_FILE: JSON of every preset's table}, for the builder to add under resources/."""
    starts = {v.name: v.start for v in slave_class.VARIABLES if v.kind == "parameter"}
    presets, default = slave_class.PRESETS, slave_class.DEFAULT_PRESET
    tables = {}
    for name in presets:
        model = slave_class.PHYSICS.from_values(apply_preset(dict(starts, preset=name), presets, default))
        tables[model.table.key] = model.table.columns()
    return {PEAK_TABLES_FILE: json.dumps(tables, sort_keys=True).encode()}
