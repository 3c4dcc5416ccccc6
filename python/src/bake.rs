//! The bakes of `brdfkit bake` returning `(array, manifest)`: the texels as a float32
//! array `(height, width, channels)`, row 0 first, and the manifest as a dict. `bake_save`
//! writes an array and its manifest as the CLI does (EXR or PNG plus `FILE.json`).

use crate::arrays::Floats;
use crate::brdf::PyBrdf;
use crate::{arg_error, to_json_text, to_python, OrRaise};
use brdfkit::error::excerpt;
use brdfkit::lut::albedo::{bake_albedo, AlbedoSettings};
use brdfkit::lut::dfg::{bake_dfg, DfgSettings};
use brdfkit::lut::io::{self, Format, HeightMap};
use brdfkit::lut::normal_map::{bake_normal_map, NormalEncoding, NormalMethod};
use brdfkit::lut::slice::{bake_slice, SliceEncoding};
use brdfkit::lut::toon::{bake_toon, ToonKind};
use brdfkit::lut::{cone, no_progress, Baked, Lut, Manifest};
use brdfkit::microfacet::{Masking, Ndf};
use numpy::{PyArray1, PyArrayMethods};
use pyo3::prelude::*;
use pyo3::types::PyTuple;
use std::path::PathBuf;

/// A square table's `width`/`height` error as the Python argument `size`.
fn size_param(e: brdfkit::Error) -> brdfkit::Error {
    match e {
        brdfkit::Error::InvalidArgument { param, message }
            if param == "width" || param == "height" =>
        {
            brdfkit::Error::argument(
                "size",
                message
                    .replacen("texture width", "texture size", 1)
                    .replacen("texture height", "texture size", 1),
            )
        }
        e => e,
    }
}

/// `(array, manifest)` of a bake.
fn result<'py>(py: Python<'py>, baked: Baked) -> PyResult<Bound<'py, PyTuple>> {
    let Lut {
        width,
        height,
        channels,
        data,
    } = baked.lut;
    let arr = PyArray1::from_vec(py, data).reshape([height, width, channels])?;
    PyTuple::new(py, [arr.into_any(), to_python(py, &baked.manifest)?])
}

fn ndf(name: &str, allowed: &[Ndf]) -> PyResult<Ndf> {
    Ndf::from_name(name)
        .filter(|n| allowed.contains(n))
        .ok_or_else(|| {
            arg_error(format!(
                "model: got '{}', expected {}",
                excerpt(name),
                allowed
                    .iter()
                    .map(|n| n.name())
                    .collect::<Vec<_>>()
                    .join(" or ")
            ))
        })
}

/// The split-sum DFG table of a microfacet specular lobe (`brdfkit bake dfg`): u = cos θv,
/// v = perceptual roughness, channels (scale, bias) and with `multiscatter` E = scale + bias.
#[pyfunction]
#[pyo3(signature = (model = "ggx", size = 128, samples = 1024, multiscatter = false))]
fn bake_dfg_table<'py>(
    py: Python<'py>,
    model: &str,
    size: usize,
    samples: u32,
    multiscatter: bool,
) -> PyResult<Bound<'py, PyTuple>> {
    let s = DfgSettings {
        ndf: ndf(model, &[Ndf::Ggx, Ndf::Beckmann])?,
        width: size,
        height: size,
        samples,
        multiscatter,
    };
    let baked = py
        .detach(|| bake_dfg(&s, &no_progress))
        .map_err(size_param)
        .or_raise()?;
    result(py, baked)
}

/// The directional-albedo table of a microfacet lobe (`brdfkit bake albedo`): u = cos θo,
/// v = perceptual roughness; `d` the distribution, `g` the masking.
#[pyfunction]
#[pyo3(signature = (d = "ggx", g = "smith", size = 32, samples = 1024))]
fn bake_albedo_table<'py>(
    py: Python<'py>,
    d: &str,
    g: &str,
    size: usize,
    samples: u32,
) -> PyResult<Bound<'py, PyTuple>> {
    let s = AlbedoSettings {
        ndf: ndf(d, &[Ndf::Ggx, Ndf::Beckmann, Ndf::Gaussian]).map_err(|_| {
            arg_error(format!(
                "d: got '{}', expected beckmann, ggx or gaussian",
                excerpt(d)
            ))
        })?,
        masking: Masking::from_name(g).ok_or_else(|| {
            arg_error(format!(
                "g: got '{}', expected smith, smith-separable, smith-rational or vcavity",
                excerpt(g)
            ))
        })?,
        width: size,
        height: size,
        samples,
    };
    let baked = py
        .detach(|| bake_albedo(&s, &no_progress))
        .map_err(size_param)
        .or_raise()?;
    result(py, baked)
}

