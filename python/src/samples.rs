//! `SampleSet`: direction pairs with measured f_r, as NumPy arrays; reading, writing and
//! `synth`.

use crate::arrays::{rows_to_array, vec_to_array, Floats, Vec3s};
use crate::brdf::{parse_illuminant, PyBrdf};
use crate::{arg_error, OrRaise};
use brdfkit::data::convert::{write_set, ConvertOptions, Gamut};
use brdfkit::data::format::{read_samples, write_samples, Format, ReadOptions};
use brdfkit::data::samples_file::Units;
use brdfkit::data::synth::{synthesize, Pattern, SynthOptions};
use brdfkit::data::{Provenance, SampleSet, DEFAULT_MAX_SAMPLES};
use brdfkit::spectral::Illuminant;
use glam::DVec3;
use numpy::PyArrayMethods;
use pyo3::prelude::*;
use std::path::{Path, PathBuf};

/// Samples of a BRDF: `wi`, `wo` (N, 3) unit vectors, `value` (N, 3) f_r in 1/sr (RGB, no
/// cosine), optional `weight` (N,) ≥ 0. Built from arrays, read from a file
/// (`Measured.samples()`, `SampleSet.read`) or made by `synth`.
#[pyclass(frozen, module = "brdfkit", name = "SampleSet")]
pub struct PySampleSet {
    pub set: SampleSet,
}

pub fn read(
    py: Python<'_>,
    path: &Path,
    format: Option<Format>,
    material: Option<String>,
    illuminant: Illuminant,
    max_samples: u64,
) -> PyResult<PySampleSet> {
    let opts = ReadOptions {
        format,
        material,
        illuminant,
        max_samples,
    };
    let set = py.detach(|| read_samples(path, &opts)).or_raise()?;
    Ok(PySampleSet { set })
}

/// The format asked for by name, else the one `path`'s extension says.
fn output_format(name: Option<&str>, path: &Path) -> PyResult<Format> {
    match name {
        Some(f) => Format::parse(f).or_raise(),
        None => Format::from_extension(path).or_raise(),
    }
}

/// The angle unit of CSV/JSON output: "deg" or "rad".
fn parse_units(units: &str) -> PyResult<Units> {
    match units {
        "deg" => Ok(Units::Degrees),
        "rad" => Ok(Units::Radians),
        other => Err(arg_error(format!(
            "units: '{}' is not one of: deg, rad",
            brdfkit::error::excerpt(other)
        ))),
    }
}

/// A path's samples with what a fit file records of it (`FitSource`): the path, its format
/// and the read options.
pub type PathSource = (PathBuf, Format, ReadOptions);

/// A `SampleSet`, or a path that `read_samples` reads (with its options, returned too).
pub fn samples_or_path(
    py: Python<'_>,
    obj: &Bound<'_, PyAny>,
    material: Option<String>,
    illuminant: &str,
    max_samples: u64,
) -> PyResult<(SampleSet, Option<PathSource>)> {
    if let Ok(s) = obj.cast::<PySampleSet>() {
        if material.is_some() {
            return Err(arg_error(
                "material: applies to a path (an NBRDF weights file), not to a SampleSet",
            ));
        }
        return Ok((s.get().set.clone(), None));
    }
    let path: PathBuf = obj.extract().map_err(|_| {
        arg_error(format!(
            "samples: expected a SampleSet or a path, got {}",
            obj.get_type()
                .name()
                .map(|n| n.to_string())
                .unwrap_or_default()
        ))
    })?;
    let illuminant = parse_illuminant(illuminant)?;
    let format = brdfkit::data::format::detect(&path).or_raise()?;
    let opts = ReadOptions {
        format: Some(format),
        material,
        illuminant,
        max_samples,
    };
    let set = py.detach(|| read_samples(&path, &opts)).or_raise()?;
    Ok((set, Some((path, format, opts))))
}

