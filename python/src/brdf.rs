//! `Brdf` (what every reflectance model answers: eval, sample, pdf, albedo), `Model` (an
//! analytic model from the registry) and `Measured` (a measured file opened as a BRDF).

use crate::arrays::{at, common_len, fill_out, fill_rows, not_unit, rows_to_array, vec_to_array};
use crate::arrays::{Floats, Vec3s};
use crate::{arg_error, to_json_text, to_python, OrRaise};
use brdfkit::data::format::{detect, info_json, Format};
use brdfkit::data::{open_measured, Lookup, MeasuredOptions};
use brdfkit::fit::{named_params, FitReport};
use brdfkit::geometry::spherical_direction;
use brdfkit::model::BATCH_CHUNK;
use brdfkit::spectral::Illuminant;
use brdfkit::{registry, Brdf, Rgb};
use glam::{DVec2, DVec3};
use pyo3::prelude::*;
use pyo3::types::{PyDict, PyTuple};
use rayon::prelude::*;
use serde_json::Value;
use std::cell::Cell;
use std::path::{Path, PathBuf};
use std::sync::atomic::{AtomicBool, Ordering};

/// f_r over `wi`, `wo` (one row broadcasts) into `out`, through the model's batch path:
/// chunks of `BATCH_CHUNK` pairs gathered per rayon task, never the whole set at once. With
/// `check`, each chunk's directions are checked to be finite unit vectors while they are in
/// cache (one pass over the input instead of one more per argument); returns false when one
/// is not, and the caller then finds and names it.
pub fn eval_into(
    brdf: &dyn Brdf,
    wi: &[DVec3],
    wo: &[DVec3],
    out: &mut [Rgb],
    check: bool,
) -> bool {
    thread_local! {
        // One gather buffer per rayon thread, kept between calls: a fresh 196 KB buffer per
        // task would be an mmap and 48 page faults each time (it doubled the time per pair).
        // Taken out while in use (not borrowed): a task that rayon runs on this thread while
        // the batch below waits finds it empty and makes its own, instead of a double borrow.
        static PAIRS: Cell<Vec<[DVec3; 2]>> = const { Cell::new(Vec::new()) };
    }
    let bad = AtomicBool::new(false);
    out.par_chunks_mut(BATCH_CHUNK)
        .enumerate()
        .for_each(|(k, o)| {
            let mut pairs = PAIRS.take();
            let start = k * BATCH_CHUNK;
            pairs.clear();
            pairs.extend((start..start + o.len()).map(|i| [at(wi, i), at(wo, i)]));
            if check && pairs.iter().any(|[a, b]| not_unit(a) || not_unit(b)) {
                bad.store(true, Ordering::Relaxed);
            } else {
                brdf.eval_batch(&pairs, o);
            }
            PAIRS.set(pairs);
        });
    !bad.load(Ordering::Relaxed)
}

/// A reflectance model: analytic (`Model`) or measured (`Measured`). Directions are
/// `(N, 3)` float64 arrays of unit vectors in brdfkit's frame (normal +z, tangent x), `wi`
/// toward the light and `wo` toward the viewer; f_r is in 1/sr with no cosine.
#[pyclass(subclass, frozen, module = "brdfkit", name = "Brdf")]
pub struct PyBrdf {
    pub inner: Box<dyn Brdf>,
}

