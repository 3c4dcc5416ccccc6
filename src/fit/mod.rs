//! Fitting: recover a registered model's parameters from a [`SampleSet`].
//!
//! The pipeline ([`fit`]):
//! 1. [`problem::Prepared`] filters the samples (invalid ones are an error unless dropped;
//!    below-horizon ones and, for the cosine loss, those beyond the grazing cutoff are dropped)
//!    and precomputes each sample's residual scale.
//! 2. [`problem::Problem`] is the variable-projection objective: albedos solved exactly per
//!    channel inside, shape parameters searched in unconstrained coordinates outside.
//! 3. Deterministic multi-start: the model's defaults plus Halton points over the shape ranges
//!    (on each parameter's own scale). On large data the starts run on a random subset of
//!    `start_subsample` samples and only the best is polished on all of them.
//! 4. [`solvers`]: Nelder-Mead, L-BFGS (argmin) or Levenberg-Marquardt from each start.
//! 5. The [`FitReport`]: parameters in natural units, loss, RMSE and relative error per
//!    channel, iterations, loss evaluations, wall time, convergence and, where `JᵀJ` is
//!    invertible, standard errors from the Jacobian at the optimum.

pub mod nnls;
pub mod problem;
pub mod refit;
pub mod solvers;
pub mod source;
pub mod variant;

pub use problem::{Loss, Prepared, Problem};
pub use refit::{refit, refit_samples, Refit, RefitTarget};
pub use solvers::Solver;
pub use source::FitSource;
pub use variant::{build_for_data, isotropic_variant, ModelForData};

use crate::data::SampleSet;
use crate::error::{Error, Result};
use crate::model::params::{ParamKind, Scale};
use crate::{registry, Brdf, Rgb};
use nalgebra::DMatrix;
use rayon::prelude::*;
use serde::{Deserialize, Serialize};
use serde_json::Value;
use std::collections::BTreeMap;
use std::path::Path;
use std::time::Instant;

/// Settings of one fit.
#[derive(Clone, Debug)]
pub struct FitOptions {
    pub loss: Loss,
    pub solver: Solver,
    /// Number of starts (the defaults first, then Halton points).
    pub starts: usize,
    /// Fit on a random subset of this many samples (all when `None`).
    pub subsample: Option<usize>,
    /// On more samples than this, the starts run on a subset of this size first.
    pub start_subsample: usize,
    pub channel_weights: Rgb,
    pub drop_invalid: bool,
    pub max_iters: u64,
    pub seed: u64,
    /// Compute standard errors (one extra pass per parameter).
    pub uncertainty: bool,
    /// Shape parameters held at the model's current value (e.g. Lafortune's `cz`, whose
    /// scale trades off against `ks`).
    pub fixed: Vec<String>,
}

impl Default for FitOptions {
    fn default() -> Self {
        FitOptions {
            loss: Loss::Cosine { cutoff_deg: 80.0 },
            solver: Solver::Lm,
            starts: 4,
            subsample: None,
            start_subsample: 20_000,
            channel_weights: Rgb::ONE,
            drop_invalid: false,
            max_iters: 100,
            seed: 1,
            uncertainty: true,
            fixed: Vec::new(),
        }
    }
}

/// Samples dropped while preparing the data.
#[derive(Clone, Debug, Default, PartialEq, Serialize, Deserialize)]
pub struct Dropped {
    pub invalid: usize,
    pub below_horizon: usize,
    pub beyond_cutoff: usize,
}

/// A fitted parameter that ended at a bound of its range: the fit pushed it as far as the
/// model allows, so the value marks a limit of the model rather than a measurement.
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
pub struct AtBound {
    /// The parameter (`f0`, `m`), with `channel` for an RGB parameter.
    pub param: String,
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub channel: Option<String>,
    pub value: f64,
    /// `min` or `max`.
    pub side: String,
    pub bound: f64,
}

impl std::fmt::Display for AtBound {
    fn fmt(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
        let name = match &self.channel {
            Some(c) => format!("{}.{c}", self.param),
            None => self.param.clone(),
        };
        write!(
            f,
            "{name} = {:.4e} at its {} {}",
            self.value, self.side, self.bound
        )
    }
}

/// How close to a bound a fitted value must end to be flagged: relative to the bound on a
/// log-scale parameter (its search runs in `ln`), absolute below 1 and relative above on a
/// linear one.
pub const AT_BOUND_TOLERANCE: f64 = 1e-6;

/// The parameters of `values` (the model's flat parameter vector) within
/// [`AT_BOUND_TOLERANCE`] of a bound of their range.
#[must_use]
pub fn at_bounds(model: &dyn Brdf, values: &[f64]) -> Vec<AtBound> {
    let near = |v: f64, b: f64, scale: Scale| match scale {
        Scale::Log if b > 0.0 && v > 0.0 => (v / b).ln().abs() <= AT_BOUND_TOLERANCE,
        _ => (v - b).abs() <= AT_BOUND_TOLERANCE * b.abs().max(1.0),
    };
    let mut out = Vec::new();
    let mut o = 0;
    for s in model.param_specs() {
        for c in 0..s.width() {
            let Some(&v) = values.get(o + c) else { break };
            let side = if near(v, s.min, s.scale) {
                Some(("min", s.min))
            } else if near(v, s.max, s.scale) {
                Some(("max", s.max))
            } else {
                None
            };
            if let Some((side, bound)) = side {
                out.push(AtBound {
                    param: s.name.to_string(),
                    channel: (s.width() == 3).then(|| ["r", "g", "b"][c].to_string()),
                    value: v,
                    side: side.to_string(),
                    bound,
                });
            }
        }
        o += s.width();
    }
    out
}

