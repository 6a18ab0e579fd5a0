"""The report of a compression fit: parameters with their uncertainty, the implied critical
energies, measured against fitted curves, and the parameter-set fragment."""

from __future__ import annotations

import json

import numpy as np

from ..pipeline.stage import Table
from .document import Bullets, FigureBlock, Heading, Paragraph, TableBlock
from .writer import fmt, write_document


def _figure(fit, label=""):
    from ..plotting.figures import mark_synthetic, new_figure, render
    fig, (ax, ax2) = new_figure(ncols=2, width=5.0, height=4.0)
    for k, p in enumerate(fit.particles):           # the points each particle was fitted on
        color = f"C{k % 10}"
        ax.loglog(p.displacement, p.force, "o", ms=3, color=color)
        ax.loglog(p.displacement, p.fitted_force, "-", color=color, lw=1)
    ax.set_xlabel("platen displacement δ (m)")
    ax.set_ylabel("force F (N)")
    ax.set_title("measured (dots) and fitted (lines)", fontsize=9)
    ax2.hist([p.strengths["pressure"] for p in fit.particles], bins=min(10, len(fit.particles)),
             color="C0", alpha=0.7)
    ax2.axvline(fit.strengths["pressure"].mean, color="k", ls="--", label="mean")
    ax2.set_xlabel("peak contact pressure at failure (Pa)")
    ax2.set_ylabel("particles")
    from matplotlib.ticker import MaxNLocator
    ax2.yaxis.set_major_locator(MaxNLocator(integer=True))       # a count of particles
    ax2.legend(fontsize=8)
    mark_synthetic(fig, label)
    return render(fig)["png"]


def _failure_reading(tests) -> str:
    """How the failure points were read: at the peak force; where a curve ends at its peak,
    that is the file's last point (a curve stopped before its particle failed ends there
    too, and its strength would be a lower bound)."""
    curves = [t for t in tests if len(t.force) > 1]
    if not curves:
        return ""
    ends = sum(t.after_peak == 0 for t in curves)
    return (f" Failure is read at each curve's peak force; {ends} of {len(curves)} curves end at "
            "their peak (their last point is taken as the failure; a curve stopped before its "
            "particle failed would end there too, and its strength would be a lower bound)"
            + (f", {len(curves) - ends} drop after it." if ends < len(curves) else "."))


def write_compression_report(fit, tests, source, target, energies=None, criterion="pressure",
                             notes=()):
    """report.html/md, summary.json, fragment.toml, particles.csv and the figure; ``notes``
    (the data file's comment lines, e.g. that it is synthetic) head the report."""
    rows = [("agglomerate modulus E", fit.modulus)]
    if fit.wall is not None:
        rows.append(("wall thickness t/a", fit.wall))
    rows += [(f"failure stress, {c}", e) for c, e in fit.strengths.items()]
    blocks = [Heading(1, "powderbreak: single-particle compression"),
              *(Paragraph(n) for n in notes),
              Paragraph(f"{len(fit.particles)} particles from {source}; ν = {fit.poisson:g}; "
                        f"{fit.mode}. The finite-element model is a sphere between two rigid "
                        "platens (the two-opposite-contacts support, docs/model.md §7); its solid "
                        "limit is Hertz's F = (4/3)E*a^½(δ/2)^{3/2}." + _failure_reading(tests)),
              Heading(2, "Parameters"),
              TableBlock(("parameter", "mean", "error", "standard error", "failure reading",
                          "spread over particles", "unit"),
                         tuple((n, fmt(e.mean), fmt(e.error), fmt(e.standard_error),
                                fmt(e.reading) if e.reading else "–", fmt(e.spread), e.unit)
                               for n, e in rows)),
              Paragraph("The error is the standard error of the mean and, for a failure "
                        "stress, the failure reading's part in quadrature: a particle fails "
                        "within one recorded step of the point it is read at, before or past "
                        "it, a step that curves recorded alike share, so it stays however many "
                        "particles there are (σ of a uniform law over ± the median step).")]
    if energies:
        blocks += [Heading(2, "Critical energy implied"),
                   Paragraph(f"For particles of the tests' median radius "
                             f"{fmt(1e6 * energies['radius'])} µm (a critical energy scales as "
                             "the radius cubed), against an equal one and against the pipe "
                             "wall of the parameter set."),
                   TableBlock(("contact", "Hertz (5.8) (J)", "finite-element corrected (J)"),
                              (("two particles", fmt(energies["hertz_pair"]),
                                fmt(energies["fem_pair"])),
                               ("particle and wall", fmt(energies["hertz_wall"]),
                                fmt(energies["fem_wall"]))))]
        if energies.get("fem_note"):
            blocks.append(Paragraph(energies["fem_note"]))
    if fit.warnings:
        blocks.append(Bullets(tuple(f"Warning: {w}" for w in fit.warnings)))
    blocks += [Heading(2, "Parameter-set fragment"), Paragraph("fragment.toml:"),
               Paragraph(fit.fragment(criterion)),
               FigureBlock("compression_fit.png", "Force against platen displacement, measured "
                           "and fitted per particle; the failure pressures over the particles."),
               Paragraph("Per particle: particles.csv.")]
    label = " ".join(notes)
    stamp = ({"data": ["SYNTHETIC"] * len(fit.particles)} if "synthetic" in label.lower()
             else {})
    table = Table({**stamp, "particle": [p.name for p in fit.particles],
                   "radius": [p.radius for p in fit.particles],
                   "modulus": [p.modulus for p in fit.particles],
                   "modulus_error": [p.modulus_error for p in fit.particles],
                   "wall": [p.wall for p in fit.particles],
                   "wall_error": [p.wall_error for p in fit.particles],
                   "correlation": [p.correlation for p in fit.particles],
                   "failure_displacement_ratio": [p.failure_ratio for p in fit.particles],
                   **{f"strength_{c}": [p.strengths[c] for p in fit.particles]
                      for c in fit.strengths},
                   **{f"strength_error_{c}": [p.strength_errors[c] for p in fit.particles]
                      for c in fit.strengths},
                   "rms_log_residual": [p.residual for p in fit.particles]},
                  {"radius": "m", "modulus": "Pa", "modulus_error": "Pa",
                   **{f"strength{kind}_{c}": "Pa" for c in fit.strengths
                      for kind in ("", "_error")}})
    summary = {"source": str(source), "notes": list(notes), "mode": fit.mode,
               "poisson": fit.poisson,
               "particles": len(fit.particles),
               "parameters": {n: {"mean": e.mean, "error": e.error,
                                  "standard_error": e.standard_error,
                                  "failure_reading": e.reading, "spread": e.spread,
                                  "unit": e.unit} for n, e in rows},
               "critical_energy": None if not energies else
               {k: v for k, v in energies.items() if k not in ("material", "structure")},
               "warnings": list(fit.warnings), "figures": ["compression_fit.png"]}
    return write_document(target, "powderbreak: compression", blocks, summary,
                          {"compression_fit.png": _figure(fit, label),
                           "fragment.toml": ("".join(f"# {n}\n" for n in notes)
                                             + fit.fragment(criterion)).encode()},
                          {"particles.csv": table})
