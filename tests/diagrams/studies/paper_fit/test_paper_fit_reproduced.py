"""The claim that the fits reproduce the shipped values, checked on the fit that is cheap to rerun: the five-link
friction estimate's fraction (step 2 of five_link.py, six simulated runs), from the shipped step-1 values. The
other fits (the delta fit, five-link step 1 and the clamp) take minutes to tens of minutes and are not rerun."""

import pytest

from hapticsim.diagrams.devices import get_device
from hapticsim.diagrams.studies.paper_fit import five_link
from hapticsim.diagrams.studies.paper_fit.tags import scenario_fitted_values


@pytest.mark.slow
def test_rerunning_the_estimate_fit_from_the_shipped_values_gives_the_shipped_fraction():
    tags = scenario_fitted_values(five_link.FIT_SCENARIO)
    fitted = get_device("five-link").load_parameters("paper-fit")
    coulomb = tags[five_link.FRICTION].value
    x = {"coulomb_1": coulomb[0], "coulomb_23": coulomb[1], "M_G": fitted.M_G, "M_Ar": fitted.M_Ar}
    fraction = five_link.fit_fraction(get_device("five-link").load_parameters(), x, tags[five_link.ENCODER].value,
                                      tags[five_link.JERK].value)
    # As fit() rounds it before shipping; the shipped estimate is that fraction of each joint's level.
    assert round(fraction, 2) == round(tags[five_link.ESTIMATE].fraction, 2)
    assert [round(round(fraction, 2) * c, 4) for c in coulomb] == tags[five_link.ESTIMATE].value
