"""Sweep results on disk: ``sweep.json`` and ``sweep.csv`` (written complete or not at all).

sweep.json: {"model", "inflow_ratio": [...], "collective_deg": [...], "complete": bool,
             "modes": [{"label", "name", "frequency_per_rev": [...], "real_part_per_rev": [...],
                        "damping_ratio": [...], "real_multiplier": [...], "split_real_part_per_rev": [...]}],
             "critical_inflow_ratio": {label: value or null}, "critical": [{"label", "inflow_ratio",
             "frequency_per_rev", "real_multiplier", "refined", "unstable_from_start",
             "kind": "flutter" | "divergence" | null}],
             "caveats": [{"kind", "quantity", "inflow_ratio", "message"}], "config_toml": "..."}
``caveats`` lists where the numbers are less than they look (``sim.caveats``: a trim or Floquet iteration that did
not converge, a clamp, a table extrapolation, a critical value that could not be refined).
Real parts are Re(s)/Omega (positive = unstable); NaN (mode not found) and absent split branches are null.
sweep.csv: one row per inflow ratio, columns <label>_frequency_per_rev, <label>_real_part_per_rev,
<label>_damping_ratio, <label>_real_multiplier.
"""

from __future__ import annotations

import csv
import io
import json
import math
import numpy as np

from sim.workflows.sweep import SweepResult


def _clean(values) -> list:
    return [None if (isinstance(v, float) and not math.isfinite(v)) else v for v in np.asarray(values).tolist()]


def sweep_to_json(result: SweepResult, config_toml: str) -> str:
    document = {
        "model": result.model,
        "inflow_ratio": _clean(result.inflow_ratio),
        "collective_deg": _clean(np.degrees(result.collective)),
        "complete": result.complete,
        "modes": [
            {
                "label": c.label,
                "name": c.name,
                "frequency_per_rev": _clean(c.frequency_per_rev),
                "real_part_per_rev": _clean(c.real_part_per_rev),
                "damping_ratio": _clean(c.damping_ratio),
                "real_multiplier": [bool(v) for v in c.real_multiplier],
                "split_real_part_per_rev": _clean(c.split_real_part_per_rev),
            }
            for c in result.modes
        ],
        "critical_inflow_ratio": {c.label: c.inflow_ratio for c in result.critical},
        "critical": [
            {
                "label": c.label,
                "inflow_ratio": c.inflow_ratio,
                "frequency_per_rev": c.frequency_per_rev,
                "real_multiplier": c.real_multiplier,
                "refined": c.refined,
                "unstable_from_start": c.unstable_from_start,
                "kind": c.kind,
                "dominant_group": c.dominant_group,
            }
            for c in result.critical
        ],
        "caveats": [c.to_json() for c in result.caveats],
        "config_toml": config_toml,
    }
    return json.dumps(document, indent=1, allow_nan=False)


def sweep_to_csv(result: SweepResult) -> str:
    buffer = io.StringIO()
    writer = csv.writer(buffer, lineterminator="\n")
    header = ["inflow_ratio", "collective_deg"]
    for c in result.modes:
        header += [f"{c.label}_frequency_per_rev", f"{c.label}_real_part_per_rev", f"{c.label}_damping_ratio",
                   f"{c.label}_real_multiplier"]
    writer.writerow(header)
    for k, ratio in enumerate(result.inflow_ratio):
        row = [f"{ratio:.6g}", f"{math.degrees(result.collective[k]):.6g}"]
        for c in result.modes:
            row += [f"{c.frequency_per_rev[k]:.8g}", f"{c.real_part_per_rev[k]:.8g}", f"{c.damping_ratio[k]:.8g}",
                    str(bool(c.real_multiplier[k])).lower()]
        writer.writerow(row)
    return buffer.getvalue()


