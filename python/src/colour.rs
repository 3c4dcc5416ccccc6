//! Colour: spectra to CIE XYZ and linear sRGB (the Cornell reader's conversion), conductor
//! F0 and complex index from an n,k file, and the sRGB transfer functions.

use crate::arrays::{rows_to_array, Floats, Vec3s};
use crate::brdf::parse_illuminant;
use crate::{arg_error, OrRaise};
use brdfkit::data::nk;
use brdfkit::spectral::{self, xyz_to_linear_srgb, Bands, Spectrum, XyzWeights};
use glam::DVec3;
use numpy::{PyArrayDyn, PyArrayMethods};
use pyo3::prelude::*;
use pyo3::types::{PyDict, PyTuple};
use rayon::prelude::*;
use std::path::PathBuf;

/// CIE 1931 XYZ of spectra: `values` (..., B) sampled at `wavelengths` (B,) nm, summed over
/// the bands 400–700 nm every 10 nm (the spectra interpolated linearly there) against the
/// illuminant ("D65" or "E") and the colour-matching functions, white Y = 1. With
/// `bands=False` the given wavelengths are summed directly. Returns (..., 3).
#[pyfunction]
#[pyo3(signature = (wavelengths, values, illuminant = "D65", bands = true))]
fn spectrum_to_xyz<'py>(
    py: Python<'py>,
    wavelengths: &Bound<'py, PyAny>,
    values: &Bound<'py, PyAny>,
    illuminant: &str,
    bands: bool,
) -> PyResult<Bound<'py, PyAny>> {
    let ill = parse_illuminant(illuminant)?;
    let wl = Floats::new("wavelengths", wavelengths)?;
    wl.finite()?;
    let wl = wl.vector()?.to_vec();
    let v = Floats::new("values", values)?;
    v.finite()?;
    let b = *v.shape.last().unwrap_or(&0);
    if v.shape.is_empty() || b != wl.len() {
        return Err(arg_error(format!(
            "values: expected a last axis of {} (one value per wavelength), got shape {}",
            wl.len(),
            v.shape_text()
        )));
    }
    let data = v.data();
    let xyz: Vec<DVec3> = if bands {
        // The wavelengths checked as the library checks a spectrum's (finite, increasing);
        // each row is then interpolated at the bands as `Spectrum::resample` does.
        Spectrum::new(wl.clone(), data[..b].to_vec()).or_raise()?;
        let w = XyzWeights::for_bands(Bands::VISIBLE_10NM, ill).or_raise()?;
        py.detach(|| {
            data.par_chunks(b)
                .map(|s| {
                    let at: Vec<f64> = w
                        .wavelengths_nm()
                        .iter()
                        .map(|&l| spectral::interp_linear(&wl, s, l))
                        .collect();
                    w.xyz(&at)
                })
                .collect()
        })
    } else {
        let w = XyzWeights::new(&wl, ill).or_raise()?;
        py.detach(|| data.par_chunks(b).map(|s| w.xyz(s)).collect())
    };
    let mut shape = v.shape[..v.shape.len() - 1].to_vec();
    shape.push(3);
    rows_to_array(py, &xyz).call_method1("reshape", (PyTuple::new(py, shape)?,))
}

/// Linear sRGB (IEC 61966-2-1 primaries, D65 white) of XYZ rows (..., 3).
#[pyfunction]
fn xyz_to_srgb<'py>(py: Python<'py>, xyz: &Bound<'py, PyAny>) -> PyResult<Bound<'py, PyAny>> {
    let f = Floats::new("xyz", xyz)?;
    let shape = f.shape.clone();
    let v = Vec3s::new("xyz", xyz).map_err(|_| {
        arg_error(format!(
            "xyz: expected a last axis of 3, got shape {}",
            crate::arrays::shape_text(&shape)
        ))
    });
    let rows: Vec<DVec3> = match v {
        Ok(v) => v
            .finite()?
            .rows()
            .iter()
            .map(|x| xyz_to_linear_srgb(*x))
            .collect(),
        Err(_) if shape.last() == Some(&3) => f
            .finite()?
            .data()
            .chunks_exact(3)
            .map(|c| xyz_to_linear_srgb(DVec3::new(c[0], c[1], c[2])))
            .collect(),
        Err(e) => return Err(e),
    };
    rows_to_array(py, &rows).call_method1("reshape", (PyTuple::new(py, shape)?,))
}

fn map_values<'py>(
    py: Python<'py>,
    name: &'static str,
    x: &Bound<'py, PyAny>,
    f: fn(f64) -> f64,
) -> PyResult<Bound<'py, PyAny>> {
    let v = Floats::new(name, x)?;
    v.finite()?;
    let out: Vec<f64> = v.data().par_iter().map(|&x| f(x)).collect();
    let arr = numpy::PyArray1::from_vec(py, out);
    let shaped: Bound<'py, PyArrayDyn<f64>> = arr.reshape(v.shape.clone())?;
    Ok(shaped.into_any())
}

/// The sRGB encoding (linear → display values), elementwise.
#[pyfunction]
fn srgb_encode<'py>(py: Python<'py>, linear: &Bound<'py, PyAny>) -> PyResult<Bound<'py, PyAny>> {
    map_values(py, "linear", linear, spectral::srgb_encode)
}

/// The sRGB decoding (display values → linear), elementwise.
#[pyfunction]
fn srgb_decode<'py>(py: Python<'py>, encoded: &Bound<'py, PyAny>) -> PyResult<Bound<'py, PyAny>> {
    map_values(py, "encoded", encoded, spectral::srgb_decode)
}

/// A conductor from a refractiveindex.info n,k file (or a compiled-in preset name: gold,
/// silver, copper, aluminium): `f0` (its normal-incidence reflectance in linear sRGB under
/// `illuminant`), `eta` and `kappa` per channel as Fresnel models take them.
#[pyfunction]
#[pyo3(signature = (source, illuminant = "D65"))]
fn conductor<'py>(
    py: Python<'py>,
    source: PathBuf,
    illuminant: &str,
) -> PyResult<Bound<'py, PyDict>> {
    let ill = parse_illuminant(illuminant)?;
    let name = source.to_string_lossy().to_string();
    let (f0, eta, kappa) = if let (Some(p), false) =
        (nk::conductor_preset_full(&name), source.exists())
    {
        if ill != spectral::Illuminant::D65 {
            return Err(arg_error(
                "illuminant: the compiled-in presets are reduced under D65; pass an n,k file for another illuminant",
            ));
        }
        (p.f0, p.eta, p.kappa)
    } else {
        let table = nk::read(&source).or_raise()?;
        let p = table.preset().or_raise()?;
        (table.f0_linear_srgb(ill).or_raise()?, p.eta, p.kappa)
    };
    let d = PyDict::new(py);
    d.set_item("f0", f0.to_array().to_vec())?;
    d.set_item("eta", eta.to_array().to_vec())?;
    d.set_item("kappa", kappa.to_array().to_vec())?;
    Ok(d)
}

pub fn register(m: &Bound<'_, PyModule>) -> PyResult<()> {
    m.add_function(wrap_pyfunction!(spectrum_to_xyz, m)?)?;
    m.add_function(wrap_pyfunction!(xyz_to_srgb, m)?)?;
    m.add_function(wrap_pyfunction!(srgb_encode, m)?)?;
    m.add_function(wrap_pyfunction!(srgb_decode, m)?)?;
    m.add_function(wrap_pyfunction!(conductor, m)?)?;
    Ok(())
}