#[pymethods]
impl PyBrdf {
    /// f_r per RGB channel at each pair: `(N, 3)` float64. A single direction `(3,)` pairs
    /// with every row of the other argument. `out`, a C-contiguous float64 `(N, 3)` array,
    /// receives the values instead of a new array (and is returned).
    #[pyo3(signature = (wi, wo, out = None))]
    fn eval<'py>(
        &self,
        py: Python<'py>,
        wi: &Bound<'py, PyAny>,
        wo: &Bound<'py, PyAny>,
        out: Option<&Bound<'py, PyAny>>,
    ) -> PyResult<Bound<'py, PyAny>> {
        let wi = Vec3s::new("wi", wi)?;
        let wo = Vec3s::new("wo", wo)?;
        let n = common_len(&[("wi", wi.len()), ("wo", wo.len())])?;
        let (wi_rows, wo_rows, brdf) = (wi.rows(), wo.rows(), self.inner.as_ref());
        let fill = |rows: &mut [Rgb]| eval_into(brdf, wi_rows, wo_rows, rows, true);
        let (arr, ok) = match out {
            Some(o) => fill_out("out", o, n, fill)?,
            None => {
                let (a, ok) = fill_rows(py, n, fill)?;
                (a.into_any(), ok)
            }
        };
        if !ok {
            // The checked loop saw a bad direction: find and name it (the message of `unit`).
            wi.unit()?;
            wo.unit()?;
        }
        Ok(arr)
    }

    /// f_r at spherical angles (radians; θ from the normal, φ from the tangent), with NumPy
    /// broadcasting; the result has the broadcast shape plus a last axis of 3 (RGB).
    fn eval_angles<'py>(
        &self,
        py: Python<'py>,
        theta_i: &Bound<'py, PyAny>,
        phi_i: &Bound<'py, PyAny>,
        theta_o: &Bound<'py, PyAny>,
        phi_o: &Bound<'py, PyAny>,
    ) -> PyResult<Bound<'py, PyAny>> {
        let np = PyModule::import(py, "numpy")?;
        let names = ["theta_i", "phi_i", "theta_o", "phi_o"];
        let args = [theta_i, phi_i, theta_o, phi_o];
        // Each argument checked alone first, so an error names it.
        for (name, a) in names.iter().zip(&args) {
            Floats::new(name, a)?;
        }
        let b = np
            .call_method1("broadcast_arrays", PyTuple::new(py, args)?)
            .map_err(|e| arg_error(format!("theta_i, phi_i, theta_o, phi_o: {e}")))?;
        let parts: Vec<Bound<'py, PyAny>> = b.try_iter()?.collect::<PyResult<_>>()?;
        let floats = names
            .iter()
            .zip(&parts)
            .map(|(name, a)| Floats::new(name, a))
            .collect::<PyResult<Vec<_>>>()?;
        for f in &floats {
            f.finite()?;
        }
        let shape = floats[0].shape.clone();
        let n: usize = shape.iter().product();
        for f in [&floats[0], &floats[2]] {
            if let Some(i) = f
                .data()
                .iter()
                .position(|t| !(0.0..=std::f64::consts::PI).contains(t))
            {
                return Err(arg_error(format!(
                    "{}: {} at flat index {i} is outside [0, pi] radians",
                    f.name,
                    f.data()[i]
                )));
            }
        }
        let (ti, pi, to, po) = (
            floats[0].data(),
            floats[1].data(),
            floats[2].data(),
            floats[3].data(),
        );
        let brdf = self.inner.as_ref();
        let (out, _) = fill_rows(py, n, |rows| {
            let wi: Vec<DVec3> = (0..n)
                .into_par_iter()
                .map(|k| spherical_direction(ti[k], pi[k]))
                .collect();
            let wo: Vec<DVec3> = (0..n)
                .into_par_iter()
                .map(|k| spherical_direction(to[k], po[k]))
                .collect();
            // Directions from finite angles are unit vectors by construction.
            eval_into(brdf, &wi, &wo, rows, false)
        })?;
        let mut full = shape;
        full.push(3);
        out.call_method1("reshape", (PyTuple::new(py, full)?,))
    }

    /// Draws `wi` for each `wo`: `u1` (N,) picks the lobe, `u2` (N, 2) places the direction,
    /// all in [0, 1). Returns `(wi, weight, pdf)`: `wi` (N, 3), `weight = f_r cos θi / pdf`
    /// (N, 3) and `pdf` (N,) per unit solid angle; rows where no direction was drawn (below
    /// the horizon) have `wi = 0`, `weight = 0`, `pdf = 0`.
    fn sample<'py>(
        &self,
        py: Python<'py>,
        wo: &Bound<'py, PyAny>,
        u1: &Bound<'py, PyAny>,
        u2: &Bound<'py, PyAny>,
    ) -> PyResult<Bound<'py, PyTuple>> {
        let wo = Vec3s::new("wo", wo)?.unit()?;
        let u1 = Floats::new("u1", u1)?;
        let u1v = unit_interval(&u1)?;
        let u2 = Floats::new("u2", u2)?;
        if !matches!(u2.shape.as_slice(), [2] | [_, 2]) {
            return Err(arg_error(format!(
                "u2: expected an (N, 2) array, got shape {}",
                u2.shape_text()
            )));
        }
        let u2v = unit_interval(&u2)?;
        let u2v: Vec<DVec2> = u2v
            .chunks_exact(2)
            .map(|c| DVec2::new(c[0], c[1]))
            .collect();
        let n = common_len(&[("wo", wo.len()), ("u1", u1v.len()), ("u2", u2v.len())])?;
        let (wo, brdf) = (wo.rows(), self.inner.as_ref());
        let (wi, weight, pdf) = py.detach(|| {
            let drawn: Vec<(DVec3, Rgb, f64)> = (0..n)
                .into_par_iter()
                .map(|i| {
                    let o = at(wo, i);
                    match brdf.sample(o, at(u1v, i), at(&u2v, i)) {
                        Some(s) if s.pdf > 0.0 => {
                            let w = brdf.eval(s.wi, o) * (s.wi.z.max(0.0) / s.pdf);
                            (s.wi, w, s.pdf)
                        }
                        _ => (DVec3::ZERO, Rgb::ZERO, 0.0),
                    }
                })
                .collect();
            let wi: Vec<DVec3> = drawn.iter().map(|d| d.0).collect();
            let weight: Vec<Rgb> = drawn.iter().map(|d| d.1).collect();
            let pdf: Vec<f64> = drawn.iter().map(|d| d.2).collect();
            (wi, weight, pdf)
        });
        PyTuple::new(
            py,
            [
                rows_to_array(py, &wi).into_any(),
                rows_to_array(py, &weight).into_any(),
                vec_to_array(py, pdf).into_any(),
            ],
        )
    }

    /// The density of `sample` per unit solid angle of `wi`: (N,) float64.
    fn pdf<'py>(
        &self,
        py: Python<'py>,
        wi: &Bound<'py, PyAny>,
        wo: &Bound<'py, PyAny>,
    ) -> PyResult<Bound<'py, PyAny>> {
        let wi = Vec3s::new("wi", wi)?.unit()?;
        let wo = Vec3s::new("wo", wo)?.unit()?;
        let n = common_len(&[("wi", wi.len()), ("wo", wo.len())])?;
        let (wi, wo, brdf) = (wi.rows(), wo.rows(), self.inner.as_ref());
        let pdf: Vec<f64> = py.detach(|| {
            (0..n)
                .into_par_iter()
                .map(|i| brdf.pdf(at(wi, i), at(wo, i)))
                .collect()
        });
        Ok(vec_to_array(py, pdf).into_any())
    }

    /// Directional albedo ρ(θo) = ∫ f_r cos θi dωi per RGB channel at each view angle
    /// `theta_o` (radians, φo = 0), by importance sampling with `samples` draws per angle
    /// (a fixed seed: the same call gives the same numbers). Returns (M, 3).
    #[pyo3(signature = (theta_o, samples = 65536, seed = 1))]
    fn albedo<'py>(
        &self,
        py: Python<'py>,
        theta_o: &Bound<'py, PyAny>,
        samples: usize,
        seed: u64,
    ) -> PyResult<Bound<'py, PyAny>> {
        let t = Floats::new("theta_o", theta_o)?;
        t.finite()?;
        let thetas = t.vector()?.to_vec();
        if let Some(x) = thetas
            .iter()
            .find(|x| !(0.0..=std::f64::consts::FRAC_PI_2).contains(*x))
        {
            return Err(arg_error(format!(
                "theta_o: {x} is outside [0, pi/2] radians"
            )));
        }
        if samples == 0 || samples > 1 << 30 {
            return Err(arg_error(format!(
                "samples: got {samples}, expected 1 to 2^30"
            )));
        }
        let brdf = self.inner.as_ref();
        let rho: Vec<Rgb> = py.detach(|| {
            thetas
                .par_iter()
                .map(|&t| {
                    let wo = spherical_direction(t, 0.0);
                    brdfkit::plot::albedo::directional_albedo(brdf, wo, samples, seed).0
                })
                .collect()
        });
        Ok(rows_to_array(py, &rho).into_any())
    }

    /// Name, variant (None for the default form), isotropy and claims.
    fn info<'py>(&self, py: Python<'py>) -> PyResult<Bound<'py, PyAny>> {
        to_python(py, &self.inner.info())
    }
}

