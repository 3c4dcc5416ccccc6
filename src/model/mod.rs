//! The one trait every reflectance model implements ([`Brdf`]), the building block each
//! analytic model file provides ([`Lobe`]) and the registry that builds models from names.
//!
//! An analytic model is `kd-term + ks · lobe` (docs/models.md): [`Model<L>`] holds the RGB albedos
//! `kd`, `ks` and one [`Lobe`] that supplies the shape (σ, m, α, n, ...). The lobe is written
//! once per model file; the parameter vector, sampling mixture and batch evaluation are
//! written once here.

pub mod params;
pub mod registry;

pub mod ashikhmin_shirley;
pub mod beckmann;
pub mod blinn_phong;
pub mod cook_torrance;
pub mod gaussian;
pub mod ggx;
pub mod gltf;
pub mod heidrich_seidel;
pub mod lafortune;
pub mod lambert;
pub mod oren_nayar;
pub mod phong;
pub mod ward;

use crate::error::{Error, Result};
use crate::geometry::{cosine_hemisphere, cosine_hemisphere_pdf};
use crate::microfacet::Microfacet;
use crate::simd::{self, Albedo, Elem, Level, PairsSoa, RgbSoa};
use crate::Rgb;
use glam::{DVec2, DVec3};
use params::{ChoiceSpec, ParamSpec};
use rayon::prelude::*;
use serde::Serialize;
use std::f64::consts::FRAC_1_PI;

/// What a model variant claims about itself; `brdfkit check` verifies each claim.
#[derive(Clone, Copy, Debug, PartialEq, Eq, Serialize)]
pub struct Claims {
    /// `f_r(wi, wo) = f_r(wo, wi)` for every pair and every parameter value.
    pub reciprocal: bool,
    /// `ρ(wo) ≤ 1` for every `wo` and every parameter in range, with `ks = 1` (and `kd = 1`).
    pub energy_conserving: bool,
}

impl Claims {
    /// Claims both properties (the default variants of the physically based models).
    pub const BOTH: Claims = Claims {
        reciprocal: true,
        energy_conserving: true,
    };
    /// Claims neither (e.g. the lecture's lighting-equation forms).
    pub const NONE: Claims = Claims {
        reciprocal: false,
        energy_conserving: false,
    };
    /// Reciprocal, but energy is not guaranteed (e.g. Blinn-Phong `approx`).
    pub const RECIPROCAL: Claims = Claims {
        reciprocal: true,
        energy_conserving: false,
    };

    /// The claims as the strings `check --json` reports.
    #[must_use]
    pub fn names(&self) -> Vec<&'static str> {
        let mut v = Vec::new();
        if self.reciprocal {
            v.push("reciprocal");
        }
        if self.energy_conserving {
            v.push("energy_conserving");
        }
        v
    }
}

/// Name, variant and properties of a model instance.
#[derive(Clone, Debug, PartialEq, Serialize)]
pub struct ModelInfo {
    pub name: &'static str,
    /// `None` for the default variant.
    pub variant: Option<&'static str>,
    /// True when `f_r` depends on `φi − φo` only.
    pub isotropic: bool,
    pub claims: Claims,
}

/// A direction drawn by [`Brdf::sample`].
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct BrdfSample {
    /// The sampled light direction.
    pub wi: DVec3,
    /// Its density per unit solid angle, equal to [`Brdf::pdf`]`(wi, wo)`.
    pub pdf: f64,
}

/// A reflectance model in the local shading frame (normal `+z`, tangent `x`).
///
/// `wi` points toward the light, `wo` toward the viewer; both are unit vectors. `f_r` is in
/// 1/sr and carries no cosine. Below the horizon (`wi.z <= 0` or `wo.z <= 0`) it is 0.
pub trait Brdf: Send + Sync {
    /// Name, variant, isotropy and claims.
    fn info(&self) -> ModelInfo;

    /// `f_r(wi, wo)` per RGB channel, 1/sr, no cosine.
    fn eval(&self, wi: DVec3, wo: DVec3) -> Rgb;

    /// The numeric parameters in the order of [`Brdf::params`].
    fn param_specs(&self) -> Vec<ParamSpec>;

    /// The flat parameter vector (an RGB parameter takes three slots).
    fn params(&self) -> Vec<f64>;