/// A (θh, θd) slice of any BRDF at difference azimuth `phi_d` (degrees), RGB, `encoding`
/// "linear" or "log" (ln(1 + f)) (`brdfkit bake slice`).
#[pyfunction]
#[pyo3(signature = (brdf, width = 256, height = 256, phi_d = 90.0, encoding = "linear"))]
fn bake_slice_table<'py>(
    py: Python<'py>,
    brdf: &Bound<'py, PyBrdf>,
    width: usize,
    height: usize,
    phi_d: f64,
    encoding: &str,
) -> PyResult<Bound<'py, PyTuple>> {
    let encoding = SliceEncoding::from_name(encoding).or_raise()?;
    if !phi_d.is_finite() {
        return Err(arg_error(format!("phi_d: {phi_d} is not finite")));
    }
    let b = brdf.get().inner.as_ref();
    let baked = py
        .detach(|| bake_slice(b, width, height, phi_d.to_radians(), encoding))
        .or_raise()?;
    result(py, baked)
}

/// A toon ramp (`brdfkit bake toon`): `ramp` "diffuse" (`tones` bands of N·L) or
/// "specular" (one band above `threshold` of N·H), edges softened by `smooth`.
#[pyfunction]
#[pyo3(signature = (ramp = "diffuse", tones = 3, threshold = 0.95, smooth = 0.0, width = 256))]
fn bake_toon_ramp<'py>(
    py: Python<'py>,
    ramp: &str,
    tones: u32,
    threshold: f64,
    smooth: f64,
    width: usize,
) -> PyResult<Bound<'py, PyTuple>> {
    let kind = match ramp {
        "diffuse" => ToonKind::Diffuse { tones },
        "specular" => ToonKind::Specular { threshold },
        other => {
            return Err(arg_error(format!(
                "ramp: got '{}', expected diffuse or specular",
                excerpt(other)
            )))
        }
    };
    let baked = bake_toon(kind, smooth, width).or_raise()?;
    result(py, baked)
}

/// A height field from a 2-D array of heights in [0, 1] (row 0 the top of the image).
fn height_map(height: &Bound<'_, PyAny>) -> PyResult<HeightMap> {
    let f = Floats::new("height", height)?;
    f.finite()?;
    let [h, w] = f.shape[..] else {
        return Err(arg_error(format!(
            "height: expected a 2-D array (H, W), got shape {}",
            f.shape_text()
        )));
    };
    if h == 0 || w == 0 {
        return Err(arg_error(format!(
            "height: expected at least one texel, got shape {}",
            f.shape_text()
        )));
    }
    if let Some(i) = f.data().iter().position(|v| !(0.0..=1.0).contains(v)) {
        return Err(arg_error(format!(
            "height: value {} at row {}, column {} is outside [0, 1]",
            f.data()[i],
            i / w,
            i % w
        )));
    }
    Ok(HeightMap {
        width: w,
        height: h,
        data: f.data().to_vec(),
    })
}

/// A tangent-space normal map from a height array (`brdfkit bake normal-map`): `method`
/// "lecture" or "central" differences, `encoding` "rgb" or "xy", `wrap` for tiling.
#[pyfunction]
#[pyo3(signature = (height, strength = 1.0, method = "lecture", encoding = "rgb", wrap = false))]
fn bake_normal_map_from<'py>(
    py: Python<'py>,
    height: &Bound<'py, PyAny>,
    strength: f64,
    method: &str,
    encoding: &str,
    wrap: bool,
) -> PyResult<Bound<'py, PyTuple>> {
    let h = height_map(height)?;
    let method = match method {
        "lecture" => NormalMethod::Lecture,
        "central" => NormalMethod::Central,
        other => {
            return Err(arg_error(format!(
                "method: got '{}', expected lecture or central",
                excerpt(other)
            )))
        }
    };
    let encoding = match encoding {
        "rgb" => NormalEncoding::Rgb,
        "xy" => NormalEncoding::Xy,
        other => {
            return Err(arg_error(format!(
                "encoding: got '{}', expected rgb or xy",
                excerpt(other)
            )))
        }
    };
    let baked = py
        .detach(|| bake_normal_map(&h, strength, method, encoding, wrap))
        .or_raise()?;
    result(py, baked)
}