/// Values in [0, 1) as a flat slice; names the argument and the first bad index.
fn unit_interval<'a>(f: &'a Floats<'_>) -> PyResult<&'a [f64]> {
    let d = f.data();
    if let Some(i) = d.iter().position(|u| !(0.0..1.0).contains(u)) {
        return Err(arg_error(format!(
            "{}: {} at flat index {i} is outside [0, 1)",
            f.name, d[i]
        )));
    }
    Ok(d)
}

/// A Python value as the text a `key=value` parameter takes: a number, three numbers
/// (RGB), or a string (a choice).
fn kv_text(key: &str, v: &Bound<'_, PyAny>) -> PyResult<String> {
    if v.is_instance_of::<pyo3::types::PyBool>() {
        return Err(arg_error(format!(
            "{key}: expected a number, three numbers or a string, got a bool"
        )));
    }
    if let Ok(s) = v.extract::<String>() {
        return Ok(s);
    }
    if let Ok(x) = v.extract::<f64>() {
        return Ok(format!("{x:?}"));
    }
    if let Ok(xs) = v.extract::<Vec<f64>>() {
        return Ok(xs
            .iter()
            .map(|x| format!("{x:?}"))
            .collect::<Vec<_>>()
            .join(","));
    }
    Err(arg_error(format!(
        "{key}: expected a number, three numbers (RGB) or a string, got {}",
        v.get_type().name()?
    )))
}

