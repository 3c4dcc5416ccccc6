//! NBRDF neural fits of the MERL materials (Sztrajman et al. 2021), read from
//! `merl_nbrdf_weights.json` (docs/data-formats.md §5).
//!
//! # File
//!
//! A JSON object keyed by material name; each material holds `w1` [6][21], `b1` [21],
//! `w2` [21][21], `b2` [21], `w3` [21][3], `b3` [3] (675 float32 values written as JSON
//! numbers). Weights are **[in][out]** (Keras kernels): each layer is `y = x·W + b`. Every
//! shape is checked; an error names the material and the field.
//!
//! # Network
//!
//! `x (6) → Dense 21, ReLU → Dense 21, ReLU → Dense 3 → exp(y) − 1 → max(·, 0)`. The input is
//! the Rusinkiewicz frame of the **light** direction with φh = 0 and φd *not* folded:
//! `x = (sin θh, 0, cos θh, sin θd cos φd, sin θd sin φd, cos θd)`. The output is `f_r` in 1/sr,
//! in MERL's units (the 1/1500, 1.15/1500, 1.66/1500 scales were applied to the training
//! targets); it has no cosine. The clamp at 0 is what the Mitsuba plugin and the PyTorch port
//! do. The fit is not exactly π-periodic in φd, so it is not exactly reciprocal: [`NbrdfBrdf`]
//! claims nothing.
//!
//! **Finite outputs.** The output layer's value `y` is capped at [`MAX_LOG_OUTPUT`] = 230
//! before `exp` (e²³⁰ ≈ 7.7·10⁹⁹ 1/sr, under [`MAX_SAMPLE_VALUE`]), so no weights can make
//! the network return an infinite `f_r`; a NaN `y` gives 0, as the clamp at 0 always did. The
//! 100 published materials stay far below the cap (their largest output is about 10⁴ 1/sr,
//! `y` ≈ 9), so their values are unchanged. Weights that reach the cap are refused at load.
//! First an interval bound of `y` over every input the network can get
//! ([`NbrdfMaterial::output_bound`]); when it is at most the cap the material is accepted (67
//! of the 100 published ones). The bound is loose, though: it reaches e⁷⁷² for
//! gold-metallic-paint2, whose outputs are small everywhere on the hemisphere. So a material
//! over it is evaluated at 1000 MERL bin centres above the horizon (every 9th θh and θd bin,
//! every 18th φd bin), and a `y` above the cap (or NaN) there is an error naming the material,
//! the probe point and the largest weight.
//!
//! **Bounded reading.** Every array is read with its size capped while it is parsed (6 or 21
//! rows, 21 or 3 values), so a hostile file cannot make the reader allocate more than a
//! fixed amount per material; materials themselves are bounded by the file's length.
//!
//! # Evaluation
//!
//! The weights are kept in f64 in the file's [in][out] order with the output dimension padded
//! from 21 to [`PAD`] = 24 lanes: each layer is then a sequence of `y += x[i] · W[i][..]`
//! over contiguous, fixed-length rows, which the compiler vectorises and which needs no
//! allocation. Writing a full MERL table ([`NbrdfMaterial::to_merl_table`]) evaluates the
//! network straight from the bin-centre angles, in parallel over θh rows.
//!
//! Reference: A. Sztrajman, G. Rainer, T. Ritschel, T. Weyrich, "Neural BRDF Representation
//! and Importance Sampling", Computer Graphics Forum 2021 (asztr/Neural-BRDF, MIT).

use super::echo;
use super::merl::{MerlTable, N_PHI_D, N_THETA_D, N_THETA_H};
use super::{FileInfo, Provenance, SampleSet, MAX_SAMPLE_VALUE};
use crate::error::{excerpt_list, Error, Result};
use crate::geometry::to_half_diff;
use crate::model::params::ParamSpec;
use crate::model::{eval_batch_with, Brdf, BrdfSample, Claims, ModelInfo};
use crate::Rgb;
use glam::{DVec2, DVec3};
use serde::de::{Deserializer, SeqAccess, Visitor};
use serde::Deserialize;
use std::collections::BTreeMap;
use std::marker::PhantomData;
use std::path::{Path, PathBuf};
use std::sync::Arc;

