"""The module's errors: one hierarchy, one-line messages that name the argument (and the first
bad row), the matching built-in class, and no Rust panic reaching Python whatever it is fed.
"""
import math

import numpy as np
import pytest

import brdfkit
from brdfkit import errors

GOOD = np.array([[0.0, 0.0, 1.0], [0.6, 0.0, 0.8]])


def one_line(e):
    text = str(e)
    assert text and "\n" not in text, repr(text)
    return text


def test_hierarchy_derives_from_the_builtins():
    assert issubclass(errors.ArgumentError, (brdfkit.Error, ValueError))
    assert issubclass(errors.ArgumentError, ValueError) and issubclass(errors.DataError, ValueError)
    assert issubclass(errors.LimitError, ValueError)
    assert issubclass(errors.FileError, OSError) and issubclass(errors.EncodeError, OSError)
    assert issubclass(errors.SolverError, RuntimeError)
    for c in (errors.ArgumentError, errors.DataError, errors.LimitError, errors.FileError, errors.EncodeError, errors.SolverError):
        assert issubclass(c, brdfkit.Error)


@pytest.mark.parametrize(
    "call, cls, words",
    [
        (lambda: brdfkit.Model("no-such-model"), errors.ArgumentError, ["no-such-model", "ggx"]),
        (lambda: brdfkit.Model("ggx", alpha=7.0), errors.ArgumentError, ["alpha", "7"]),
        (lambda: brdfkit.Model("ggx", variant="nope"), errors.ArgumentError, ["nope"]),
        (lambda: brdfkit.Model("ggx", fresnel="glass"), errors.ArgumentError, ["fresnel", "glass"]),
        (lambda: brdfkit.Model("ggx", colour=1.0), errors.ArgumentError, ["colour"]),
        (lambda: brdfkit.Model("ggx", alpha=True), errors.ArgumentError, ["alpha", "bool"]),
        (lambda: brdfkit.Model("ggx", kd=[0.1, 0.2]), errors.ArgumentError, ["kd"]),
        (lambda: brdfkit.Model("ggx").eval(np.zeros((4, 2)), GOOD), errors.ArgumentError, ["wi", "(N, 3)", "(4, 2)"]),
        (lambda: brdfkit.Model("ggx").eval(GOOD.astype(complex), GOOD), errors.ArgumentError, ["wi", "complex"]),
        (lambda: brdfkit.Model("ggx").eval(np.array([["a", "b", "c"]]), GOOD), errors.ArgumentError, ["wi"]),
        (lambda: brdfkit.Model("ggx").eval(GOOD, np.array([[0, 0, 1], [0, 0, 2.0]])), errors.ArgumentError, ["wo[1]", "unit"]),
        (lambda: brdfkit.Model("ggx").eval(np.array([[0, 0, 1], [0, 0, 1], [np.nan, 0, 1]]), GOOD[:1]), errors.ArgumentError, ["wi[2]", "finite"]),
        (lambda: brdfkit.Model("ggx").eval(np.tile(GOOD, (2, 1)), np.tile(GOOD, (3, 1))), errors.ArgumentError, ["rows"]),
        (lambda: brdfkit.Model("ggx").eval_angles(4.0, 0, 0.1, 0), errors.ArgumentError, ["theta_i", "pi"]),
        (lambda: brdfkit.Model("ggx").eval_angles(0.1, np.inf, 0.1, 0), errors.ArgumentError, ["phi_i", "finite"]),
        (lambda: brdfkit.Model("ggx").eval_angles(np.zeros(3), 0, np.zeros(4), 0), errors.ArgumentError, ["broadcast"]),
        (lambda: brdfkit.Model("ggx").sample(GOOD, [0.5, 1.0], [[0.1, 0.1], [0.2, 0.2]]), errors.ArgumentError, ["u1", "[0, 1)"]),
        (lambda: brdfkit.Model("ggx").sample(GOOD, [0.5, 0.5], [[0.1, 0.1, 0.1]]), errors.ArgumentError, ["u2", "(N, 2)"]),
        (lambda: brdfkit.Model("ggx").albedo([2.0]), errors.ArgumentError, ["theta_o"]),
        (lambda: brdfkit.Model("ggx").albedo([0.1], samples=0), errors.ArgumentError, ["samples"]),
        (lambda: brdfkit.Model("ggx").check(samples=10), errors.ArgumentError, ["samples"]),
        (lambda: brdfkit.SampleSet(GOOD, GOOD, np.array([[1, 1, 1], [np.nan, 1, 1]])), errors.ArgumentError, ["value[1]"]),
        (lambda: brdfkit.SampleSet(GOOD, GOOD[:1], GOOD), errors.ArgumentError, ["wo", "rows"]),
        (lambda: brdfkit.SampleSet(GOOD, GOOD, GOOD, weight=[1.0, -1.0]), errors.ArgumentError, ["weight[1]", "negative"]),
        (lambda: brdfkit.SampleSet(GOOD, GOOD, GOOD).save("/tmp/x.unknown-ext"), errors.ArgumentError, ["extension"]),
        (lambda: brdfkit.load("/no/such/file.brdf"), errors.FileError, ["/no/such/file.brdf"]),
        (lambda: brdfkit.SampleSet.read("/no/such/file.csv"), errors.FileError, ["/no/such/file.csv"]),
        (lambda: brdfkit.fit(brdfkit.SampleSet(GOOD, GOOD, GOOD), model="ggx", loss="huber"), errors.ArgumentError, ["huber"]),
        (lambda: brdfkit.fit(brdfkit.SampleSet(GOOD, GOOD, GOOD), model="ggx", starts=10**9), errors.ArgumentError, ["starts"]),
        (lambda: brdfkit.fit(brdfkit.SampleSet(GOOD, GOOD, GOOD), model="ggx", fix=["beta"]), errors.ArgumentError, ["beta"]),
        (lambda: brdfkit.fit(brdfkit.SampleSet(GOOD, GOOD, GOOD), model="all"), errors.ArgumentError, ["rank"]),
        (lambda: brdfkit.rank(brdfkit.SampleSet(GOOD, GOOD, GOOD), models="ggx"), errors.ArgumentError, ["models"]),
        (lambda: brdfkit.synth(brdfkit.Model("ggx"), pattern="spiral"), errors.ArgumentError, ["spiral"]),
        (lambda: brdfkit.synth(brdfkit.Model("ggx"), count=10**6, max_samples=1000), errors.LimitError, ["1000"]),
        (lambda: brdfkit.bake.dfg(model="gaussian"), errors.ArgumentError, ["model", "gaussian"]),
        (lambda: brdfkit.bake.dfg(size=0), errors.ArgumentError, ["size"]),
        (lambda: brdfkit.bake.normal_map(np.full((4, 4), 2.0)), errors.ArgumentError, ["height", "[0, 1]"]),
        (lambda: brdfkit.bake.normal_map(np.zeros(5)), errors.ArgumentError, ["height", "2-D"]),
        (lambda: brdfkit.bake.save(np.zeros((2, 2)), "/tmp/x.exr", {"kind": "dfg"}), errors.ArgumentError, ["manifest"]),
        (lambda: brdfkit.plot.lobe(brdfkit.Model("ggx"), quantity="power"), errors.ArgumentError, ["quantity", "power"]),
        (lambda: brdfkit.plot.lobe(brdfkit.Model("ggx"), path="/tmp/lobe.gif"), errors.ArgumentError, ["gif"]),
        (lambda: brdfkit.plot.lobe([]), errors.ArgumentError, ["sources"]),
        (lambda: brdfkit.plot.slice(brdfkit.Model("ggx"), channel="rgb"), errors.ArgumentError, ["channel"]),
        (lambda: brdfkit.colour.spectrum_to_xyz([400, 500], [[1, 2, 3]]), errors.ArgumentError, ["values"]),
        (lambda: brdfkit.colour.spectrum_to_xyz([500, 400], [1, 2]), errors.DataError, ["increase"]),
        (lambda: brdfkit.colour.xyz_to_srgb([[1, 2]]), errors.ArgumentError, ["xyz"]),
        (lambda: brdfkit.colour.conductor("/no/such/gold.yml"), errors.FileError, ["gold.yml"]),
        (lambda: brdfkit.Model.from_fit({"model": "ggx"}), errors.DataError, ["fit"]),
        (lambda: brdfkit.Fit.load("/no/such/fit.json"), errors.FileError, ["fit.json"]),
    ],
)
def test_error_cases_raise_their_class_with_one_line(call, cls, words):
    with pytest.raises(cls) as e:
        call()
    text = one_line(e.value)
    for w in words:
        assert w in text, f"{w!r} not in {text!r}"