pub fn kv_pairs(params: Option<&Bound<'_, PyDict>>) -> PyResult<Vec<(String, String)>> {
    let mut kv = Vec::new();
    if let Some(d) = params {
        for (k, v) in d.iter() {
            let k: String = k.extract()?;
            let text = kv_text(&k, &v)?;
            kv.push((k, text));
        }
    }
    Ok(kv)
}

/// An analytic model of the registry (`brdfkit.models()` lists them):
/// `Model("ggx", alpha=0.3, fresnel="schlick", f0=0.04)`. Keyword arguments are the
/// parameters (`alpha` sets `alpha_x` and `alpha_y`; RGB parameters take one number or
/// three) and the discrete choices (`d`, `g`, `fresnel`); `variant` names a variant.
/// Models are immutable: `with_params` returns a changed copy.
#[pyclass(extends = PyBrdf, frozen, module = "brdfkit", name = "Model")]
pub struct PyModel {}

impl PyModel {
    pub fn create(py: Python<'_>, brdf: Box<dyn Brdf>) -> PyResult<Bound<'_, PyModel>> {
        let init = PyClassInitializer::from(PyBrdf { inner: brdf }).add_subclass(PyModel {});
        Bound::new(py, init)
    }

    pub fn brdf<'a>(slf: &'a Bound<'_, Self>) -> &'a dyn Brdf {
        slf.as_super().get().inner.as_ref()
    }
}

/// A fit's model from a fit file path or a dict (what `Fit.to_json()` holds).
pub fn report_from(obj: &Bound<'_, PyAny>) -> PyResult<FitReport> {
    if let Ok(path) = obj.extract::<PathBuf>() {
        if !obj.is_instance_of::<PyDict>() {
            return FitReport::load(&path).or_raise();
        }
    }
    let text = to_json_text(obj, "fit")?;
    FitReport::parse(&text, Path::new("<fit dict>")).or_raise()
}

#[pymethods]
impl PyModel {
    #[new]
    #[pyo3(signature = (name, variant = None, **params))]
    fn new(
        name: &str,
        variant: Option<&str>,
        params: Option<&Bound<'_, PyDict>>,
    ) -> PyResult<PyClassInitializer<Self>> {
        let kv = kv_pairs(params)?;
        let brdf = registry::build(name, variant, &kv).or_raise()?;
        Ok(PyClassInitializer::from(PyBrdf { inner: brdf }).add_subclass(PyModel {}))
    }

    /// The model of a fit: a fit file's path, or a fit as a dict.
    #[staticmethod]
    fn from_fit<'py>(py: Python<'py>, fit: &Bound<'py, PyAny>) -> PyResult<Bound<'py, PyModel>> {
        let report = report_from(fit)?;
        PyModel::create(py, report.build_model().or_raise()?)
    }

    /// The registry name (`ggx`, `oren-nayar`, ...).
    #[getter]
    fn name(slf: &Bound<'_, Self>) -> &'static str {
        Self::brdf(slf).info().name
    }

    /// The variant's name, or None for the default form.
    #[getter]
    fn variant(slf: &Bound<'_, Self>) -> Option<&'static str> {
        Self::brdf(slf).info().variant
    }

    /// The numeric parameters by name; RGB parameters as 3-tuples.
    #[getter]
    fn params<'py>(slf: &Bound<'py, Self>) -> PyResult<Bound<'py, PyDict>> {
        let brdf = Self::brdf(slf);
        crate::fitting::values_dict(slf.py(), &named_params(brdf, &brdf.params()))
    }

