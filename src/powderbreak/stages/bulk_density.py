"""Stage ``bulk_density``: packing of the size distribution and the bulk density along the
line, with the occluded air released by broken particles (docs/model.md §8)."""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np

from .. import packing as pk
from ..pipeline.stage import Check, FigureSpec, Quantity, Stage, StageResult, Table, option
from ..pipeline.questions import BULK_DENSITY
from ._registry import STAGES


@dataclass(frozen=True)
class BulkDensityOptions:
    """The modelling choices of the stage; what the powder is (its densities and packing
    parameters) is the parameter set's ``powder`` group (docs/model.md §8)."""

    packing_model: str = option("linear", choices=tuple(pk.PACKING_MODELS),
                                doc="linear (Yu, Zou & Standish; keeps the Furnas bounds), "
                                    "ouchiyama_tanaka (warned where it breaks them), "
                                    "de_larrard; their parameters are powder fields")
    cohesion: bool = option(False, doc="apply the Bond-number porosity correction for fines "
                                       "(powder.cohesion_m, powder.cohesion_n)")


#: options of this stage up to version 2, now fields of the powder: a scene that still sets
#: one is told where it went
MOVED_OPTIONS = {name: f"parameters.powder.{name}" for name in (
    "solid_density", "occluded_air", "monosized_packing", "residual_packing", "compaction_index",
    "cohesion_m", "cohesion_n")}


def _phi(o, powder, diameters, number):
    model = pk.PACKING_MODELS[o.packing_model]
    phi = pk.packing_fraction(o.packing_model, diameters, number, **model.parameters(powder))
    if o.cohesion:
        vol = number * diameters**3
        bo = float(np.sum(vol * pk.bond_number(diameters, powder.solid_density)) / vol.sum())
        phi = 1.0 - float(pk.cohesive_porosity(1.0 - phi, bo, powder.cohesion_m,
                                               powder.cohesion_n))
    return phi


def compute(ctx, state=None):
    """(packing fraction, particle density (kg/m³), bulk density (kg/m³)) at the inlet and
    after each segment of the population balance (``state``, default the stage input)."""
    o, powder = ctx.options, ctx.params.powder
    state = ctx.inputs["psd_evolution"] if state is None else state
    d = 2 * ctx.radii
    phi = np.array([_phi(o, powder, d, n) for n in state.number])
    rho_p = pk.particle_density(powder.solid_density, powder.occluded_air,
                                state.released_air_fraction())
    return phi, rho_p, phi * rho_p


