"""fort.8 (solutions) reader on recorded AUTO output, the link fort.7 -> fort.8 -> fort.9,
both reading paths (bulk and line by line), and every kind of bad input."""

from __future__ import annotations

import gzip
from pathlib import Path

import numpy as np
import pytest

from flexmech_auto.fortfiles import (ParseError, parse_fort8, parse_number, read_fort7, read_fort8, read_fort9,
                                     solution_by_label)
from flexmech_auto.fortfiles.number_format import decode_fields

from .conftest import STAGE_NAMES

DATA = Path(__file__).resolve().parents[1] / "data"
AB = DATA / "ab1" / "s.ab1"  # six algebraic solutions, 7 lines each
FRC = DATA / "frc1" / "s.frc1"  # three periodic orbits, 167 lines each
LOR = DATA / "lor1" / "s.lor1"
PP2 = DATA / "pp2" / "s.pp2"
FRC_RECORD_LINES = 167  # header + 81 mesh points + ICP + RLDOT + 81 U-dot + 2 lines of PAR
AB_RECORD_LINES = 7  # header + 1 point + ICP + RLDOT + U-dot + 2 lines of PAR (NPAR=11)


def lines_of(path: Path) -> list[str]:
    return path.read_text().splitlines(keepends=True)


def write(tmp_path: Path, lines, name="s.bad") -> Path:
    p = tmp_path / name
    p.write_text("".join(lines))
    return p


def parse_error(path: Path) -> ParseError:
    with pytest.raises(ParseError) as info:
        read_fort8(path)
    assert info.value.path == str(path)
    return info.value


# ------------------------------------------------------------------ what AUTO wrote

def test_ab_algebraic_solutions_headers_states_and_parameters():
    sols = read_fort8(AB)
    assert [s.label for s in sols] == [1, 2, 3, 4, 5, 6]
    assert [s.type_name for s in sols] == ["EP", "UZ", "UZ", "UZ", "UZ", "UZ"]
    first = sols[0]
    assert tuple(first.header) == (1, 1, 9, 1, 1, 1, 1, 3, 6, 1, 0, 11, 0, 2, 1, 0)
    assert first.t.tolist() == [0.0] and first.u.shape == (1, 2)
    assert first.free == (2,) and first.rldot.tolist() == [1.0]
    assert first.parameter(2) == 8.0 and first.parameter(3) == 3.0 and len(first.par) == 11
    assert [s.parameter(2) for s in sols[1:]] == [1.4000000600e1, 1.5000000700e1, 1.6000000800e1,
                                                  1.7000000900e1, 1.8000001000e1]


def test_frc_periodic_orbit_mesh_states_direction_and_period():
    sols = read_fort8(FRC)
    assert [(s.point, s.label, s.type_name) for s in sols] == [(1, 1, "EP"), (4, 2, "UZ"), (10, 3, "EP")]
    s = sols[0]
    assert (s.header.NTST, s.header.NCOL, s.header.NTPL, s.ndim) == (20, 4, 81, 4)
    assert s.t[0] == 0.0 and s.t[-1] == 1.0 and np.all(np.diff(s.t) > 0)
    # STPNT of frc: the forcing oscillator x = sin(2 pi t), y = cos(2 pi t) as U(3), U(4)
    np.testing.assert_allclose(s.u[:, 2], np.sin(2 * np.pi * s.t), atol=1e-10)
    np.testing.assert_allclose(s.u[:, 3], np.cos(2 * np.pi * s.t), atol=1e-10)
    assert s.free == (3, 11) and s.rldot.tolist() == [9.9989157569e-01, 0.0]
    assert s.udot.shape == (81, 4)
    assert np.signbit(s.udot[0, 2])  # AUTO wrote -0.0000000000E+000
    assert s.parameter(11) == 6.2831853072e-02  # PAR(11): the period


def test_solutions_are_read_only_arrays():
    s = read_fort8(FRC)[1]
    for a in (s.t, s.u, s.par, s.udot, s.rldot):
        assert not a.flags.writeable


