"""fort.7 (bifurcation diagram) reader on recorded AUTO output (tests/data), the point-type
codes, AUTO's number quirks, and every kind of bad input (ParseError with file and line)."""

from __future__ import annotations

import gzip
from pathlib import Path

import numpy as np
import pytest

from flexmech_auto.fortfiles import ParseError, PointType, parse_fort7, point_type, read_fort7, type_name

DATA = Path(__file__).resolve().parents[1] / "data"
AB = DATA / "ab1" / "b.ab1"  # equilibria: 51 points, labels 1..6
FRC = DATA / "frc1" / "b.frc1"  # periodic orbits, 10 points
PP2 = DATA / "pp2" / "b.pp2"  # five branches, named columns
LOR = DATA / "lor1" / "b.lor1"
AB_FIRST_DATA_LINE = 18  # lines 1-17 of b.ab1 are the constants echo and the column names


def lines_of(path: Path) -> list[str]:
    return path.read_text().splitlines(keepends=True)


def write(tmp_path: Path, lines, name="b.bad") -> Path:
    p = tmp_path / name
    p.write_text("".join(lines))
    return p


def parse_error(path: Path) -> ParseError:
    with pytest.raises(ParseError) as info:
        read_fort7(path)
    assert info.value.path == str(path)
    return info.value


# ------------------------------------------------------------------ what AUTO wrote

def test_ab_equilibria_branch_columns_labels_and_first_point():
    (branch,) = read_fort7(AB)
    assert branch.number == 1 and not branch.is_periodic
    assert branch.columns == ("PAR(2)", "L2-NORM", "U(1)", "U(2)")
    assert len(branch) == 51 and branch.data.shape == (51, 4)
    assert branch.labels.tolist() == [1, 2, 3, 4, 5, 6]
    assert (branch.pt[0], branch.ty[0], branch.lab[0]) == (-1, 9, 1)
    assert branch.data[0].tolist() == [8.0, 0.0, 0.0, 0.0]
    assert branch.type_names[0] == "EP" and branch.type_names[-1] == "UZ"
    assert branch.pt.tolist() == [-(i + 1) for i in range(51)]  # every point stable
    assert branch.stable.all()
    assert branch.line == AB_FIRST_DATA_LINE
    assert branch.header[0].startswith("   0  -1.7976+308")  # the constants echo is kept


def test_ab_uz_points_sit_at_the_requested_parameter_values():
    # c.ab.1: UZR = {2: [14, 15, 16, 17]}, UZSTOP = {2: 18} (last point, also UZ)
    (branch,) = read_fort7(AB)
    uz = branch.column("PAR(2)")[branch.ty == PointType.UZ]
    np.testing.assert_allclose(uz, [14, 15, 16, 17, 18], rtol=1e-7)


def test_frc_periodic_branch_has_negative_BR_and_AUTO_column_names():
    (branch,) = read_fort7(FRC)
    assert branch.number == -1 and branch.is_periodic
    assert branch.columns == ("PAR(3)", "L2-NORM U(1)", "MAX U(1)", "MAX U(2)", "MAX U(3)", "MAX U(4)", "PERIOD")
    np.testing.assert_allclose(branch.column("PERIOD"), 2 * np.pi / 100, rtol=1e-10)  # 6.2831853072E-002
    assert branch.column("PAR(3)")[0] == 0.0 and branch.column("PAR(3)")[1] == 4.9994583780e-02


def test_lor_period_doubling_point_and_integral_column():
    (branch,) = read_fort7(LOR)
    assert branch.columns[1] == "INTEGRAL U(1)"
    i = branch.index_of_label(2)
    assert branch.type_names[i] == "PD" and branch.point_types[i] is PointType.PD
    assert branch.pt[i] == -18 and branch.column("PAR(1)")[i] == 2.2940671020e02


def test_pp2_named_columns_five_branches_and_special_points():
    branches = read_fort7(PP2)
    assert [b.number for b in branches] == [1, 2, 2, 3, 3]  # each switched branch, both directions
    assert all(b.columns == ("quota", "L2-NORM", "fish", "sharks") for b in branches)
    labelled = {int(lab): name for b in branches for lab, name in zip(b.lab, b.type_names) if lab}
    assert labelled == {1: "EP", 2: "BP", 3: "UZ", 4: "BP", 5: "LP", 6: "UZ", 7: "UZ", 8: "UZ", 9: "HB", 10: "UZ"}
    assert branches[1].header == ("   0", branches[1].header[1])  # only "0" and the column names
    assert sum(len(b) for b in branches) == 160


def test_column_lookup_by_name_and_its_errors():
    (branch,) = read_fort7(AB)
    np.testing.assert_array_equal(branch.column(" U(1) "), branch.data[:, 2])
    with pytest.raises(KeyError, match=r"no column named 'U\(3\)'"):
        branch.column("U(3)")