/// The cap of the output layer's value before `exp` (see the module docs): `e^230 − 1`
/// ≈ 7.7·10⁹⁹ 1/sr is the largest `f_r` the network returns.
pub const MAX_LOG_OUTPUT: f64 = 230.0;

/// How many material names an error lists before "… (N in all)".
const NAMES_SHOWN: usize = 12;

/// Hidden-layer width of the network.
pub const HIDDEN: usize = 21;
/// Hidden width padded to a multiple of 4 and 8 lanes, so rows vectorise without a tail.
pub const PAD: usize = 24;

/// One material's network, ready to evaluate.
#[derive(Clone, Debug, PartialEq)]
pub struct NbrdfMaterial {
    pub name: String,
    /// `[in][out]`, padded with zeros.
    w1: [[f64; PAD]; 6],
    b1: [f64; PAD],
    w2: [[f64; PAD]; HIDDEN],
    b2: [f64; PAD],
    /// `[in][out]`.
    w3: [[f64; 3]; HIDDEN],
    b3: [f64; 3],
}

/// A JSON array read with at most `MAX` elements: one more is an error while parsing, so
/// the reader never holds more than `MAX` of them.
struct Capped<T, const MAX: usize>(Vec<T>);

impl<'de, T: Deserialize<'de>, const MAX: usize> Deserialize<'de> for Capped<T, MAX> {
    fn deserialize<D: Deserializer<'de>>(d: D) -> std::result::Result<Self, D::Error> {
        struct V<T, const MAX: usize>(PhantomData<T>);
        impl<'de, T: Deserialize<'de>, const MAX: usize> Visitor<'de> for V<T, MAX> {
            type Value = Capped<T, MAX>;
            fn expecting(&self, f: &mut std::fmt::Formatter) -> std::fmt::Result {
                write!(f, "an array of at most {MAX} values")
            }
            fn visit_seq<A: SeqAccess<'de>>(
                self,
                mut seq: A,
            ) -> std::result::Result<Self::Value, A::Error> {
                let mut v = Vec::with_capacity(MAX.min(seq.size_hint().unwrap_or(0)));
                while let Some(x) = seq.next_element()? {
                    if v.len() == MAX {
                        return Err(serde::de::Error::invalid_length(MAX + 1, &self));
                    }
                    v.push(x);
                }
                Ok(Capped(v))
            }
        }
        d.deserialize_seq(V(PhantomData))
    }
}

/// The JSON form of one material, as written by the reference converter (sizes capped at
/// the network's; exact sizes are checked after parsing, with messages naming the field).
#[derive(Deserialize)]
#[serde(deny_unknown_fields)]
struct RawMaterial {
    w1: Capped<Capped<f64, HIDDEN>, 6>,
    b1: Capped<f64, HIDDEN>,
    w2: Capped<Capped<f64, HIDDEN>, HIDDEN>,
    b2: Capped<f64, HIDDEN>,
    w3: Capped<Capped<f64, 3>, HIDDEN>,
    b3: Capped<f64, 3>,
}

/// The rows of a capped matrix.
fn rows<const R: usize, const C: usize>(m: &Capped<Capped<f64, C>, R>) -> Vec<&[f64]> {
    m.0.iter().map(|r| r.0.as_slice()).collect()
}

impl NbrdfMaterial {
    /// The input vector of the network at `(θh, θd, φd)` (φh = 0, φd unfolded).
    #[inline]
    #[must_use]
    pub fn input(theta_h: f64, theta_d: f64, phi_d: f64) -> [f64; 6] {
        let (sh, ch) = theta_h.sin_cos();
        let (sd, cd) = theta_d.sin_cos();
        let (sp, cp) = phi_d.sin_cos();
        [sh, 0.0, ch, sd * cp, sd * sp, cd]
    }