/// The result of a fit; also the fit file (`-o FIT.json`), which `eval --fit` and the
/// exporters read back.
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
pub struct FitReport {
    pub model: String,
    pub variant: String,
    /// Discrete settings the model was built with (`d`, `g`, `fresnel`).
    #[serde(default)]
    pub choices: BTreeMap<String, String>,
    /// Fitted parameters in natural units: a number, or `[r, g, b]`.
    pub params: BTreeMap<String, Value>,
    /// The minimized loss value (see `loss_name`).
    pub loss: f64,
    /// With a subsample: the same loss over every usable sample.
    #[serde(default)]
    pub loss_all_samples: Option<f64>,
    pub loss_name: String,
    /// RMS of `f_m − f_d` over the fitted samples (1/sr), all channels.
    pub rmse: f64,
    pub rmse_rgb: [f64; 3],
    /// `sqrt(Σ (f_m − f_d)² / Σ f_d²)` per channel.
    pub relative_error_rgb: [f64; 3],
    pub iterations: u64,
    pub loss_evaluations: u64,
    pub seconds: f64,
    pub samples: usize,
    pub dropped: Dropped,
    pub converged: bool,
    pub status: String,
    pub solver: String,
    pub starts: usize,
    /// Standard errors of the parameters (same shape as `params`), where defined.
    pub uncertainty: Option<BTreeMap<String, Value>>,
    /// The data file, when there was one.
    pub data: Option<String>,
    /// Which variant was fitted and why ([`build_for_data`]); `None` in fit files written
    /// before it was recorded, or when the caller built the model itself.
    #[serde(default)]
    pub variant_reason: Option<String>,
    /// The data file and the settings of the fit, enough to fit the same samples again
    /// ([`refit`]); `None` for in-memory samples and older fit files.
    #[serde(default)]
    pub source: Option<FitSource>,
    /// The fitted parameters that ended at a bound of their range ([`at_bounds`]); empty in
    /// fit files written before it was recorded.
    #[serde(default)]
    pub at_bound: Vec<AtBound>,
}

impl FitReport {
    /// Reads a fit file and checks it: the model, variant and choices must be registered,
    /// and every parameter must be a parameter of the model, within its range, exactly as a
    /// `key=value` given to [`registry::build`] is checked.
    pub fn load(path: &Path) -> Result<FitReport> {
        let text = std::fs::read_to_string(path).map_err(|e| Error::io(path, e))?;
        FitReport::parse(&text, path)
    }

    /// Parses and checks a fit file's text as [`FitReport::load`] does; `path` names it in
    /// errors (a caller holding the text in memory passes a label).
    pub fn parse(text: &str, path: &Path) -> Result<FitReport> {
        let report: FitReport = serde_json::from_str(text).map_err(|e| {
            Error::format(
                path,
                format!("line {}, column {}", e.line(), e.column()),
                format!("not a brdfkit fit file: {e}"),
            )
        })?;
        report.check_params(path)?;
        Ok(report)
    }

    /// Checks the model and every parameter value against the registry (see
    /// [`FitReport::load`]); errors name `path` and the field.
    pub fn check_params(&self, path: &Path) -> Result<()> {
        let choices: Vec<(String, String)> = self
            .choices
            .iter()
            .map(|(k, v)| (k.clone(), v.clone()))
            .collect();
        registry::build(&self.model, self.variant_opt(), &choices)
            .map_err(|e| Error::format(path, "model", e.to_string()))?;
        for (k, v) in &self.params {
            let field = format!("params.{}", crate::error::excerpt(k));
            let value = self
                .value_text(k, v)
                .map_err(|e| Error::format(path, &field, e.to_string()))?;
            let mut kv = choices.clone();
            kv.push((k.clone(), value));
            registry::build(&self.model, self.variant_opt(), &kv)
                .map_err(|e| Error::format(path, &field, short_message(&e)))?;
        }
        Ok(())
    }

    /// Every number the report holds must be finite (exit status 0 means every number written
    /// is finite); otherwise a solver error naming the field.
    pub fn check_finite(&self) -> Result<()> {
        let bad = |field: &str, v: f64| {
            Err(Error::solver(
                &self.model,
                format!("the fit produced {field} = {v:?}, not a finite number"),
            ))
        };
        let mut scalars = vec![
            ("loss", self.loss),
            ("rmse", self.rmse),
            ("seconds", self.seconds),
        ];
        if let Some(l) = self.loss_all_samples {
            scalars.push(("loss_all_samples", l));
        }
        for (field, v) in scalars {
            if !v.is_finite() {
                return bad(field, v);
            }
        }
        for (field, rgb) in [
            ("rmse_rgb", self.rmse_rgb),
            ("relative_error_rgb", self.relative_error_rgb),
        ] {
            if let Some(v) = rgb.iter().find(|v| !v.is_finite()) {
                return bad(field, *v);
            }
        }
        let maps = std::iter::once(("params", &self.params))
            .chain(self.uncertainty.as_ref().map(|u| ("uncertainty", u)));
        for (what, map) in maps {
            for (k, v) in map {
                let numbers: Vec<Option<f64>> = match v {
                    Value::Array(a) => a.iter().map(Value::as_f64).collect(),
                    other => vec![other.as_f64()],
                };
                if let Some(n) = numbers.iter().find(|n| !n.is_some_and(f64::is_finite)) {
                    return bad(&format!("{what}.{k}"), n.unwrap_or(f64::NAN));
                }
            }
        }
        Ok(())
    }

    /// The fitted parameters other than the albedos, for a table row: `m=0.1823 f0=1.0000`.
    #[must_use]
    pub fn shape_summary(&self) -> String {
        self.params
            .iter()
            .filter(|(k, _)| *k != "kd" && *k != "ks")
            .map(|(k, v)| match v.as_f64() {
                Some(x) => format!("{k}={x:.4}"),
                None => format!("{k}={v}"),
            })
            .collect::<Vec<_>>()
            .join(" ")
    }

    /// The variant as the registry takes it (`None` for the default).
    #[must_use]
    pub fn variant_opt(&self) -> Option<&str> {
        (self.variant != "default").then_some(self.variant.as_str())
    }

    /// The fit as `key=value` pairs (choices first, then the fitted numbers), ready for
    /// [`registry::build`].
    pub fn key_values(&self) -> Result<Vec<(String, String)>> {
        let mut kv: Vec<(String, String)> = self
            .choices
            .iter()
            .map(|(k, v)| (k.clone(), v.clone()))
            .collect();
        for (k, v) in &self.params {
            kv.push((k.clone(), self.value_text(k, v)?));
        }
        Ok(kv)
    }