def test_malformed_files_are_data_errors(tmp_path):
    bad = tmp_path / "bad.csv"
    bad.write_text("# brdfkit samples v1 units=deg\ntheta_i,phi_i,theta_o,phi_o,r,g,b\n10,0,20,180,0.1,zz,0.1\n")
    with pytest.raises(errors.DataError) as e:
        brdfkit.SampleSet.read(bad)
    assert "bad.csv" in one_line(e.value)
    with pytest.raises(errors.DataError):
        brdfkit.fit(bad, model="ggx")
    fit = tmp_path / "fit.json"
    fit.write_text("{not json")
    with pytest.raises(errors.DataError) as e:
        brdfkit.Model.from_fit(fit)
    assert "fit.json" in one_line(e.value)


def test_unwritable_output_is_a_file_error(tmp_path):
    s = brdfkit.SampleSet(GOOD, GOOD, GOOD)
    with pytest.raises(errors.FileError) as e:
        s.save(tmp_path / "no-such-folder" / "s.csv")
    assert isinstance(e.value, OSError)
    one_line(e.value)


# Values that break naive code: NaN, infinities, huge and negative numbers, empty and
# oddly shaped arrays, wrong types. Every entry point gets each in each argument position.
HOSTILE = [
    None, "", "ggx", -1, 0, 2**70, math.nan, math.inf, -math.inf, 1e308, -0.0, True, b"\xff",
    [], [[]], [1, 2], [[math.nan] * 3], np.zeros((0, 3)), np.zeros((3,)), np.zeros((2, 3, 3)),
    np.full((2, 3), np.inf), np.array([[1e300, 0, 0]]), np.array([None, 1], dtype=object), {"a": 1},
    np.zeros((2, 2), dtype=np.complex128), "\u0000", "x" * 100_000,
]