def run(ctx) -> StageResult:
    powder = ctx.params.powder
    state = ctx.inputs["psd_evolution"]
    phi, rho_p, rho_b = compute(ctx)
    res = StageResult(outputs={"bulk_density": rho_b})
    q = res.quantities
    q["inlet_bulk_density"] = Quantity(float(rho_b[0]), "kg/m³", "bulk density at the inlet")
    q["outlet_bulk_density"] = Quantity(float(rho_b[-1]), "kg/m³", "bulk density at the outlet")
    q["bulk_density_change"] = Quantity(float(rho_b[-1] - rho_b[0]), "kg/m³", "outlet − inlet")
    q["bulk_density_change_percent"] = Quantity(float(100 * (rho_b[-1] / rho_b[0] - 1)), "%",
                                                "relative change")
    q["packing_change_percent"] = Quantity(float(100 * (phi[-1] / phi[0] - 1)), "%",
                                           "of which from the packing fraction")
    res.tables["bulk_density"] = Table({"segment": list(state.labels), "packing_fraction": phi,
                                        "particle_density": rho_p, "bulk_density": rho_b},
                                       {"particle_density": "kg/m³", "bulk_density": "kg/m³"},
                                       "packing fraction, particle density and bulk density")
    # Oracle: with nothing broken the particle density is 1/(1/ρ_s + v_oa) (docs/model.md §8).
    res.checks.append(Check("ρ_p,0 = 1/(1/ρ_s + v_oa)",
                            abs(rho_p[0] * (1 / powder.solid_density + powder.occluded_air) - 1)
                            if state.broken_fraction()[0] == 0 else 0.0, 1e-12))
    from ..psd import mean_diameters
    d_in, d_out = (mean_diameters(ctx.radii, state.number[i])[0] for i in (0, -1))
    res.answer(BULK_DENSITY, (
        f"D[4,3] goes from {d_in * 1e6:.4g} to {d_out * 1e6:.4g} µm ({100 * (d_out / d_in - 1):+.3g} %) "
        f"and {100 * state.broken_fraction()[-1]:.3g} % of the volume breaks, releasing "
        f"{100 * state.released_air_fraction()[-1]:.3g} % of the occluded air; the bulk density "
        f"goes from {rho_b[0]:.4g} to {rho_b[-1]:.4g} kg/m³, {rho_b[-1] - rho_b[0]:+.3g} kg/m³ "
        f"({100 * (rho_b[-1] / rho_b[0] - 1):+.3g} %), of which packing "
        f"{100 * (phi[-1] / phi[0] - 1):+.3g} % and the occluded air released "
        f"{100 * (rho_p[-1] / rho_p[0] - 1):+.3g} %."))
    res.notes.append(f"Bulk density {rho_b[0]:.4g} → {rho_b[-1]:.4g} kg/m³ "
                     f"({100 * (rho_b[-1] / rho_b[0] - 1):+.3g} %): packing "
                     f"{100 * (phi[-1] / phi[0] - 1):+.3g} %, particle density (occluded air "
                     f"released) {100 * (rho_p[-1] / rho_p[0] - 1):+.3g} %.")
    return res


def figures(result, ctx):
    from ..plotting.figures import new_figure
    state = ctx.inputs["psd_evolution"]
    rho = result.outputs["bulk_density"]
    fig, ax = new_figure(right_axis=True, margins={"bottom": 1.1})
    rho = np.asarray(rho, float)
    ax.plot(range(len(rho)), rho - rho[0], "o-")
    ax.set_xticks(range(len(rho)), state.labels, rotation=45, ha="right", fontsize=7)
    ax.set_ylabel("bulk density − inlet (kg/m³)")
    ax.set_title(f"inlet {rho[0]:.1f} kg/m³, outlet {rho[-1]:.1f} kg/m³ "
                 f"({100 * (rho[-1] / rho[0] - 1):+.2f} %)", fontsize=9)
    # a percent scale beside the absolute one
    sec = ax.secondary_yaxis("right", functions=(lambda d: 100 * d / rho[0],
                                                 lambda pct: pct * rho[0] / 100))
    sec.set_ylabel("change (%)")
    return [FigureSpec("bulk_density", "Bulk density along the line, as the rise over the "
                       "inlet value (left axis, kg/m³; right axis, %): it rises where bends "
                       "break particles and stays level along straight runs.", fig)]


STAGES.register("bulk_density", Stage(
    name="bulk_density", description="bulk density along the line", run=run, figures=figures,
    figure_names=("bulk_density",), answers=(BULK_DENSITY,),
    quantities=('inlet_bulk_density', 'outlet_bulk_density', 'bulk_density_change',
                'bulk_density_change_percent', 'packing_change_percent'),
    reads=("powder",),
    requires=("psd_evolution",), provides=("bulk_density",), options=BulkDensityOptions,
    moved_options=MOVED_OPTIONS,
    version="2",
    references=("Yu, Zou & Standish, Ind. Eng. Chem. Res. 35 (1996) 3730 (linear packing)",
                "Furnas, Ind. Eng. Chem. 23 (1931) 1052",
                "Ouchiyama & Tanaka, Ind. Eng. Chem. Fundam. 23 (1984) 490",
                "de Larrard, Concrete Mixture Proportioning, E & FN Spon (1999)",
                "Yu, Bridgwater & Burbidge / Yu et al., Powder Technol. 130 (2003) 70")))