    /// A parameter value of the fit file as `key=value` text: a number, or `r,g,b`.
    fn value_text(&self, name: &str, v: &Value) -> Result<String> {
        let bad = |held: String| Error::InvalidParam {
            model: crate::error::excerpt(&self.model),
            name: crate::error::excerpt(name),
            message: format!("fit file holds {held}, expected a number or [r, g, b]"),
        };
        match v {
            Value::Number(n) => Ok(n.to_string()),
            Value::Array(a) if a.len() == 3 && a.iter().all(Value::is_number) => Ok(a
                .iter()
                .map(|x| x.as_f64().map(|f| format!("{f:?}")).unwrap_or_default())
                .collect::<Vec<_>>()
                .join(",")),
            Value::Array(a) => {
                let items: Vec<String> = a.iter().map(Value::to_string).collect();
                Err(bad(format!(
                    "{} values [{}]",
                    a.len(),
                    crate::error::excerpt_list(&items, 8)
                )))
            }
            Value::String(text) => {
                Err(bad(format!("the text \"{}\"", crate::error::excerpt(text))))
            }
            other => Err(bad(crate::error::excerpt(&other.to_string()))),
        }
    }

    /// The fitted model, rebuilt through the registry.
    pub fn build_model(&self) -> Result<Box<dyn Brdf>> {
        registry::build(&self.model, self.variant_opt(), &self.key_values()?)
    }

    /// A report that describes `model` as it is (name, variant, choices, values) with no fit
    /// behind it: zero samples and iterations, loss and errors NaN, status `not fitted`. What
    /// the exporters read from a fit is only the model, so they take a model this way.
    #[must_use]
    pub fn describing(model: &dyn Brdf) -> FitReport {
        let info = model.info();
        FitReport {
            model: info.name.to_string(),
            variant: info.variant.unwrap_or("default").to_string(),
            choices: model
                .choices()
                .into_iter()
                .map(|(k, v)| (k.to_string(), v))
                .collect(),
            params: named_params(model, &model.params()),
            loss: f64::NAN,
            loss_all_samples: None,
            loss_name: String::new(),
            rmse: f64::NAN,
            rmse_rgb: [f64::NAN; 3],
            relative_error_rgb: [f64::NAN; 3],
            iterations: 0,
            loss_evaluations: 0,
            seconds: 0.0,
            samples: 0,
            dropped: Dropped::default(),
            converged: false,
            status: "not fitted".to_string(),
            solver: String::new(),
            starts: 0,
            uncertainty: None,
            data: None,
            variant_reason: None,
            source: None,
            at_bound: Vec::new(),
        }
    }
}

/// The message of a registry error, with an out-of-range value in its shortest form
/// (`-1e308`, not 309 digits).
fn short_message(e: &Error) -> String {
    match e {
        Error::ParamOutOfRange {
            model,
            name,
            value,
            min,
            max,
        } => format!(
            "model '{model}': parameter {name} = {value:?} is outside its range [{min}, {max}]"
        ),
        other => other.to_string(),
    }
}

/// Named values of a model's flat parameter vector (`kd: [r, g, b]`, `m: 0.3`).
#[must_use]
pub fn named_params(model: &dyn Brdf, values: &[f64]) -> BTreeMap<String, Value> {
    let mut out = BTreeMap::new();
    let mut o = 0;
    for s in model.param_specs() {
        let v = match s.kind {
            ParamKind::Scalar => Value::from(values[o]),
            ParamKind::Rgb => Value::from(vec![values[o], values[o + 1], values[o + 2]]),
        };
        out.insert(s.name.to_string(), v);
        o += s.width();
    }
    out
}

/// The `i`-th point of the Halton sequence in dimension `dim` (bases 2, 3, 5, ...).
fn halton(i: u64, dim: usize) -> f64 {
    const PRIMES: [u64; 12] = [2, 3, 5, 7, 11, 13, 17, 19, 23, 29, 31, 37];
    let b = PRIMES[dim % PRIMES.len()];
    let (mut f, mut r, mut n) = (1.0, 0.0, i);
    while n > 0 {
        f /= b as f64;
        r += f * (n % b) as f64;
        n /= b;
    }
    r
}

/// Fraction of each range kept free of starts at both ends: the logistic map is flat at the
/// edges, so a start there would barely move.
const START_MARGIN: f64 = 0.05;

/// Mixed into the seed of the coarse start subset, so that it is not the same draw as a
/// `subsample` taken with the same seed.
const COARSE_SEED_MIX: u64 = 0x5eed;

/// The starting points in unconstrained coordinates: the defaults, then Halton points.
#[must_use]
pub fn starts(problem: &Problem, count: usize) -> Vec<Vec<f64>> {
    let mut out = vec![problem.z_of_template()];
    for i in 1..count.max(1) as u64 {
        out.push(
            problem
                .free
                .iter()
                .enumerate()
                .map(|(d, f)| {
                    let u = START_MARGIN + (1.0 - 2.0 * START_MARGIN) * halton(i, d);
                    f.to_unconstrained(f.at_fraction(u))
                })
                .collect(),
        );
    }
    out
}

/// A progress report: `done` of `total` local solves finished.
pub type Progress<'a> = &'a (dyn Fn(usize, usize) + Sync);

/// A progress report of a ranking: `model`'s `done` of `total` local solves finished.
pub type ModelProgress<'a> = &'a (dyn Fn(&str, usize, usize) + Sync);

/// The most starts a fit takes. The starts are Halton points over at most four shape
/// dimensions: 10 000 of them already put a start within about a tenth of every range in
/// all four, and each start is a complete local solve (about a second on a measured table),
/// so more only multiplies the time. A larger request is refused rather than offered a
/// raise: there is nothing it could find that these starts miss.
pub const MAX_STARTS: usize = 10_000;

/// The most iterations of one local solve. Every solver here converges in a few hundred at
/// most (the default is 100); the bound only keeps a solve from running unbounded, so a
/// larger request is refused rather than offered a raise.
pub const MAX_ITERS: u64 = 1_000_000;

impl FitOptions {
    /// Checks every setting that does not depend on the data; runs before anything is
    /// allocated (and before the data is read, when the caller checks first).
    pub fn validate(&self) -> Result<()> {
        if self.starts == 0 {
            return Err(Error::argument("starts", "0: expected at least 1"));
        }
        if self.starts > MAX_STARTS {
            return Err(Error::argument(
                "starts",
                format!(
                    "{}: at most {MAX_STARTS} (Halton starts over at most four shape dimensions; more add time, not coverage)",
                    self.starts
                ),
            ));
        }
        if self.subsample == Some(0) {
            return Err(Error::argument(
                "subsample",
                "0: expected at least 1 sample",
            ));
        }
        if self.start_subsample == 0 {
            return Err(Error::argument(
                "start_subsample",
                "0: expected at least 1 sample",
            ));
        }
        if self.max_iters > MAX_ITERS {
            return Err(Error::argument(
                "max_iters",
                format!(
                    "{}: at most {MAX_ITERS} (the solvers converge in a few hundred)",
                    self.max_iters
                ),
            ));
        }
        self.loss.validate()?;
        let w = self.channel_weights;
        if !w.is_finite() || w.min_element() < 0.0 {
            return Err(Error::argument(
                "channel_weights",
                format!("expected three finite numbers >= 0, got {w}"),
            ));
        }
        Ok(())
    }
}