    /// The discrete settings (`d`, `g`, `fresnel`) by name.
    #[getter]
    fn choices<'py>(slf: &Bound<'py, Self>) -> PyResult<Bound<'py, PyDict>> {
        let d = PyDict::new(slf.py());
        for (k, v) in Self::brdf(slf).choices() {
            d.set_item(k, v)?;
        }
        Ok(d)
    }

    /// The parameter specifications (name, range, default, scale, kind) as `list` shows them.
    #[getter]
    fn param_specs<'py>(slf: &Bound<'py, Self>) -> PyResult<Bound<'py, PyAny>> {
        to_python(slf.py(), &Self::brdf(slf).param_specs())
    }

    /// A copy with some parameters or choices changed (same keywords as the constructor).
    #[pyo3(signature = (**params))]
    fn with_params<'py>(
        slf: &Bound<'py, Self>,
        params: Option<&Bound<'py, PyDict>>,
    ) -> PyResult<Bound<'py, PyModel>> {
        let brdf = Self::brdf(slf);
        let info = brdf.info();
        // The current choices and values as a fit file would hold them, then the changes.
        let mut kv = FitReport::describing(brdf).key_values().or_raise()?;
        kv.extend(kv_pairs(params)?);
        let new = registry::build(info.name, info.variant, &kv).or_raise()?;
        PyModel::create(slf.py(), new)
    }

    /// Runs `brdfkit check` on this model's variant (over its parameter ranges, not only the
    /// current values) and returns the report `check --json` prints for it.
    #[pyo3(signature = (samples = None, seed = None))]
    fn check<'py>(
        slf: &Bound<'py, Self>,
        samples: Option<usize>,
        seed: Option<u64>,
    ) -> PyResult<Bound<'py, PyAny>> {
        use brdfkit::check::{check_many, CheckSettings};
        let py = slf.py();
        let info = Self::brdf(slf).info();
        let mut settings = match samples {
            Some(n) if !(1000..=1_000_000_000).contains(&n) => {
                return Err(arg_error(format!(
                    "samples: got {n}, expected 1000 to 1000000000"
                )))
            }
            Some(n) => CheckSettings::with_samples(n),
            None => CheckSettings::default(),
        };
        if let Some(s) = seed {
            settings.seed = s;
        }
        let reports = py
            .detach(|| check_many(&[(info.name, info.variant)], &settings, &|_| {}))
            .or_raise()?;
        to_python(py, &reports[0])
    }

    /// The model as a dict for `mitsuba.load_dict` (the mapping of `brdfkit export-mitsuba`).
    fn to_mitsuba<'py>(slf: &Bound<'py, Self>) -> PyResult<Bound<'py, PyAny>> {
        let py = slf.py();
        let text =
            brdfkit::export::mitsuba_dict(&FitReport::describing(Self::brdf(slf))).or_raise()?;
        PyModule::import(py, "ast")?.call_method1("literal_eval", (text,))
    }

    /// The model as a Disney BRDF Explorer `.brdf` file (its values as the defaults).
    fn to_brdf_explorer(slf: &Bound<'_, Self>) -> PyResult<String> {
        let brdf = Self::brdf(slf);
        brdfkit::export::brdf::brdf_file(brdf, &format!("values: brdfkit.{}", model_repr(brdf)))
            .or_raise()
    }

    fn __repr__(slf: &Bound<'_, Self>) -> String {
        model_repr(Self::brdf(slf))
    }
}

/// `Model('ggx', alpha_x=0.3, ..., fresnel='none')`: what rebuilds the model.
fn model_repr(brdf: &dyn Brdf) -> String {
    let info = brdf.info();
    let mut parts = vec![format!("'{}'", info.name)];
    if let Some(v) = info.variant {
        parts.push(format!("variant='{v}'"));
    }
    for (k, v) in named_params(brdf, &brdf.params()) {
        let text = match v {
            Value::Array(a) => format!(
                "({})",
                a.iter()
                    .map(|x| format!("{}", x.as_f64().unwrap_or(f64::NAN)))
                    .collect::<Vec<_>>()
                    .join(", ")
            ),
            other => format!("{}", other.as_f64().unwrap_or(f64::NAN)),
        };
        parts.push(format!("{k}={text}"));
    }
    for (k, v) in brdf.choices() {
        parts.push(format!("{k}='{v}'"));
    }
    format!("Model({})", parts.join(", "))
}