    /// The network at one input vector: `f_r` in 1/sr (clamped at 0, and below
    /// `e^MAX_LOG_OUTPUT`; see the module docs).
    #[inline]
    #[must_use]
    pub fn forward(&self, x: &[f64; 6]) -> Rgb {
        let y = self.output_layer(x);
        // `>` is false for NaN, which exp_m1 keeps and max(·, 0) turns into 0.
        let f = |y: f64| {
            let y = if y > MAX_LOG_OUTPUT {
                MAX_LOG_OUTPUT
            } else {
                y
            };
            y.exp_m1().max(0.0)
        };
        Rgb::new(f(y[0]), f(y[1]), f(y[2]))
    }

    /// The output layer's value `y` (before `exp(y) − 1`) at one input vector.
    #[inline]
    #[must_use]
    pub fn output_layer(&self, x: &[f64; 6]) -> [f64; 3] {
        let mut h1 = self.b1;
        for (xi, row) in x.iter().zip(&self.w1) {
            for (h, w) in h1.iter_mut().zip(row) {
                *h += xi * w;
            }
        }
        for h in &mut h1 {
            *h = h.max(0.0);
        }
        let mut h2 = self.b2;
        for (xi, row) in h1.iter().take(HIDDEN).zip(&self.w2) {
            for (h, w) in h2.iter_mut().zip(row) {
                *h += xi * w;
            }
        }
        let mut y = self.b3;
        for (xi, row) in h2.iter().take(HIDDEN).zip(&self.w3) {
            let xi = xi.max(0.0);
            y[0] += xi * row[0];
            y[1] += xi * row[1];
            y[2] += xi * row[2];
        }
        y
    }

    /// `f_r` at half/difference angles (radians).
    #[inline]
    #[must_use]
    pub fn eval_angles(&self, theta_h: f64, theta_d: f64, phi_d: f64) -> Rgb {
        self.forward(&Self::input(theta_h, theta_d, phi_d))
    }

    /// `f_r(wi, wo)`; 0 below the horizon.
    #[inline]
    #[must_use]
    pub fn eval(&self, wi: DVec3, wo: DVec3) -> Rgb {
        if wi.z <= 0.0 || wo.z <= 0.0 {
            return Rgb::ZERO;
        }
        match to_half_diff(wi, wo) {
            Some(hd) => self.eval_angles(hd.theta_h, hd.theta_d, hd.phi_d),
            None => Rgb::ZERO,
        }
    }

    /// The full MERL table of this network at the bin centres (1.46 M evaluations, in
    /// parallel over θh rows); bins below the horizon are marked −1.
    #[must_use]
    pub fn to_merl_table(&self) -> MerlTable {
        // Angle inputs once per axis: sin/cos tables shared by every bin.
        let sc = |n: usize, f: &dyn Fn(usize) -> f64| -> Vec<(f64, f64)> {
            (0..n).map(|i| f(i).sin_cos()).collect()
        };
        let th = sc(N_THETA_H, &|i| super::merl::bin_centre(i, 0, 0).0);
        let td = sc(N_THETA_D, &|i| super::merl::bin_centre(0, i, 0).1);
        let pd = sc(N_PHI_D, &|i| super::merl::bin_centre(0, 0, i).2);
        MerlTable::from_fn(|ith, itd, ipd, _wi, _wo| {
            let (sh, ch) = th[ith];
            let (sd, cd) = td[itd];
            let (sp, cp) = pd[ipd];
            self.forward(&[sh, 0.0, ch, sd * cp, sd * sp, cd])
        })
    }

