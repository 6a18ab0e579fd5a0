"""Collision statistics (report §6) against Monte Carlo and limits."""

import numpy as np
import pytest

from powderbreak import collisions as co
from powderbreak.hertz import sphere_mass

RHO = 300.0


def problem(n, seed=0):
    rng = np.random.default_rng(seed)
    a = np.geomspace(1e-5, 3e-4, n)
    v = -5.0 * (a / 1e-4) ** 2                      # drift ∝ a², m/s
    N = rng.uniform(0.5, 1.5, n) * 1e8
    ec = 1e-13 * (a[:, None] * a[None, :] / (a[:, None] + a[None, :]) / 5e-5) ** 3
    return a, v, N, ec


def monte_carlo(stats, N, model, ec, samples, rng):
    """Sample collisions (i, j) ∝ N_i N_j K_ij and impact parameters; count fractures of i."""
    rate = stats.collision_rate(N)
    total = rate.sum()
    p = (rate / total).ravel()
    idx = rng.choice(p.size, size=samples, p=p)
    i, j = np.unravel_index(idx, rate.shape)
    s = rng.uniform(size=samples)
    energy = stats.split[i, j] * stats.energy[i, j] * (1 - s)
    if model.sharp:
        broken = energy >= ec[i, j]
    else:
        masses = sphere_mass(stats.radii, RHO)
        prob = np.array([model.probability(np.full((len(N), len(N)), e), stats.radii, masses)[ii, 0]
                         for e, ii in zip(energy, i)])
        broken = rng.uniform(size=samples) < prob
    counts = np.bincount(i[broken], minlength=len(N)).astype(float)
    return total * counts / samples, total * np.sqrt(np.maximum(counts, 1.0)) / samples


@pytest.mark.parametrize("n, samples", [(3, 400000), (50, 400000)])
def test_fracture_rate_against_monte_carlo_threshold(n, samples):
    a, v, N, ec = problem(n)
    stats = co.collision_statistics(a, v, RHO, ec)
    F = stats.fracture_rate(N)
    est, err = monte_carlo(stats, N, co.breakage_model(), ec, samples, np.random.default_rng(1))
    big = F > 0.02 * F.max()
    assert np.all(np.abs(est[big] - F[big]) < 4.5 * err[big] + 1e-12)


def test_fracture_rate_against_monte_carlo_weibull():
    a, v, N, _ = problem(3)
    model = co.breakage_model("weibull", median_energy=3e-12, reference_radius=1e-4,
                              modulus=1.5, size_exponent=2.0)
    stats = co.collision_statistics(a, v, RHO, model=model, quadrature=32)
    F = stats.fracture_rate(N)
    est, err = monte_carlo(stats, N, model, None, 20000, np.random.default_rng(2))
    big = F > 0.02 * F.max()
    assert np.all(np.abs(est[big] - F[big]) < 4.5 * err[big])


def test_limits():
    a, v, N, ec = problem(20)
    collisions = N * (co.collision_kernel(a, v) @ N)
    zero = co.collision_statistics(a, v, RHO, np.zeros_like(ec))
    np.testing.assert_allclose(zero.fracture_rate(N), collisions, rtol=1e-12)   # E_c → 0
    none = co.collision_statistics(a, v, RHO, np.full_like(ec, np.inf))
    assert np.all(none.fracture_rate(N) == 0)                                    # E_c → ∞
    K = co.collision_kernel(a, v)
    assert np.all(np.diag(K) == 0)                       # equal sizes drift together
    C = zero.collision_rate(N)
    np.testing.assert_allclose(C, C.T, rtol=1e-14)       # the pair count seen from either size
    same = co.collision_kernel(a, np.full_like(a, -3.0))
    assert np.all(same == 0)


def test_sharp_inner_integral_is_exact():
    a, v, N, ec = problem(5)
    stats = co.collision_statistics(a, v, RHO, ec)
    received = stats.split * stats.energy
    s = np.linspace(0, 1, 200001)
    i, j = 0, 4
    numeric = np.mean(received[i, j] * (1 - s) >= ec[i, j])
    assert stats.breakage[i, j] == pytest.approx(numeric, abs=2e-5)


def test_split_rules():
    a = np.array([1e-5, 2e-5])
    m = co.mass_split(a, RHO)
    assert m[0, 1] == pytest.approx(1 / 9) and m[0, 1] + m[1, 0] == pytest.approx(1.0)
    assert np.all(co.equal_split(a, RHO) == 0.5)
    np.testing.assert_allclose(co.compliance_split(a, RHO, [1.0, 3.0])[0, 1], 0.25)


def test_bad_inputs():
    from powderbreak.errors import ParameterError
    with pytest.raises(ParameterError, match="needs critical_energy"):
        co.collision_statistics([1e-5, 2e-5], [0.0, -1.0], RHO)
    with pytest.raises(ParameterError, match="unknown parameters"):
        co.breakage_model("weibull", shape=3)
    with pytest.raises(ValueError, match="breakage model = 'weibul'"):
        co.breakage_model("weibul")


@pytest.mark.parametrize("name, kw", [("weibull", dict(median_energy=3e-12, modulus=1.5)),
                                      ("vogel_peukert", dict(f_mat=10.0, x_w_min=1e-4))])
def test_closed_form_inner_integral_matches_quadrature(name, kw):
    a, v, N, _ = problem(30)
    model = co.breakage_model(name, **kw)
    exact = co.collision_statistics(a, v, RHO, model=model).breakage
    numeric = co.collision_statistics(a, v, RHO, model=model, quadrature=400).breakage
    # the Vogel–Peukert integrand has a kink at W_min, which limits the quadrature to ~1e-7
    np.testing.assert_allclose(exact, numeric, atol=1e-6)
    assert exact.max() > 0.01
