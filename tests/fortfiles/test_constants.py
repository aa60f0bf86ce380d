"""Constants files: AUTO-07p's keyword format and the old numeric format, read, written
and read back; what AUTO itself makes of the files we write; bad input."""

from __future__ import annotations

import math
from pathlib import Path

import numpy as np
import pytest

from flexmech_auto.fortfiles import (AUTO_DEFAULTS, Constants, ParseError, format_constants, parse_constants,
                                     read_constants, read_fort7, read_fort8, write_constants)

DATA = Path(__file__).resolve().parents[1] / "data"
RECORDED = sorted(DATA.glob("*/c.*"))

# AUTO's own test file (python/auto/test_data/c.ab): keyword lines, then the numeric
# format, whose IRS (0) replaces the IRS=5 of the keyword part.
C_AB_MIXED = """\
unames = { 1:'a', 2:"b" }
IRS=5  unames = { 1:'a', 2:"b" }
ICP=[ 'ab' , 2 ]
e='ab'
e=ab
2 1 0 1\t\t\t\tNDIM,IPS,IRS,ILP
1   1   \t\t\tNICP,(ICP(I),I=1,NICP)
50 4 3 1 1 0 0 0 \t\tNTST,NCOL,IAD,ISP,ISW,IPLT,NBC,NINT
100 0 0.15 0 100 \t\tNMX,RL0,RL1,A0,A1
100 10 2 8 5 3 0\t\tNPR,MXBF,IID,ITMX,ITNW,NWTN,JAC
1.e-6 1.e-6 0.0001 \t\tEPSL,EPSU,EPSS
0.01 0.005 0.05 1 \t\tDS,DSMIN,DSMAX,IADS
1 \t\t\t\tNTHL,((I,THL(I)),I=1,NTHL)
11 0.
0 \t\t\t\tNTHU,((I,THU(I)),I=1,NTHU)
0 \t\t\t\tNUZR,((I,UZR(I)),I=1,NUZR)
"""

# Everything the keyword format allows (src/io.f90 READC, SCANVALUE).
C_KEYWORDS = """\
# a comment line
unames = {1: 'x', 2: "x'dot"},   parnames = {1: 'omega', 3: 'It''s', 11: 'T'}  ! trailing comment
NDIM=4 IPS =2, IRS = 'UZ1'
ICP = [omega, 'T',
       3]
NTST= 20 NCOL=4, NMX=  +200
EPSL= 1d-07, EPSU = 1.0E-07, EPSS = 1.7976+308
DS = -0.05, DSMIN= 1e-4, DSMAX = .5
THL = {'T': 0.0, 2: 1}, THU = {}
UZR = {'omega': [0.8, 1.0,
\t1.2], 3: -1}
UZSTOP = {omega: 2.0}
SP = ['LP0', 'BP'], STOP = ['HB2']
NUNSTAB = 1, NSTAB = 1, IEQUIB = -2, IREV = [1, 0], IPSI = []
s = 'run1', dat = 'orbit', TY = 'PD'
"""


def test_AUTOs_mixed_keyword_and_numeric_file():
    c = parse_constants(C_AB_MIXED, "c.ab")
    assert c.format == "numeric"
    assert c["unames"] == {1: "a", 2: "b"} and c["e"] == "ab"
    assert c["IRS"] == 0 and c["ICP"] == (1,)  # the numeric part wins
    assert (c["NTST"], c["NCOL"], c["ISP"], c["NMX"], c["RL1"], c["A1"]) == (50, 4, 1, 100, 0.15, 100.0)
    assert (c["EPSL"], c["EPSS"], c["DSMAX"], c["IADS"]) == (1e-6, 1e-4, 0.05, 1)
    assert c["THL"] == {11: 0.0} and c["THU"] == {} and c["UZR"] == {}