/// The data of a fit, ready for any model: the samples the fit uses and, with a
/// subsample, every usable sample (what the report's `loss_all_samples` is measured on).
#[derive(Clone, Debug)]
pub struct FitData {
    pub fitted: Prepared,
    pub all_samples: Option<Prepared>,
    /// The data file, when there was one.
    pub source: Option<String>,
}

/// Step 1, prepare: checks the options, filters the samples ([`Prepared::new`]) and draws
/// the subsample. Independent of the model, so a ranking prepares once.
pub fn prepare(set: &SampleSet, opts: &FitOptions) -> Result<FitData> {
    opts.validate()?;
    let mut fitted = Prepared::new(set, opts.loss, opts.channel_weights, opts.drop_invalid)?;
    let mut all_samples = None;
    if let Some(k) = opts.subsample {
        let sub = fitted.subsample(k, opts.seed);
        all_samples = Some(std::mem::replace(&mut fitted, sub));
    }
    Ok(FitData {
        fitted,
        all_samples,
        source: set
            .provenance
            .file
            .as_ref()
            .map(|p| p.display().to_string()),
    })
}

/// The best local solve of a multi-start search and what the search cost.
struct Search {
    best: solvers::LocalResult,
    /// Iterations of every local solve.
    iterations: u64,
    /// Loss evaluations on the coarse subset (those on the fitted samples are counted by
    /// their problem).
    coarse_evals: u64,
    /// Whether the starts ran on a coarse subset, so the best still needs a polish.
    coarse: bool,
    starts: usize,
}

/// Step 2, multi-start: runs the local solver from every start (the template's values, then
/// Halton points) and keeps the lowest loss. On more samples than `start_subsample` the
/// starts run on a random subset of that size: even a single start is cheaper as a coarse
/// solve followed by a polish on everything, which then starts next to the optimum.
fn multi_start(
    model: &dyn Brdf,
    problem: &Problem,
    opts: &FitOptions,
    progress: Option<Progress>,
) -> Result<Search> {
    let data = problem.data;
    let start_points = starts(problem, opts.starts);
    let total = start_points.len() + 1;
    let coarse_data = (data.len() > opts.start_subsample)
        .then(|| data.subsample(opts.start_subsample, opts.seed ^ COARSE_SEED_MIX));
    let coarse = coarse_data
        .as_ref()
        .map(|d| Problem::new(model, d).with_fixed(&opts.fixed));
    let search = coarse.as_ref().unwrap_or(problem);
    let mut best: Option<solvers::LocalResult> = None;
    let mut iterations = 0;
    for (k, z0) in start_points.iter().enumerate() {
        let r = solvers::run(search, opts.solver, z0, opts.max_iters)?;
        iterations += r.iterations;
        if best.as_ref().is_none_or(|b| r.loss < b.loss) {
            best = Some(r);
        }
        if let Some(p) = progress {
            p(k + 1, total);
        }
    }
    let best = best
        .filter(|b| b.loss.is_finite())
        .ok_or_else(|| Error::solver(model.info().name, "no start converged to a finite loss"))?;
    Ok(Search {
        best,
        iterations,
        coarse_evals: coarse.as_ref().map_or(0, Problem::evals),
        coarse: coarse.is_some(),
        starts: start_points.len(),
    })
}

/// Step 3, polish: after a coarse search, one more local solve on every fitted sample from
/// the best coarse point.
fn polish(problem: &Problem, opts: &FitOptions, mut search: Search) -> Result<Search> {
    if search.coarse {
        let r = solvers::run(problem, opts.solver, &search.best.z, opts.max_iters)?;
        search.iterations += r.iterations;
        search.best = r;
    }
    Ok(search)
}

/// Step 4, report: the albedos solved at the best shape, the errors, standard errors and
/// (with a subsample) the loss on every sample, as a [`FitReport`] whose every number is
/// finite.
fn report(
    model: &dyn Brdf,
    problem: &Problem,
    data: &FitData,
    opts: &FitOptions,
    search: Search,
    t0: Instant,
) -> Result<FitReport> {
    let prepared = &data.fitted;
    let (params, loss) = problem.solve(&search.best.z)?;
    let evals = search.coarse_evals + problem.evals();
    let mut fitted = model.clone_box();
    fitted.set_params(&params)?;
    let (rmse_rgb, rel) = errors(fitted.as_ref(), prepared);
    let uncertainty = if opts.uncertainty {
        standard_errors(fitted.as_ref(), prepared)
    } else {
        None
    };
    // With a subsample, how the fit does on every sample (what the subset stands for).
    let loss_all_samples = data
        .all_samples
        .as_ref()
        .map(|all| Problem::new(fitted.as_ref(), all).direct_loss(fitted.as_ref()));
    let info = fitted.info();
    let report = FitReport {
        model: info.name.to_string(),
        variant: info.variant.unwrap_or("default").to_string(),
        choices: fitted
            .choices()
            .into_iter()
            .map(|(k, v)| (k.to_string(), v))
            .collect(),
        params: named_params(fitted.as_ref(), &params),
        loss,
        loss_all_samples,
        loss_name: opts.loss.name().to_string(),
        rmse: (rmse_rgb.iter().map(|e| e * e).sum::<f64>() / 3.0).sqrt(),
        rmse_rgb,
        relative_error_rgb: rel,
        iterations: search.iterations,
        loss_evaluations: evals,
        seconds: t0.elapsed().as_secs_f64(),
        samples: prepared.len(),
        dropped: Dropped {
            invalid: prepared.dropped_invalid,
            below_horizon: prepared.dropped_horizon,
            beyond_cutoff: prepared.dropped_cutoff,
        },
        converged: search.best.converged && loss.is_finite(),
        status: search.best.status,
        solver: opts.solver.name().to_string(),
        starts: search.starts,
        uncertainty,
        data: data.source.clone(),
        variant_reason: None,
        source: None,
        at_bound: at_bounds(fitted.as_ref(), &params),
    };
    report.check_finite()?;
    Ok(report)
}

