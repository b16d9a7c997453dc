"""The course map and the checks of Chapter 1."""

import math

import pytest

from lifter_lib import course
from lifter_lib.course import checks
from lifter_lib.course.chapters import navigation
from lifter_lib.machine.linkage import Linkage


def test_navigation_links_neighbours():
    names = [c[0] for c in course.CHAPTERS]
    for i, name in enumerate(names):
        nav = navigation(name)
        assert "[Contents](00-start-here.ipynb)" in nav
        if i > 0:
            assert f"({names[i - 1]})" in nav.split("|")[0]
        if i + 1 < len(names):
            assert f"({names[i + 1]})" in nav.split("|")[2]
    with pytest.raises(ValueError):
        navigation("99-missing.ipynb")


def test_chapter1_checks_accept_right_and_reject_wrong():
    k = Linkage()
    assert checks.check("1.2", k.y_max - k.y_min)
    assert not checks.check("1.2", 0.05)
    assert not checks.check("1.2", "a lot")
    assert checks.check("1.3", math.degrees(k.theta_top - k.theta_bottom))
    assert not checks.check("1.3", 180.0)
    k2 = Linkage(L2=0.3)
    assert checks.check("1.4", 0.3, k2.stroke)
    assert not checks.check("1.4", 0.3, k.stroke)
    r = checks.check("1.2", 0.05)
    assert "Not yet" in repr(r) and "L2 ± L1" in repr(r)