def test_arrays_are_read_only():
    (branch,) = read_fort7(AB)
    with pytest.raises(ValueError):
        branch.data[0, 0] = 1.0


# ------------------------------------------------------------------ point types

@pytest.mark.parametrize("code, name, kind", [
    (0, "", PointType.NONE), (1, "BP", PointType.BP), (2, "LP", PointType.LP), (3, "HB", PointType.HB),
    (4, "RG", PointType.RG), (-4, "UZ", PointType.UZ), (5, "LP", PointType.LP_ODE), (6, "BP", PointType.BP_ODE),
    (7, "PD", PointType.PD), (8, "TR", PointType.TR), (9, "EP", PointType.EP), (-9, "MX", PointType.MX),
    # two-parameter continuations add 10 x the branch type (mod-10 rule, sign kept)
    (20, "", PointType.NONE), (-24, "UZ", PointType.UZ), (25, "LP", PointType.LP_ODE), (-34, "UZ", PointType.UZ),
    (39, "EP", PointType.EP), (-21, "BT", PointType.BT), (-31, "BT", PointType.BT), (-22, "CP", PointType.CP),
    (-23, "ZH", PointType.ZH), (-32, "GH", PointType.GH), (-55, "R1", PointType.R1), (-76, "R2", PointType.R2),
    (-87, "R3", PointType.R3), (-88, "R4", PointType.R4), (28, "LPD", PointType.LPD), (78, "LPD", PointType.LPD),
    (23, "LTR", PointType.LTR), (83, "LTR", PointType.LTR), (77, "PTR", PointType.PTR), (87, "PTR", PointType.PTR),
    (88, "TTR", PointType.TTR),
])
def test_type_codes_follow_AUTOs_tables_and_mod10_rule(code, name, kind):
    assert type_name(code) == name
    assert point_type(code) is kind


# ------------------------------------------------------------------ AUTO's number format

def _replace_field(line: str, column: int, text: str) -> str:
    """Put `text` (19 characters) in data column `column` (0-based) of a fort.7 line."""
    assert len(text) == 19
    start = 19 + 19 * column
    return line[:start] + text + line[start + 19:]


def test_three_digit_exponent_without_E_and_NaN_are_read_exactly(tmp_path):
    lines = lines_of(AB)
    i = AB_FIRST_DATA_LINE  # second data line (0-based index 18)
    lines[i] = _replace_field(lines[i], 1, "  -2.0507100000-106")
    lines[i] = _replace_field(lines[i], 2, "   1.7976000000+308")
    lines[i + 1] = _replace_field(lines[i + 1], 3, "                NaN")
    lines[i + 2] = _replace_field(lines[i + 2], 3, "  -1.0000000000D-05")
    lines[i + 3] = _replace_field(lines[i + 3], 0, "  -4.9406564584-324")  # subnormal
    (branch,) = read_fort7(write(tmp_path, lines))
    assert branch.data[1, 1] == -2.05071e-106
    assert branch.data[1, 2] == 1.7976e308
    assert np.isnan(branch.data[2, 3])
    assert branch.data[3, 3] == -1e-5
    assert branch.data[4, 0] == -4.9406564584e-324
    # and nothing else changed
    (original,) = read_fort7(AB)
    same = np.ones(original.data.shape, bool)
    same[[1, 1, 2, 3, 4], [1, 2, 3, 3, 0]] = False
    np.testing.assert_array_equal(branch.data[same], original.data[same])


def test_crlf_line_ends_give_the_same_branches(tmp_path):
    # not AUTO's fixed layout any more (one byte longer per line): read word by word
    crlf = write(tmp_path, [x.replace("\n", "\r\n") for x in lines_of(PP2)])
    for ours, ref in zip(read_fort7(crlf), read_fort7(PP2), strict=True):
        assert ours.columns == ref.columns and ours.number == ref.number
        np.testing.assert_array_equal(ours.data, ref.data)
        np.testing.assert_array_equal(ours.pt, ref.pt)


def test_point_numbers_wrap_after_9999_on_one_branch(tmp_path):
    # AUTO writes PT modulo 9999 (io.f90 WRLINE); a branch longer than that goes on at 1
    lines = lines_of(AB)[:AB_FIRST_DATA_LINE + 4]
    rows = lines[AB_FIRST_DATA_LINE - 1:]
    pts = [9998, 9999, 1, 2, 3]
    rows = [r[:4] + f"{-p:6d}" + r[10:] for r, p in zip(rows, pts)]
    (branch,) = read_fort7(write(tmp_path, lines[:AB_FIRST_DATA_LINE - 1] + rows))
    assert branch.pt.tolist() == [-p for p in pts]


