"""The Python module against the CLI: the same library underneath, so the same numbers.

`Model.eval` must equal `brdfkit eval --dirs` to the bit for every model's default variant
(both call the model's batch path on the same f64 pairs; the CLI prints shortest
round-trip decimals, which parse back exactly). Fits from NumPy arrays must give the CLI's
parameters on the same data; files, bakes and exports must match the CLI's byte for byte
where the output is deterministic.
"""
import ast
import json

import numpy as np
import pytest

import brdfkit
from conftest import brdfkit as run, brdfkit_json, eval_pairs_cli as eval_pairs, hemisphere, shared_data

SEED = 20261217


def pairs(n=2000, below=0.05, seed=SEED):
    rng = np.random.default_rng(seed)
    return hemisphere(rng, n, below), hemisphere(rng, n, below)


def test_models_is_list_json():
    assert brdfkit.models() == brdfkit_json("list", "--json")


@pytest.mark.parametrize("name", [m["model"] for m in brdfkit.models()])
def test_eval_equals_cli_to_the_bit(name):
    wi, wo = pairs()
    ours = brdfkit.Model(name).eval(wi, wo)
    cli = eval_pairs([name], wi, wo)
    assert ours.shape == (len(wi), 3) and ours.dtype == np.float64
    assert np.array_equal(ours, cli), f"{name}: max |diff| {np.max(np.abs(ours - cli)):.3e}"


def test_eval_with_params_and_variant_equals_cli():
    wi, wo = pairs(500)
    m = brdfkit.Model("cook-torrance", d="ggx", fresnel="conductor", m=0.2, kd=(0.1, 0.2, 0.3))
    cli = eval_pairs(["cook-torrance", "-p", "d=ggx", "-p", "fresnel=conductor", "-p", "m=0.2", "-p", "kd=0.1,0.2,0.3"], wi, wo)
    assert np.array_equal(m.eval(wi, wo), cli)
    w = brdfkit.Model("ward", variant="original", alpha_x=0.1, alpha_y=0.3)
    cli = eval_pairs(["ward", "--variant", "original", "-p", "alpha_x=0.1", "-p", "alpha_y=0.3"], wi, wo)
    assert np.array_equal(w.eval(wi, wo), cli)


def test_eval_reads_views_and_broadcasts_one_direction():
    wi, wo = pairs(300)
    m = brdfkit.Model("ggx", alpha=0.25)
    ref = m.eval(wi, wo)
    # A non-contiguous view (every other column of a wider array) is copied, not misread.
    wide = np.zeros((len(wi), 6))
    wide[:, ::2] = wi
    assert np.array_equal(m.eval(wide[:, ::2], wo), ref)
    # Fortran order, float32-representable input given as float32 (converted, not refused).
    assert np.array_equal(m.eval(np.asfortranarray(wi), wo), ref)
    assert np.array_equal(m.eval(wi.astype(np.float32), wo), m.eval(wi.astype(np.float32).astype(np.float64), wo))
    one = m.eval(wi[0], wo)
    assert np.array_equal(one, m.eval(np.repeat(wi[:1], len(wo), axis=0), wo))
    assert m.eval(np.zeros((0, 3)), np.zeros((0, 3))).shape == (0, 3)


def test_eval_angles_broadcasts_like_numpy():
    m = brdfkit.Model("ward", alpha_x=0.1, alpha_y=0.3)
    ti = np.linspace(0.1, 1.4, 7)[:, None]
    po = np.linspace(-3, 3, 5)[None, :]
    out = m.eval_angles(ti, 0.0, 0.6, po)
    assert out.shape == (7, 5, 3)
    t, p = np.broadcast_arrays(ti, po)

    def d(theta, phi):
        return np.stack([np.sin(theta) * np.cos(phi), np.sin(theta) * np.sin(phi), np.cos(theta) + 0 * phi], -1).reshape(-1, 3)

    ref = m.eval(d(t, 0 * p), d(0.6 + 0 * t, p)).reshape(7, 5, 3)
    np.testing.assert_allclose(out, ref, rtol=1e-12, atol=0)


@pytest.mark.parametrize("name", ["lambert", "ggx", "ward", "phong", "cook-torrance"])
def test_sample_and_pdf_agree(name):
    rng = np.random.default_rng(7)
    m = brdfkit.Model(name)
    wo = hemisphere(rng, 4000)
    wi, weight, pdf = m.sample(wo, rng.random(4000), rng.random((4000, 2)))
    ok = pdf > 0
    assert ok.mean() > 0.5
    np.testing.assert_allclose(m.pdf(wi[ok], wo[ok]), pdf[ok], rtol=1e-9)
    f = m.eval(wi[ok], wo[ok])
    np.testing.assert_allclose(weight[ok], f * wi[ok, 2:3] / pdf[ok, None], rtol=1e-12)
    assert np.all(wi[~ok] == 0) and np.all(weight[~ok] == 0)