    /// Sets the flat parameter vector; rejects a wrong length, a non-finite value or a value
    /// outside its range without changing the model.
    fn set_params(&mut self, values: &[f64]) -> Result<()>;

    /// The discrete settings (`d`, `g`, `fresnel`) as `(name, current value)`.
    fn choices(&self) -> Vec<(&'static str, String)> {
        Vec::new()
    }

    /// Draws `wi` for a given `wo`; `uc` picks the lobe, `u` places the direction. `None` when
    /// the draw lands below the horizon or the model cannot reflect at `wo`.
    fn sample(&self, wo: DVec3, uc: f64, u: DVec2) -> Option<BrdfSample>;

    /// The density of [`Brdf::sample`] per unit solid angle of `wi`.
    fn pdf(&self, wi: DVec3, wo: DVec3) -> f64;

    /// The microfacet distribution of the specular lobe, for the NDF and furnace checks.
    fn microfacet(&self) -> Option<Microfacet> {
        None
    }

    /// The basis of the linear parameters at one pair: `(diffuse per unit kd, lobe per unit
    /// ks)`, so `f_r = kd · diffuse + ks · lobe` channel-wise. `None` when `f_r` is not linear
    /// in its albedos (the fitter then searches them too).
    fn linear_basis(&self, wi: DVec3, wo: DVec3) -> Option<(Rgb, Rgb)> {
        let _ = (wi, wo);
        None
    }

    /// The affine basis of the linear parameters at one pair: `(diffuse, lobe, offset)` with
    /// `f_r = kd · diffuse + ks · lobe + offset` channel-wise, where the first linear RGB
    /// parameter plays `kd` (glTF's `base_color`, whose metal Fresnel adds an offset). The
    /// fitter's variable projection uses it; by default the [`Brdf::linear_basis`] with no
    /// offset.
    fn affine_basis(&self, wi: DVec3, wo: DVec3) -> Option<(Rgb, Rgb, Rgb)> {
        self.linear_basis(wi, wo).map(|(d, s)| (d, s, Rgb::ZERO))
    }

    /// `f_r` over many pairs, in parallel: on the vector path where the model has one
    /// ([`Brdf::simd_path`]; then within [`simd::allowed_ulps`] of `eval`), else `eval` per
    /// pair. `out.len()` must equal `pairs.len()`.
    fn eval_batch(&self, pairs: &[[DVec3; 2]], out: &mut [Rgb]);

    /// [`Brdf::affine_basis`] over many pairs on the calling thread (no rayon inside), on the
    /// vector path; false (the default, and for a model without a lane form) leaves `out`
    /// alone and the caller calls `affine_basis` per pair.
    fn affine_basis_batch(&self, pairs: &[[DVec3; 2]], out: &mut [(Rgb, Rgb, Rgb)]) -> bool {
        let _ = (pairs, out);
        false
    }

    /// `f_r` over pairs in structure-of-arrays form, in parallel, on the vector path where
    /// the model has one ([`Brdf::simd_path`]) at the process's [`simd::level`], else by the
    /// scalar `eval`. `out.len()` must equal `pairs.len()`.
    fn eval_batch_soa(&self, pairs: &PairsSoa<f64>, out: &mut RgbSoa<f64>) {
        self.eval_soa_at(simd::level(), pairs, out);
    }

    /// [`Brdf::eval_batch_soa`] in f32: inputs, arithmetic and results in single precision
    /// on the vector path (the scalar fallback computes in f64 and rounds).
    fn eval_batch_f32(&self, pairs: &PairsSoa<f32>, out: &mut RgbSoa<f32>) {
        self.eval_f32_at(simd::level(), pairs, out);
    }

    /// [`Brdf::eval_batch_soa`] at a given [`Level`] (capped at what the CPU has); for tests
    /// and benchmarks of each path. The default is the scalar `eval` at every level.
    fn eval_soa_at(&self, level: Level, pairs: &PairsSoa<f64>, out: &mut RgbSoa<f64>) {
        let _ = level;
        simd::scalar(|wi, wo| self.eval(wi, wo), pairs, out);
    }

    /// [`Brdf::eval_batch_f32`] at a given [`Level`].
    fn eval_f32_at(&self, level: Level, pairs: &PairsSoa<f32>, out: &mut RgbSoa<f32>) {
        let _ = level;
        simd::scalar(|wi, wo| self.eval(wi, wo), pairs, out);
    }

