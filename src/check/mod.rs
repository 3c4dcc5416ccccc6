//! The checks `brdfkit check` runs: reciprocity, directional albedo (energy), NDF
//! normalization and the weak white furnace, a χ² test of each sampler, and finiteness at
//! the hard cases of docs/models.md. Table-driven over the registry, so a model is checked the
//! moment it is registered; returns data and prints nothing.
//!
//! Every check runs over a grid of the model's shape parameters built from its
//! [`ParamSpec`]s ([`shape_points`]): the model's defaults, each shape parameter over
//! `grid_points` values of its range (log-spaced for [`Scale::Log`]) with the others at their
//! defaults, and the corners of the range box. Albedos are set to `ks = 1, kd = 0` and
//! separately `kd = 1, ks = 0` so that each term is measured on its own.
//!
//! | check | module | grid | criterion |
//! |---|---|---|---|
//! | reciprocity | [`reciprocity`] | full × hard and random pairs | ≤ 1e-9 relative, if claimed |
//! | albedo | [`energy`] | full × θo (× φo if anisotropic) | max ρ ≤ 1 + 1e-3, if claimed |
//! | NDF, weak furnace | [`furnace`] | every distinct distribution of the full grid | ≤ 1e-3, if conservation is claimed |
//! | sampling | [`chi2`] | defaults at θo = 10°, 45°, 80°; moderate points at 10°, 80° | Šidák-corrected p ≥ 0.01 |
//! | finiteness | [`finite`] | extremes × hard cases, random pairs, sampler probes; extremes of every other choice combination × hard cases | no non-finite, negative, below-horizon or inconsistent value; `eval_batch` = `eval` (within `simd::allowed_ulps` on the vector path) |
//!
//! The verdict ([`CheckReport::pass`]): every claim the variant makes holds, the sampler
//! passes χ², and no value anywhere is non-finite, negative, non-zero below the horizon or
//! inconsistent between `sample` and `pdf`. Claims the variant does not make are measured and
//! reported, never failed. The χ² test runs at α = 0.01 per variant, so about one correct
//! variant in a hundred fails it by chance at a given seed (`--seed` re-runs with another).

pub mod chi2;
pub mod energy;
pub mod finite;
pub mod furnace;
pub mod gamma;
pub mod reciprocity;

#[cfg(test)]
mod tests;

use crate::error::{Error, Result};
use crate::model::params::{unpack, ParamSpec, Scale};
use crate::model::registry;
use crate::{Brdf, Rgb};
use rayon::prelude::*;
use serde::Serialize;
use std::time::Instant;

/// Tolerance of a reciprocity claim (relative).
pub const RECIPROCITY_TOL: f64 = 1e-9;
/// Tolerance of an energy-conservation claim: `max ρ ≤ 1 + ENERGY_TOL`.
pub const ENERGY_TOL: f64 = 1e-3;
/// Tolerance of the NDF normalization and the weak white furnace (relative).
pub const MICROFACET_TOL: f64 = 1e-3;
/// The χ² test's significance level (after the Šidák correction).
pub const CHI2_ALPHA: f64 = 0.01;

/// How hard the checks look. [`CheckSettings::default`] is what `brdfkit check` uses;
/// [`CheckSettings::with_samples`] scales every sample count with the χ² count.
#[derive(Clone, Debug, PartialEq, Serialize)]
pub struct CheckSettings {
    /// Samples per χ² configuration (one `wo` and one parameter point).
    pub samples: usize,
    /// Samples per albedo estimate (one `wo` and one parameter point), split over
    /// `scrambles` independently scrambled Sobol sequences.
    pub energy_samples: usize,
    /// Independent XOR scrambles of the albedo integrator (its standard error comes from
    /// their spread).
    pub scrambles: usize,
    /// Random direction pairs per parameter point for reciprocity and finiteness.
    pub random_pairs: usize,
    /// Values per shape parameter in the parameter grid.
    pub grid_points: usize,
    /// Seed of every random choice (scrambles, random pairs), so a run is reproducible.
    pub seed: u64,
}