def test_albedo_of_lambert_is_kd():
    rho = brdfkit.Model("lambert", kd=(0.2, 0.5, 0.8)).albedo(np.array([0.0, 0.7, 1.5]), samples=4096)
    np.testing.assert_allclose(rho, np.tile([0.2, 0.5, 0.8], (3, 1)), rtol=1e-12)


def test_params_with_params_repr_and_from_fit(tmp_path):
    m = brdfkit.Model("ggx", alpha=0.3, fresnel="schlick", f0=0.04)
    assert m.name == "ggx" and m.variant is None
    assert m.params["alpha_x"] == 0.3 and m.params["alpha_y"] == 0.3
    assert m.params["ks"] == (1.0, 1.0, 1.0)
    assert m.choices["fresnel"] == "schlick"
    n = m.with_params(alpha_x=0.1)
    assert n.params["alpha_x"] == 0.1 and n.params["alpha_y"] == 0.3 and n.choices["fresnel"] == "schlick"
    assert m.params["alpha_x"] == 0.3  # unchanged: models are immutable
    assert "ggx" in repr(m) and "alpha_x=0.3" in repr(m) and "fresnel='schlick'" in repr(m)
    # repr rebuilds the model.
    again = eval("brdfkit." + repr(n))
    wi, wo = pairs(200)
    assert np.array_equal(again.eval(wi, wo), n.eval(wi, wo))
    data = tmp_path / "s.csv"
    run("synth", "ggx", "-p", "alpha=0.2", "--count", "3000", "-o", data)
    fit_file = tmp_path / "fit.json"
    run("fit", data, "--model", "ggx", "--starts", "1", "-o", fit_file)
    a = brdfkit.Model.from_fit(fit_file)
    b = brdfkit.Model.from_fit(json.loads(fit_file.read_text()))
    cli = eval_pairs(["--fit", fit_file], wi, wo)
    assert np.array_equal(a.eval(wi, wo), cli) and np.array_equal(b.eval(wi, wo), cli)


def test_check_is_check_json():
    ours = brdfkit.Model("lambert").check(samples=20000)
    cli = [r for r in brdfkit_json("check", "lambert", "--samples", "20000", "--json") if r["variant"] == "default"][0]
    drop = {"seconds"}
    assert {k: v for k, v in ours.items() if k not in drop} == {k: v for k, v in cli.items() if k not in drop}


def test_to_mitsuba_is_export_mitsuba(tmp_path):
    m = brdfkit.Model("ggx", alpha_x=0.2, alpha_y=0.35, g="smith-separable", ks=(0.9, 0.8, 0.7))
    fit_file = tmp_path / "fit.json"
    data = tmp_path / "s.csv"
    brdfkit.synth(m, count=2000).save(data)
    f = brdfkit.fit(data, model=m, starts=1, fix=["alpha_x", "alpha_y"])
    f.save(fit_file)
    cli = ast.literal_eval(run("export-mitsuba", fit_file, "--dict").stdout)
    assert f.model.to_mitsuba() == cli
    d = m.to_mitsuba()
    assert d["type"] == "roughconductor" and d["alpha_u"] == 0.2 and d["alpha_v"] == 0.35
    mi = pytest.importorskip("mitsuba")
    mi.set_variant("scalar_rgb")
    mi.load_dict(d)


def test_to_brdf_explorer_is_export_brdf():
    m = brdfkit.Model("beckmann", m=0.3)
    cli = run("export-brdf", "beckmann", "-p", "m=0.3").stdout
    ours = m.to_brdf_explorer()
    # Only the comment line saying where the values came from differs.
    strip = lambda t: [line for line in t.splitlines() if not line.startswith("# defaults") and not line.startswith("# values")]
    assert strip(ours) == strip(cli)


def test_sampleset_round_trips_every_written_format(tmp_path):
    wi, wo = pairs(400, below=0.0)
    v = brdfkit.Model("oren-nayar", sigma=0.4).eval(wi, wo)
    s = brdfkit.SampleSet(wi, wo, v, weight=np.linspace(0.5, 2, 400))
    assert len(s) == 400 and s.weight.shape == (400,)
    assert np.array_equal(s.wi, wi) and np.array_equal(s.value, v)
    for name in ("s.csv", "s.json"):
        s.save(tmp_path / name, units="rad")
        back = brdfkit.SampleSet.read(tmp_path / name)
        # Angles are written with 9 significant digits: directions come back to ~1e-8.
        np.testing.assert_allclose(back.wi, wi, rtol=0, atol=1e-7)
        np.testing.assert_allclose(back.wo, wo, rtol=0, atol=1e-7)
        np.testing.assert_allclose(back.value, v, rtol=1e-15, atol=0)
        np.testing.assert_array_equal(back.weight, s.weight)
        info = brdfkit_json("info", tmp_path / name, "--json")
        assert info["samples"] == 400
    s.save(tmp_path / "t.binary")
    assert brdfkit_json("info", tmp_path / "t.binary", "--json")["format"] == "merl"