    fn from_raw(name: &str, raw: &RawMaterial, path: &Path) -> Result<Self> {
        let bad = |field: &str, message: String| Error::Format {
            path: path.to_path_buf(),
            location: format!("material '{}', field {field}", echo(name)),
            message,
        };
        let vec_of = |field: &str, v: &[f64], n: usize| -> Result<()> {
            if v.len() != n {
                return Err(bad(field, format!("expected {n} values, got {}", v.len())));
            }
            if let Some(k) = v.iter().position(|x| !x.is_finite()) {
                return Err(bad(field, format!("value [{k}] is not finite")));
            }
            Ok(())
        };
        let mat_of = |field: &str, m: &[&[f64]], rows: usize, cols: usize| -> Result<()> {
            if m.len() != rows {
                return Err(bad(
                    field,
                    format!(
                        "expected {rows} rows of {cols} ([in][out]), got {} rows",
                        m.len()
                    ),
                ));
            }
            for (r, row) in m.iter().enumerate() {
                if row.len() != cols {
                    return Err(bad(
                        field,
                        format!("row {r} has {} values, expected {cols}", row.len()),
                    ));
                }
                if let Some(k) = row.iter().position(|x| !x.is_finite()) {
                    return Err(bad(field, format!("value [{r}][{k}] is not finite")));
                }
            }
            Ok(())
        };
        let (w1, w2, w3) = (rows(&raw.w1), rows(&raw.w2), rows(&raw.w3));
        let (b1, b2, b3) = (&raw.b1.0, &raw.b2.0, &raw.b3.0);
        mat_of("w1", &w1, 6, HIDDEN)?;
        vec_of("b1", b1, HIDDEN)?;
        mat_of("w2", &w2, HIDDEN, HIDDEN)?;
        vec_of("b2", b2, HIDDEN)?;
        mat_of("w3", &w3, HIDDEN, 3)?;
        vec_of("b3", b3, 3)?;
        let pad = |v: &[f64]| {
            let mut out = [0.0; PAD];
            out[..v.len()].copy_from_slice(v);
            out
        };
        let mut m = NbrdfMaterial {
            name: name.to_string(),
            w1: [[0.0; PAD]; 6],
            b1: pad(b1),
            w2: [[0.0; PAD]; HIDDEN],
            b2: pad(b2),
            w3: [[0.0; 3]; HIDDEN],
            b3: [b3[0], b3[1], b3[2]],
        };
        for (dst, src) in m.w1.iter_mut().zip(&w1) {
            *dst = pad(src);
        }
        for (dst, src) in m.w2.iter_mut().zip(&w2) {
            *dst = pad(src);
        }
        for (dst, src) in m.w3.iter_mut().zip(&w3) {
            *dst = [src[0], src[1], src[2]];
        }
        m.check_outputs(path)?;
        Ok(m)
    }

    /// The parameter of largest magnitude, as `(name with index, value)`.
    fn largest_weight(&self) -> (String, f64) {
        let mut best = (String::new(), -1.0f64);
        let mut see = |name: String, v: f64| {
            if v.abs() > best.1.abs() {
                best = (name, v);
            }
        };
        for (i, row) in self.w1.iter().enumerate() {
            for (j, &v) in row.iter().take(HIDDEN).enumerate() {
                see(format!("w1[{i}][{j}]"), v);
            }
        }
        for (j, &v) in self.b1.iter().take(HIDDEN).enumerate() {
            see(format!("b1[{j}]"), v);
        }
        for (i, row) in self.w2.iter().enumerate() {
            for (j, &v) in row.iter().take(HIDDEN).enumerate() {
                see(format!("w2[{i}][{j}]"), v);
            }
        }
        for (j, &v) in self.b2.iter().take(HIDDEN).enumerate() {
            see(format!("b2[{j}]"), v);
        }
        for (i, row) in self.w3.iter().enumerate() {
            for (j, &v) in row.iter().enumerate() {
                see(format!("w3[{i}][{j}]"), v);
            }
        }
        for (j, &v) in self.b3.iter().enumerate() {
            see(format!("b3[{j}]"), v);
        }
        best
    }

