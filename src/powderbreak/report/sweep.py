"""A sweep's table and figures, as the scene report and ``powderbreak sweep`` write them."""

from __future__ import annotations

import csv
import os
from pathlib import Path

from .tables import CSV_ENCODING, csv_cell


def sweep_units(result) -> dict:
    """output → its unit, from the first row that has it ("" when none ran)."""
    return {o: next((r.get(f"{o} unit") for r in result.rows if f"{o} unit" in r), "")
            for o in result.outputs}


def write_sweep_table(result, path) -> Path:
    """One CSV row per variant of a :class:`~powderbreak.studies.sweep.SweepResult`: inputs,
    outputs (unit in the header), error; written atomically."""
    path = Path(path)
    path.parent.mkdir(parents=True, exist_ok=True)
    units = sweep_units(result)
    header = ["variant", *result.keys, *(f"{o} ({units[o]})" if units[o] else o
                                         for o in result.outputs), "error"]
    tmp = path.with_name(f".{path.name}.tmp")
    with open(tmp, "w", newline="", encoding=CSV_ENCODING) as fh:
        w = csv.writer(fh)
        w.writerow(header)
        for r in result.rows:
            w.writerow([r["variant"], *(r[k] for k in result.keys),
                        *(csv_cell(r.get(o, "")) for o in result.outputs), r["error"]])
    os.replace(tmp, path)
    return path


def plot_sweep(result, output: str, path, formats=("png",)) -> list:
    """The output against the first swept key, one line per combination of the others,
    written at ``path`` (its stem) in each of ``formats``; returns the files."""
    from ..plotting.figures import new_figure, save
    key, others = result.keys[0], result.keys[1:]
    fig, ax = new_figure(width=6.0, height=4.0)
    groups = {}
    for r in result.rows:
        if not r["error"]:
            groups.setdefault(tuple(r[k] for k in others), []).append((r[key], r[output]))
    for label, pts in groups.items():
        pts.sort()
        ax.plot(*zip(*pts), "o-", label=", ".join(f"{k}={v}" for k, v in zip(others, label)) or None)
    unit = sweep_units(result)[output]
    ax.set_xlabel(key)
    ax.set_ylabel(f"{output} ({unit})" if unit and unit != "–" else output)
    if others:
        ax.legend(fontsize=7)
    return save(fig, path, formats)
