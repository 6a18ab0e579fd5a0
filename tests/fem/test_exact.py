"""Exactness and convergence: uniform pressure (σ = −pI) and the Lamé hollow sphere."""

import numpy as np
import pytest
from skfem import Functional

from powderbreak.fem import forms
from powderbreak.fem.hertz_loading import HertzProblem
from powderbreak.fem.meshes import refine_uniformly, sphere_section

NU = 0.3


def uniform(x):
    return np.ones_like(x[0])


@pytest.mark.parametrize("order", [1, 2])
@pytest.mark.parametrize("section, support", [("quarter", "compression"), ("half", "inertia")])
def test_uniform_pressure_is_exact(order, section, support):
    sphere = sphere_section((0.05,), 1.0, section)
    sol = HertzProblem(sphere, NU, order, support).solve_pressure(uniform)
    sr, sz, st, trz = sol.nodal_stress
    # Round-off only: the graded stiffness matrix (element sizes 6e-3 to 9e-2, one pinned
    # translation) amplifies ε ≈ 2e-16 by its condition number, giving errors up to 1e-10.
    for comp in (sr, sz, st):
        np.testing.assert_allclose(comp, -1.0, atol=1e-9)
    np.testing.assert_allclose(trz, 0.0, atol=1e-9)


def _lame_energy_error(sol, inner):
    """Relative energy-norm error against u_ρ = Aρ + B/ρ², external pressure 1 on ρ = 1."""
    lam, mu = forms.lame_from_youngpoisson(1.0, NU)
    C = -1.0 / (1 - inner**3)
    A, B = C / (3 * lam + 2 * mu), C * inner**3 / (4 * mu)

    def exact(x):
        r, z = x
        rho = np.hypot(r, z)
        f = A + B / rho**3
        return f - 3 * B * r**2 / rho**5, f - 3 * B * z**2 / rho**5, f, -6 * B * r * z / rho**5

    def energy(e, r):
        tr = e[0] + e[1] + e[2]
        return (lam * tr**2 + 2 * mu * (e[0]**2 + e[1]**2 + e[2]**2 + 0.5 * e[3]**2)) * 2 * np.pi * r

    @Functional
    def err(w):
        return energy([a - b for a, b in zip(forms.strain(w["u"], w.x[0]), exact(w.x))], w.x[0])

    @Functional
    def ref(w):
        return energy(exact(w.x), w.x[0])

    basis = sol.problem.basis
    uh = basis.interpolate(sol.displacement)
    return np.sqrt(err.assemble(basis, u=uh) / ref.assemble(basis, u=uh))


@pytest.mark.parametrize("order, levels, rate", [(1, 4, 1.0), (2, 3, 2.0)])
def test_lame_hollow_sphere_converges_at_the_optimal_rate(order, levels, rate):
    inner = 0.6
    base = sphere_section((0.3,), 1 - inner, "quarter", elements_per_contact=1, max_size=0.4,
                          wall_elements=2)
    errors = []
    for k in range(levels):
        sphere = refine_uniformly(base, k)
        sol = HertzProblem(sphere, NU, order, "compression").solve_pressure(uniform)
        errors.append(_lame_energy_error(sol, inner))
    observed = np.polyfit(np.log(0.5 ** np.arange(levels)), np.log(errors), 1)[0]
    # energy norm: O(h^p); the polygonal boundary (vertices on the circle) does not spoil it
    assert observed == pytest.approx(rate, abs=0.1)
    assert errors[-1] < (0.012 if order == 1 else 6e-4)


def test_lame_stresses_at_the_walls():
    inner = 0.6
    sphere = refine_uniformly(sphere_section((0.3,), 0.4, "quarter", elements_per_contact=1,
                                             max_size=0.4, wall_elements=2), 2)
    sol = HertzProblem(sphere, NU, 2, "compression").solve_pressure(uniform)
    C = -1.0 / (1 - inner**3)
    phi = np.linspace(0.2, 1.3, 5)
    s_in = sol.inner_surface_stress(phi)
    # at the inner wall σ_ρρ = 0 and σ_θθ = 1.5 C (Lamé)
    np.testing.assert_allclose(s_in.sigma_theta, 1.5 * C, rtol=5e-3)