    /// An upper bound of the output layer's `y` over every input the network can get
    /// (interval arithmetic over `x = (sin θh ∈ [0,1], 0, cos θh ∈ [0,1], sin θd cos φd ∈ [−1,1],
    /// sin θd sin φd ∈ [−1,1], cos θd ∈ [0,1])`, through the ReLUs).
    #[must_use]
    pub fn output_bound(&self) -> f64 {
        // Per input: the largest w·x over its range, as a function of w.
        let reach: [fn(f64) -> f64; 6] = [
            |w| w.max(0.0),
            |_| 0.0,
            |w| w.max(0.0),
            f64::abs,
            f64::abs,
            |w| w.max(0.0),
        ];
        let mut h1 = [0.0; HIDDEN];
        for (j, h) in h1.iter_mut().enumerate() {
            let mut v = self.b1[j];
            for (i, row) in self.w1.iter().enumerate() {
                v += reach[i](row[j]);
            }
            *h = v.max(0.0);
        }
        let mut h2 = [0.0; HIDDEN];
        for (k, h) in h2.iter_mut().enumerate() {
            let mut v = self.b2[k];
            for (j, row) in self.w2.iter().enumerate() {
                v += row[k].max(0.0) * h1[j];
            }
            *h = v.max(0.0);
        }
        (0..3)
            .map(|c| {
                let mut v = self.b3[c];
                for (k, row) in self.w3.iter().enumerate() {
                    v += row[c].max(0.0) * h2[k];
                }
                v
            })
            .fold(f64::NEG_INFINITY, f64::max)
    }

    /// The load-time check of the module docs: `y ≤ MAX_LOG_OUTPUT` everywhere when
    /// [`NbrdfMaterial::output_bound`] proves it, otherwise (and not NaN) at 1000 bin centres
    /// above the horizon.
    fn check_outputs(&self, path: &Path) -> Result<()> {
        if self.output_bound() <= MAX_LOG_OUTPUT {
            return Ok(());
        }
        for ith in (0..N_THETA_H).step_by(9) {
            for itd in (0..N_THETA_D).step_by(9) {
                for ipd in (0..N_PHI_D).step_by(18) {
                    let (wi, wo) = super::merl::bin_centre_directions(ith, itd, ipd);
                    if wi.z <= 0.0 || wo.z <= 0.0 {
                        continue;
                    }
                    let (th, td, pd) = super::merl::bin_centre(ith, itd, ipd);
                    let y = self.output_layer(&Self::input(th, td, pd));
                    let Some(c) = y.iter().position(|&v| v.is_nan() || v > MAX_LOG_OUTPUT) else {
                        continue;
                    };
                    let (weight, value) = self.largest_weight();
                    return Err(Error::format(
                        path,
                        format!("material '{}'", echo(&self.name)),
                        format!(
                            "the network's {} output at (θh, θd, φd) = ({:.2}°, {:.2}°, {:.2}°) is exp({:e}), above the cap exp({MAX_LOG_OUTPUT}) ≈ {:.1e} 1/sr (largest weight: {weight} = {value:e}); the weights are corrupt",
                            ["red", "green", "blue"][c],
                            th.to_degrees(),
                            td.to_degrees(),
                            pd.to_degrees(),
                            y[c],
                            MAX_LOG_OUTPUT.exp()
                        ),
                    ));
                }
            }
        }
        debug_assert!(MAX_LOG_OUTPUT.exp() < MAX_SAMPLE_VALUE);
        Ok(())
    }
}

/// Every material of an NBRDF weights file, by name (sorted).
#[derive(Clone, Debug)]
pub struct NbrdfFile {
    pub path: PathBuf,
    pub materials: BTreeMap<String, Arc<NbrdfMaterial>>,
}

impl NbrdfFile {
    /// Reads and validates a weights file.
    pub fn read(path: &Path) -> Result<Self> {
        let text = super::read_text(path)?;
        Self::parse(path, &text)
    }

