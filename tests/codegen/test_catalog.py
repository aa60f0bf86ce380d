"""The catalog of models: its named entries and NAME_Nmode, a model with N bending modes
(derived on demand, never written to auto_models/)."""
import pytest

from flexmech_auto.catalog import CATALOG, catalog_entry, model_name


def test_slider_crank_with_three_modes_is_derived_from_the_one_mode_entry():
    entry = catalog_entry("slider_crank_3mode")
    assert entry.kwargs == {"n_modes": 3, "kinematics": "simplified"} and entry.spec.name == "slider_crank_3mode"
    assert entry.recipe.endswith("slider_crank(n_modes=3, kinematics='simplified')")
    assert "slider_crank_3mode" not in CATALOG          # auto_models/ keeps the paper's models
    assert catalog_entry("slider_crank_2mode") is CATALOG["slider_crank_2mode"]
    assert catalog_entry("four_bar_cw_2mode").kwargs == {"n_modes": 2, "direction": -1, "branch": "open",
                                                         "kinematics": "simplified"}


def test_slider_crank_exact_kinematics_is_derived_with_any_number_of_modes():
    assert catalog_entry("slider_crank_exact").kwargs == {"n_modes": 1, "kinematics": "exact"}
    assert catalog_entry("slider_crank_3mode_exact").kwargs == {"n_modes": 3, "kinematics": "exact"}
    assert model_name("slider_crank", 2, "exact") == "slider_crank_2mode_exact"
    assert model_name("slider_crank_2mode_exact", 1) == "slider_crank_exact"
    assert model_name("slider_crank_exact", None, "simplified") == "slider_crank"
    with pytest.raises(ValueError, match="kinematics must be one of"):
        model_name("slider_crank", None, "full")


def test_model_name_adds_or_drops_the_modes_suffix():
    assert model_name("slider_crank", None) == "slider_crank"
    assert model_name("slider_crank", 3) == "slider_crank_3mode"
    assert model_name("slider_crank_2mode", 1) == "slider_crank"
    assert model_name("four_bar", 2) == "four_bar_2mode"


@pytest.mark.parametrize("name, words", [
    ("slider_crank_0mode", ["unknown model", "NAME_Nmode"]),
    ("steam_engine_2mode", ["unknown model", "slider_crank"]),
    ("slider_crank_9mode", ["between 1 and 6", "9"]),
])
def test_unknown_model_or_mode_count_is_refused_by_name(name, words):
    with pytest.raises(ValueError) as err:
        catalog_entry(name)
    assert all(w in str(err.value) for w in words)


@pytest.mark.parametrize("n", [0, 7, 1.5, True])
def test_a_number_of_modes_outside_1_to_6_is_refused(n):
    with pytest.raises(ValueError, match="between 1 and 6"):
        model_name("slider_crank", n)