@pytest.mark.parametrize("name", ["ab1", "frc1", "lor1", "pp2"])
def test_every_labelled_fort7_point_links_to_its_solution(name):
    # fort.7 row (BR, PT, TY, LAB) <-> fort.8 header (IBR, NTOT, ITP, LAB); the first fort.7
    # column is PAR(ICP(1)), written from the same double as the solution's PAR
    run = DATA / name
    branches = read_fort7(run / f"b.{name}")
    sols = read_fort8(run / f"s.{name}")
    linked = 0
    for b in branches:
        for i in np.flatnonzero(b.lab):
            s = solution_by_label(sols, int(b.lab[i]))
            assert (s.branch, s.point, s.ty) == (abs(b.number), abs(int(b.pt[i])), int(b.ty[i]))
            assert b.data[i, 0] == s.parameter(_first_parameter(b.columns[0], s))
            linked += 1
    assert linked == len(sols)


def _first_parameter(column: str, s) -> int:
    names = {"quota": 1}  # pp2's parnames
    if column in names:
        return names[column]
    return int(column[4:-1]) if column.startswith("PAR(") else s.free[0]


@pytest.mark.parametrize("name", ["ab1", "frc1", "lor1"])
def test_every_point_links_to_its_diagnostics_and_stability_agrees(name):
    # fort.9: the same (|BR|, |PT|, LAB) in the same order; AUTO marks a point stable
    # (PT < 0) when all NDIM eigenvalues (multipliers, with the trivial one) are stable
    run = DATA / name
    points = [(b, i) for b in read_fort7(run / f"b.{name}") for i in range(len(b))]
    diag = read_fort9(run / f"d.{name}")
    ndim = read_fort8(run / f"s.{name}")[0].ndim
    assert len(diag) == len(points)
    for (b, i), d in zip(points, diag):
        assert (d.branch, d.point, d.label, d.pt) == (abs(b.number), abs(int(b.pt[i])), int(b.lab[i]), int(b.pt[i]))
        assert d.ty_name == b.type_names[i].replace("RG", "")
        assert (d.n_stable == ndim) == bool(b.stable[i])
        assert len(d.spectrum) == ndim


# ------------------------------------------------------------------ reading paths

def test_line_by_line_path_gives_what_the_bulk_path_gives(tmp_path):
    # CRLF line ends take every solution off AUTO's byte layout
    for path in (AB, FRC, PP2):
        crlf = write(tmp_path, [x.replace("\n", "\r\n") for x in lines_of(path)], name=path.name)
        for a, b in zip(read_fort8(crlf), read_fort8(path), strict=True):
            assert a.header == b.header and a.free == b.free
            for x, y in ((a.t, b.t), (a.u, b.u), (a.par, b.par), (a.rldot, b.rldot), (a.udot, b.udot)):
                np.testing.assert_array_equal(x, y)
                assert np.array_equal(np.signbit(x), np.signbit(y))


def test_one_odd_solution_among_regular_ones(tmp_path):
    # the second solution has trailing blanks: it alone is read line by line
    lines = lines_of(FRC)
    for k in range(FRC_RECORD_LINES, 2 * FRC_RECORD_LINES):
        lines[k] = lines[k].rstrip("\n") + "  \n"
    sols = read_fort8(write(tmp_path, lines))
    ref = read_fort8(FRC)
    assert [s.label for s in sols] == [1, 2, 3]
    for a, b in zip(sols, ref):
        np.testing.assert_array_equal(a.u, b.u)
        np.testing.assert_array_equal(a.par, b.par)


