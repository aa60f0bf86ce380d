"""The runner against the real AUTO: build, cache, run, keep raw output, explain failures.

Smoke model (tests/models/forced_oscillator.c): x'' + 2 zeta x' + x = A cos(Omega t),
made autonomous with AUTO demo frc's appended oscillator and continued in Omega.
"""
import shutil
from pathlib import Path

import numpy as np
import pytest

from flexmech_auto.fortfiles import read_fort7
from flexmech_auto.runner import (
    AutoBuildError,
    AutoInstall,
    AutoNotFoundError,
    AutoRunError,
    AutoTimeoutError,
    build_executable,
    run_auto,
)

MODELS = Path(__file__).resolve().parent / "models"

pytestmark = pytest.mark.auto


def _exact_amplitude(omega, force=1.0, zeta=0.1):
    """|H| A with H = 1 / (1 - Omega^2 + 2 i zeta Omega): the steady response amplitude."""
    return force / np.sqrt((1.0 - omega**2) ** 2 + (2.0 * zeta * omega) ** 2)


@pytest.fixture(scope="module")
def oscillator_run(auto_install, exe_cache, tmp_path_factory):
    exe = build_executable(MODELS / "forced_oscillator.c", auto_install, exe_cache)
    return run_auto(exe, MODELS / "c.forced_oscillator", tmp_path_factory.mktemp("fo"), "fo")


def test_forced_oscillator_amplitude_matches_exact_response(oscillator_run):
    # Every continuation point from Omega = 0.5 to 2, through resonance: the AUTO amplitude
    # (sqrt(2) * L2 norm of x, from PVLS) against |H| A, to 1e-6 relative.
    (branch,) = read_fort7(oscillator_run.b)
    omega = branch.column("OMEGA")
    amplitude = branch.column("AMPLITUDE")
    assert omega.min() == pytest.approx(0.5) and omega.max() == pytest.approx(2.0)
    assert len(omega) > 20
    np.testing.assert_allclose(amplitude, _exact_amplitude(omega), rtol=1e-6)
    # the user zeros at Omega = 0.8, 1.0, 1.2 and the stop at 2.0 are located (UZ) and hit exactly
    is_uz = np.array(branch.type_names) == "UZ"
    uz = omega[is_uz]
    np.testing.assert_allclose(np.sort(uz), [0.8, 1.0, 1.2, 2.0], rtol=1e-6)   # located to EPSS
    np.testing.assert_allclose(amplitude[is_uz], _exact_amplitude(uz), rtol=1e-6)


def test_forced_oscillator_run_keeps_raw_output_named_like_autos_clui(oscillator_run):
    for path in (oscillator_run.b, oscillator_run.s, oscillator_run.d):
        assert path.is_file() and path.stat().st_size > 0
    assert (oscillator_run.workdir / "c.fo").read_text() == (MODELS / "c.forced_oscillator").read_text()
    assert "Total Time" in oscillator_run.stdout
    assert not list(oscillator_run.workdir.glob("fort.*")), "scratch files left behind"


def test_build_is_cached_by_source_hash(auto_install, tmp_path):
    src = tmp_path / "fo.c"
    shutil.copy(MODELS / "forced_oscillator.c", src)
    first = build_executable(src, auto_install, tmp_path / "cache")
    mtime = first.stat().st_mtime_ns
    assert build_executable(src, auto_install, tmp_path / "cache") == first
    assert first.stat().st_mtime_ns == mtime  # not rebuilt
    src.write_text(src.read_text() + "\n/* changed */\n")
    assert build_executable(src, auto_install, tmp_path / "cache") != first


def test_compiler_error_is_quoted(auto_install, tmp_path):
    bad = tmp_path / "bad.c"
    bad.write_text('#include "auto_f2c.h"\nint func(void) { return undeclared_name; }\n')
    with pytest.raises(AutoBuildError, match="undeclared_name"):
        build_executable(bad, auto_install, tmp_path / "cache")


def test_missing_auto_dir_lists_where_it_looked(tmp_path):
    with pytest.raises(AutoNotFoundError, match="make auto") as info:
        AutoInstall.locate(tmp_path / "nowhere")
    assert str(tmp_path / "nowhere") in str(info.value)


def test_auto_failure_keeps_output_and_quotes_it(auto_install, exe_cache, tmp_path):
    # A constants file AUTO cannot read: the run fails and its output is kept, not lost.
    exe = build_executable(MODELS / "forced_oscillator.c", auto_install, exe_cache)
    bad = tmp_path / "c.bad"
    bad.write_text("NDIM = 4, IPS = 2, ICP = ['NO_SUCH_PARAMETER']\n")
    with pytest.raises(AutoRunError) as info:
        run_auto(exe, bad, tmp_path / "run", "bad")
    assert "bad" in str(info.value)
    assert (tmp_path / "run" / "stdout.bad.failed").is_file()


def test_timeout_is_reported(auto_install, exe_cache, tmp_path):
    exe = build_executable(MODELS / "forced_oscillator.c", auto_install, exe_cache)
    slow = tmp_path / "c.slow"
    text = (MODELS / "c.forced_oscillator").read_text()
    slow.write_text(text.replace("NMX=  200", "NMX=1000000").replace("UZSTOP = {'OMEGA': 2.0}", "")
                    .replace("DSMAX=  0.05", "DSMAX=  1e-4"))
    with pytest.raises(AutoTimeoutError, match="exceeded"):
        run_auto(exe, slow, tmp_path / "run", "slow", timeout=0.5)


def test_auto_is_stopped_at_its_first_nan_point_and_keeps_what_came_before(auto_install, tmp_path):
    # A FUNC that answers NaN beyond Omega = 1.1 (as a mechanism that cannot assemble once
    # did): AUTO itself would go on writing NaN points to NMX; the runner stops it at the
    # first one and keeps the good points, with fort.7 and fort.9 cut before the NaN.
    src = tmp_path / "nan_oscillator.c"
    text = (MODELS / "forced_oscillator.c").read_text()
    text = text.replace("f[U_XDOT] = force * c - 2.0 * zeta * xdot - x;",
                        "f[U_XDOT] = omega > 1.1 ? NAN : force * c - 2.0 * zeta * xdot - x;")
    src.write_text(text)
    exe = build_executable(src, auto_install, tmp_path / "cache")
    result = run_auto(exe, MODELS / "c.forced_oscillator", tmp_path / "run", "nan", timeout=60)
    assert "NaN" in result.stopped
    (branch,) = read_fort7(result.b)
    omega = branch.column("OMEGA")
    assert np.all(np.isfinite(branch.data)) and 1.0 < omega.max() <= 1.1 + 0.05
    from flexmech_auto.fortfiles import read_fort8, read_fort9
    assert len(read_fort9(result.d)) > 0
    read_fort8(result.s, allow_empty=True)     # whole records only
