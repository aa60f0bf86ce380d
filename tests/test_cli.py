"""The `flexmech` command: bad input is refused before AUTO runs, naming the parameter and
its valid range; a curve writes its files."""
import json

import pytest

from flexmech_auto.cli import main


@pytest.mark.parametrize("setting, words", [
    ("R1=1.2", ["R1", "(0, 1)"]),          # a crank as long as the rod cannot turn
    ("R1=0", ["R1", "(0, 1)"]),
    ("M=-1", ["M", "(0, inf)"]),
    ("mu1=-0.1", ["mu1", "[0, inf)"]),
    ("omega=3", ["omega", "R1", "V", "M", "mu1", "F"]),   # unknown: the known names are listed
    ("R1=abc", ["R1", "not a number"]),
])
def test_slider_crank_curve_refuses_bad_parameters(setting, words, capsys, tmp_path):
    rc = main(["curve", "slider_crank", "--set", setting, "--out", str(tmp_path / "out")])
    err = capsys.readouterr().err
    assert rc == 2
    for w in words:
        assert w in err, err
    assert not (tmp_path / "out" / "raw").exists(), "AUTO must not have run"


def test_slider_crank_curve_refuses_a_value_of_the_swept_speed(capsys, tmp_path):
    # V is what the curve sweeps: --set V=0.5 was accepted and ignored
    rc = main(["curve", "slider_crank", "--set", "V=0.5", "--out", str(tmp_path / "out")])
    err = capsys.readouterr().err
    assert rc == 2 and "--V-min" in err and "V" in err
    assert not (tmp_path / "out" / "raw").exists()


def test_curve_says_in_one_line_when_its_out_directory_cannot_be_made(capsys, tmp_path):
    (tmp_path / "a_file").write_text("in the way")
    rc = main(["curve", "slider_crank", "--set", "R1=0.04", "--out", str(tmp_path / "a_file" / "out")])
    err = capsys.readouterr().err
    assert rc == 2 and err.startswith("flexmech: error: cannot write") and "a_file" in err
    assert "Traceback" not in err and len(err.strip().splitlines()) == 1


def test_curve_refuses_an_empty_speed_range(capsys, tmp_path):
    rc = main(["curve", "slider_crank", "--V-min", "1.0", "--V-max", "0.5", "--out", str(tmp_path)])
    assert rc == 2 and "V_min" in capsys.readouterr().err


def test_four_bar_curve_refuses_a_crank_that_cannot_turn(capsys, tmp_path):
    rc = main(["curve", "four_bar", "--set", "R1=0.65", "--out", str(tmp_path)])
    err = capsys.readouterr().err
    assert rc == 2 and "R1" in err and "a1" in err


def test_unknown_model_lists_the_known_ones(capsys, tmp_path):
    rc = main(["curve", "steam_engine", "--out", str(tmp_path)])
    err = capsys.readouterr().err
    assert rc == 2 and "slider_crank" in err and "four_bar" in err


@pytest.mark.auto
def test_slider_crank_curve_command_writes_csv_json_png_and_raw_files(auto_install, tmp_path, capsys):
    out = tmp_path / "curve"
    rc = main(["curve", "slider_crank", "--set", "R1=0.04", "--set", "M=2", "--set", "mu1=0.085",
               "--V-min", "0.7", "--V-max", "0.9", "--out", str(out)])
    assert rc == 0
    doc = json.loads((out / "events.json").read_text())
    assert doc["model"] == "slider_crank" and doc["parameters"]["M"] == 2.0
    assert [e["type"] for e in doc["events"]][:1] == ["LP"]      # the jump at V = 0.8034
    assert abs(doc["events"][0]["V"] - 0.8034) / 0.8034 < 1e-3
    for name in ("curve.csv", "curve.png", "raw/b.sweep", "raw/s.sweep", "raw/d.sweep"):
        assert (out / name).stat().st_size > 0
    assert "LP  V = 0.8034" in capsys.readouterr().out


def test_crank_length_sweep_grid_never_passes_its_upper_end():
    from flexmech_auto.maps.boundaries import sweep_grid
    assert sweep_grid(0.01, 0.27, 0.1) == [0.01, 0.11, 0.21]
    assert sweep_grid(0.01, 0.05, 0.01) == [0.01, 0.02, 0.03, 0.04, 0.05]


@pytest.mark.parametrize("args, words", [
    (["--R1", "0.01:0.25:0.01"], ["--R1", "a:b", "--sweep STEP"]),     # the old grid form points to --sweep
    (["--R1", "0.2:0.1"], ["--R1", "a < b"]),
    (["--seeds", "0"], ["--seeds", ">= 1"]),
    (["--seed-R1", "0.04,0.5"], ["--seed-R1", "0.5", "outside"]),
    (["--sweep", "0"], ["--sweep", "step > 0"]),
    (["--modes", "0"], ["modes", "between 1 and 6"]),
])
def test_slider_crank_boundaries_refuse_bad_ranges_in_one_line(args, words, capsys, tmp_path):
    rc = main(["boundaries", "slider_crank", *args, "--out", str(tmp_path / "b")])
    err = capsys.readouterr().err
    assert rc == 2 and err.startswith("flexmech: error:") and len(err.strip().splitlines()) == 1
    assert all(w in err for w in words), err


def test_slider_crank_boundaries_over_a_range_with_a_negative_end_is_a_range_not_an_option(capsys, tmp_path):
    # `--over F -0.05:0.03` (gas forces of both signs): argparse took "-0.05:0.03" for an
    # unknown option; the range now reaches the map's checks, here those of the speeds
    rc = main(["boundaries", "slider_crank", "--over", "F", "-0.05:0.03", "--seeds", "0", "--out", str(tmp_path / "b")])
    err = capsys.readouterr().err
    assert rc == 2 and err.startswith("flexmech: error:") and "--seeds" in err, err