    /// True when [`Brdf::eval_batch_soa`] runs lane code (false: the scalar `eval`).
    fn simd_path(&self) -> bool {
        false
    }

    /// A boxed copy (the fitter and the checks modify copies).
    fn clone_box(&self) -> Box<dyn Brdf>;
}

impl Clone for Box<dyn Brdf> {
    fn clone(&self) -> Self {
        self.clone_box()
    }
}

/// How many pairs one rayon task evaluates: large enough that scheduling costs nothing
/// next to the arithmetic, small enough that two cores stay balanced.
pub const BATCH_CHUNK: usize = 4096;

/// Evaluates `eval` over `pairs` in parallel chunks. Generic so each model's batch loop is
/// monomorphized (no virtual call per pair).
pub fn eval_batch_with<F>(pairs: &[[DVec3; 2]], out: &mut [Rgb], eval: F)
where
    F: Fn(DVec3, DVec3) -> Rgb + Sync,
{
    assert_eq!(
        pairs.len(),
        out.len(),
        "eval_batch: pairs and out differ in length"
    );
    out.par_chunks_mut(BATCH_CHUNK)
        .zip(pairs.par_chunks(BATCH_CHUNK))
        .for_each(|(o, p)| {
            for (dst, [wi, wo]) in o.iter_mut().zip(p) {
                *dst = eval(*wi, *wo);
            }
        });
}

/// The shape of an analytic model: what a model file implements. Albedos are handled by
/// [`Model`]; the lobe is evaluated for `ks = 1`.
pub trait Lobe: Clone + Send + Sync + 'static {
    /// Name, variant, isotropy, claims.
    fn info(&self) -> ModelInfo;

    /// Whether the model has a diffuse term scaled by `kd` (all but pure lobes).
    fn has_kd(&self) -> bool {
        true
    }

    /// Whether the model has a specular lobe scaled by `ks` (all but lambert, oren-nayar).
    fn has_ks(&self) -> bool {
        true
    }

    /// The default `kd` (0 for specular models, so that `eval` reproduces docs/models.md's
    /// `ks = 1, kd = 0` reference values; 1 for the diffuse models).
    fn default_kd(&self) -> f64 {
        if self.has_ks() {
            0.0
        } else {
            1.0
        }
    }

    /// The shape parameters (not `kd`, `ks`), in vector order.
    fn shape_specs(&self) -> Vec<ParamSpec>;

    /// The current shape values, one per spec (a scalar is broadcast into all three slots).
    fn shape_values(&self) -> Vec<Rgb>;

    /// Sets the shape values (already validated against [`Lobe::shape_specs`]).
    fn set_shape(&mut self, values: &[Rgb]);

    /// The discrete settings and their current values.
    fn choices(&self) -> Vec<(ChoiceSpec, String)> {
        Vec::new()
    }

    /// The diffuse term for albedo `kd`. Lambertian `kd/π` unless the model says otherwise.
    #[inline]
    fn diffuse(&self, kd: Rgb, wi: DVec3, wo: DVec3) -> Rgb {
        let _ = (wi, wo);
        kd * FRAC_1_PI
    }

    /// True when [`Lobe::diffuse`] is linear in `kd` (not Oren-Nayar `full`, whose
    /// interreflection term goes with `kd²`).
    fn diffuse_is_linear(&self) -> bool {
        true
    }

    /// The specular lobe for `ks = 1`, per channel (a conductor Fresnel colours it). Zero
    /// below the horizon.
    fn specular(&self, wi: DVec3, wo: DVec3) -> Rgb;

    /// Draws `wi` from the lobe's own sampling density. Cosine sampling unless overridden.
    #[inline]
    fn sample_specular(&self, wo: DVec3, u: DVec2) -> Option<DVec3> {
        let _ = wo;
        Some(cosine_hemisphere(u))
    }

    /// The density of [`Lobe::sample_specular`] per solid angle of `wi`.
    #[inline]
    fn pdf_specular(&self, wi: DVec3, wo: DVec3) -> f64 {
        let _ = wo;
        cosine_hemisphere_pdf(wi)
    }

    /// The microfacet distribution, for microfacet lobes.
    fn microfacet(&self) -> Option<Microfacet> {
        None
    }

    /// True when the lobe (in its current variant) has a lane form ([`simd::LaneLobe`]) and
    /// [`Lobe::eval_lanes`] runs it.
    fn has_lanes(&self) -> bool {
        false
    }

    /// `f_r` over SoA pairs by the lobe's lane form: a lobe with one forwards to
    /// [`simd::drive`] and returns true; false (the default) makes [`Model`] use the scalar
    /// `eval`.
    fn eval_lanes<T: Elem>(
        &self,
        albedo: &Albedo,
        level: Level,
        pairs: &PairsSoa<T>,
        out: &mut RgbSoa<T>,
    ) -> bool {
        let _ = (albedo, level, pairs, out);
        false
    }

    /// [`Lobe::eval_lanes`] over array-of-structures pairs in f64 on the calling thread
    /// ([`simd::drive_pairs`]): what [`Brdf::eval_batch`] runs per chunk for a lobe with a
    /// lane form.
    fn eval_lanes_pairs(
        &self,
        albedo: &Albedo,
        level: Level,
        pairs: &[[DVec3; 2]],
        out: &mut [Rgb],
    ) -> bool {
        let _ = (albedo, level, pairs, out);
        false
    }
}