    /// Parses the text of a weights file; `path` names it in errors.
    pub fn parse(path: &Path, text: &str) -> Result<Self> {
        let raw: BTreeMap<String, RawMaterial> =
            super::parse_json_text(path, text, "not an NBRDF weights file")?;
        if raw.is_empty() {
            return Err(Error::Format {
                path: path.to_path_buf(),
                location: "line 1".into(),
                message: "no materials in the NBRDF weights file".into(),
            });
        }
        let mut materials = BTreeMap::new();
        for (name, m) in raw {
            let mat = NbrdfMaterial::from_raw(&name, &m, path)?;
            materials.insert(name, Arc::new(mat));
        }
        Ok(NbrdfFile {
            path: path.to_path_buf(),
            materials,
        })
    }

    /// The material names, sorted.
    #[must_use]
    pub fn names(&self) -> Vec<&str> {
        self.materials.keys().map(String::as_str).collect()
    }

    /// The material names as an error message lists them (the first few, then the count).
    #[must_use]
    pub fn names_excerpt(&self) -> String {
        excerpt_list(&self.names(), NAMES_SHOWN)
    }

    /// One material, or an argument error on `material` listing the names.
    pub fn material(&self, name: &str) -> Result<Arc<NbrdfMaterial>> {
        self.materials.get(name).cloned().ok_or_else(|| {
            Error::argument(
                "material",
                format!(
                    "{}: no material '{}'; materials: {}",
                    self.path.display(),
                    echo(name),
                    self.names_excerpt()
                ),
            )
        })
    }

    /// The material `name` names, or an argument error on `material` when it is `None` (an
    /// NBRDF file holds many) listing the names.
    pub fn require(&self, name: Option<&str>) -> Result<Arc<NbrdfMaterial>> {
        match name {
            Some(n) => self.material(n),
            None => Err(Error::argument(
                "material",
                format!(
                    "{}: an NBRDF file holds {} materials; name one ({})",
                    self.path.display(),
                    self.materials.len(),
                    self.names_excerpt()
                ),
            )),
        }
    }

    /// What `brdfkit info` reports: the materials (one per table entry), no samples.
    #[must_use]
    pub fn info(&self) -> FileInfo {
        FileInfo {
            file: self.path.clone(),
            format: "nbrdf".into(),
            samples: self.materials.len(),
            channels: vec!["r".into(), "g".into(), "b".into()],
            theta_i_deg: None,
            theta_o_deg: None,
            delta_phi_deg: None,
            value_range: None,
            invalid: 0,
            below_horizon: 0,
            notes: vec![
                format!(
                    "{} materials, each a 6-21-21-3 MLP (use --material NAME to convert one)",
                    self.materials.len()
                ),
                format!("materials: {}", self.names().join(", ")),
            ],
        }
    }

    /// The valid MERL bin centres of one material as samples (what `convert` to CSV/JSON
    /// writes for an NBRDF material).
    pub fn to_samples(&self, name: &str) -> Result<SampleSet> {
        let m = self.material(name)?;
        let table = m.to_merl_table();
        Ok(table.to_samples(Provenance {
            file: Some(self.path.clone()),
            format: "nbrdf".into(),
            colour: None,
            isotropic: true,
            notes: vec![format!(
                "material {name}, evaluated at the MERL bin centres"
            )],
        }))
    }
}

/// One NBRDF material as a [`Brdf`]: no parameters, no claims, cosine sampling.
#[derive(Clone, Debug)]
pub struct NbrdfBrdf {
    pub material: Arc<NbrdfMaterial>,
}

impl NbrdfBrdf {
    #[must_use]
    pub fn new(material: Arc<NbrdfMaterial>) -> Self {
        NbrdfBrdf { material }
    }
}

