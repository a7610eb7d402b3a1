"""The one validation layer: each check names the field and the rule in its message."""
import math

import numpy as np
import pytest

from entromap.pose import Pose
from entromap.validate import (check_array, check_instance, did_you_mean, flag, integer, non_negative, number, one_of,
                               positive)


@pytest.mark.parametrize("check, val, message", [
    (lambda v: positive("A.x", v), 0.0, "A.x must be a finite number > 0, got 0.0"),
    (lambda v: positive("A.x", v), math.inf, "A.x must be a finite number > 0, got inf"),
    (lambda v: non_negative("A.x", v), math.nan, "A.x must be a finite number >= 0, got nan"),
    (lambda v: non_negative("A.x", v), True, "A.x must be a finite number >= 0, got True"),
    (lambda v: non_negative("A.x", v), "1", "A.x must be a finite number >= 0, got '1'"),
    (lambda v: number("A.f", v, 0, 1, lo_open=True), 0.0, "A.f must be a finite number in (0, 1], got 0.0"),
    (lambda v: number("A.f", v, 0, 1, hi_open=True), 1.0, "A.f must be a finite number in [0, 1), got 1.0"),
    (lambda v: integer("A.n", v, 2, 1024), 1025, "A.n must be an integer in [2, 1024], got 1025"),
    (lambda v: integer("A.n", v, 1), 2.0, "A.n must be an integer >= 1, got 2.0"),
    (lambda v: one_of("A.mode", v, ("truth", "ceiling")), "sky", "A.mode must be one of truth, ceiling, got 'sky'"),
    (lambda v: one_of("A.mode", v, ("truth", "ceiling")), None, "A.mode must be one of truth, ceiling, got None"),
    (lambda v: one_of("A.mode", v, ("truth", "ceiling")), "ceilng",
     "A.mode must be one of truth, ceiling, got 'ceilng' (did you mean 'ceiling'?)"),
    (lambda v: flag("A.on", v), 1, "A.on must be a bool, got 1"),
])
def test_bad_values_are_named_with_the_rule(check, val, message):
    with pytest.raises(ValueError) as err:
        check(val)
    assert str(err.value) == message


def test_did_you_mean_names_only_close_names():
    assert did_you_mean("robts", ["robots", "seed", "bins"]) == " (did you mean 'robots'?)"
    assert did_you_mean("xyz", ["robots", "seed"]) == ""
    assert did_you_mean(3, ["robots"]) == ""


@pytest.mark.parametrize("check, val", [
    (lambda v: positive("x", v), 1e-300), (lambda v: non_negative("x", v), 0), (lambda v: non_negative("x", v),
                                                                               np.float32(2.5)),
    (lambda v: number("f", v, 0, 1, lo_open=True), 1.0), (lambda v: integer("n", v, 2, 1024), np.int64(1024)),
])
def test_good_values_pass(check, val):
    check(val)


def test_checks_return_the_value_as_a_python_number():
    for got, want in ((positive("x", np.float32(2.5)), 2.5), (non_negative("x", 0), 0.0),
                      (number("x", np.float64(0.25), 0, 1), 0.25), (integer("n", np.int64(7), 1), 7)):
        assert got == want and type(got) is type(want)
    one_of("mode", "truth", ("truth", "ceiling"))
    flag("on", np.bool_(False))


def test_a_wrong_type_is_a_type_error_naming_the_argument():
    pose = Pose([0, 0, 0])
    assert check_instance("pose", pose, Pose) is pose
    with pytest.raises(TypeError, match="pose must be an instance of Pose, got tuple"):
        check_instance("pose", (0, 0, 0), Pose)
    with pytest.raises(TypeError, match="rng must be an instance of int or float, got str"):
        check_instance("rng", "1", (int, float))


@pytest.mark.parametrize("val, shape, message", [
    ([[0, 0]], (None, 3), r"must have shape \(N, 3\), got \(1, 2\)"),
    ([0, 0, 0, 0], (3,), r"must have shape \(3,\), got \(4,\)"),
    ([["a", "b", "c"]], (None, 3), "must be a numeric array"),
    ([[0, np.nan, 0], [1, 1, 1]], (None, 3), r"has 1 row\(s\) with NaN or inf"),
    ([0, np.inf, 0], (3,), "must be finite"),
])
def test_check_array_names_the_argument_and_the_problem(val, shape, message):
    with pytest.raises(ValueError, match="points " + message):
        check_array("points", val, shape)


def test_check_array_returns_float64_of_the_shape():
    out = check_array("points", np.arange(6, dtype=np.int32).reshape(2, 3), (None, 3))
    assert out.dtype == np.float64 and out.shape == (2, 3)