/// `kd-term + ks · lobe` with RGB albedos: the one [`Brdf`] implementation of every
/// analytic model. Parameter vector: `[kd (3)] [ks (3)] [shape ...]`, each part present only
/// if the model has it.
#[derive(Clone, Debug)]
pub struct Model<L: Lobe> {
    pub kd: Rgb,
    pub ks: Rgb,
    pub lobe: L,
}

impl<L: Lobe> Model<L> {
    /// A model with the default albedos (see [`Lobe::default_kd`], `ks = 1`).
    pub fn new(lobe: L) -> Self {
        let kd = Rgb::splat(if lobe.has_kd() {
            lobe.default_kd()
        } else {
            0.0
        });
        let ks = Rgb::splat(if lobe.has_ks() { 1.0 } else { 0.0 });
        Model { kd, ks, lobe }
    }

    fn all_specs(&self) -> Vec<ParamSpec> {
        let mut specs = Vec::new();
        if self.lobe.has_kd() {
            specs.push(ParamSpec::kd(self.lobe.default_kd()));
        }
        if self.lobe.has_ks() {
            specs.push(ParamSpec::ks(1.0));
        }
        specs.extend(self.lobe.shape_specs());
        specs
    }

    /// Probability of sampling the specular lobe: proportional to the larger channel of
    /// each albedo (a cheap, reciprocity-free choice; the pdf accounts for it exactly).
    #[inline]
    fn specular_weight(&self) -> f64 {
        let d = if self.lobe.has_kd() {
            self.kd.max_element()
        } else {
            0.0
        };
        let s = if self.lobe.has_ks() {
            self.ks.max_element()
        } else {
            0.0
        };
        if d + s <= 0.0 {
            if self.lobe.has_ks() {
                1.0
            } else {
                0.0
            }
        } else {
            s / (d + s)
        }
    }

    /// The albedos as the vector path applies them.
    fn albedo(&self) -> Albedo {
        Albedo {
            kd: self.kd,
            ks: self.ks,
            has_kd: self.lobe.has_kd(),
            has_ks: self.lobe.has_ks(),
        }
    }

    /// The SoA batch at `level`: the lobe's lane form, or the scalar `eval` per pair.
    fn soa_at<T: Elem>(&self, level: Level, pairs: &PairsSoa<T>, out: &mut RgbSoa<T>) {
        if level != Level::Scalar && self.lobe.eval_lanes(&self.albedo(), level, pairs, out) {
            return;
        }
        simd::scalar(|wi, wo| self.eval_inline(wi, wo), pairs, out);
    }

    #[inline(always)]
    fn eval_inline(&self, wi: DVec3, wo: DVec3) -> Rgb {
        if wi.z <= 0.0 || wo.z <= 0.0 {
            return Rgb::ZERO;
        }
        let mut f = Rgb::ZERO;
        if self.lobe.has_kd() {
            f += self.lobe.diffuse(self.kd, wi, wo);
        }
        if self.lobe.has_ks() {
            f += self.ks * self.lobe.specular(wi, wo);
        }
        f
    }
}

impl<L: Lobe> Brdf for Model<L> {
    fn info(&self) -> ModelInfo {
        self.lobe.info()
    }