/// A relaxed cone map from a height array (`brdfkit bake cone-map`): depth = 1 − height
/// and the cone ratio per texel.
#[pyfunction]
#[pyo3(signature = (height, wrap = false))]
fn bake_cone_map_from<'py>(
    py: Python<'py>,
    height: &Bound<'py, PyAny>,
    wrap: bool,
) -> PyResult<Bound<'py, PyTuple>> {
    let h = height_map(height)?;
    let baked = py.detach(|| cone::bake_cone_map(&h, wrap)).or_raise()?;
    result(py, baked)
}

/// Looks a baked array up at normalized `(u, v)` points (M, 2) as a GPU does with linear
/// filtering and clamp-to-edge at texel centres (the mapping every manifest states): (M, C).
#[pyfunction]
fn bake_lookup<'py>(
    py: Python<'py>,
    array: &Bound<'py, PyAny>,
    uv: &Bound<'py, PyAny>,
) -> PyResult<Bound<'py, PyAny>> {
    let lut = lut_of(array)?;
    let p = Floats::new("uv", uv)?;
    p.finite()?;
    if !matches!(p.shape[..], [_, 2]) {
        return Err(arg_error(format!(
            "uv: expected an (M, 2) array, got shape {}",
            p.shape_text()
        )));
    }
    let c = lut.channels;
    let out: Vec<f64> = p
        .data()
        .chunks_exact(2)
        .flat_map(|q| {
            (0..c)
                .map(|k| lut.sample_bilinear(q[0], q[1], k))
                .collect::<Vec<_>>()
        })
        .collect();
    let m = p.shape[0];
    Ok(PyArray1::from_vec(py, out).reshape([m, c])?.into_any())
}

/// A `(height, width[, channels])` array as a table of float32 texels.
fn lut_of(array: &Bound<'_, PyAny>) -> PyResult<Lut> {
    let f = Floats::new("array", array)?;
    let (height, width, channels) = match f.shape[..] {
        [h, w] => (h, w, 1),
        [h, w, c] => (h, w, c),
        _ => {
            return Err(arg_error(format!(
                "array: expected (height, width) or (height, width, channels), got shape {}",
                f.shape_text()
            )))
        }
    };
    let mut lut = Lut::new(width, height, channels).or_raise()?;
    for (dst, src) in lut.data.iter_mut().zip(f.data()) {
        *dst = *src as f32;
    }
    Ok(lut)
}

/// Writes a baked array and its manifest as `brdfkit bake` does: `.exr` (float32, or
/// float16 with `half`) or `.png` (`bits` 8 or 16), plus the manifest beside it
/// (`FILE.json`), both atomically. Returns the manifest as written.
#[pyfunction]
#[pyo3(signature = (array, path, manifest, half = false, bits = 16))]
fn bake_save<'py>(
    py: Python<'py>,
    array: &Bound<'py, PyAny>,
    path: PathBuf,
    manifest: &Bound<'py, PyAny>,
    half: bool,
    bits: u8,
) -> PyResult<Bound<'py, PyAny>> {
    let lut = lut_of(array)?;
    let (width, height) = (lut.width, lut.height);
    let text = to_json_text(manifest, "manifest")?;
    let manifest: Manifest = serde_json::from_str(&text)
        .map_err(|e| arg_error(format!("manifest: not a brdfkit texture manifest: {e}")))?;
    if (manifest.width, manifest.height) != (width, height) {
        return Err(arg_error(format!(
            "manifest: says {}×{}, the array is {width}×{height}",
            manifest.width, manifest.height
        )));
    }
    let format = Format::from_path(&path, half, bits).or_raise()?;
    let baked = Baked { lut, manifest };
    let written = py.detach(|| io::save(&path, &baked, format)).or_raise()?;
    to_python(py, &written)
}

pub fn register(m: &Bound<'_, PyModule>) -> PyResult<()> {
    m.add_function(wrap_pyfunction!(bake_dfg_table, m)?)?;
    m.add_function(wrap_pyfunction!(bake_albedo_table, m)?)?;
    m.add_function(wrap_pyfunction!(bake_slice_table, m)?)?;
    m.add_function(wrap_pyfunction!(bake_toon_ramp, m)?)?;
    m.add_function(wrap_pyfunction!(bake_normal_map_from, m)?)?;
    m.add_function(wrap_pyfunction!(bake_cone_map_from, m)?)?;
    m.add_function(wrap_pyfunction!(bake_save, m)?)?;
    m.add_function(wrap_pyfunction!(bake_lookup, m)?)?;
    Ok(())
}
