"""The Python API (`import flexmech_auto as fm`): the same curves and maps as the
command, results in memory when ``out=None``, back from disk with `fm.load_curve`, and
figures on a matplotlib Axes."""
import matplotlib

matplotlib.use("Agg")

import pytest  # noqa: E402

import flexmech_auto as fm  # noqa: E402


@pytest.mark.parametrize("call, words", [
    (lambda: fm.curve("slider_crank", R1=1.5), ["R1", "(0, 1)"]),
    (lambda: fm.curve("slider_crank", R1=0.04, V=0.5), ["V", "V_min"]),
    (lambda: fm.curve("slider_crank", R1=0.04, modes=0), ["modes", "between 1 and 6"]),
    (lambda: fm.boundaries("slider_crank", R1=0.04), ["R1", "range"]),
    (lambda: fm.boundaries("slider_crank", R1=(0.01, 0.25), seed_R1=[0.3]), ["seed_R1", "0.01..0.25"]),
    (lambda: fm.boundaries("slider_crank", R1=(0.01, 0.25), sweep=-0.01), ["step", "> 0"]),
])
def test_api_refuses_bad_input_before_auto_runs_naming_the_parameter(call, words):
    with pytest.raises(ValueError) as err:
        call()
    assert all(w in str(err.value) for w in words), str(err.value)


@pytest.mark.auto
def test_slider_crank_curve_in_memory_matches_the_curve_on_disk(auto_install, tmp_path):
    kwargs = dict(R1=0.04, M=2, mu1=0.085, V_min=0.7, V_max=0.9, auto_dir=auto_install.root)
    mem = fm.curve("slider_crank", **kwargs)
    assert mem.out is None and mem.data.raw == {}
    disk = fm.curve("slider_crank", out=tmp_path / "c", **kwargs)
    back = fm.load_curve(tmp_path / "c")
    # the jump of paper section 4.1.1, R1 = 0.04: V = 0.8034 (1e-3 relative)
    assert mem.events[0].type == "LP" and abs(mem.events[0].V - 0.8034) / 0.8034 < 1e-3
    assert [(e.type, e.V) for e in mem.events] == [(e.type, e.V) for e in disk.events] \
        == [(e.type, e.V) for e in back.events]
    assert back.parameters["R1"] == 0.04 and len(back.V) == len(disk.V)
    ax = back.plot()
    ax = disk.plot(ax=ax, label="again")
    labels = [line.get_label() for line in ax.get_lines()]
    assert labels.count("LP: fold (jump)") == 1 and "again" in labels


@pytest.mark.auto
def test_slider_crank_boundary_map_of_two_seed_curves_in_memory(auto_install):
    b = fm.boundaries("slider_crank", M=2, mu1=0.085, R1=(0.03, 0.06), seed_R1=[0.04, 0.05], V_min=0.7, V_max=0.9,
                      fill=False, workers=2, auto_dir=auto_install.root)
    assert b.seeds == (0.04, 0.05) and b.fills == () and b.out is None
    assert "LP" in [l.type for l in b.loci] and len(b.curves) == 2
    # the jump zone between the two folds of the locus, followed over the whole range
    assert any(band.kind == "jump" and band.p[0] <= 0.035 and band.p[-1] >= 0.055 for band in b.bands)
    assert b.parameter == "R1" and b.plot().get_ylabel() == "crank length over rod length, R1 = a / L"