#[pymethods]
impl PySampleSet {
    #[new]
    #[pyo3(signature = (wi, wo, value, weight = None, isotropic = false))]
    fn new(
        wi: &Bound<'_, PyAny>,
        wo: &Bound<'_, PyAny>,
        value: &Bound<'_, PyAny>,
        weight: Option<&Bound<'_, PyAny>>,
        isotropic: bool,
    ) -> PyResult<Self> {
        let wi = Vec3s::new("wi", wi)?.unit()?;
        let wo = Vec3s::new("wo", wo)?.unit()?;
        let value = Vec3s::new("value", value)?.finite()?;
        let n = wi.len();
        for (name, len) in [("wo", wo.len()), ("value", value.len())] {
            if len != n {
                return Err(arg_error(format!(
                    "{name}: has {len} rows, wi has {n}; wi, wo and value must have one row per sample"
                )));
            }
        }
        if let Some(i) = value
            .rows()
            .iter()
            .position(|v| v.max_element() > brdfkit::data::MAX_SAMPLE_VALUE)
        {
            return Err(arg_error(format!(
                "value[{i}]: {} is above the largest sample value {:e}",
                value.rows()[i].max_element(),
                brdfkit::data::MAX_SAMPLE_VALUE
            )));
        }
        let weights = match weight {
            None => None,
            Some(w) => {
                let w = Floats::new("weight", w)?;
                w.finite()?;
                let v = w.vector()?;
                if v.len() != n {
                    return Err(arg_error(format!(
                        "weight: has {} rows, wi has {n}",
                        v.len()
                    )));
                }
                if let Some(i) = v.iter().position(|x| *x < 0.0) {
                    return Err(arg_error(format!("weight[{i}]: {} is negative", v[i])));
                }
                Some(v.to_vec())
            }
        };
        let pairs: Vec<[DVec3; 2]> = wi
            .rows()
            .iter()
            .zip(wo.rows())
            .map(|(a, b)| [*a, *b])
            .collect();
        Ok(PySampleSet {
            set: SampleSet {
                pairs,
                values: value.rows().to_vec(),
                weights,
                spectral: None,
                provenance: Provenance {
                    file: None,
                    format: "arrays".into(),
                    colour: None,
                    notes: Vec::new(),
                    isotropic,
                },
            },
        })
    }

    /// Reads any sample file brdfkit reads (`fit` accepts the same): CSV/JSON samples, MERL,
    /// Cornell, RGL, NBRDF (`material=NAME`).
    #[staticmethod]
    #[pyo3(signature = (path, material = None, illuminant = "D65", max_samples = DEFAULT_MAX_SAMPLES))]
    fn read(
        py: Python<'_>,
        path: PathBuf,
        material: Option<String>,
        illuminant: &str,
        max_samples: u64,
    ) -> PyResult<Self> {
        let illuminant = parse_illuminant(illuminant)?;
        read(py, &path, None, material, illuminant, max_samples)
    }

    /// Light directions (N, 3).
    #[getter]
    fn wi<'py>(&self, py: Python<'py>) -> Bound<'py, PyAny> {
        let v: Vec<DVec3> = self.set.pairs.iter().map(|p| p[0]).collect();
        rows_to_array(py, &v).into_any()
    }

    /// View directions (N, 3).
    #[getter]
    fn wo<'py>(&self, py: Python<'py>) -> Bound<'py, PyAny> {
        let v: Vec<DVec3> = self.set.pairs.iter().map(|p| p[1]).collect();
        rows_to_array(py, &v).into_any()
    }

    /// f_r per sample and RGB channel (N, 3), 1/sr.
    #[getter]
    fn value<'py>(&self, py: Python<'py>) -> Bound<'py, PyAny> {
        rows_to_array(py, &self.set.values).into_any()
    }

    /// Per-sample weights (N,), or None.
    #[getter]
    fn weight<'py>(&self, py: Python<'py>) -> Option<Bound<'py, PyAny>> {
        self.set
            .weights
            .as_ref()
            .map(|w| vec_to_array(py, w.clone()).into_any())
    }

    /// The spectral values when the file had them (Cornell): `(wavelengths_nm (B,), values
    /// (N, B))` in 1/sr, or None.
    #[getter]
    fn spectral<'py>(&self, py: Python<'py>) -> PyResult<Option<Bound<'py, pyo3::types::PyTuple>>> {
        let Some(sp) = &self.set.spectral else {
            return Ok(None);
        };
        let b = sp.wavelengths_nm.len();
        let flat: Vec<f64> = sp.values.iter().flat_map(|v| v.iter().copied()).collect();
        let values = vec_to_array(py, flat).reshape([sp.values.len(), b])?;
        Ok(Some(pyo3::types::PyTuple::new(
            py,
            [
                vec_to_array(py, sp.wavelengths_nm.clone()).into_any(),
                values.into_any(),
            ],
        )?))
    }

    /// Where the samples came from (file, format, colour conversion, notes).
    #[getter]
    fn provenance<'py>(&self, py: Python<'py>) -> PyResult<Bound<'py, PyAny>> {
        crate::to_python(py, &self.set.provenance)
    }

    fn __len__(&self) -> usize {
        self.set.len()
    }

    fn __repr__(&self) -> String {
        format!(
            "SampleSet({} samples, format='{}'{})",
            self.set.len(),
            self.set.provenance.format,
            if self.set.weights.is_some() {
                ", weighted"
            } else {
                ""
            }
        )
    }

    /// Writes the samples in the format of `path`'s extension (or `format`): `.csv` and
    /// `.json` sample files (angles in `units`, "deg" or "rad"; negative values kept),
    /// `.brdf` (Cornell), or a MERL `.binary` table (each bin the mean of its samples), with
    /// the rules of `brdfkit convert`: where the format cannot hold a sample (MERL: negative
    /// channels, below the horizon) the write is refused unless `gamut="clamp"` (negatives
    /// set to 0) or `allow_drop=True`. The write is atomic. Returns what was written, kept,
    /// clamped, merged and left behind, per reason (the report of `convert --json`).
    #[pyo3(signature = (path, format = None, units = "deg", gamut = "keep", allow_drop = false))]
    fn save<'py>(
        &self,
        py: Python<'py>,
        path: PathBuf,
        format: Option<&str>,
        units: &str,
        gamut: &str,
        allow_drop: bool,
    ) -> PyResult<Option<Bound<'py, PyAny>>> {
        let format = output_format(format, &path)?;
        let units = parse_units(units)?;
        let gamut = Gamut::parse(gamut).or_raise()?;
        let set = &self.set;
        if format == Format::Cornell {
            py.detach(|| write_samples(&path, set, format)).or_raise()?;
            return Ok(None);
        }
        let opts = ConvertOptions {
            to: format,
            read: ReadOptions::default(),
            units,
            gamut,
            allow_drop,
        };
        let report = py.detach(|| write_set(set, &path, &opts)).or_raise()?;
        Ok(Some(crate::to_python(py, &report)?))
    }
}