MODEL = brdfkit.Model("ggx")
SET = brdfkit.SampleSet(GOOD, GOOD, GOOD * 0.1)

ENTRY_POINTS = {
    "Model": (brdfkit.Model, ["ggx", None]),
    "Model.eval": (MODEL.eval, [GOOD, GOOD]),
    "Model.eval_angles": (MODEL.eval_angles, [0.1, 0.0, 0.2, 0.0]),
    "Model.sample": (MODEL.sample, [GOOD, [0.1, 0.2], [[0.1, 0.2], [0.3, 0.4]]]),
    "Model.pdf": (MODEL.pdf, [GOOD, GOOD]),
    "Model.albedo": (MODEL.albedo, [[0.1], 64]),
    "Model.with_params": (lambda v: MODEL.with_params(alpha=v), [0.2]),
    "Model.from_fit": (brdfkit.Model.from_fit, [{"model": "ggx"}]),
    "SampleSet": (brdfkit.SampleSet, [GOOD, GOOD, GOOD]),
    "SampleSet.read": (brdfkit.SampleSet.read, ["/no/such.csv"]),
    "load": (brdfkit.load, ["/no/such.brdf"]),
    "synth": (brdfkit.synth, [MODEL, "uniform", 10]),
    "fit": (lambda s, m, st: brdfkit.fit(s, model=m, starts=st, max_iters=5), [SET, "lambert", 1]),
    "bake.dfg": (brdfkit.bake.dfg, ["ggx", 4, 16]),
    "bake.albedo": (brdfkit.bake.albedo, ["ggx", "smith", 4, 16]),
    "bake.slice": (brdfkit.bake.slice, [MODEL, 4, 4]),
    "bake.toon": (brdfkit.bake.toon, ["diffuse", 3]),
    "bake.normal_map": (brdfkit.bake.normal_map, [np.zeros((3, 3))]),
    "bake.cone_map": (brdfkit.bake.cone_map, [np.zeros((3, 3))]),
    "bake.save": (brdfkit.bake.save, [np.zeros((2, 2)), "/no/such/dir/x.exr", {}]),
    "plot.lobe": (lambda s, t: brdfkit.plot.lobe(s, theta_i=t, steps=9), [MODEL, [30.0]]),
    "plot.slice": (lambda b, r: brdfkit.plot.slice(b, resolution=r), [MODEL, 4]),
    "plot.albedo": (lambda b, t: brdfkit.plot.albedo(b, theta_o=t, samples=16), [MODEL, [10.0]]),
    "plot.cost": (brdfkit.plot.cost, [[{"cheap_ns_per_eval": 1.0, "max_rel_error": 1.0}]]),
    "colour.spectrum_to_xyz": (brdfkit.colour.spectrum_to_xyz, [[500.0, 600.0], [1.0, 1.0]]),
    "colour.xyz_to_srgb": (brdfkit.colour.xyz_to_srgb, [[[0.5, 0.5, 0.5]]]),
    "colour.srgb_encode": (brdfkit.colour.srgb_encode, [[0.5]]),
    "colour.conductor": (brdfkit.colour.conductor, ["gold"]),
}


@pytest.mark.parametrize("name", sorted(ENTRY_POINTS))
def test_hostile_input_never_panics(name):
    """Each argument replaced by each hostile value: the call returns or raises an ordinary
    exception (a brdfkit.Error with a one-line message, or Python's TypeError/OverflowError
    for a wrong argument type); pyo3's PanicException derives from BaseException and would
    escape the `except Exception` below, failing the test."""
    fn, good = ENTRY_POINTS[name]
    try:
        fn(*good)  # the baseline call (some baselines are refusals: a missing file)
    except brdfkit.Error as e:
        one_line(e)
    for pos in range(len(good)):
        for bad in HOSTILE:
            args = list(good)
            args[pos] = bad
            try:
                fn(*args)
            except brdfkit.Error as e:
                one_line(e)
            except (TypeError, OverflowError, ValueError):
                pass