def test_alternating_layouts_read_like_each_file_alone():
    # solutions of two runs interleaved (periodic NTPL=81, algebraic NTPL=1): no run of
    # equal layouts to view at once, so each layout's blocks are gathered
    frc, ab = lines_of(FRC), lines_of(AB)
    frc_records = ["".join(frc[i:i + FRC_RECORD_LINES]) for i in range(0, len(frc), FRC_RECORD_LINES)]
    ab_records = ["".join(ab[i:i + AB_RECORD_LINES]) for i in range(0, len(ab), AB_RECORD_LINES)]
    text = "".join(frc_records[i % 3] + ab_records[i % 6] for i in range(60))
    sols = parse_fort8(text, "s.mixed")
    ref_frc, ref_ab = read_fort8(FRC), read_fort8(AB)
    assert len(sols) == 120
    for i in range(60):
        for s, ref in ((sols[2 * i], ref_frc[i % 3]), (sols[2 * i + 1], ref_ab[i % 6])):
            assert s.header == ref.header and s.free == ref.free
            np.testing.assert_array_equal(s.u, ref.u)
            np.testing.assert_array_equal(s.udot, ref.udot)
            np.testing.assert_array_equal(s.par, ref.par)
    assert sols[1].line == FRC_RECORD_LINES + 1 and sols[2].line == FRC_RECORD_LINES + AB_RECORD_LINES + 1


def test_three_digit_exponent_without_E_and_NaN_in_a_solution(tmp_path):
    lines = lines_of(FRC)
    lines[1] = lines[1][:4 + 19] + "  -2.0507100000-106" + lines[1][4 + 38:]
    lines[2] = lines[2][:4 + 19 * 3] + "                NaN" + lines[2][4 + 19 * 4:]
    s = read_fort8(write(tmp_path, lines))[0]
    assert s.u[0, 0] == -2.05071e-106
    assert np.isnan(s.u[1, 2])
    assert s.u[1, 1] == read_fort8(FRC)[0].u[1, 1]


def test_old_twelve_field_header(tmp_path):
    # AUTO up to 2000 wrote IBR ... NPAR only
    lines = lines_of(AB)
    for k in range(0, len(lines), AB_RECORD_LINES):
        lines[k] = lines[k][:73] + "\n"  # (6I6,I8,I6,I8,3I5): 73 characters
    sols = read_fort8(write(tmp_path, lines))
    assert sols[0].header.NPAR == 11 and sols[0].header.NPARI is None and sols[0].header.IPS is None
    np.testing.assert_array_equal(sols[3].par, read_fort8(AB)[3].par)


def test_empty_file_allowed_when_asked(tmp_path):
    p = tmp_path / "s.empty"
    p.write_text("")
    assert read_fort8(p, allow_empty=True) == []
    assert parse_fort8("", "s.x", allow_empty=True) == []


# ------------------------------------------------------------------ bad input

@pytest.mark.parametrize("offset", [50, 3000, 15000, 30000, 45140])
def test_file_truncated_mid_line_is_a_ParseError(tmp_path, offset):
    data = FRC.read_bytes()[:offset]
    p = tmp_path / "s.truncated"
    p.write_bytes(data)
    err = parse_error(p)
    assert err.line == data.count(b"\n") + 1 and "truncated" in err.reason


@pytest.mark.parametrize("n_lines", [1, 100, FRC_RECORD_LINES + 1, 2 * FRC_RECORD_LINES + 166])
def test_file_truncated_at_a_line_end_is_a_ParseError(tmp_path, n_lines):
    p = write(tmp_path, lines_of(FRC)[:n_lines])
    err = parse_error(p)
    assert err.line == n_lines + 1  # the first missing line
    assert "missing" in err.reason


def test_missing_value_on_a_line_is_a_ParseError_at_that_line(tmp_path):
    lines = lines_of(FRC)
    lines[200] = lines[200][:4 + 19] + lines[200][4 + 38:]  # 4 values instead of 5
    err = parse_error(write(tmp_path, lines))
    assert err.line == 201 and "expected 5 values" in err.reason


def test_line_cut_inside_its_last_number_is_a_ParseError(tmp_path):
    lines = lines_of(FRC)
    lines[10] = lines[10].rstrip("\n")[:-2] + "\n"  # E+000 -> E+0: same count, wrong value
    err = parse_error(write(tmp_path, lines))
    assert err.line == 11 and "cut short" in err.reason


def test_line_cut_in_half_is_a_ParseError(tmp_path):
    lines = lines_of(LOR)
    lines[40] = lines[40][:45] + "\n"
    assert parse_error(write(tmp_path, lines)).line == 41


def test_garbage_in_a_number_is_a_ParseError_at_its_line(tmp_path):
    lines = lines_of(FRC)
    lines[250] = lines[250][:30] + "x" + lines[250][31:]
    err = parse_error(write(tmp_path, lines))
    assert err.line == 251 and "not a number" in err.reason