/// A synthetic measurement of a model (`brdfkit synth`): the pattern's pairs (`uniform`,
/// `inplane`, `merl`, `cornell`; `count` sets its size), f_r with relative Gaussian noise
/// `noise`, seeded.
#[pyfunction]
#[pyo3(signature = (model, pattern = "uniform", count = None, noise = 0.0, seed = 1, max_samples = DEFAULT_MAX_SAMPLES))]
fn synth(
    py: Python<'_>,
    model: &Bound<'_, PyBrdf>,
    pattern: &str,
    count: Option<usize>,
    noise: f64,
    seed: u64,
    max_samples: u64,
) -> PyResult<PySampleSet> {
    let opts = SynthOptions {
        pattern: Pattern::parse(pattern).or_raise()?,
        count,
        noise,
        seed,
        max_samples,
    };
    let brdf = model.get().inner.as_ref();
    let set = py.detach(|| synthesize(brdf, &opts)).or_raise()?;
    Ok(PySampleSet { set })
}

/// Converts a measured file (`brdfkit convert`): to a MERL `.binary` table or `.csv`/`.json`
/// samples (by `output`'s extension, or `to`), with `material` for NBRDF files. Where the
/// target cannot hold a sample the conversion is refused unless `gamut="clamp"` or
/// `allow_drop=True`. Returns the report `convert --json` prints (samples written, kept,
/// clamped, merged, left behind per reason).
#[pyfunction]
#[pyo3(signature = (input, output, to = None, material = None, illuminant = "D65",
    units = "deg", gamut = "keep", allow_drop = false, max_samples = DEFAULT_MAX_SAMPLES))]
#[allow(clippy::too_many_arguments)]
fn convert<'py>(
    py: Python<'py>,
    input: PathBuf,
    output: PathBuf,
    to: Option<&str>,
    material: Option<String>,
    illuminant: &str,
    units: &str,
    gamut: &str,
    allow_drop: bool,
    max_samples: u64,
) -> PyResult<Bound<'py, PyAny>> {
    let to = output_format(to, &output)?;
    let units = parse_units(units)?;
    let opts = ConvertOptions {
        to,
        read: ReadOptions {
            format: None,
            material,
            illuminant: parse_illuminant(illuminant)?,
            max_samples,
        },
        units,
        gamut: Gamut::parse(gamut).or_raise()?,
        allow_drop,
    };
    let report = py
        .detach(|| brdfkit::data::convert::convert(&input, &output, &opts))
        .or_raise()?;
    crate::to_python(py, &report)
}

pub fn register(m: &Bound<'_, PyModule>) -> PyResult<()> {
    m.add_function(wrap_pyfunction!(convert, m)?)?;
    m.add_class::<PySampleSet>()?;
    m.add_function(wrap_pyfunction!(synth, m)?)?;
    Ok(())
}