impl Default for CheckSettings {
    fn default() -> Self {
        CheckSettings::with_samples(1_000_000)
    }
}

impl CheckSettings {
    /// Settings with `samples` χ² samples per configuration and the albedo and pair counts
    /// scaled with it (4096 albedo samples and 2000 pairs at the default 10⁶). Fewer χ²
    /// samples never lower the albedo and pair counts below those defaults: a claim of
    /// `ρ ≤ 1 + 1e-3` needs a standard error well below 1e-3 whatever the χ² budget.
    #[must_use]
    pub fn with_samples(samples: usize) -> Self {
        let samples = samples.max(1000);
        let scale = samples as f64 / 1e6;
        CheckSettings {
            samples,
            energy_samples: ((4096.0 * scale) as usize).max(4096),
            scrambles: 8,
            random_pairs: ((2000.0 * scale) as usize).max(2000),
            grid_points: 5,
            seed: 0x00b7_dfc1_7e57,
        }
    }
}

/// Where the largest albedo was found.
#[derive(Clone, Debug, Default, PartialEq, Serialize)]
pub struct Argmax {
    /// Which albedo was on: `"ks"` (ks = 1, kd = 0) or `"kd"` (kd = 1, ks = 0).
    pub albedo: String,
    pub theta_o_deg: f64,
    pub phi_o_deg: f64,
    /// The shape parameters by name (the first channel of an RGB parameter).
    pub params: std::collections::BTreeMap<String, f64>,
}

/// The result of every check on one (model, variant). The JSON keys are the field names.
#[derive(Clone, Debug, PartialEq, Serialize)]
pub struct CheckReport {
    pub model: String,
    /// `"default"` for the default variant.
    pub variant: String,
    /// What the variant claims: `"reciprocal"`, `"energy_conserving"`.
    pub claims: Vec<&'static str>,
    /// Max of `|f(wi,wo) − f(wo,wi)| / max(|f(wi,wo)|, |f(wo,wi)|, tiny)` over every pair,
    /// channel and parameter point.
    pub reciprocity_max_rel_error: f64,
    /// The parameters and pair where it occurs (empty when the error is 0).
    pub reciprocity_worst: String,
    /// Max directional albedo over the `wo` grid, the parameter grid and the channels.
    pub max_albedo: f64,
    /// The integrator's standard error at the maximum.
    pub albedo_std_error: f64,
    /// Max albedo of the specular lobe alone (`ks = 1, kd = 0`); `None` without `ks`.
    pub max_albedo_specular: Option<f64>,
    /// Max albedo of the diffuse term alone (`kd = 1, ks = 0`); `None` without `kd`.
    pub max_albedo_diffuse: Option<f64>,
    pub argmax: Argmax,
    /// Max `|∫ D cos θh dωh − 1|`; `None` without a microfacet distribution.
    pub ndf_normalization_error: Option<f64>,
    /// Max `|∫ G1 max(0, wo·h) D dωh / cos θo − 1|`; `None` without a microfacet distribution.
    pub furnace_max_error: Option<f64>,
    /// The smallest χ² p-value after the Šidák correction for `chi2_tests` tests.
    pub chi2_p_value: Option<f64>,
    /// The smallest raw p-value.
    pub chi2_min_raw_p_value: Option<f64>,
    pub chi2_tests: usize,
    /// Non-finite `f_r`, pdf or sampled values at the hard cases and random pairs.
    pub nonfinite_count: usize,
    /// Negative `f_r` or pdf values.
    pub negative_count: usize,
    /// Non-zero `f_r` or pdf with a direction at or below the horizon, or a sample below it.
    pub horizon_violations: usize,
    /// Samples whose returned pdf differs from `pdf(wi, wo)` (relative 1e-9) or whose `wi`
    /// is not a unit vector.
    pub pdf_mismatch_count: usize,
    /// Hard-case and random pairs where `eval_batch` differs from `eval` (bit for bit, or by
    /// more than [`crate::simd::allowed_ulps`] on the vector path).
    pub batch_mismatch_count: usize,
    /// Every claim holds, χ² passes, and all four counts are zero.
    pub pass: bool,
    /// Why `pass` is false, one short line each (empty when it passes).
    pub failures: Vec<String>,
    /// Wall time of the checks on this variant.
    pub seconds: f64,
}