/// Fits `model` (its current parameters are the template and the first start; its choices are
/// kept) to `set`: [`prepare`], then [`fit_prepared`].
pub fn fit(
    model: &dyn Brdf,
    set: &SampleSet,
    opts: &FitOptions,
    progress: Option<Progress>,
) -> Result<FitReport> {
    let t0 = Instant::now();
    let data = prepare(set, opts)?;
    fit_from(model, &data, opts, progress, t0)
}

/// Fits `model` to data already prepared with the same `opts`: multi-start, polish, report.
pub fn fit_prepared(
    model: &dyn Brdf,
    data: &FitData,
    opts: &FitOptions,
    progress: Option<Progress>,
) -> Result<FitReport> {
    fit_from(model, data, opts, progress, Instant::now())
}

fn fit_from(
    model: &dyn Brdf,
    data: &FitData,
    opts: &FitOptions,
    progress: Option<Progress>,
    t0: Instant,
) -> Result<FitReport> {
    opts.validate()?;
    check_fixed(model, &opts.fixed)?;
    let problem = Problem::new(model, &data.fitted).with_fixed(&opts.fixed);
    let search = multi_start(model, &problem, opts, progress)?;
    let total = search.starts + 1;
    let search = polish(&problem, opts, search)?;
    if let Some(p) = progress {
        p(total, total);
    }
    report(model, &problem, data, opts, search, t0)
}

/// Every name in `fixed` must be a parameter of `model`.
fn check_fixed(model: &dyn Brdf, fixed: &[String]) -> Result<()> {
    let specs = model.param_specs();
    for name in fixed {
        if !specs.iter().any(|s| s.name == name) {
            return Err(Error::UnknownParam {
                model: model.info().name.to_string(),
                name: crate::error::excerpt(name),
                known: specs.iter().map(|s| s.name).collect::<Vec<_>>().join(", "),
            });
        }
    }
    Ok(())
}

/// Fits the model `name` to `set`, in the variant [`build_for_data`] picks (`requested`, or
/// the isotropic variant of an anisotropic model on isotropic data), built with `kv`
/// (choices and starting values): the report records which variant and why.
pub fn fit_model(
    name: &str,
    requested: Option<&str>,
    kv: &[(String, String)],
    set: &SampleSet,
    opts: &FitOptions,
    progress: Option<Progress>,
) -> Result<FitReport> {
    let chosen = build_for_data(name, requested, kv, set)?;
    let mut report = fit(chosen.model.as_ref(), set, opts, progress)?;
    report.variant_reason = Some(chosen.reason);
    Ok(report)
}

/// Fits every registered model (built with its defaults, in the variant [`build_for_data`]
/// picks: the default, or on isotropic data the isotropic variant of an anisotropic model)
/// to `set` and returns the reports ranked by loss, lowest first. The data is prepared once.
pub fn rank_models(
    set: &SampleSet,
    opts: &FitOptions,
    progress: Option<ModelProgress>,
) -> Result<Vec<FitReport>> {
    let data = prepare(set, opts)?;
    let mut reports = Vec::new();
    for name in registry::names() {
        let chosen = build_for_data(name, None, &[], set)?;
        let model = chosen.model;
        let mut report = match progress {
            Some(p) => {
                let per_model = |done: usize, total: usize| p(name, done, total);
                fit_prepared(model.as_ref(), &data, opts, Some(&per_model))?
            }
            None => fit_prepared(model.as_ref(), &data, opts, None)?,
        };
        report.variant_reason = Some(chosen.reason);
        reports.push(report);
    }
    reports.sort_by(|a, b| a.loss.total_cmp(&b.loss));
    Ok(reports)
}

/// Weighted RMSE and relative RMS error per channel of `model` on the prepared samples.
fn errors(model: &dyn Brdf, d: &Prepared) -> ([f64; 3], [f64; 3]) {
    let (se, sy) = (0..d.len())
        .into_par_iter()
        .with_min_len(8192)
        .map(|i| {
            let e = model.eval(d.pairs[i][0], d.pairs[i][1]) - d.y[i];
            (e * e * d.w[i], d.y[i] * d.y[i] * d.w[i])
        })
        .reduce(|| (Rgb::ZERO, Rgb::ZERO), |a, b| (a.0 + b.0, a.1 + b.1));
    let rmse = (se / d.wsum).to_array().map(f64::sqrt);
    let rel = [0, 1, 2].map(|c| {
        if sy[c] > 0.0 {
            (se[c] / sy[c]).sqrt()
        } else {
            0.0
        }
    });
    (rmse, rel)
}

