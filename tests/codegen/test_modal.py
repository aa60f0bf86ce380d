"""The elastic modes' frequencies of a model (codegen/modal.py), against limits with known
answers: the slider-crank's pinned-pinned rod (r_k = k**2, Beale & Lee 1996 eq. 22 and
26), the Fig. 8 four-bar's follower (sqrt(S3 / (M R3**3)), mechanisms/four_bar_2flex.py),
and the pickled card's text evaluated without SymPy."""
import functools
import math
import pickle

import pytest

from flexmech_auto.catalog import catalog_entry, model_name
from flexmech_auto.codegen.modal import ModalFrequencies, modal_frequencies
from flexmech_auto.eom import derive_eom


@functools.lru_cache(maxsize=None)
def _modal(name):
    entry = catalog_entry(name)
    mech = entry.build(**entry.kwargs)
    return modal_frequencies(derive_eom(mech)), mech.defaults


@pytest.mark.parametrize("n_modes", [1, 2])
def test_slider_crank_rod_modes_turn_at_k_squared_over_V(n_modes):
    modal, values = _modal(model_name("slider_crank", n_modes))
    # r_k = k**2 whatever the other parameters (the rigid motion is frozen, no axial load)
    for v in (values, {**values, "M": 9.2, "R1": 0.2, "F": -0.03, "V": 0.37}):
        assert modal.rates(v) == pytest.approx([k * k for k in range(1, n_modes + 1)], rel=1e-12)


def test_four_bar_follower_mode_turns_at_sqrt_s3_over_m_r3_cubed():
    modal, values = _modal("four_bar_2flex")
    for S3 in (1.0, 3.0, 1e4):
        v = {**values, "S3": S3}
        follower = math.sqrt(S3 / (v["M"] * v["R3"] ** 3))
        assert modal.rates(v) == pytest.approx(sorted([1.0, follower]), rel=1e-12)


def test_modal_text_survives_the_card_and_needs_no_sympy():
    modal, values = _modal("four_bar_2flex")
    back = pickle.loads(pickle.dumps(modal))
    assert all(isinstance(e, str) for row in back.mass + back.stiffness for e in row)
    assert back.rates(values) == modal.rates(values)
    # a parameter missing (S3), or a buckled link: no rate, no error
    assert back.rates({"V": 1.0}) == ()
    assert ModalFrequencies((("1",),), (("-1",),)).rates({}) == ()