def test_keyword_format_features():
    c = parse_constants(C_KEYWORDS, "c.features")
    assert c.format == "keyword"
    assert c["parnames"] == {1: "omega", 3: "It's", 11: "T"} and c["unames"][2] == "x'dot"
    assert c["IRS"] == "UZ1" and c["ICP"] == ("omega", "T", 3)
    assert (c["NTST"], c["NCOL"], c["NMX"]) == (20, 4, 200)
    assert (c["EPSL"], c["EPSU"], c["EPSS"]) == (1e-7, 1e-7, 1.7976e308)
    assert (c["DS"], c["DSMIN"], c["DSMAX"]) == (-0.05, 1e-4, 0.5)
    assert c["THL"] == {"T": 0.0, 2: 1.0}
    assert c["UZR"] == {"omega": (0.8, 1.0, 1.2), 3: (-1.0,)} and c["UZSTOP"] == {"omega": (2.0,)}
    assert c["SP"] == ("LP0", "BP") and c["STOP"] == ("HB2",)
    assert (c["NUNSTAB"], c["IEQUIB"], c["IREV"], c["IPSI"]) == (1, -2, (1, 0), ())
    assert (c["s"], c["dat"], c["TY"]) == ("run1", "orbit", "PD")
    assert list(c)[:4] == ["unames", "parnames", "NDIM", "IPS"]  # file order


@pytest.mark.parametrize("path", RECORDED, ids=[p.name for p in RECORDED])
@pytest.mark.parametrize("fmt", ["keyword", "numeric"])
def test_recorded_constants_read_back_unchanged_in_both_formats(tmp_path, path, fmt):
    c = read_constants(path)
    back = read_constants(write_constants(c, tmp_path / "c.out", fmt))
    assert back.format == fmt
    assert {k: back[k] for k in c} == dict(c)
    # the numeric format also writes AUTO's defaults for its records
    for k in set(back) - set(c):
        assert back[k] == (AUTO_DEFAULTS[k] if k != "THL" else ({11: 0.0} if c["IPS"] == 2 else {}))


@pytest.mark.parametrize("text", [C_AB_MIXED, C_KEYWORDS])
@pytest.mark.parametrize("fmt", ["keyword", "numeric"])
def test_written_text_reads_back_to_equal_constants(text, fmt):
    c = parse_constants(text)
    back = parse_constants(format_constants(c, fmt))
    assert {k: back[k] for k in c} == dict(c)


def test_floats_round_trip_bit_for_bit():
    values = [0.1, 1 / 3, 1e-300, 5e-324, -1.7976931348623157e308, 2.0 ** -1074 * 3, math.pi * 1e22]
    c = Constants({"DS": values[0], "PAR": {i + 1: v for i, v in enumerate(values)}, "RL0": values[4]})
    for fmt in ("keyword", "numeric"):
        back = parse_constants(format_constants(c, fmt))
        assert back["PAR"] == c["PAR"] and back["RL0"] == values[4] and back["DS"] == 0.1


def test_numeric_format_layout():
    c = Constants({"NDIM": 3, "IPS": 2, "ICP": [1, "PERIOD"], "UZR": {1: [10.0, 20.0]}, "unames": {1: "x"},
                   "UZSTOP": {1: 30.0}})
    lines = format_constants(c, "numeric").splitlines()
    assert lines[0] == "unames = {1: 'x'}" and lines[1] == "UZSTOP = {1: 30.0}"  # keyword preamble
    assert lines[2].split()[:4] == ["3", "2", "0", "1"]
    assert lines[3].split()[:3] == ["2", "1", "'PERIOD'"]
    assert lines[-6:] == ["1                       NTHL,((I,THL(I)),I=1,NTHL)", "11 0.0",  # THL default of IPS=2
                          "0                       NTHU,((I,THU(I)),I=1,NTHU)",
                          "2                       NUZR,((I,PAR(I)),I=1,NUZR)", "1 10.0", "1 20.0"]