/// An albedo setting of a parameter point.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub enum Albedo {
    /// `ks = 1, kd = 0`: the specular lobe alone.
    Specular,
    /// `kd = 1, ks = 0`: the diffuse term alone.
    Diffuse,
    /// `kd = 1, ks = 1`: both (the sampling mixture).
    Both,
}

impl Albedo {
    fn name(self) -> &'static str {
        match self {
            Albedo::Specular => "ks",
            Albedo::Diffuse => "kd",
            Albedo::Both => "kd+ks",
        }
    }
}

/// One configured copy of the model under test and what it was configured with.
pub struct Point {
    pub model: Box<dyn Brdf>,
    pub albedo: Albedo,
    /// Shape parameter `(name, value)` pairs (first channel).
    pub shape: Vec<(&'static str, f64)>,
}

/// `n` values over a spec's range: geometric for a log scale with a positive minimum,
/// uniform otherwise; both ends included.
#[must_use]
pub fn spec_grid(spec: &ParamSpec, n: usize) -> Vec<f64> {
    let n = n.max(2);
    let log = spec.scale == Scale::Log && spec.min > 0.0;
    (0..n)
        .map(|i| {
            let t = i as f64 / (n - 1) as f64;
            let v = if log {
                (spec.min.ln() + t * (spec.max.ln() - spec.min.ln())).exp()
            } else {
                spec.min + t * (spec.max - spec.min)
            };
            // exp(ln) can land one ulp outside the range; the ends must stay settable.
            v.clamp(spec.min, spec.max)
        })
        .collect()
}

/// The point `t ∈ [0, 1]` of the way from `a` to `b` in the spec's scale.
fn spec_lerp(spec: &ParamSpec, a: f64, b: f64, t: f64) -> f64 {
    let v = if spec.scale == Scale::Log && a > 0.0 && b > 0.0 {
        (a.ln() + t * (b.ln() - a.ln())).exp()
    } else {
        a + t * (b - a)
    };
    v.clamp(spec.min, spec.max)
}

/// The shape specs (the non-linear parameters) of a model with their current values.
fn shape_specs_and_values(model: &dyn Brdf) -> Result<(Vec<ParamSpec>, Vec<Rgb>)> {
    let specs = model.param_specs();
    let values = unpack(model.info().name, &specs, &model.params())?;
    let mut s = Vec::new();
    let mut v = Vec::new();
    for (spec, value) in specs.into_iter().zip(values) {
        if !spec.linear {
            s.push(spec);
            v.push(value);
        }
    }
    Ok((s, v))
}

/// Which grid of shape parameters a check walks.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub enum Grid {
    /// Defaults, each parameter over its grid, and the corners of the range box (the energy,
    /// reciprocity and furnace checks).
    Full,
    /// Defaults and, per parameter, the points halfway (in its scale) from the default to
    /// each end of the range (the χ² test, whose cell quadrature needs a resolvable lobe).
    Moderate,
    /// Defaults, every end of every range and the corners (the finiteness check).
    Extremes,
}