def test_synth_equals_cli_synth(tmp_path):
    run("synth", "blinn-phong", "-p", "n=40", "--count", "1500", "--noise", "0.01", "--seed", "9", "-o", tmp_path / "cli.csv")
    ours = brdfkit.synth(brdfkit.Model("blinn-phong", n=40), count=1500, noise=0.01, seed=9)
    ours.save(tmp_path / "py.csv")
    assert (tmp_path / "py.csv").read_bytes() == (tmp_path / "cli.csv").read_bytes()


def test_fit_from_arrays_equals_cli(tmp_path):
    data = tmp_path / "s.csv"
    run("synth", "cook-torrance", "-p", "m=0.25", "-p", "kd=0.3,0.2,0.1", "--count", "4000", "--noise", "0.02", "-o", data)
    cli = brdfkit_json("fit", data, "--model", "cook-torrance", "--json")
    s = brdfkit.SampleSet.read(data)
    arrays = brdfkit.SampleSet(s.wi.copy(), s.wo.copy(), s.value.copy())
    f = brdfkit.fit(arrays, model="cook-torrance")
    assert f.samples == cli["samples"] and f.converged == cli["converged"]
    for k, v in cli["params"].items():
        np.testing.assert_allclose(np.asarray(f.params[k]), np.asarray(v), rtol=1e-9, err_msg=k)
    np.testing.assert_allclose(f.loss, cli["loss"], rtol=1e-9)
    # The fit file is the CLI's, field for field (timings aside; the data path is the CLI's own).
    mine = json.loads(f.to_json())
    for k in set(cli) - {"seconds", "params", "loss", "rmse", "rmse_rgb", "relative_error_rgb", "uncertainty", "data", "loss_all_samples", "source"}:
        assert mine[k] == cli[k], k


def test_rank_is_fit_model_all(tmp_path):
    data = tmp_path / "s.csv"
    run("synth", "ggx", "-p", "alpha=0.3", "--count", "1500", "-o", data)
    cli = brdfkit_json("fit", data, "--model", "all", "--starts", "1", "--json")
    ours = brdfkit.rank(data, starts=1)
    assert [f.to_dict()["model"] for f in ours] == [r["model"] for r in cli]
    np.testing.assert_allclose([f.loss for f in ours], [r["loss"] for r in cli], rtol=1e-9)


def test_fit_progress_callable_is_called(tmp_path):
    s = brdfkit.synth(brdfkit.Model("lambert", kd=0.4), count=500)
    seen = []
    f = brdfkit.fit(s, model="lambert", starts=2, progress=lambda name, done, total: seen.append((name, done, total)))
    assert seen and seen[-1] == ("lambert", 3, 3)
    np.testing.assert_allclose(f.params["kd"], (0.4, 0.4, 0.4), rtol=1e-9)


def test_bake_dfg_writes_the_cli_texture(tmp_path):
    arr, manifest = brdfkit.bake.dfg(size=16, samples=64)
    assert arr.shape == (16, 16, 2) and arr.dtype == np.float32
    assert manifest["kind"] == "dfg" and manifest["width"] == 16
    brdfkit.bake.save(arr, tmp_path / "py.exr", manifest)
    run("bake", "dfg", "--size", "16", "--samples", "64", "-o", tmp_path / "cli.exr")
    assert (tmp_path / "py.exr").read_bytes() == (tmp_path / "cli.exr").read_bytes()
    written = json.loads((tmp_path / "py.exr.json").read_text())
    assert written["file"] == "py.exr" and written["format"] == "exr-f32"


def test_other_bakes_have_their_shapes():
    a, m = brdfkit.bake.albedo(size=8, samples=64)
    assert a.shape[:2] == (8, 8) and m["kind"] == "albedo"
    a, m = brdfkit.bake.slice(brdfkit.Model("ggx"), width=16, height=8)
    assert a.shape == (8, 16, 3) and m["kind"] == "slice"
    a, m = brdfkit.bake.toon(tones=4, width=32)
    assert a.shape[:2] == (1, 32)
    h = np.add.outer(np.linspace(0, 1, 12), np.linspace(0, 1, 10)) / 2
    a, m = brdfkit.bake.normal_map(h)
    assert a.shape == (12, 10, 3) and m["kind"] == "normal-map"
    np.testing.assert_allclose(np.linalg.norm(a * 2 - 1, axis=2), 1, atol=1e-5)
    a, m = brdfkit.bake.cone_map(h)
    assert a.shape[:2] == (12, 10) and m["kind"] == "cone-map"


