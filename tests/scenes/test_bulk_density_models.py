"""The bulk-density stage with each packing model and with the cohesion correction, on one
light line scene: the bounds and trends of the whole chain (docs/model.md §8).

- every packing fraction lies inside its model's bounds: above the loosest monosized packing
  and below the densest (Furnas: 1 − (1 − φ0)², the binary optimum of a large size ratio);
- de Larrard's compressible packing of a spread distribution packs at least as densely as one
  of its classes alone, β K/(1 + K);
- cohesion (Bond number > 1 for the fines) only loosens: the packing with it is lower, and the
  bulk density is the packing fraction times the particle density;
- breakage only densifies (fragments fill gaps, occluded air is released): the bulk density
  never falls along the line, whatever the model.
"""

import numpy as np
import pytest

from powderbreak.pipeline import run_scene
from powderbreak.scenes import parse_scene
from scene_texts import light_line

LINE = light_line("bulk_models", extra="[bulk_density]\n")


def _run(tmp_path, **options):
    text = LINE + "".join(f"{k} = {str(v).lower() if isinstance(v, bool) else repr(v)}\n"
                          for k, v in options.items()).replace("'", '"')
    run = run_scene(parse_scene(text), progress=False)
    table = run.results["bulk_density"].tables["bulk_density"].columns
    return (np.asarray(table["packing_fraction"]), np.asarray(table["particle_density"]),
            np.asarray(table["bulk_density"]))


@pytest.mark.parametrize("model", ["linear", "de_larrard", "ouchiyama_tanaka"])
def test_each_packing_model_stays_in_bounds_and_breakage_densifies(tmp_path, model):
    phi, rho_p, rho_b = _run(tmp_path, packing_model=model)
    phi0, beta, k = 0.30, 0.64, 4.1
    loosest = phi0 if model != "de_larrard" else beta * k / (1 + k)
    densest = 1 - (1 - (phi0 if model != "de_larrard" else beta)) ** 2
    assert np.all(phi >= loosest - 1e-9) and np.all(phi <= densest + 1e-9)
    np.testing.assert_allclose(rho_b, phi * rho_p, rtol=1e-12)
    assert np.all(np.diff(rho_b) >= -1e-9 * rho_b[0])
    assert rho_b[-1] > rho_b[0]


def test_cohesion_only_loosens(tmp_path):
    phi, rho_p, rho_b = _run(tmp_path, packing_model="de_larrard")
    phi_c, rho_p_c, rho_b_c = _run(tmp_path, packing_model="de_larrard", cohesion=True)
    np.testing.assert_allclose(rho_p_c, rho_p, rtol=1e-12)      # the particles are the same
    assert np.all(phi_c < phi)
    np.testing.assert_allclose(rho_b_c, phi_c * rho_p_c, rtol=1e-12)