/// The shape-parameter vectors of a grid, deduplicated, defaults first.
pub fn shape_points(model: &dyn Brdf, grid: Grid, grid_points: usize) -> Result<Vec<Vec<Rgb>>> {
    let (specs, base) = shape_specs_and_values(model)?;
    let mut points: Vec<Vec<Rgb>> = vec![base.clone()];
    let mut push = |p: Vec<Rgb>| {
        if !points.contains(&p) {
            points.push(p);
        }
    };
    for (j, spec) in specs.iter().enumerate() {
        let values = match grid {
            Grid::Full => spec_grid(spec, grid_points),
            Grid::Moderate => vec![
                spec_lerp(spec, base[j].x, spec.min, 0.5),
                spec_lerp(spec, base[j].x, spec.max, 0.5),
            ],
            Grid::Extremes => vec![spec.min, spec.max],
        };
        for v in values {
            let mut p = base.clone();
            p[j] = Rgb::splat(v);
            push(p);
        }
    }
    // Corners: every combination of range ends (2^k of them; k ≤ 4 in practice, capped so a
    // model with many shape parameters cannot explode the grid).
    if grid != Grid::Moderate && !specs.is_empty() && specs.len() <= 6 {
        for mask in 0..(1usize << specs.len()) {
            let p = specs
                .iter()
                .enumerate()
                .map(|(j, s)| Rgb::splat(if mask >> j & 1 == 1 { s.max } else { s.min }))
                .collect();
            push(p);
        }
    }
    Ok(points)
}

/// The albedo settings a model supports for measuring each term on its own.
fn separate_albedos(model: &dyn Brdf) -> Vec<Albedo> {
    let specs = model.param_specs();
    let has = |n: &str| specs.iter().any(|s| s.name == n);
    let mut v = Vec::new();
    if has("ks") {
        v.push(Albedo::Specular);
    }
    if has("kd") {
        v.push(Albedo::Diffuse);
    }
    if v.is_empty() {
        // No albedo parameters at all: the model as it is.
        v.push(Albedo::Both);
    }
    v
}

/// A copy of `model` with the given albedo setting and shape values.
pub fn configure(model: &dyn Brdf, albedo: Albedo, shape: &[Rgb]) -> Result<Point> {
    let specs = model.param_specs();
    let (kd, ks) = match albedo {
        Albedo::Specular => (0.0, 1.0),
        Albedo::Diffuse => (1.0, 0.0),
        Albedo::Both => (1.0, 1.0),
    };
    let mut values = Vec::with_capacity(specs.len());
    let mut shape_iter = shape.iter();
    let mut named = Vec::new();
    for spec in &specs {
        if spec.linear {
            values.push(Rgb::splat(if spec.name == "kd" { kd } else { ks }));
        } else {
            let v = *shape_iter.next().ok_or_else(|| Error::ParamCount {
                model: model.info().name.to_string(),
                expected: specs.iter().filter(|s| !s.linear).count(),
                got: shape.len(),
            })?;
            named.push((spec.name, v.x));
            values.push(v);
        }
    }
    let mut m = model.clone_box();
    m.set_params(&crate::model::params::pack(&specs, &values))?;
    Ok(Point {
        model: m,
        albedo,
        shape: named,
    })
}

/// Every configured point of a grid for the given albedo settings.
pub fn points(
    model: &dyn Brdf,
    grid: Grid,
    albedos: &[Albedo],
    settings: &CheckSettings,
) -> Result<Vec<Point>> {
    let shapes = shape_points(model, grid, settings.grid_points)?;
    let mut out = Vec::new();
    for &a in albedos {
        for s in &shapes {
            out.push(configure(model, a, s)?);
        }
    }
    Ok(out)
}

/// NaN sorts above everything: a NaN albedo is the worst.
fn energy_key(x: f64) -> f64 {
    if x.is_nan() {
        f64::INFINITY
    } else {
        x
    }
}

/// `x ≤ limit`, false for NaN: a measurement that is NaN never satisfies a claim.
#[inline]
fn at_most(x: f64, limit: f64) -> bool {
    x <= limit
}

/// Runs every check on one model instance (its variant and choices as built).
pub fn check_model(model: &dyn Brdf, settings: &CheckSettings) -> Result<CheckReport> {
    check_model_with_choices(model, &[], settings)
}

