"""Stage options of model parameters follow from the registered specs: names, defaults and
ranges are the spec's, and a new registration brings its options along."""

import dataclasses

import pytest

from powderbreak import collisions as co
from powderbreak import population as pb
from powderbreak import psd
from powderbreak.registry import ModelSpec, Registry, check_parameters, parameter
from powderbreak.stages import STAGES
from powderbreak.stages._options import model_parameters, with_model_options

OFFERED = (("fracture_rate", co.BREAKAGE_MODELS), ("psd_evolution", pb.FRAGMENTS),
           ("inlet_psd", psd.DISTRIBUTIONS))


@pytest.mark.parametrize("stage, registry", OFFERED, ids=[o[0] for o in OFFERED])
def test_option_defaults_and_ranges_are_the_specs(stage, registry):
    options = {f.name: f for f in STAGES[stage].option_fields()}
    for spec in registry.values():
        for f in dataclasses.fields(spec.parameters):
            o = options[spec.option_prefix + f.name]
            assert o.default == f.default
            for key in ("lower", "upper", "lower_open", "upper_open", "unit", "file"):
                assert o.metadata[key] == f.metadata[key], (spec.name, f.name, key)
        # the options read back as the spec's parameters
        assert model_parameters(spec, STAGES[stage].options()) == spec.make_parameters()


def test_vogel_peukert_has_one_default():
    # the built-in scenes set f_Mat = 10 kg/(J m), the spec's default: one value, not two
    assert co.VogelPeukertParameters().f_mat == 10.0
    assert STAGES["fracture_rate"].options().vp_f_mat == co.VogelPeukertParameters().f_mat


@dataclasses.dataclass(frozen=True)
class _Base:
    choice: str = "a"


@dataclasses.dataclass(frozen=True)
class _Params:
    rate: float = parameter(2.0, lower=0.0, lower_open=True, upper=5.0, unit="1/s", doc="rate")

    def __post_init__(self):
        check_parameters(self)


def test_one_registration_brings_its_options_and_a_clash_is_an_error():
    reg = Registry("toy model")
    reg.add(ModelSpec(name="a", parameters=_Params, source="test", option_prefix="a_"))
    cls = with_model_options(_Base, reg, "ToyOptions", __name__)
    (f,) = [f for f in dataclasses.fields(cls) if f.name == "a_rate"]
    assert f.default == 2.0 and f.metadata["upper"] == 5.0 and f.metadata["unit"] == "1/s"
    assert model_parameters(reg["a"], cls(a_rate=3.0)) == _Params(3.0)
    with pytest.raises(dataclasses.FrozenInstanceError):
        cls().a_rate = 1.0
    reg.add(ModelSpec(name="b", parameters=_Params, source="test", option_prefix="a_"))
    with pytest.raises(ValueError, match="option 'a_rate' is taken"):
        with_model_options(_Base, reg, "ToyOptions", __name__)


def test_fit_bounds_lie_inside_the_options_allowed_ranges():
    from powderbreak.calibration.campaign import FITTABLE
    for p in FITTABLE.values():
        (f,) = [f for f in STAGES[p.stage].option_fields() if f.name == p.option]
        lo, hi = p.bounds
        m = f.metadata
        assert (lo > m["lower"] if m["lower_open"] else lo >= m["lower"]), p.name
        assert (hi < m["upper"] if m["upper_open"] else hi <= m["upper"]), p.name