    #[inline]
    fn eval(&self, wi: DVec3, wo: DVec3) -> Rgb {
        self.eval_inline(wi, wo)
    }

    fn param_specs(&self) -> Vec<ParamSpec> {
        self.all_specs()
    }

    fn params(&self) -> Vec<f64> {
        let mut values = Vec::new();
        if self.lobe.has_kd() {
            values.push(self.kd);
        }
        if self.lobe.has_ks() {
            values.push(self.ks);
        }
        values.extend(self.lobe.shape_values());
        params::pack(&self.all_specs(), &values)
    }

    fn set_params(&mut self, values: &[f64]) -> Result<()> {
        let specs = self.all_specs();
        let named = params::unpack(self.lobe.info().name, &specs, values)?;
        let mut it = named.into_iter();
        if self.lobe.has_kd() {
            self.kd = it.next().expect("kd slot");
        }
        if self.lobe.has_ks() {
            self.ks = it.next().expect("ks slot");
        }
        let shape: Vec<Rgb> = it.collect();
        self.lobe.set_shape(&shape);
        Ok(())
    }

    fn choices(&self) -> Vec<(&'static str, String)> {
        self.lobe
            .choices()
            .into_iter()
            .map(|(spec, value)| (spec.name, value))
            .collect()
    }

    fn sample(&self, wo: DVec3, uc: f64, u: DVec2) -> Option<BrdfSample> {
        if wo.z <= 0.0 {
            return None;
        }
        let ps = self.specular_weight();
        let wi = if uc < ps {
            self.lobe.sample_specular(wo, u)?
        } else {
            cosine_hemisphere(u)
        };
        if wi.z <= 0.0 {
            return None;
        }
        let pdf = self.pdf(wi, wo);
        if pdf > 0.0 && pdf.is_finite() {
            Some(BrdfSample { wi, pdf })
        } else {
            None
        }
    }

    fn pdf(&self, wi: DVec3, wo: DVec3) -> f64 {
        if wi.z <= 0.0 || wo.z <= 0.0 {
            return 0.0;
        }
        let ps = self.specular_weight();
        let mut pdf = 0.0;
        if ps > 0.0 {
            pdf += ps * self.lobe.pdf_specular(wi, wo);
        }
        if ps < 1.0 {
            pdf += (1.0 - ps) * cosine_hemisphere_pdf(wi);
        }
        pdf
    }

    fn microfacet(&self) -> Option<Microfacet> {
        self.lobe.microfacet()
    }

    fn linear_basis(&self, wi: DVec3, wo: DVec3) -> Option<(Rgb, Rgb)> {
        if !self.lobe.diffuse_is_linear() {
            return None;
        }
        if wi.z <= 0.0 || wo.z <= 0.0 {
            return Some((Rgb::ZERO, Rgb::ZERO));
        }
        let d = if self.lobe.has_kd() {
            self.lobe.diffuse(Rgb::ONE, wi, wo)
        } else {
            Rgb::ZERO
        };
        let s = if self.lobe.has_ks() {
            self.lobe.specular(wi, wo)
        } else {
            Rgb::ZERO
        };
        Some((d, s))
    }

    fn eval_batch(&self, pairs: &[[DVec3; 2]], out: &mut [Rgb]) {
        // The vector path where the lobe has a lane form (each rayon chunk transposed into
        // SoA), else eval per pair.
        let level = simd::level();
        if level != Level::Scalar && self.lobe.has_lanes() {
            assert_eq!(
                pairs.len(),
                out.len(),
                "eval_batch: pairs and out differ in length"
            );
            let albedo = self.albedo();
            out.par_chunks_mut(BATCH_CHUNK)
                .zip(pairs.par_chunks(BATCH_CHUNK))
                .for_each(|(o, p)| {
                    self.lobe.eval_lanes_pairs(&albedo, level, p, o);
                });
            return;
        }
        eval_batch_with(pairs, out, |wi, wo| self.eval_inline(wi, wo));
    }