/// Standard errors `sqrt(diag(s² (JᵀJ)⁻¹))` of every parameter from the Jacobian of the
/// loss's residuals at the optimum (finite differences in natural units, one-sided at a
/// bound), `s² = SSR / (3N − p)`. `None` when `JᵀJ` is singular.
fn standard_errors(model: &dyn Brdf, d: &Prepared) -> Option<BTreeMap<String, Value>> {
    let specs = model.param_specs();
    let p0 = model.params();
    let np = p0.len();
    let m = 3 * d.len();
    if np == 0 || m <= np {
        return None;
    }
    let mut bounds = Vec::with_capacity(np);
    for s in &specs {
        for _ in 0..s.width() {
            bounds.push((s.min, s.max));
        }
    }
    let resid = |mdl: &dyn Brdf| -> Vec<f64> {
        let mut out = vec![0.0; m];
        out.par_chunks_mut(3).enumerate().for_each(|(i, r3)| {
            let r = problem::residual(d, i, mdl.eval(d.pairs[i][0], d.pairs[i][1]));
            let w = (d.w[i] / d.wsum).sqrt();
            for c in 0..3 {
                r3[c] = r[c] * w * d.channel_weights[c].sqrt();
            }
        });
        out
    };
    let r0 = resid(model);
    let ssr: f64 = r0.iter().map(|v| v * v).sum();
    let mut cols = Vec::with_capacity(np);
    for k in 0..np {
        let (lo, hi) = bounds[k];
        let h = 1e-6 * p0[k].abs().max(1e-3);
        let (a, b) = if p0[k] + h <= hi {
            (p0[k], p0[k] + h)
        } else {
            (p0[k] - h, p0[k])
        };
        let (a, b) = (a.max(lo), b.min(hi));
        if b <= a {
            return None;
        }
        let eval_at = |v: f64| {
            let mut mm = model.clone_box();
            let mut p = p0.clone();
            p[k] = v;
            mm.set_params(&p).ok().map(|_| resid(mm.as_ref()))
        };
        let ra = if a == p0[k] { r0.clone() } else { eval_at(a)? };
        let rb = eval_at(b)?;
        cols.push(
            ra.iter()
                .zip(&rb)
                .map(|(x, y)| (y - x) / (b - a))
                .collect::<Vec<f64>>(),
        );
    }
    let mut jtj = DMatrix::<f64>::zeros(np, np);
    for a in 0..np {
        for b in 0..=a {
            let v: f64 = cols[a].par_iter().zip(&cols[b]).map(|(x, y)| x * y).sum();
            jtj[(a, b)] = v;
            jtj[(b, a)] = v;
        }
    }
    let inv = jtj.try_inverse()?;
    let s2 = ssr / (m - np) as f64;
    let se: Vec<f64> = (0..np)
        .map(|k| (s2 * inv[(k, k)]).max(0.0).sqrt())
        .collect();
    if se.iter().any(|v| !v.is_finite()) {
        return None;
    }
    Some(named_params(model, &se))
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::data::Provenance;
    use crate::geometry::SplitMix64;

    pub(super) fn synth(model: &dyn Brdf, n: usize, noise: f64, seed: u64) -> SampleSet {
        let mut rng = SplitMix64::new(seed);
        let mut set = SampleSet::new(Provenance {
            format: "synthetic".into(),
            ..Provenance::default()
        });
        for _ in 0..n {
            let wi = rng.next_hemisphere();
            let wo = rng.next_hemisphere();
            let f = model.eval(wi, wo);
            let e = 1.0 + noise * (2.0 * rng.next_f64() - 1.0);
            set.push(wi, wo, f * e);
        }
        set
    }

    #[test]
    fn lambert_albedo_recovered_exactly_by_projection() {
        let kv = registry::parse_kv(&["kd=0.2,0.5,0.7".to_string()]).unwrap();
        let truth = registry::build("lambert", None, &kv).unwrap();
        let set = synth(truth.as_ref(), 2000, 0.0, 3);
        let start = registry::build_default("lambert", None).unwrap();
        for loss in [
            Loss::L2,
            Loss::Cosine { cutoff_deg: 80.0 },
            Loss::Log,
            Loss::Relative,
        ] {
            let opts = FitOptions {
                loss,
                ..FitOptions::default()
            };
            let r = fit(start.as_ref(), &set, &opts, None).unwrap();
            let kd = r.params["kd"].as_array().unwrap();
            for (c, want) in [0.2, 0.5, 0.7].iter().enumerate() {
                let got = kd[c].as_f64().unwrap();
                assert!((got - want).abs() < 1e-9, "{loss:?}: kd[{c}] = {got}");
            }
            assert!(r.rmse < 1e-9 && r.converged, "{r:?}");
        }
    }

    #[test]
    fn bad_data_is_rejected_with_counts() {
        let truth = registry::build_default("lambert", None).unwrap();
        let mut set = synth(truth.as_ref(), 10, 0.0, 1);
        set.values[3] = Rgb::splat(f64::NAN);
        let start = registry::build_default("lambert", None).unwrap();
        let err = fit(start.as_ref(), &set, &FitOptions::default(), None).unwrap_err();
        assert!(err.to_string().contains("1 of 10 samples"), "{err}");
        let opts = FitOptions {
            drop_invalid: true,
            ..FitOptions::default()
        };
        let r = fit(start.as_ref(), &set, &opts, None).unwrap();
        assert_eq!(r.dropped.invalid, 1);
        let empty = SampleSet::default();
        assert!(fit(start.as_ref(), &empty, &opts, None).is_err());
        let mut zeros = synth(truth.as_ref(), 10, 0.0, 1);
        zeros.values.iter_mut().for_each(|v| *v = Rgb::ZERO);
        let err = fit(start.as_ref(), &zeros, &opts, None).unwrap_err();
        assert!(err.to_string().contains("every value is zero"), "{err}");
    }

    #[test]
    fn a_default_start_on_its_bounds_still_moves() {
        // Lafortune's defaults, cxy = −1 and cz = 1, are the ends of their ranges. From that
        // one start, on noiseless data of a lobe tilted off the mirror direction, the fit must
        // find the lobe: its axis (the ratio cz / −cxy; the scale of C trades against ks)
        // and its exponent. Started on the bounds themselves it stayed at the defaults.
        let kv = registry::parse_kv(&[
            "cxy=-1".to_string(),
            "cz=0.8".to_string(),
            "n=200".to_string(),
            "kd=0.1".to_string(),
            "ks=0.8".to_string(),
        ])
        .unwrap();
        let truth = registry::build("lafortune", None, &kv).unwrap();
        let set = synth(truth.as_ref(), 4000, 0.0, 7);
        let start = registry::build_default("lafortune", None).unwrap();
        let opts = FitOptions {
            starts: 1,
            ..FitOptions::default()
        };
        let r = fit(start.as_ref(), &set, &opts, None).unwrap();
        let p = |k: &str| r.params[k].as_f64().unwrap();
        let ratio = p("cz") / -p("cxy");
        assert!((ratio / 0.8 - 1.0).abs() < 1e-4, "cz/-cxy = {ratio}: {r:?}");
        assert!((p("n") / 200.0 - 1.0).abs() < 1e-4, "n = {}: {r:?}", p("n"));
    }

    #[test]
    fn starts_keep_off_the_bounds_and_other_values_stay() {
        let f = problem::FreeSlot {
            slot: 0,
            lo: -1.0,
            hi: 1.0,
            scale: crate::model::params::Scale::Linear,
        };
        let inside = -1.0 + 2.0 * problem::START_INSIDE;
        assert!((f.to_natural(f.to_unconstrained_start(-1.0)) - inside).abs() < 1e-12);
        assert!((f.to_natural(f.to_unconstrained_start(1.0)) + inside).abs() < 1e-12);
        assert!((f.to_natural(f.to_unconstrained_start(0.3)) - 0.3).abs() < 1e-12);
    }

    #[test]
    fn transforms_stay_in_range_and_invert() {
        use crate::model::params::Scale;
        for scale in [Scale::Linear, Scale::Log] {
            let f = problem::FreeSlot {
                slot: 0,
                lo: 1e-3,
                hi: 1.0,
                scale,
            };
            for z in [-1e6, -50.0, -1.0, 0.0, 1.0, 50.0, 1e6] {
                let x = f.to_natural(z);
                assert!(x.is_finite() && (1e-3..=1.0).contains(&x), "{z} -> {x}");
            }
            for x in [0.002, 0.1, 0.9] {
                assert!((f.to_natural(f.to_unconstrained(x)) - x).abs() < 1e-12);
            }
        }
    }

    #[test]
    fn fit_file_round_trip_rebuilds_the_model() {
        let truth = registry::build(
            "lambert",
            None,
            &registry::parse_kv(&["kd=0.3".into()]).unwrap(),
        )
        .unwrap();
        let set = synth(truth.as_ref(), 500, 0.01, 9);
        let r = fit(truth.as_ref(), &set, &FitOptions::default(), None).unwrap();
        let dir = tempfile::tempdir().unwrap();
        let path = dir.path().join("fit.json");
        std::fs::write(&path, serde_json::to_string(&r).unwrap()).unwrap();
        let back = FitReport::load(&path).unwrap();
        assert_eq!(back, r);
        let m = back.build_model().unwrap();
        assert_eq!(
            m.params(),
            truth
                .clone_box()
                .params()
                .iter()
                .enumerate()
                .map(|(i, _)| r.params["kd"][i].as_f64().unwrap())
                .collect::<Vec<_>>()
        );
        std::fs::write(&path, "{\"model\": 3}").unwrap();
        let err = FitReport::load(&path).unwrap_err().to_string();
        assert!(
            err.contains("fit.json") && err.contains("not a brdfkit fit file"),
            "{err}"
        );
    }
}

