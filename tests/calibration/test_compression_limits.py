"""Compression curves at the edges of the model: a Reissner shell's curve through the
command, a shell pressed past its inversion, and the points a known wall holds (the rest of
the fit: test_compression_fit.py)."""

import warnings

import numpy as np
import pytest

from powderbreak.calibration import compression as cc
from powderbreak.calibration import synthetic
from powderbreak.cli import main
from powderbreak.errors import ValidityWarning

E, NU = 1e7, 0.3


def test_a_thin_shell_curve_runs_the_command_to_its_report(tmp_path, cache, capsys):
    """A Reissner shell's curve (t/a = 0.05, F = 4Et²w/(a√(3(1 − ν²)))) fitted with its wall
    known: the command completes and writes its report even where the corrected critical
    energy meets its limits (said in the report, never an abort)."""
    a = 100e-6
    d = np.geomspace(1e-3, 0.05, 10) * a
    F = 4 * E * (0.05 * a) ** 2 * (d / 2) / (a * np.sqrt(3 * (1 - NU**2)))
    lines = ["particle,diameter_um,displacement_um,force_mN"]
    lines += [f"s1,{2e6 * a:.4f},{1e6 * x:.6f},{1e3 * f:.8g}" for x, f in zip(d, F)]
    path = tmp_path / "shell.csv"
    path.write_text("\n".join(lines) + "\n")
    out = tmp_path / "shell_report"
    assert main(["compression", str(path), "--wall", "0.05", "--out", str(out),
                 "--cache-dir", str(cache)]) == 0
    assert (out / "report.html").is_file() and (out / "fragment.toml").is_file()


def test_a_shell_pressed_past_its_inversion_is_said_so(table):
    """A thin shell (t/a = 0.05) loaded to 20 % strain turns inward (its contact becomes a
    ring, recorded per wall in the table, δ/a ≈ 0.07 at t/a = 0.05): the fit says which
    points lie beyond, naming the particle; a solid sphere's curve never turns inward."""
    assert 0.03 < table.inversion_displacement(0.05) < 0.15
    assert table.inversion_displacement(1.0) == np.inf
    tests = synthetic.compression_tests(E, 0.05, NU, particles=1, noise=0.01, seed=3,
                                        strain=(5e-4, 0.2), points=12)
    with pytest.warns(ValidityWarning) as record:
        cc.identify(tests, NU, table=table, wall=0.05)
    text = " ".join(str(w.message) for w in record)
    assert f"particle '{tests[0].name}'" in text and "turned inward" in text
    solid = synthetic.compression_tests(E, 1.0, NU, particles=1, noise=0.01, seed=3,
                                        strain=(5e-4, 0.3), points=12)
    with warnings.catch_warnings(record=True) as record:
        warnings.simplefilter("always")
        cc.identify(solid, NU, table=table, wall=1.0)
    assert not any("turned inward" in str(w.message) for w in record)


def test_the_points_a_known_wall_holds_are_kept(table):
    """With t/a given, a point is dropped only beyond that wall's curve: a table whose
    thinnest wall ends at δ/a = 0.1 keeps a solid sphere's points up to 0.3."""
    import dataclasses
    d = np.asarray(table.displacements)
    force = table.force.copy()
    force[0, d > 0.1] = np.nan
    short = dataclasses.replace(table, force=force)
    assert short.max_displacement(0.05) <= 0.1 and short.max_displacement(1.0) == 0.3
    solid = synthetic.compression_tests(E, 1.0, NU, particles=1, noise=0.01, seed=3,
                                        strain=(5e-4, 0.3), points=12)
    with warnings.catch_warnings(record=True) as record:
        warnings.simplefilter("always")
        fit = cc.identify(solid, NU, table=short, wall=1.0)
    assert not any("dropped" in str(w.message) for w in record)
    assert fit.modulus.mean == pytest.approx(E, rel=0.01)