impl Brdf for NbrdfBrdf {
    fn info(&self) -> ModelInfo {
        ModelInfo {
            name: "nbrdf",
            variant: None,
            isotropic: true,
            claims: Claims::NONE,
        }
    }

    #[inline]
    fn eval(&self, wi: DVec3, wo: DVec3) -> Rgb {
        self.material.eval(wi, wo)
    }

    fn param_specs(&self) -> Vec<ParamSpec> {
        Vec::new()
    }

    fn params(&self) -> Vec<f64> {
        Vec::new()
    }

    fn set_params(&mut self, values: &[f64]) -> Result<()> {
        crate::model::set_no_params("nbrdf", values)
    }

    fn sample(&self, wo: DVec3, _uc: f64, u: DVec2) -> Option<BrdfSample> {
        crate::model::cosine_sample(wo, u)
    }

    fn pdf(&self, wi: DVec3, wo: DVec3) -> f64 {
        crate::model::cosine_pdf(wi, wo)
    }

    fn eval_batch(&self, pairs: &[[DVec3; 2]], out: &mut [Rgb]) {
        let m = &*self.material;
        eval_batch_with(pairs, out, |wi, wo| m.eval(wi, wo));
    }

    fn clone_box(&self) -> Box<dyn Brdf> {
        Box::new(self.clone())
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    fn one_material(patch: &str) -> String {
        let row = |n: usize| format!("[{}]", vec!["0.1"; n].join(","));
        let mat = |r: usize, c: usize| format!("[{}]", vec![row(c); r].join(","));
        let body = format!(
            r#""w1": {}, "b1": {}, "w2": {}, "b2": {}, "w3": {}, "b3": {}"#,
            mat(6, 21),
            row(21),
            mat(21, 21),
            row(21),
            mat(21, 3),
            row(3)
        );
        format!("{{\"m\": {{{}{patch}}}}}", body)
    }

    #[test]
    fn parses_a_minimal_file_and_evaluates() {
        let f = NbrdfFile::parse(Path::new("w.json"), &one_material("")).unwrap();
        assert_eq!(f.names(), vec!["m"]);
        let m = f.material("m").unwrap();
        // All weights 0.1: h1 = 0.1 + 0.1 Σx, h2 = 0.1 + 0.1·21·h1, y = 0.1 + 0.1·21·h2.
        let x = NbrdfMaterial::input(0.0, 0.0, 0.0);
        let s: f64 = x.iter().sum();
        let h1 = 0.1 + 0.1 * s;
        let h2 = 0.1 + 2.1 * h1;
        let y = 0.1 + 2.1 * h2;
        let got = m.forward(&x);
        assert!((got.x - y.exp_m1()).abs() < 1e-12 * y.exp_m1(), "{got}");
        assert!(f
            .material("nope")
            .unwrap_err()
            .to_string()
            .contains("materials: m"));
    }

    #[test]
    fn a_huge_weight_is_refused_at_load_naming_material_layer_and_index() {
        // All weights 0.1 is fine; one w2 weight of 2^32 makes the output overflow.
        let ok = one_material("");
        assert!(NbrdfFile::parse(Path::new("w.json"), &ok).is_ok());
        let mut rows: Vec<String> = Vec::new();
        for r in 0..21 {
            let mut row = vec!["0.1".to_string(); 21];
            if r == 3 {
                row[7] = "4294967296".into();
            }
            rows.push(format!("[{}]", row.join(",")));
        }
        let w2 = format!("[{}]", rows.join(","));
        let plain_w2 = format!(
            "[{}]",
            vec![format!("[{}]", vec!["0.1"; 21].join(",")); 21].join(",")
        );
        let text = ok.replacen(&format!("\"w2\": {plain_w2}"), &format!("\"w2\": {w2}"), 1);
        assert_ne!(text, ok);
        let e = NbrdfFile::parse(Path::new("w.json"), &text).unwrap_err();
        assert_eq!(e.kind(), crate::error::ErrorKind::Data);
        let m = e.to_string();
        assert!(
            m.contains("w.json")
                && m.contains("material 'm'")
                && m.contains("w2[3][7] = 4.294967296e9"),
            "{m}"
        );
        assert!(!m.contains('\n') && m.len() < 400, "{m}");
    }

    #[test]
    fn the_output_is_capped_and_a_nan_gives_zero() {
        let f = NbrdfFile::parse(Path::new("w.json"), &one_material("")).unwrap();
        let mut m = (*f.material("m").unwrap()).clone();
        // Past the load check (weights changed in memory): the output stays finite.
        m.b3 = [1e6, f64::NAN, -1e6];
        let v = m.forward(&NbrdfMaterial::input(0.1, 0.2, 0.3));
        assert_eq!(v.x, MAX_LOG_OUTPUT.exp_m1());
        assert!(v.x.is_finite() && v.x < MAX_SAMPLE_VALUE);
        assert_eq!((v.y, v.z), (0.0, 0.0));
        // The bound is a bound: never below what the network gives.
        let m0 = f.material("m").unwrap();
        let bound = m0.output_bound();
        for k in 0..100 {
            let t = f64::from(k) / 100.0;
            let y = m0.output_layer(&NbrdfMaterial::input(t, 1.5 * t, 6.0 * t - 3.0));
            assert!(y.iter().all(|&v| v <= bound), "{y:?} > {bound}");
        }
    }

    #[test]
    fn oversized_arrays_stop_the_parse_and_long_names_are_shortened() {
        // 22 values in b1: refused while parsing (the cap), naming the field path.
        let text = one_material("").replacen(
            &format!("\"b1\": [{}]", vec!["0.1"; 21].join(",")),
            &format!("\"b1\": [{}]", vec!["0.1"; 22].join(",")),
            1,
        );
        let e = NbrdfFile::parse(Path::new("w.json"), &text)
            .unwrap_err()
            .to_string();
        assert!(e.contains("m.b1") && e.contains("at most 21"), "{e}");
        // A 10⁷-character material name and an unknown 10⁷-character field.
        let long = "k".repeat(10_000_000);
        let text = one_material("").replacen("{\"m\":", &format!("{{\"{long}\":"), 1);
        let text = text.replacen(
            &format!("\"b3\": [{}]", ["0.1"; 3].join(",")),
            &format!("\"b3\": [{}]", ["0.1"; 2].join(",")),
            1,
        );
        let e = NbrdfFile::parse(Path::new("w.json"), &text)
            .unwrap_err()
            .to_string();
        assert!(e.len() < 400 && e.contains("(10000000 characters)"), "{e}");
        let text = one_material(&format!(", \"{long}\": 1"));
        let e = NbrdfFile::parse(Path::new("w.json"), &text)
            .unwrap_err()
            .to_string();
        assert!(e.len() < 400 && e.contains("unknown field"), "{e}");
    }

    #[test]
    fn shape_errors_name_material_and_field() {
        let text = one_material("").replace(r#""b3": [0.1,0.1,0.1]"#, r#""b3": [0.1,0.1]"#);
        let err = NbrdfFile::parse(Path::new("w.json"), &text)
            .unwrap_err()
            .to_string();
        assert!(
            err.contains("material 'm'") && err.contains("b3") && err.contains("expected 3"),
            "{err}"
        );
        let err = NbrdfFile::parse(Path::new("w.json"), &one_material(r#", "w4": []"#))
            .unwrap_err()
            .to_string();
        assert!(err.contains("w4") && err.contains("line 1"), "{err}");
        let err = NbrdfFile::parse(Path::new("w.json"), "{}")
            .unwrap_err()
            .to_string();
        assert!(err.contains("no materials"), "{err}");
        let err = NbrdfFile::parse(Path::new("w.json"), "")
            .unwrap_err()
            .to_string();
        assert!(err.contains("w.json"), "{err}");
    }
}