#[cfg(test)]
mod hostile_tests {
    use super::tests::synth;
    use super::*;
    use crate::data::Provenance;
    use crate::error::ErrorKind;
    use crate::geometry::SplitMix64;

    fn lambert_set(n: usize) -> SampleSet {
        let model = registry::build_default("lambert", None).unwrap();
        let mut rng = SplitMix64::new(5);
        let mut set = SampleSet::new(Provenance::default());
        for _ in 0..n {
            let (wi, wo) = (rng.next_hemisphere(), rng.next_hemisphere());
            set.push(wi, wo, model.eval(wi, wo));
        }
        set
    }

    #[test]
    fn options_are_checked_before_anything_is_allocated() {
        let ok = FitOptions::default();
        assert!(ok.validate().is_ok());
        let cases = [
            (
                FitOptions {
                    starts: 100_000_000,
                    ..FitOptions::default()
                },
                "starts",
            ),
            (
                FitOptions {
                    starts: 0,
                    ..FitOptions::default()
                },
                "starts",
            ),
            (
                FitOptions {
                    max_iters: MAX_ITERS + 1,
                    ..FitOptions::default()
                },
                "max_iters",
            ),
            (
                FitOptions {
                    subsample: Some(0),
                    ..FitOptions::default()
                },
                "subsample",
            ),
            (
                FitOptions {
                    start_subsample: 0,
                    ..FitOptions::default()
                },
                "start_subsample",
            ),
            (
                FitOptions {
                    loss: Loss::Cosine { cutoff_deg: 95.0 },
                    ..FitOptions::default()
                },
                "cutoff",
            ),
            (
                FitOptions {
                    channel_weights: Rgb::new(1.0, -1.0, 1.0),
                    ..FitOptions::default()
                },
                "channel_weights",
            ),
        ];
        let start = registry::build_default("lambert", None).unwrap();
        let set = lambert_set(50);
        for (opts, param) in cases {
            let err = opts.validate().unwrap_err();
            assert_eq!(err.kind(), ErrorKind::Argument, "{err}");
            assert!(
                matches!(&err, Error::InvalidArgument { param: p, .. } if p == param),
                "{err}"
            );
            assert!(!err.to_string().contains("--"), "{err}");
            // fit itself refuses them too (a library caller need not validate first).
            let err = fit(start.as_ref(), &set, &opts, None).unwrap_err();
            assert_eq!(err.kind(), ErrorKind::Argument, "{err}");
        }
        // At the cap is accepted.
        let at_cap = FitOptions {
            starts: MAX_STARTS,
            ..FitOptions::default()
        };
        assert!(at_cap.validate().is_ok());
    }

    #[test]
    fn a_value_whose_square_overflows_is_refused_naming_the_sample() {
        let start = registry::build_default("lambert", None).unwrap();
        let mut set = lambert_set(40);
        let before = fit(start.as_ref(), &set, &FitOptions::default(), None).unwrap();
        assert!(before.check_finite().is_ok());
        set.values[17] = Rgb::new(1e308, 0.5, 0.5);
        let err = fit(start.as_ref(), &set, &FitOptions::default(), None).unwrap_err();
        assert_eq!(err.kind(), ErrorKind::Data, "{err}");
        let text = err.to_string();
        assert!(
            text.contains("samples[17]") && text.contains("1e308"),
            "{text}"
        );
        // Huge weights whose sum overflows are refused too.
        let mut set = lambert_set(40);
        set.weights = Some(vec![1e308; 40]);
        let err = fit(start.as_ref(), &set, &FitOptions::default(), None).unwrap_err();
        assert_eq!(err.kind(), ErrorKind::Data, "{err}");
    }

    #[test]
    fn a_report_with_a_non_finite_number_is_a_solver_error() {
        let start = registry::build_default("ggx", None).unwrap();
        let set = lambert_set(60);
        let good = fit(start.as_ref(), &set, &FitOptions::default(), None).unwrap();
        assert!(good.check_finite().is_ok());
        let mut bad = good.clone();
        bad.rmse = f64::INFINITY;
        let err = bad.check_finite().unwrap_err();
        assert_eq!(err.kind(), ErrorKind::Solver);
        assert!(err.to_string().contains("rmse = inf"), "{err}");
        let mut bad = good.clone();
        bad.relative_error_rgb[1] = f64::NAN;
        assert!(bad
            .check_finite()
            .unwrap_err()
            .to_string()
            .contains("relative_error_rgb"));
        let mut bad = good.clone();
        bad.params.insert("alpha_x".into(), Value::Null);
        assert!(bad
            .check_finite()
            .unwrap_err()
            .to_string()
            .contains("params.alpha_x"));
        let mut bad = good;
        bad.loss_all_samples = Some(f64::NAN);
        assert!(bad
            .check_finite()
            .unwrap_err()
            .to_string()
            .contains("loss_all_samples"));
    }

