"""Boundary values and source powers as functions of t: the expression grammar, tables,
their exact rates, and the scene-file errors (one line, naming the key)."""

import math

import pytest

from cfcore.scene import SceneError
from cfcore.scene_file import scene_from_toml, scene_to_toml
from cfcore.timefunc import TimeFunction

SCENE = """
id = "ramp"
[material]
k = 1.0
rho = 1.0
c = 1.0
[domain]
shape = "interval"
size = [1.0]
[[boundary]]
side = "left"
kind = "temperature"
value = {value}
[[source]]
shape = "gaussian"
power = {power}
position = [0.5]
radius = 0.1
[time]
end = 0.1
dt = 0.01
"""


def scene(value="1.0", power="2.0"):
    return scene_from_toml(SCENE.format(value=value, power=power))


@pytest.mark.parametrize("text, t, expected", [
    ("100*min(t/0.1, 1)", 0.05, 50.0),
    ("100*min(t/0.1, 1)", 0.3, 100.0),
    ("2^3^2", 0.0, 512.0),            # right-associative power
    ("-2**2", 0.0, -4.0),             # unary minus binds looser than the power
    ("1 - 2 - 3", 0.0, -4.0),         # left-associative
    ("8 / 4 / 2", 0.0, 1.0),
    ("3*step(t - 0.5)", 0.5, 3.0),
    ("max(t, 1, 2) + abs(-t)", 0.25, 2.25),
    ("exp(-t)*sin(pi*t) + cos(t)^2 + sqrt(t) + tanh(t) + log(1 + t) + e", 0.5,
     math.exp(-0.5) * math.sin(math.pi * 0.5) + math.cos(0.5) ** 2 + math.sqrt(0.5)
     + math.tanh(0.5) + math.log(1.5) + math.e),
    (".5e1 + 1E-1*t", 2.0, 5.2),
])
def test_expression_values(text, t, expected):
    f = TimeFunction.parse(text, "k")
    assert f.at(t) == pytest.approx(expected, rel=1e-14, abs=1e-14), (text, f.at(t))


@pytest.mark.parametrize("text", ["100*min(t/0.1, 1)", "exp(-t)*sin(pi*t)", "t^3 - 2*t",
                                  "2^t", "max(t*t, 0.1) / (1 + t)", "sqrt(1 + t)*cos(t)^2"])
@pytest.mark.parametrize("t", [0.03, 0.37, 1.3])
def test_expression_rates_are_the_derivative(text, t):
    f = TimeFunction.parse(text, "k")
    h = 1e-6
    fd = (f.at(t + h) - f.at(t - h)) / (2 * h)
    assert f.rate(t) == pytest.approx(fd, rel=1e-7, abs=1e-7), (text, t, f.rate(t), fd)


def test_kink_rates_are_the_mean_slope_for_tables_and_expressions():
    table = TimeFunction.table([0.0, 0.1, 0.3], [0.0, 100.0, 0.0], "k")
    assert table.evaluate(0.05) == pytest.approx((50.0, 1000.0))
    assert table.evaluate(0.0) == (0.0, 1000.0)  # t = 0: the data's own (right) slope
    assert table.evaluate(0.1) == pytest.approx((100.0, 0.5 * (1000.0 - 500.0)))
    assert table.evaluate(0.5) == (0.0, 0.0) and table.evaluate(-1.0) == (0.0, 0.0)
    ramp = TimeFunction.parse("100*min(t/0.1, 1)", "k")
    assert ramp.rate(0.1) == pytest.approx(500.0), ramp.rate(0.1)


@pytest.mark.parametrize("value, message", [
    ('"100*min(t/0.1, x)"', "boundary[0].value: unknown name 'x' (allowed: t, pi, e, exp, log, "
     "sin, cos, tanh, sqrt, abs, step, min, max) in '100*min(t/0.1, x)'"),
    ('"1/t"', "boundary[0].value: '1/t' cannot be evaluated at t = 0 (division by zero)"),
    ('"2*(t + 1"', "boundary[0].value: unexpected end (expected ')') in '2*(t + 1'"),
    ('"2 t"', "boundary[0].value: unexpected 't' in '2 t'"),
    ('"t; import os"', "boundary[0].value: unexpected ';' in 't; import os'"),
    ('"__import__(1)"', "boundary[0].value: unknown name '__import__' (allowed: t, pi, e, exp, "
     "log, sin, cos, tanh, sqrt, abs, step, min, max) in '__import__(1)'"),
    ('"min(t)"', "boundary[0].value: min() takes at least 2 argument(s), got 1 in 'min(t)'"),
    ('"sqrt(t - 1)"', "boundary[0].value: 'sqrt(t - 1)' cannot be evaluated at t = 0 "
     "(math domain error)"),
    ("{ t = [0.0, 0.0], values = [1.0, 2.0] }",
     "boundary[0].value.t must be strictly increasing, got [0.0, 0.0]"),
    ("{ t = [0.0, 1.0], values = [1.0] }",
     "boundary[0].value needs as many values as times (at least one), got 2 times and 1 values"),
    ("{ t = [0.0], vals = [1.0] }",
     "unknown key 'boundary[0].value.vals' (did you mean 'boundary[0].value.values'?)"),
    ("{ t = [0.0, 'a'], values = [1.0, 2.0] }",
     "boundary[0].value.t[1] must be a number, got 'a'"),
])
def test_bad_boundary_values_are_one_line_errors(value, message):
    with pytest.raises(SceneError) as err:
        scene(value=value)
    assert str(err.value) == message


def test_bad_source_power_names_its_key():
    with pytest.raises(SceneError) as err:
        scene(power='"1/(t - 0)"')
    assert str(err.value) == ("source[0].power: '1/(t - 0)' cannot be evaluated at t = 0 "
                              "(division by zero)")


@pytest.mark.parametrize("value, power", [
    ('"100*min(t/0.1, 1)"', '"50*(1 - cos(2*pi*t/0.02))"'),
    ("{ t = [0.0, 0.05], values = [0.0, 100.0] }",
     "{ t = [0.0, 0.01, 0.02], values = [0, 5, 0] }"),
])
def test_time_data_round_trip_through_toml(value, power):
    s = scene(value=value, power=power)
    assert s.time_dependent
    again = scene_from_toml(scene_to_toml(s))
    assert again == s
    assert again.boundaries[0].value_at([[0.0]], 0.025)[0] == s.boundaries[0].value_at(
        [[0.0]], 0.025)[0]
    assert not scene().time_dependent


def test_an_infinite_rate_is_refused_only_where_the_rate_is_used():
    s = scene(value='"1 + t"', power='"2*sqrt(t)"')  # a source power needs no rate
    assert s.sources[0].power_at(0.25) == pytest.approx(1.0)
    with pytest.raises(SceneError) as err:
        scene(value='"100*sqrt(t)"')
    assert str(err.value) == ("boundary[0].value: the rate of '100*sqrt(t)' is not finite at "
                              "t = 0 (a prescribed temperature needs a finite d/dt)")
