"""The bindings give the C++ library's numbers to the last bit (tests/python/oracle.cpp prints them)."""
import json
import os
import subprocess

import numpy as np
import pytest

from fulcrum import kinematics as k


def hexes(values, shape):
    return np.array([float.fromhex(v) for v in values]).reshape(shape)


@pytest.fixture(scope="module")
def oracle():
    exe = os.environ.get("FULCRUM_PYTHON_ORACLE")
    if not exe or not os.path.exists(exe):
        pytest.skip("FULCRUM_PYTHON_ORACLE not set (run through CTest: python.pytest)")
    return json.loads(subprocess.run([exe], check=True, capture_output=True, text=True).stdout)


def test_forward_inverse_nearest_bit_for_bit(oracle):
    assert len(oracle["opw"]) == 60
    for case in oracle["opw"]:
        m = k.robot_model(case["robot"])
        q = hexes(case["q"], (6,))
        T = k.forward(m.geometry, q)
        assert np.array_equal(T, hexes(case["T"], (4, 4)))
        sol = k.inverse(m.geometry, T)
        assert np.array_equal(sol.q, hexes(case["branches"], (8, 6)))
        assert list(sol.valid) == case["valid"]
        qn, branch = k.nearest(sol, m.limits, q)
        assert np.array_equal(qn, hexes(case["nearest"], (6,))) and branch == case["branch"]


def test_arm_solve_bit_for_bit(oracle):
    c = k.SystemConfig.paper_default()
    a = c.arm("left")
    arm = c.make_arm("left")
    home_robot, home_instrument = a.home
    for case in oracle["arm"]:
        T = a.trocar.straight_tip(hexes(case["p"], (3,)))
        assert np.array_equal(T, hexes(case["T"], (4, 4)))
        q_robot, q_instrument = arm.solve(T, 0.1, home_robot, home_instrument)
        assert np.array_equal(q_robot, hexes(case["robot"], (6,)))
        assert np.array_equal(q_instrument, hexes(case["instrument"], (4,)))