    #[test]
    fn fit_files_out_of_range_are_refused_on_load() {
        let start = registry::build_default("ggx", None).unwrap();
        let set = lambert_set(60);
        let good = fit(start.as_ref(), &set, &FitOptions::default(), None).unwrap();
        let dir = tempfile::tempdir().unwrap();
        let path = dir.path().join("fit.json");
        let load = |r: &FitReport| {
            std::fs::write(&path, serde_json::to_string(r).unwrap()).unwrap();
            FitReport::load(&path)
        };
        assert_eq!(load(&good).unwrap(), good);
        let with = |key: &str, v: Value| {
            let mut r = good.clone();
            r.params.insert(key.to_string(), v);
            r
        };
        let cases = [
            (
                with("kd", Value::from(vec![-1e308, 0.1, 0.1])),
                "params.kd",
                "-1e308",
            ),
            (
                with("alpha_x", Value::from(5.0)),
                "params.alpha_x",
                "[0.001, 1]",
            ),
            (
                with("alpha_x", Value::from("NaN")),
                "params.alpha_x",
                "\"NaN\"",
            ),
            (
                with("sheen", Value::from(0.5)),
                "params.sheen",
                "no parameter",
            ),
            (
                with("kd", Value::from(vec![0.1; 300])),
                "params.kd",
                "300 in all",
            ),
        ];
        for (report, field, detail) in cases {
            let err = load(&report).unwrap_err();
            assert_eq!(err.kind(), ErrorKind::Data, "{err}");
            let text = err.to_string();
            assert!(text.contains("fit.json") && text.contains(field), "{text}");
            assert!(text.contains(detail), "{text}");
            assert!(text.len() < 400, "one bounded line: {text}");
        }
        let mut other = good.clone();
        other.model = "no-such-model".into();
        let err = load(&other).unwrap_err();
        assert!(err.to_string().contains("model: unknown model"), "{err}");
    }

    #[test]
    fn ranking_fits_every_model_once_and_sorts_by_loss() {
        let set = lambert_set(200);
        let opts = FitOptions {
            starts: 1,
            uncertainty: false,
            ..FitOptions::default()
        };
        let seen = std::sync::Mutex::new(Vec::new());
        let progress = |name: &str, done: usize, total: usize| {
            seen.lock().unwrap().push((name.to_string(), done, total));
        };
        let ranked = rank_models(&set, &opts, Some(&progress)).unwrap();
        assert_eq!(ranked.len(), registry::names().len());
        assert!(ranked.windows(2).all(|w| w[0].loss <= w[1].loss));
        let seen = seen.into_inner().unwrap();
        for name in registry::names() {
            assert!(seen.iter().any(|(n, d, t)| n == name && d == t), "{name}");
        }
        // The same fit as one model at a time.
        let lambert = registry::build_default("lambert", None).unwrap();
        let single = fit(lambert.as_ref(), &set, &opts, None).unwrap();
        let ranked_lambert = ranked.iter().find(|r| r.model == "lambert").unwrap();
        assert_eq!(single.params, ranked_lambert.params);
        assert_eq!(single.loss, ranked_lambert.loss);
    }

    #[test]
    fn a_parameter_at_a_bound_is_flagged_and_one_inside_is_not() {
        let m = registry::build_default("cook-torrance", None).unwrap();
        let specs = m.param_specs();
        // kd, ks and f0 inside their ranges (the defaults put kd at 0 and ks at 1).
        let mut p: Vec<f64> = m.params().iter().map(|v| v.clamp(0.2, 0.8)).collect();
        assert!(at_bounds(m.as_ref(), &p).is_empty(), "{p:?}");
        // Slot of each parameter in the flat vector.
        let slot = |name: &str| {
            let mut o = 0;
            for s in &specs {
                if s.name == name {
                    return (o, s.clone());
                }
                o += s.width();
            }
            panic!("no {name}")
        };
        let (kd, _) = slot("kd");
        let (m_slot, m_spec) = slot("m");
        p[kd + 1] = 0.0;
        p[m_slot] = m_spec.max * (1.0 - 1e-9);
        let flagged = at_bounds(m.as_ref(), &p);
        assert_eq!(flagged.len(), 2, "{flagged:?}");
        assert_eq!(
            (flagged[0].param.as_str(), flagged[0].channel.as_deref()),
            ("kd", Some("g"))
        );
        assert_eq!(flagged[0].side, "min");
        assert_eq!(
            (flagged[1].param.as_str(), flagged[1].side.as_str()),
            ("m", "max")
        );
        // A log-scale value 1e-4 (relative) inside its bound is a value, not a bound.
        p[m_slot] = m_spec.max * (1.0 - 1e-4);
        p[kd + 1] = 1e-4;
        assert!(at_bounds(m.as_ref(), &p).is_empty());
    }

    #[test]
    fn a_fit_that_needs_no_specular_reports_its_albedo_at_the_bound() {
        // Lambertian data fitted by Phong: the best specular albedo is zero, the bound.
        let truth = registry::build(
            "lambert",
            None,
            &registry::parse_kv(&["kd=0.4".to_string()]).unwrap(),
        )
        .unwrap();
        let set = synth(truth.as_ref(), 800, 0.0, 7);
        let start = registry::build_default("phong", None).unwrap();
        let r = fit(start.as_ref(), &set, &FitOptions::default(), None).unwrap();
        assert!(
            r.at_bound
                .iter()
                .any(|b| b.param == "ks" && b.side == "min"),
            "{:?} {:?}",
            r.params,
            r.at_bound
        );
        assert!(
            !r.at_bound.iter().any(|b| b.param == "kd"),
            "{:?}",
            r.at_bound
        );
        let text = serde_json::to_string(&r).unwrap();
        let back = FitReport::parse(&text, Path::new("fit.json")).unwrap();
        assert_eq!(back.at_bound, r.at_bound);
    }
}
