"""The M = 9.2 apparatus of paper section 4.1.2 in physical units: every analytical
speed the paper reports, computed from the rig's lengths (R1 = a/L) with M = 9.2 and
mu1 = 0.085, within 2e-3 relative (the loose "near 780 rpm" within 3 %); tolerances and
sources are on each record of flexmech_auto.physical.EXPERIMENT_EVENTS."""
import pytest

from flexmech_auto.physical import EXPERIMENT_EVENTS
from flexmech_auto.pipeline import compute_experiment, experiment_table

pytestmark = [pytest.mark.auto, pytest.mark.slow]


@pytest.fixture(scope="module")
def experiment(auto_install, tmp_path_factory):
    return compute_experiment(tmp_path_factory.mktemp("experiment"), install=auto_install, progress=None, workers=2)


def test_experiment_compares_every_reported_speed(experiment):
    compared = {id(e) for case in experiment for e, _, _ in case.comparisons}
    assert compared == {id(e) for e in EXPERIMENT_EVENTS}


@pytest.mark.parametrize("index", range(8))
def test_experiment_speed_matches_paper(experiment, index):
    rows = [(case, e, rpm, which) for case in experiment for e, rpm, which in case.comparisons]
    case, event, rpm, which = rows[index]
    paper = event.rpm_low if which in ("", "low end") else event.rpm_high
    assert rpm is not None, f"no computed {event.type} for the {case.crank_length_in} in crank"
    assert abs(rpm - paper) / paper < event.rel_tol, f"{event.source}: computed {rpm:.1f} rpm"


def test_experiment_table_has_a_row_per_comparison(experiment):
    csv, md = experiment_table(experiment)
    assert len(csv.splitlines()) == 1 + 8 and "| 0.5 | 0.04348 | LP | 994 |" in md
