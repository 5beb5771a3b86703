"""The argument check the LeafSystems share."""

import numpy as np
import pytest

from hapticsim.systems.control.force_rendering import ForceRendering
from hapticsim.systems.validation import positive_int


def test_positive_int_accepts_python_and_numpy_integers():
    assert positive_int("n", 3) == 3 and positive_int("n", np.int64(2)) == 2
    assert type(positive_int("n", np.int64(2))) is int


@pytest.mark.parametrize("value", [0, -1, 2.0, True, "3", None])
def test_positive_int_refuses_anything_else_naming_the_argument(value):
    with pytest.raises(ValueError, match="num_joints must be a positive integer"):
        positive_int("num_joints", value)


def test_a_system_refuses_a_bad_size_through_it():
    with pytest.raises(ValueError, match="num_joints"):
        ForceRendering(lambda theta: np.zeros((3, 3)), 0)