def test_constants_mapping_replace_and_defaults():
    c = parse_constants(C_AB_MIXED)
    d = c.replace(IRS=3, ICP=[1, 11], UZR=None)
    assert d["IRS"] == 3 and d["ICP"] == (1, 11) and "UZR" not in d and c["IRS"] == 0
    assert d.get_or_default("UZR") == {} and d.get_or_default("IID") == 2
    assert Constants({"NDIM": 2}).get_or_default("THL") == {}
    assert Constants({"IPS": 2}).get_or_default("THL") == {11: 0.0}
    with pytest.raises(KeyError, match="unknown AUTO constant"):
        Constants({"NDIMS": 2})
    with pytest.raises(TypeError):
        Constants({"NTST": 2.5})


# ------------------------------------------------------------------ bad input

@pytest.mark.parametrize("text, line, words", [
    ("NDIM = 2\nNTST = 20, NXYZ = 3\n", 2, "unknown AUTO constant 'NXYZ'"),
    ("NDIM = 2.5\n", 1, "bad value for NDIM"),
    ("NDIM = 2\nICP = [1, 11\nNTST = 5\n", 2, "not closed"),
    ("NDIM 2\n", 1, "expected '='"),
    ("NDIM =\n", 1, "no value"),
    ("e = 'abc\n", 1, "not closed"),
    ("UZR = {1 2.0}\n", 1, "expected ':'"),
    ("THL = {11: 0.0, 11: 1.0}\n", 1, "given twice"),
    ("DS = 1.0.0\n", 1, "bad value for DS"),
    ("2 1 0 1\n1 1\n50 4 3 1 1 0 0\n", 3, "end early"),
    (C_AB_MIXED + "2 1 0 1\n", 17, "second run"),
    ("2 1 0 1\n1 1\n50 4 3 1 1 0 0 0\n100 0 0.15 x 100\n", 4, "bad value 'x' for A0"),
])
def test_bad_constants_are_ParseErrors_at_their_line(text, line, words):
    with pytest.raises(ParseError) as info:
        parse_constants(text, "c.bad")
    assert info.value.path == "c.bad" and info.value.line == line
    assert words in info.value.reason


def test_empty_and_binary_constants_files_are_ParseErrors(tmp_path):
    empty, binary = tmp_path / "c.empty", tmp_path / "c.bin"
    empty.write_text("\n\n")
    binary.write_bytes(b"\x1f\x8b\x08\x00\x00binary")
    for p in (empty, binary):
        with pytest.raises(ParseError) as info:
            read_constants(p)
        assert info.value.path == str(p) and info.value.line == 1


# ------------------------------------------------------------------ what AUTO makes of it

@pytest.mark.auto
@pytest.mark.parametrize("demo, cfile", [("frc", "c.frc"), ("pp2", "c.pp2"), ("ab", "c.ab.1")])
def test_AUTO_computes_the_same_from_our_keyword_and_numeric_files(auto_install_for_demos, tmp_path, demo, cfile):
    # The demo's own constants file, our keyword rendering and our numeric rendering of it
    # give AUTO the same run: identical solutions and bifurcation diagram.
    from flexmech_auto.runner import build_executable, run_auto

    from .conftest import EXE_CACHE

    src = auto_install_for_demos.root / "demos" / demo
    EXE_CACHE.mkdir(parents=True, exist_ok=True)
    exe = build_executable(src / f"{demo}.f90", auto_install_for_demos, EXE_CACHE)
    c = read_constants(src / cfile)
    runs = {fmt: run_auto(exe, write_constants(c, tmp_path / f"c.{fmt}", fmt) if fmt else src / cfile,
                          tmp_path, fmt or "demo") for fmt in ("", "keyword", "numeric")}
    reference = runs[""]
    for fmt in ("keyword", "numeric"):
        assert runs[fmt].s.read_bytes() == reference.s.read_bytes(), fmt
        for ours, ref in zip(read_fort7(runs[fmt].b), read_fort7(reference.b), strict=True):
            np.testing.assert_array_equal(ours.data, ref.data)
            np.testing.assert_array_equal(ours.pt, ref.pt)
            np.testing.assert_array_equal(ours.ty, ref.ty)
        assert len(read_fort8(runs[fmt].s)) == len(read_fort8(reference.s))
