"""fort.9 (diagnostics) reader: eigenvalues of equilibria, Floquet multipliers of periodic
orbits, stable counts, AUTO's notes, located special points, and bad input."""

from __future__ import annotations

import gzip
from pathlib import Path

import numpy as np
import pytest

from flexmech_auto.fortfiles import ParseError, parse_fort9, read_fort9

DATA = Path(__file__).resolve().parents[1] / "data"
AB = DATA / "ab1" / "d.ab1"
FRC = DATA / "frc1" / "d.frc1"
LOR = DATA / "lor1" / "d.lor1"

# What src/periodic.f90 FNSPBV writes when the trivial multiplier is inaccurate: the
# multipliers without their modulus, then the stable count (formats 101, 105, 104).
INACCURATE = """\
===============================================

  BR    PT  IT         PAR           L2-NORM
   1     5   0        5.99957E-01   1.11807E+00
   1     5   1        5.99957E-01   1.11807E+00

   1     5 NOTE:Multiplier inaccurate
   1     5         Multiplier  1    1.20000E+00   0.00000E+00  Abs. Val.
   1     5         Multiplier  2    8.81911E-01   1.00000E-01  Abs. Val.
   1     5         Multiplier  3    8.81911E-01  -1.00000E-01  Abs. Val.
   1     5         Multipliers:     Stable:   0

  BR    PT  TY  LAB    PAR(3)        L2-NORM       MAX U(1)
  -1     5        0   5.99957E-01   5.00059E-01   5.10901E-01
===============================================
   1     6         Multipliers:     Stable:   3
   1     6         Multiplier  1    1.00000E+00   0.00000E+00  Abs. Val.   1.00000E+00
   1     6         Multiplier  2   -2.05071-106   0.00000E+00  Abs. Val.   2.05071-106
   1     6         Multiplier  3    9.00000E-01   0.00000E+00  Abs. Val.   9.00000E-01

  BR    PT  TY  LAB    PAR(3)        L2-NORM       MAX U(1)
  -1    -6  PD    4   6.10000E-01   5.00059E-01   5.10901E-01

 Total Time    0.525E-02
"""


def parse_error(path: Path) -> ParseError:
    with pytest.raises(ParseError) as info:
        read_fort9(path)
    assert info.value.path == str(path)
    return info.value


def test_ab_eigenvalues_and_stable_counts_of_every_point():
    diag = read_fort9(AB)
    assert len(diag) == 51
    first = diag[0]
    assert (first.branch, first.point, first.pt, first.ty_name, first.label) == (1, 1, -1, "EP", 1)
    np.testing.assert_array_equal(first.eigenvalues, [-1.0, -4.0])  # the A->B system at PAR(2)=8
    assert first.n_stable == 2 and first.multipliers.size == 0
    assert all(d.n_stable == 2 and d.stable for d in diag)
    assert [d.label for d in diag if d.label] == [1, 2, 3, 4, 5, 6]


def test_ab_located_user_point_keeps_its_notes_and_test_functions():
    uz = read_fort9(AB).by_label(2)
    assert uz.ty_name == "UZ" and (uz.branch, uz.point) == (1, 31)
    assert uz.messages == ("==> Location of special point :  Convergence.   Step size =  -6.00000E-07",)
    assert uz.test_functions == {"Fold Function": 1.0, "BP Function": 8.0, "Hopf Function": 0.0}
    assert uz.iterations == 1
    assert uz.values[0] == 14.0  # PAR(2) of the summary line, six digits


def test_frc_floquet_multipliers_with_the_trivial_one():
    diag = read_fort9(FRC)
    assert len(diag) == 10
    for d in diag:
        assert d.multipliers.shape == (4,) and d.eigenvalues.size == 0
        assert d.multipliers[0] == 1.0  # the trivial multiplier, printed 1.00000E+00
        assert d.n_stable == np.sum(np.abs(d.multipliers) <= 1 + 1e-5)
        assert d.br == -1 and d.branch == 1  # periodic: BR negative on the summary line only
    np.testing.assert_array_equal(diag[0].multipliers, [1.0, 0.881911, 1.22893, 17.6832])
    assert diag[0].messages[0] == "Starting direction of the free parameter(s) :"
    assert len(diag.trailing) == 1 and diag.trailing[0].startswith("Total Time")