def test_header_that_is_not_AUTOs_is_a_ParseError(tmp_path):
    lines = lines_of(AB)
    lines[AB_RECORD_LINES] = "     1    31    -4\n"
    assert parse_error(write(tmp_path, lines)).line == AB_RECORD_LINES + 1


def test_NROWPR_that_disagrees_with_the_counts_is_a_ParseError(tmp_path):
    lines = lines_of(AB)
    lines[0] = lines[0][:50] + f"{7:8d}" + lines[0][58:]  # NROWPR is I8 in columns 51-58
    err = parse_error(write(tmp_path, lines))
    assert err.line == 1 and "NROWPR" in err.reason


def test_empty_file_is_a_ParseError(tmp_path):
    p = tmp_path / "s.empty"
    p.write_text("")
    assert parse_error(p).line == 1


def test_binary_file_is_a_ParseError(tmp_path):
    p = tmp_path / "s.gz"
    p.write_bytes(gzip.compress(FRC.read_bytes()))
    assert "binary" in parse_error(p).reason


@pytest.mark.auto
def test_every_demo_solution_file_reads(demo_runs):
    # the demos of conftest (all problem types): nothing raises, every record is used
    for name in STAGE_NAMES:
        run = demo_runs[name]
        sols = read_fort8(run.s, allow_empty=True)
        assert sum(1 + s.header.NROWPR for s in sols) == len(run.s.read_bytes().splitlines())


# ------------------------------------------------------------------ the bulk number decoder

def _es19(x: float) -> str:
    """x as Fortran's ES19.10E3 (what AUTO writes)."""
    mantissa, exp = f"{x:.10E}".split("E")
    return f"{mantissa}E{int(exp):+04d}".rjust(19)


def test_bulk_number_decoder_is_bit_identical_to_float():
    # random doubles over the whole range, both signs, and the edge cases of the fast
    # path (exponents -12..32 are exact; beyond, numpy's string conversion takes over)
    rng = np.random.default_rng(7)
    values = rng.uniform(-1, 1, 20000) * 10.0 ** rng.integers(-320, 308, 20000)
    values = np.concatenate([values, [0.0, -0.0, 5e-324, -2.2250738585072014e-308, 1.7976931348623157e308,
                                      1e22, 1e23, 1e-12, 1e-13, 9.9999999999e32, 1e33, 0.1, -0.3]])
    tokens = [_es19(float(v)) for v in values] + ["                NaN", "  -2.0507100000-106",
                                                   "   1.0000000000D+00", "           Infinity"]
    fields = np.frombuffer("".join(tokens).encode(), np.uint8).reshape(-1, 19)
    decoded = decode_fields(fields)
    expected = np.array([parse_number(t) for t in tokens])
    assert np.array_equal(decoded, expected, equal_nan=True)
    assert np.array_equal(np.signbit(decoded), np.signbit(expected))


def test_bulk_number_decoder_never_accepts_a_corrupted_field():
    # one byte of real AUTO fields replaced by anything: what the fast kernel accepts as
    # canonical must be exactly what float() reads from the same 19 characters
    from flexmech_auto.fortfiles.number_format import decode_canonical

    lines = [x for x in lines_of(FRC)[1:82]]
    fields = np.frombuffer("".join(x[4:4 + 95] for x in lines).encode(), np.uint8).reshape(-1, 19)
    rng = np.random.default_rng(11)
    corrupt = np.repeat(fields, 400, axis=0).copy()
    corrupt[np.arange(len(corrupt)), rng.integers(0, 19, len(corrupt))] = rng.integers(0, 256, len(corrupt))
    words = [np.ascontiguousarray(corrupt[:, a:a + 8]).view("<u8").ravel() for a in (0, 8, 11)]
    values, good = decode_canonical(*words)
    assert 0 < good.sum() < len(good)
    for i in np.flatnonzero(good):
        token = corrupt[i].tobytes()
        assert values[i] == float(token) and np.signbit(values[i]) == np.signbit(float(token)), token