/// A measured file opened as a BRDF (`brdfkit.load`): RGL `.bsdf`, MERL `.binary`, Cornell
/// `.brdf`, or one material of an NBRDF weights file.
#[pyclass(extends = PyBrdf, frozen, module = "brdfkit", name = "Measured")]
pub struct PyMeasured {
    path: PathBuf,
    format: Format,
    material: Option<String>,
    illuminant: Illuminant,
}

#[pymethods]
impl PyMeasured {
    /// The file.
    #[getter]
    fn path(&self) -> PathBuf {
        self.path.clone()
    }

    /// The format's name (`rgl`, `merl`, `cornell`, `nbrdf`).
    #[getter]
    fn format(&self) -> &'static str {
        self.format.name()
    }

    /// The NBRDF material, if one was chosen.
    #[getter]
    fn material(&self) -> Option<String> {
        self.material.clone()
    }

    /// What `brdfkit info --json` says about the file.
    fn info<'py>(&self, py: Python<'py>) -> PyResult<Bound<'py, PyAny>> {
        let path = self.path.clone();
        let v = py.detach(|| info_json(&path)).or_raise()?;
        to_python(py, &v)
    }

    /// The file's samples as a `SampleSet` (what `fit` reads from it).
    #[pyo3(signature = (max_samples = brdfkit::data::DEFAULT_MAX_SAMPLES))]
    fn samples(&self, py: Python<'_>, max_samples: u64) -> PyResult<crate::samples::PySampleSet> {
        crate::samples::read(
            py,
            &self.path,
            Some(self.format),
            self.material.clone(),
            self.illuminant,
            max_samples,
        )
    }

    fn __repr__(&self) -> String {
        match &self.material {
            Some(m) => format!(
                "Measured('{}', material='{m}', format='{}')",
                self.path.display(),
                self.format.name()
            ),
            None => format!(
                "Measured('{}', format='{}')",
                self.path.display(),
                self.format.name()
            ),
        }
    }
}

pub fn parse_illuminant(text: &str) -> PyResult<Illuminant> {
    text.parse::<Illuminant>()
        .map_err(|e| arg_error(format!("illuminant: {e}")))
}

/// Opens a measured file as a BRDF (`brdfkit eval --data`): RGL `.bsdf` (its own
/// interpolant), MERL `.binary` (nearest bin, or trilinear with `interpolate=True`), Cornell
/// `.brdf` (spectral samples to RGB under `illuminant`), NBRDF weights (`material=NAME`).
#[pyfunction]
#[pyo3(signature = (path, material = None, illuminant = "D65", interpolate = false))]
fn load<'py>(
    py: Python<'py>,
    path: PathBuf,
    material: Option<String>,
    illuminant: &str,
    interpolate: bool,
) -> PyResult<Bound<'py, PyMeasured>> {
    let illuminant = parse_illuminant(illuminant)?;
    let format = detect(&path).or_raise()?;
    let opts = MeasuredOptions {
        format: Some(format),
        material: material.clone(),
        lookup: if interpolate {
            Lookup::Interpolated
        } else {
            Lookup::Nearest
        },
        illuminant,
    };
    let p = path.clone();
    let brdf = py
        .detach(|| open_measured(&p, &opts))
        .map_err(|e| match e {
            // The library's option is this function's `interpolate`.
            brdfkit::Error::InvalidArgument { param, message } if param == "lookup" => {
                brdfkit::Error::argument("interpolate", message)
            }
            e => e,
        })
        .or_raise()?;
    let init = PyClassInitializer::from(PyBrdf { inner: brdf }).add_subclass(PyMeasured {
        path,
        format,
        material,
        illuminant,
    });
    Bound::new(py, init)
}

/// Every registered model: what `brdfkit list --json` prints.
#[pyfunction]
fn models(py: Python<'_>) -> PyResult<Bound<'_, PyAny>> {
    to_python(py, &registry::catalog().or_raise()?)
}

pub fn register(m: &Bound<'_, PyModule>) -> PyResult<()> {
    m.add_class::<PyBrdf>()?;
    m.add_class::<PyModel>()?;
    m.add_class::<PyMeasured>()?;
    m.add_function(wrap_pyfunction!(load, m)?)?;
    m.add_function(wrap_pyfunction!(models, m)?)?;
    Ok(())
}
