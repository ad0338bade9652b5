"""A measure written in Python equals its built-in twin; parameters, errors, listing."""
import numpy as np
import pytest

import ibatm
from conftest import small_config


class PyMaxIntensity:
    """max_intensity (measures/max_intensity.h) in numpy: the rise of s above its running max."""
    name = "py_max_intensity"
    needs = "s"
    description = "max_intensity, vectorised in numpy"
    state = "running max of s"

    def first(self, seg, state):
        state[0] = seg.s[0]

    def step(self, seg, state):
        run = np.maximum.accumulate(np.concatenate((state[:1], seg.s)))
        state[0] = run[-1]
        return np.maximum(0, seg.s - run[:-1])


class PyMaxGradient:
    """max_gradient (the rise of g above its running max), with a scale parameter."""
    name = "py_max_gradient"
    needs = "g"

    def __init__(self, scale=1.0):
        self.scale = float(scale)

    def first(self, seg, state):
        state[0] = seg.g[0]

    def step(self, seg, state):
        run = np.maximum.accumulate(np.concatenate((state[:1], seg.g)))
        state[0] = run[-1]
        return self.scale * np.maximum(0, seg.g - run[:-1])


ibatm.register_measure(PyMaxIntensity)
ibatm.register_measure(PyMaxGradient)
CONFIG = small_config(camera={"type": "orbit", "azimuth": 40, "elevation": 25, "width": 32, "height": 24})


@pytest.mark.parametrize("overrides", [{}, {"sampling.skipping": False}, {"sampling.precision": "double"},
                                       {"sampling.step": 0.5, "compositing.mode": "ibatm"}])
def test_python_max_intensity_equals_the_built_in(shepp, overrides):
    builtin = ibatm.render(CONFIG, volume=shepp, overrides=overrides, compositing__weights={"max_intensity": 1})
    python = ibatm.render(CONFIG, volume=shepp, overrides=overrides, compositing__weights={"py_max_intensity": 1})
    assert np.abs(python.hdr - builtin.hdr).max() <= 1e-6
    assert np.abs(python.hdr - ibatm.render(CONFIG, volume=shepp, compositing__mode="dvr").hdr).max() > 1e-2


def test_a_python_measure_mixes_with_built_ins_and_takes_parameters(shepp):
    builtin = ibatm.render(CONFIG, volume=shepp, compositing__weights={"max_intensity": 0.5, "max_gradient": 3})
    python = ibatm.render(CONFIG, volume=shepp, compositing__weights={"max_intensity": 0.5, "py_max_gradient": 1},
                          compositing__measures={"py_max_gradient": {"scale": 3}})
    assert np.abs(python.hdr - builtin.hdr).max() <= 1e-5


def test_python_measures_are_listed():
    listed = {m["name"]: m for m in ibatm.measures()}
    assert listed["py_max_intensity"]["origin"] == "python"
    assert listed["py_max_intensity"]["needs"] == "s" and listed["py_max_gradient"]["needs"] == "g"
    assert listed["py_max_intensity"]["description"] == "max_intensity, vectorised in numpy"
    assert listed["max_intensity"]["origin"] == "built-in"


def test_errors_in_a_python_measure_are_raised(shepp):
    class Broken:
        name = "py_broken"

        def step(self, seg, state):
            raise ZeroDivisionError("broken on purpose")

    class WrongLength:
        name = "py_wrong_length"

        def step(self, seg, state):
            return np.zeros(len(seg) + 1)

    ibatm.register_measure(Broken)
    ibatm.register_measure(WrongLength)
    with pytest.raises(ZeroDivisionError, match="broken on purpose"):
        ibatm.render(CONFIG, volume=shepp, compositing__weights={"py_broken": 1})
    with pytest.raises(ValueError, match="one δ per sample"):
        ibatm.render(CONFIG, volume=shepp, compositing__weights={"py_wrong_length": 1})
    with pytest.raises(ibatm.ConfigError, match="constructor raised"):
        ibatm.render(CONFIG, volume=shepp, compositing__weights={"py_max_gradient": 1},
                     compositing__measures={"py_max_gradient": {"scael": 3}})


def test_registering_again_replaces_a_python_class_but_not_a_built_in(shepp):
    class Zero:
        name = "py_replaced"

        def step(self, seg, state):
            return np.zeros(len(seg))

    class Intensity(PyMaxIntensity):
        name = "py_replaced"

    ibatm.register_measure(Zero)
    dvr = ibatm.render(CONFIG, volume=shepp, compositing__mode="dvr").hdr
    zero = ibatm.render(CONFIG, volume=shepp, compositing__weights={"py_replaced": 1}).hdr
    assert np.abs(zero - dvr).max() <= 1e-6
    ibatm.register_measure(Intensity)
    replaced = ibatm.render(CONFIG, volume=shepp, compositing__weights={"py_replaced": 1}).hdr
    assert np.abs(replaced - dvr).max() > 1e-2

    class Clash(PyMaxIntensity):
        name = "max_intensity"

    with pytest.raises(ibatm.ValueError, match="already registered"):
        ibatm.register_measure(Clash)
    with pytest.raises(ibatm.ValueError, match="needs"):
        ibatm.register_measure(type("BadNeeds", (PyMaxIntensity,), {"name": "py_bad_needs", "needs": "q"}))