/// The registered model built with every combination of its discrete choices (`d`, `g`,
/// `fresnel`) except the defaults, with default parameters; the combinations the registry
/// refuses to build (e.g. `d=gaussian` with a Smith `g`) are left out.
pub fn other_choice_models(name: &str, variant: Option<&str>) -> Result<Vec<Box<dyn Brdf>>> {
    let entry = registry::entry(name)?;
    let specs = (entry.choices)();
    let mut combos: Vec<Vec<(String, String)>> = vec![Vec::new()];
    for spec in &specs {
        combos = combos
            .into_iter()
            .flat_map(|c| {
                spec.options.iter().map(move |o| {
                    let mut c = c.clone();
                    c.push((spec.name.to_string(), (*o).to_string()));
                    c
                })
            })
            .collect();
    }
    let is_default = |c: &[(String, String)]| {
        c.iter()
            .zip(&specs)
            .all(|((_, value), spec)| value == spec.default)
    };
    Ok(combos
        .into_iter()
        .filter(|c| !is_default(c))
        .filter_map(|c| registry::build(name, variant, &c).ok())
        .collect())
}

/// [`check_model`], with the finiteness scan also run over the extremes of each model in
/// `other_choices` (the same model with other discrete choices, see [`other_choice_models`])
/// at the hard pairs (see [`finite::scan_with_choices`]).
pub fn check_model_with_choices(
    model: &dyn Brdf,
    other_choices: &[Box<dyn Brdf>],
    settings: &CheckSettings,
) -> Result<CheckReport> {
    let start = Instant::now();
    let info = model.info();
    let separate = separate_albedos(model);

    let full = points(model, Grid::Full, &separate, settings)?;
    let mut finite_albedos = separate.clone();
    if separate.len() == 2 {
        finite_albedos.push(Albedo::Both);
    }
    let extremes = points(model, Grid::Extremes, &finite_albedos, settings)?;
    let mut other_extremes = Vec::new();
    for other in other_choices {
        let p = points(other.as_ref(), Grid::Extremes, &finite_albedos, settings)?;
        other_extremes.extend(p);
    }
    // χ² on the sampler of the whole model; the specular lobe alone when there is one,
    // because a diffuse share would dilute a lobe sampler's error.
    let chi2_albedo = [separate[0]];
    let moderate = points(model, Grid::Moderate, &chi2_albedo, settings)?;

    let claims_limit = info.claims.energy_conserving.then_some(1.0 + ENERGY_TOL);
    let (((recip, recip_at), energy), (fin, (chi, mf))) = rayon::join(
        || {
            rayon::join(
                || reciprocity::max_rel_error(&full, settings),
                || {
                    // Per term, so a Lambertian kd = 1 (exactly 1) does not hide the lobe's.
                    separate
                        .iter()
                        .map(|&a| {
                            let pts: Vec<&Point> = full.iter().filter(|p| p.albedo == a).collect();
                            (a, energy::max_albedo(&pts, settings, claims_limit))
                        })
                        .collect::<Vec<_>>()
                },
            )
        },
        || {
            rayon::join(
                || finite::scan_with_choices(&extremes, &other_extremes, settings),
                || {
                    rayon::join(
                        || chi2::test_points(&moderate, settings),
                        || furnace::check_points(&full),
                    )
                },
            )
        },
    );

    let term = |a: Albedo| {
        energy
            .iter()
            .find(|(x, _)| *x == a)
            .map(|(_, r)| r.max_albedo)
    };
    let (max_albedo_specular, max_albedo_diffuse) = (term(Albedo::Specular), term(Albedo::Diffuse));
    let energy = energy
        .into_iter()
        .map(|(_, r)| r)
        .max_by(|a, b| energy_key(a.max_albedo).total_cmp(&energy_key(b.max_albedo)))
        .unwrap_or_default();
    let claims = info.claims;
    let mut failures = Vec::new();
    if claims.reciprocal && !at_most(recip, RECIPROCITY_TOL) {
        failures.push(format!(
            "claims reciprocity but the relative error reaches {recip:.3e} (> {RECIPROCITY_TOL:e}) at {recip_at}"
        ));
    }
    if claims.energy_conserving && !at_most(energy.max_albedo, 1.0 + ENERGY_TOL) {
        failures.push(format!(
            "claims energy conservation but the albedo reaches {:.5} ± {:.1e}",
            energy.max_albedo, energy.std_error
        ));
    }
    if let Some(mf) = &mf {
        // A normalized NDF and a masking term that satisfies the furnace are what a
        // conserving microfacet lobe rests on; for the other variants they are reported.
        if claims.energy_conserving && !at_most(mf.ndf_error, MICROFACET_TOL) {
            failures.push(format!(
                "NDF normalization error {:.3e} (> {MICROFACET_TOL:e})",
                mf.ndf_error
            ));
        }
        if claims.energy_conserving && !at_most(mf.furnace_error, MICROFACET_TOL) {
            failures.push(format!(
                "weak white furnace error {:.3e} (> {MICROFACET_TOL:e})",
                mf.furnace_error
            ));
        }
    }
    if let Some(p) = chi.corrected_p {
        if !at_most(CHI2_ALPHA, p) {
            failures.push(format!(
                "sampler fails χ²: p = {p:.3e} after Šidák correction for {} tests (worst at {})",
                chi.tests, chi.worst
            ));
        }
    }
    if fin.nonfinite > 0 {
        failures.push(format!(
            "{} non-finite values (first: {})",
            fin.nonfinite, fin.first
        ));
    }
    if fin.negative > 0 {
        failures.push(format!(
            "{} negative values (first: {})",
            fin.negative, fin.first
        ));
    }
    if fin.horizon > 0 {
        failures.push(format!(
            "{} non-zero values at or below the horizon (first: {})",
            fin.horizon, fin.first
        ));
    }
    if fin.batch_mismatch > 0 {
        failures.push(format!(
            "{} pairs where eval_batch differs from eval (first: {})",
            fin.batch_mismatch, fin.first
        ));
    }
    let mismatches = fin.pdf_mismatch + chi.pdf_mismatch;
    if mismatches > 0 {
        failures.push(format!(
            "{mismatches} samples whose pdf differs from pdf(wi, wo) or whose wi is not unit"
        ));
    }

    Ok(CheckReport {
        model: info.name.to_string(),
        variant: info.variant.unwrap_or("default").to_string(),
        claims: claims.names(),
        reciprocity_max_rel_error: recip,
        reciprocity_worst: recip_at,
        max_albedo: energy.max_albedo,
        albedo_std_error: energy.std_error,
        max_albedo_specular,
        max_albedo_diffuse,
        argmax: energy.argmax,
        ndf_normalization_error: mf.as_ref().map(|m| m.ndf_error),
        furnace_max_error: mf.as_ref().map(|m| m.furnace_error),
        chi2_p_value: chi.corrected_p,
        chi2_min_raw_p_value: chi.min_p,
        chi2_tests: chi.tests,
        nonfinite_count: fin.nonfinite,
        negative_count: fin.negative,
        horizon_violations: fin.horizon,
        pdf_mismatch_count: mismatches,
        batch_mismatch_count: fin.batch_mismatch,
        pass: failures.is_empty(),
        failures,
        seconds: start.elapsed().as_secs_f64(),
    })
}

/// Builds a registered (model, variant) with its defaults and checks it.
pub fn check_variant(
    name: &str,
    variant: Option<&str>,
    settings: &CheckSettings,
) -> Result<CheckReport> {
    let model = registry::build_default(name, variant)?;
    let others = other_choice_models(name, variant)?;
    check_model_with_choices(model.as_ref(), &others, settings)
}

/// Checks many (model, variant) pairs in parallel, in the order given; `progress` is called
/// (from any thread) as each one finishes.
pub fn check_many(
    targets: &[(&str, Option<&str>)],
    settings: &CheckSettings,
    progress: &(dyn Fn(&CheckReport) + Sync),
) -> Result<Vec<CheckReport>> {
    targets
        .par_iter()
        .map(|(name, variant)| {
            let r = check_variant(name, *variant, settings)?;
            progress(&r);
            Ok(r)
        })
        .collect()
}

/// Checks every registered (model, variant).
pub fn check_all(
    settings: &CheckSettings,
    progress: &(dyn Fn(&CheckReport) + Sync),
) -> Result<Vec<CheckReport>> {
    check_many(&registry::all_variants(), settings, progress)
}