    fn affine_basis_batch(&self, pairs: &[[DVec3; 2]], out: &mut [(Rgb, Rgb, Rgb)]) -> bool {
        let level = simd::level();
        if level == Level::Scalar || !self.lobe.has_lanes() || !self.lobe.diffuse_is_linear() {
            return false;
        }
        assert_eq!(pairs.len(), out.len(), "affine_basis_batch: lengths differ");
        // Unit albedos kd = (1, 0, 0), ks = (0, 1, 0): the red channel is the diffuse term,
        // the green one the lobe (1·x + 0·y = x exactly for the finite terms).
        let unit = Albedo {
            kd: Rgb::X,
            ks: Rgb::Y,
            ..self.albedo()
        };
        thread_local! {
            static TERMS: std::cell::RefCell<Vec<Rgb>> = const { std::cell::RefCell::new(Vec::new()) };
        }
        TERMS.with(|terms| {
            let mut terms = terms.borrow_mut();
            terms.resize(pairs.len(), Rgb::ZERO);
            self.lobe.eval_lanes_pairs(&unit, level, pairs, &mut terms);
            for (o, t) in out.iter_mut().zip(terms.iter()) {
                *o = (Rgb::splat(t.x), Rgb::splat(t.y), Rgb::ZERO);
            }
        });
        true
    }

    fn eval_soa_at(&self, level: Level, pairs: &PairsSoa<f64>, out: &mut RgbSoa<f64>) {
        self.soa_at(level, pairs, out);
    }

    fn eval_f32_at(&self, level: Level, pairs: &PairsSoa<f32>, out: &mut RgbSoa<f32>) {
        self.soa_at(level, pairs, out);
    }

    fn simd_path(&self) -> bool {
        self.lobe.has_lanes()
    }

    fn clone_box(&self) -> Box<dyn Brdf> {
        Box::new(self.clone())
    }
}

/// The two [`Lobe`] methods of a lobe that implements [`simd::LaneLobe`]: `has_lanes` true
/// (or the given condition on `self`) and `eval_lanes` through [`simd::drive`].
#[macro_export]
macro_rules! lane_lobe_methods {
    () => {
        $crate::lane_lobe_methods!(|_s| true);
    };
    (|$s:ident| $cond:expr) => {
        fn has_lanes(&self) -> bool {
            let $s = self;
            $cond
        }

        fn eval_lanes<T: $crate::simd::Elem>(
            &self,
            albedo: &$crate::simd::Albedo,
            level: $crate::simd::Level,
            pairs: &$crate::simd::PairsSoa<T>,
            out: &mut $crate::simd::RgbSoa<T>,
        ) -> bool {
            if !self.has_lanes() {
                return false;
            }
            $crate::simd::drive(self, albedo, level, pairs, out);
            true
        }

        fn eval_lanes_pairs(
            &self,
            albedo: &$crate::simd::Albedo,
            level: $crate::simd::Level,
            pairs: &[[glam::DVec3; 2]],
            out: &mut [$crate::Rgb],
        ) -> bool {
            if !self.has_lanes() {
                return false;
            }
            $crate::simd::drive_pairs(self, albedo, level, pairs, out);
            true
        }
    };
}

/// `set_params` of a source without parameters (measured data): only the empty vector.
pub fn set_no_params(model: &str, values: &[f64]) -> Result<()> {
    if values.is_empty() {
        Ok(())
    } else {
        Err(Error::ParamCount {
            model: model.to_string(),
            expected: 0,
            got: values.len(),
        })
    }
}

/// `sample` for a source without a sampler of its own: cosine-weighted `wi`.
#[inline]
pub fn cosine_sample(wo: DVec3, u: DVec2) -> Option<BrdfSample> {
    if wo.z <= 0.0 {
        return None;
    }
    let wi = cosine_hemisphere(u);
    let pdf = cosine_hemisphere_pdf(wi);
    (wi.z > 0.0 && pdf > 0.0).then_some(BrdfSample { wi, pdf })
}

/// The density of [`cosine_sample`].
#[inline]
pub fn cosine_pdf(wi: DVec3, wo: DVec3) -> f64 {
    if wo.z <= 0.0 {
        0.0
    } else {
        cosine_hemisphere_pdf(wi)
    }
}

/// Looks up a choice value in its spec; the error lists the accepted options.
pub fn parse_choice(model: &str, spec: &ChoiceSpec, value: &str) -> Result<&'static str> {
    spec.options
        .iter()
        .copied()
        .find(|o| *o == value)
        .ok_or_else(|| Error::InvalidParam {
            model: model.to_string(),
            name: spec.name.to_string(),
            message: format!("'{value}' is not one of: {}", spec.options.join(", ")),
        })
}