def test_lor_period_doubling_has_a_multiplier_at_minus_one():
    pd = read_fort9(LOR).by_label(2)
    assert pd.ty_name == "PD" and pd.pt == -18
    assert abs(pd.multipliers + 1).min() < 1e-5
    assert pd.test_functions["SPB Function"] == -1.21397e-07


def test_find_by_branch_and_point_as_in_fort7():
    diag = read_fort9(LOR)
    assert diag.find(-1, -18) is diag.by_label(2)  # signs as in fort.7 do not matter
    with pytest.raises(KeyError):
        diag.find(1, 999)


def test_inaccurate_multipliers_are_kept_with_their_count():
    diag = parse_fort9(INACCURATE, "d.snippet")
    first, second = diag
    np.testing.assert_array_equal(first.multipliers, [1.2, 0.881911 + 0.1j, 0.881911 - 0.1j])
    assert first.n_stable == 0 and first.messages == ("1     5 NOTE:Multiplier inaccurate",)
    assert (second.pt, second.ty_name, second.label, second.n_stable) == (-6, "PD", 4, 3)
    assert second.multipliers[1] == -2.05071e-106  # three-digit exponent without E
    assert diag.trailing == ("Total Time    0.525E-02",)


def test_empty_file_allowed_when_asked(tmp_path):
    p = tmp_path / "d.empty"
    p.write_text("")
    assert len(read_fort9(p, allow_empty=True)) == 0
    assert parse_error(p).line == 1


def test_summary_header_at_the_end_is_a_truncated_file(tmp_path):
    p = tmp_path / "d.cut"
    lines = INACCURATE.splitlines(keepends=True)
    p.write_text("".join(lines[:13]))
    assert parse_error(p).line == 13


def test_cut_summary_line_is_a_ParseError(tmp_path):
    p = tmp_path / "d.cut"
    lines = INACCURATE.splitlines(keepends=True)
    lines[13] = lines[13][:12] + "\n"
    p.write_text("".join(lines))
    err = parse_error(p)
    assert err.line == 14


def test_unreadable_multiplier_is_a_ParseError_at_its_line(tmp_path):
    p = tmp_path / "d.bad"
    p.write_text(INACCURATE.replace("8.81911E-01   1.00000E-01", "8.81911E-01   1.0000xE-01"))
    assert parse_error(p).line == 9  # the line of "Multiplier  2"


def test_file_truncated_mid_line_is_a_ParseError(tmp_path):
    data = FRC.read_bytes()[:5000]
    p = tmp_path / "d.truncated"
    p.write_bytes(data)
    assert parse_error(p).line == data.count(b"\n") + 1


def test_binary_file_is_a_ParseError(tmp_path):
    p = tmp_path / "d.gz"
    p.write_bytes(gzip.compress(AB.read_bytes()))
    assert "binary" in parse_error(p).reason


def _lines(path: Path) -> list[str]:
    return path.read_text().splitlines(keepends=True)


def test_missing_eigenvalue_line_is_a_ParseError_at_the_next_one(tmp_path):
    lines = _lines(AB)
    i = next(k for k, x in enumerate(lines) if "Eigenvalue  1:" in x)
    del lines[i]
    p = tmp_path / "d.bad"
    p.write_text("".join(lines))
    err = parse_error(p)
    assert err.line == i + 1 and "missing" in err.reason


def test_eigenvalue_line_without_its_imaginary_part_is_a_ParseError(tmp_path):
    lines = _lines(AB)
    i = next(k for k, x in enumerate(lines) if "Eigenvalue  2:" in x)
    lines[i] = lines[i][:46] + "\n"
    p = tmp_path / "d.bad"
    p.write_text("".join(lines))
    assert parse_error(p).line == i + 1


def test_summary_line_with_a_missing_column_is_a_ParseError(tmp_path):
    lines = _lines(FRC)
    i = next(k for k, x in enumerate(lines) if x.startswith("  BR    PT  TY  LAB")) + 1
    lines[i] = lines[i][:19 + 14] + lines[i][19 + 28:]
    p = tmp_path / "d.bad"
    p.write_text("".join(lines))
    err = parse_error(p)
    assert err.line == i + 1 and "column" in err.reason