def test_point_number_one_again_starts_a_new_branch(tmp_path):
    lines = lines_of(AB)
    row = lines[AB_FIRST_DATA_LINE + 10]
    lines[AB_FIRST_DATA_LINE + 10] = row[:4] + f"{-1:6d}" + row[10:]
    first, second = read_fort7(write(tmp_path, lines))
    assert len(first) == 11 and len(second) == 40
    assert second.columns == first.columns  # inherited: AUTO wrote no header for it
    assert second.line == AB_FIRST_DATA_LINE + 11


def test_label_above_9999_merging_with_TY_is_read_from_its_fixed_columns(tmp_path):
    # (I4,I6,I4,I5): TY=9 and LAB=12345 are written "   912345" with no blank between
    lines = lines_of(AB)
    row = lines[AB_FIRST_DATA_LINE - 1]
    lines[AB_FIRST_DATA_LINE - 1] = row[:10] + "   912345" + row[19:]
    (branch,) = read_fort7(write(tmp_path, lines))
    assert (branch.ty[0], branch.lab[0]) == (9, 12345)


def test_constants_echo_without_points_gives_no_branches():
    # AUTO writes the constants at the start; a run that stopped before its first point
    header = "".join(lines_of(AB)[:15])
    assert parse_fort7(header, "b.header-only") == []


# ------------------------------------------------------------------ bad input

@pytest.mark.parametrize("cut_line", [AB_FIRST_DATA_LINE, 30, 68])
def test_line_cut_in_half_is_a_ParseError_at_that_line(tmp_path, cut_line):
    lines = lines_of(AB)
    lines[cut_line - 1] = lines[cut_line - 1][:55] + "\n"
    err = parse_error(write(tmp_path, lines))
    assert err.line == cut_line


def test_line_cut_inside_its_last_number_is_caught(tmp_path):
    # the same number of fields, but the last value lost its exponent digits
    lines = lines_of(AB)
    lines[29] = lines[29].rstrip("\n")[:-3] + "\n"
    assert parse_error(write(tmp_path, lines)).line == 30


@pytest.mark.parametrize("offset", [100, 2000, 4000, 5700])
def test_file_truncated_mid_line_is_a_ParseError_at_the_last_line(tmp_path, offset):
    data = AB.read_bytes()[:offset]
    p = tmp_path / "b.truncated"
    p.write_bytes(data)
    err = parse_error(p)
    assert err.line == data.count(b"\n") + 1
    assert "truncated" in err.reason


def test_file_truncated_after_the_column_names_is_a_ParseError(tmp_path):
    p = write(tmp_path, lines_of(AB)[:AB_FIRST_DATA_LINE - 1])
    assert parse_error(p).line == AB_FIRST_DATA_LINE - 1


def test_missing_column_in_one_row_is_a_ParseError_at_that_row(tmp_path):
    lines = lines_of(PP2)
    i = 40  # a data line of branch 2
    lines[i] = lines[i][:19 + 19] + lines[i][19 + 38:]  # drop the L2-NORM field
    assert parse_error(write(tmp_path, lines)).line == i + 1


def test_extra_column_in_one_row_is_a_ParseError(tmp_path):
    lines = lines_of(AB)
    i = AB_FIRST_DATA_LINE + 5
    lines[i] = lines[i].rstrip("\n") + "  1.0000000000E+000\n"
    assert parse_error(write(tmp_path, lines)).line == i + 1


def test_value_that_is_not_a_number_is_a_ParseError(tmp_path):
    lines = lines_of(AB)
    i = AB_FIRST_DATA_LINE + 2
    lines[i] = _replace_field(lines[i], 2, "   1.00000x0000E+00")
    err = parse_error(write(tmp_path, lines))
    assert err.line == i + 1 and "1.00000x0000E+00" in err.reason


def test_column_names_not_matching_the_rows_are_a_ParseError(tmp_path):
    lines = lines_of(AB)
    lines[AB_FIRST_DATA_LINE - 2] = lines[AB_FIRST_DATA_LINE - 2].rstrip() + "          U(3)\n"
    assert parse_error(write(tmp_path, lines)).line == AB_FIRST_DATA_LINE - 1


def test_empty_file_is_a_ParseError(tmp_path):
    p = tmp_path / "b.empty"
    p.write_bytes(b"")
    assert parse_error(p).line == 1


def test_binary_file_is_a_ParseError(tmp_path):
    p = tmp_path / "b.gz"
    p.write_bytes(gzip.compress(AB.read_bytes()))
    assert "binary" in parse_error(p).reason


def test_blank_line_is_a_ParseError(tmp_path):
    lines = lines_of(AB)
    lines.insert(25, "\n")
    assert parse_error(write(tmp_path, lines)).line == 26
