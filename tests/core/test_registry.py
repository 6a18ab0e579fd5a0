"""Registered model specs: every parameters class is the table of its defaults and ranges, and
a model is built by name with its parameters validated against them."""

import dataclasses

import numpy as np
import pytest

from powderbreak import collisions as co
from powderbreak import population as pb
from powderbreak import psd
from powderbreak.errors import ParameterError
from powderbreak.registry import ModelSpec, check_parameters, parameter

REGISTRIES = (co.BREAKAGE_MODELS, pb.FRAGMENTS, psd.DISTRIBUTIONS)
SPECS = [spec for r in REGISTRIES for spec in r.values()]


@pytest.mark.parametrize("spec", SPECS, ids=[s.name for s in SPECS])
def test_every_spec_is_frozen_and_its_defaults_lie_in_their_ranges(spec):
    assert isinstance(spec, ModelSpec) and spec.source
    with pytest.raises(dataclasses.FrozenInstanceError):
        spec.name = "other"
    p = spec.make_parameters()                     # the defaults pass their own validation
    for f in dataclasses.fields(p):
        assert getattr(p, f.name) == f.default
        lo, hi = f.metadata["lower"], f.metadata["upper"]
        if isinstance(f.default, str):
            continue
        assert lo is not None and hi is not None, f"{spec.name}.{f.name} has an open range"
        assert lo <= f.default <= hi


@pytest.mark.parametrize("spec", SPECS, ids=[s.name for s in SPECS])
def test_values_beyond_the_declared_range_are_refused_naming_field_and_range(spec):
    cls = spec.parameters
    for f in dataclasses.fields(cls):
        m = f.metadata
        if isinstance(f.default, str):
            continue
        for bound, open_, step in ((m["lower"], m["lower_open"], -1), (m["upper"], m["upper_open"], 1)):
            outside = bound if open_ else bound + step * max(abs(bound), 1.0) * 1e-6
            with pytest.raises(ParameterError, match=rf"{cls.__name__}\.{f.name} = .*allowed range"):
                spec.make_parameters(**{f.name: outside})
    with pytest.raises(ParameterError, match=rf"{spec.kind} '{spec.name}': unknown parameters"):
        spec.make_parameters(no_such_parameter=1.0)


def test_a_weibull_modulus_of_either_sign_is_not_silently_accepted():
    # no silent abs(): a negative or zero modulus is an error, not the positive one
    for m in (-3.0, 0.0):
        with pytest.raises(ParameterError, match="WeibullParameters.modulus"):
            co.breakage_model("weibull", modulus=m)


def test_check_parameters_reads_the_declared_range():
    @dataclasses.dataclass(frozen=True)
    class P:
        x: float = parameter(1.0, lower=0.0, upper=2.0, upper_open=True)

        def __post_init__(self):
            check_parameters(self)

    assert P(0.0).x == 0.0                                  # closed at the lower end
    with pytest.raises(ParameterError, match=r"P\.x = 2: allowed range \[0, 2\)"):
        P(2.0)
    with pytest.raises(ParameterError, match=r"P\.x = nan"):
        P(float("nan"))


def test_fragment_functions_are_their_specs_with_the_spec_defaults():
    z = np.linspace(0.0, 1.0, 11)
    for built, named in ((pb.diemer_olson(), pb.fragment_distribution("diemer_olson")),
                         (pb.austin(), pb.fragment_distribution("austin")),
                         (pb.binary_uniform(), pb.fragment_distribution())):
        assert built.name == named.name and built.number == named.number
        np.testing.assert_array_equal(built.cumulative(z), named.cumulative(z))
    # Austin's number of fragments at the defaults φ = 0.5, γ = 1.5, β = 3: φγ/(γ−1) + (1−φ)β/(β−1)
    assert pb.austin().number == pytest.approx(0.5 * 3.0 + 0.5 * 1.5, rel=1e-15)
    with pytest.raises(ParameterError, match="AustinParameters.gamma"):
        pb.austin(gamma=0.8)              # γ ≤ 1: infinitely many fragments


def test_named_distribution_is_the_function():
    a = np.geomspace(5e-6, 5e-4, 21)
    np.testing.assert_array_equal(psd.volume_fractions("lognormal", a, median_diameter=1e-4),
                                  psd.lognormal_volume(a, 1e-4, 1.6))
    np.testing.assert_array_equal(psd.volume_fractions("rosin_rammler", a),
                                  psd.rosin_rammler_volume(a, 2.5e-4, 2.5))
