"""The everyday path from Python on the measured data: conversions that account for every
sample, Cornell samples to CSV with their out-of-gamut negatives, a fit exported to Mitsuba
through a refit to the nearest form it has, and isotropic data fitted with isotropic lobes."""
import json

import numpy as np
import pytest

import brdfkit
from conftest import brdfkit_json, shared_data


def cayman():
    return shared_data("cornell/cayman.brdf") / "cornell" / "cayman.brdf"


def test_cornell_to_merl_is_refused_unless_asked(tmp_path):
    src = cayman()
    with pytest.raises(brdfkit.DataError) as e:
        brdfkit.convert(src, tmp_path / "c.binary")
    text = str(e.value)
    assert "\n" not in text and "1409" in text, text
    assert not (tmp_path / "c.binary").exists()
    r = brdfkit.convert(src, tmp_path / "c.binary", gamut="clamp")
    assert r["clamped"] > 0 and r["samples_written"] == 1439 and r["bins_valid"] > 1400, r
    r = brdfkit.convert(src, tmp_path / "d.binary", allow_drop=True)
    assert sum(d["count"] for d in r["dropped"]) == 1409, r
    cli = brdfkit_json("convert", src, tmp_path / "e.binary", "--gamut", "clamp", "--json")
    assert cli["bins_valid"] == brdfkit.convert(src, tmp_path / "f.binary", gamut="clamp")["bins_valid"]


def test_cornell_to_csv_keeps_every_sample_and_its_negatives(tmp_path):
    s = brdfkit.load(cayman()).samples()
    assert (s.value < 0).any()
    r = s.save(tmp_path / "c.csv")
    assert r["samples_written"] == len(s) == 1439 and r["negative_kept"] > 0, r
    back = brdfkit.SampleSet.read(tmp_path / "c.csv")
    np.testing.assert_allclose(back.value, s.value, rtol=1e-15, atol=0)
    # The MERL target refuses the same set from memory, as convert does from the file.
    with pytest.raises(brdfkit.DataError):
        s.save(tmp_path / "c.binary")
    assert s.save(tmp_path / "c.binary", gamut="clamp")["clamped"] > 0


def test_the_best_fit_reaches_mitsuba_through_a_refit(tmp_path):
    f = brdfkit.fit(cayman(), model="cook-torrance", starts=2)
    assert f.to_dict()["source"]["path"].endswith("cayman.brdf")
    with pytest.raises(brdfkit.Error) as e:
        f.model.to_mitsuba()
    assert "Mitsuba" in str(e.value)
    g, report = f.refit("mitsuba")
    assert report["old_loss"] == pytest.approx(f.loss, rel=1e-6)
    assert report["ratio"] == pytest.approx(g.loss / report["old_loss"], rel=1e-12)
    d = g.model.to_mitsuba()
    assert d["type"] in ("roughconductor", "blendbsdf", "roughplastic"), d
    mi = pytest.importorskip("mitsuba")
    mi.set_variant("scalar_rgb")
    mi.load_dict(d)
    # From arrays, the data are passed in.
    s = brdfkit.load(cayman()).samples()
    h = brdfkit.fit(brdfkit.SampleSet(s.wi, s.wo, s.value, isotropic=True), model="cook-torrance", starts=2)
    with pytest.raises(brdfkit.Error):
        h.refit("mitsuba")  # no recorded data and none given
    h2, rep2 = h.refit("mitsuba", samples=s)
    assert rep2 is not None and h2.model.to_mitsuba()["type"]
    # A fit the exporter takes as it is needs no refit.
    same, none = g.refit("mitsuba")
    assert none is None and same.loss == g.loss


def test_isotropic_rgl_data_get_the_isotropic_variant():
    shared = shared_data("rgl/*.bsdf")
    path = sorted((shared / "rgl").glob("*.bsdf"))[0]
    f = brdfkit.fit(path, model="ggx", starts=1, subsample=20000)
    assert f.model.variant == "isotropic", f.model
    assert "isotropic" in f.to_dict()["variant_reason"]
    g = brdfkit.fit(path, model="ggx", variant="default", starts=1, subsample=20000)
    assert g.model.variant is None
    # Arrays say nothing about isotropy unless told.
    s = brdfkit.load(path).samples()
    a = brdfkit.fit(brdfkit.SampleSet(s.wi, s.wo, s.value), model="ggx", starts=1, subsample=20000)
    b = brdfkit.fit(brdfkit.SampleSet(s.wi, s.wo, s.value, isotropic=True), model="ggx", starts=1, subsample=20000)
    assert a.model.variant is None and b.model.variant == "isotropic"