def test_plot_lobe_data_is_eval_and_writes_figures(tmp_path):
    m = brdfkit.Model("ggx", alpha=0.2)
    d = brdfkit.plot.lobe(m, theta_i=[40.0], path=tmp_path / "lobe.png")
    s = d["panels"][0]["series"][0]
    t = np.radians(s["theta_o_deg"])
    wo = np.stack([-np.sin(t), 0 * t, np.cos(t)], 1)
    wi = np.array([np.sin(np.radians(40.0)), 0, np.cos(np.radians(40.0))])
    f = m.eval(wi, wo)
    lum = 0.2126 * f[:, 0] + 0.7152 * f[:, 1] + 0.0722 * f[:, 2]
    np.testing.assert_allclose(s["values"], lum, rtol=1e-12)
    assert (tmp_path / "lobe.png").read_bytes()[:8] == b"\x89PNG\r\n\x1a\n"
    sl = brdfkit.plot.slice(m, resolution=30, path=tmp_path / "slice.svg")
    assert sl["values"].shape == (30, 30) and (tmp_path / "slice.svg").read_text().startswith("<svg")
    al = brdfkit.plot.albedo([m, brdfkit.Model("lambert")], theta_o=[0, 45, 80], samples=2048)
    np.testing.assert_allclose(al["curves"][1]["albedo"], 1.0, rtol=1e-12)


def test_measured_file_equals_cli(tmp_path):
    shared = shared_data("cornell/*.brdf")
    path = sorted((shared / "cornell").glob("*.brdf"))[0]
    m = brdfkit.load(path)
    assert m.info() == brdfkit_json("info", path, "--json")
    wi, wo = pairs(1000, below=0.02)
    assert np.array_equal(m.eval(wi, wo), eval_pairs(["--data", path], wi, wo))
    s = m.samples()
    assert len(s) == m.info()["samples"]


def test_colour_matches_the_library_conversion():
    wl = np.arange(400.0, 701.0, 10.0)
    flat = np.ones((2, len(wl)))
    xyz = brdfkit.colour.spectrum_to_xyz(wl, flat)
    np.testing.assert_allclose(xyz[:, 1], 1.0, rtol=1e-12)  # white Y = 1 by construction
    rgb = brdfkit.colour.spectrum_to_srgb(wl, flat)
    # A flat spectrum under D65 is sRGB white up to the 10 nm sums (measured: 0.9974, 1.0010, 0.9979).
    np.testing.assert_allclose(rgb, 1.0, atol=3e-3)
    x = np.linspace(0, 1, 101)
    np.testing.assert_allclose(brdfkit.colour.srgb_decode(brdfkit.colour.srgb_encode(x)), x, atol=1e-12)
    gold = brdfkit.colour.conductor("gold")
    assert gold["f0"][0] > gold["f0"][2] and len(gold["eta"]) == 3


def test_readme_example_runs():
    """The README's Python example, run as written: it prints f_r and recovers α = 0.3."""
    import re
    import subprocess
    import sys
    from conftest import REPO

    text = (REPO / "README.md").read_text()
    block = re.search(r"```python\n(.*?)```", text, re.S).group(1)
    assert len(block.strip().splitlines()) == 5, block
    r = subprocess.run([sys.executable, "-c", block], capture_output=True, text=True, timeout=120)
    assert r.returncode == 0, r.stderr
    lines = r.stdout.strip().splitlines()
    assert "1.1616" in lines[0], lines
    assert abs(float(lines[-1]) - 0.3) < 1e-3, lines


def test_plot_fit_and_cost_return_their_data(tmp_path):
    m = brdfkit.Model("ggx", alpha=0.25)
    s = brdfkit.synth(m, pattern="inplane", count=20)
    d = brdfkit.plot.fit(m, s, theta_i=[30.0], path=tmp_path / "fit.png")
    r = d["residuals"]
    # The model against its own noiseless samples: every log residual is 0.
    assert r["used"] > 0 and abs(r["median"]) < 1e-12 and r["rms"] < 1e-12
    assert (tmp_path / "fit.png").read_bytes()[:4] == b"\x89PNG"
    rows = [{"cheap_ns_per_eval": 2.0, "max_rel_error": 1e-3, "choice": "a"},
            {"cheap_ns_per_eval": 5.0, "max_rel_error": 1e-5, "choice": "b"},
            {"cheap_ns_per_eval": 0.0, "max_rel_error": 1e-2, "choice": "a"}]
    c = brdfkit.plot.cost(rows, path=tmp_path / "cost.svg")
    assert list(c["x"]) == [2.0, 5.0] and c["dropped"] == 1 and c["groups"] == ["a", "b"]
