//! The fitting problem: prepared samples, the loss, the unconstrained parameterization and the
//! variable-projection objective.
//!
//! Every loss is a sum of squared residuals `Σ_i w_i Σ_c cw_c r_ic² / Σ_i w_i`:
//!
//! | loss | residual `r_ic` | reference |
//! |---|---|---|
//! | `l2` | `f_m − f_d` | plain least squares on f_r |
//! | `cosine` | `(f_m − f_d) cos θi`, samples with θi or θo above the cutoff (80°) dropped | Ngan et al. 2005 |
//! | `log` | `ln(1 + f_m cos θi) − ln(1 + f_d cos θi)` | Löw et al. 2012 |
//! | `relative` | `(f_m − f_d) / max(f_d, ε)`, ε = 1e-3 · the channel's mean | |
//!
//! Variable projection: `f_m = kd·d(wi, wo; θ) + ks·s(wi, wo; θ) + o(wi, wo; θ)` is affine in
//! the albedos (`o = 0` but for glTF, whose `base_color` plays `kd` and whose metal Fresnel
//! adds the offset `o`; [`Brdf::affine_basis`]), so for a given shape θ they are solved
//! exactly per channel (box-constrained least squares,
//! [`super::nnls`]) and the search runs over θ alone. For `log` the albedos start from the
//! first-order linearization of the log residual and take three projected Gauss-Newton steps
//! on the true log loss. Models whose `f_r` is not linear in its albedos (Oren-Nayar `full`)
//! search every parameter.
//!
//! The search space is unconstrained: a parameter in `[lo, hi]` is `lo + (hi − lo)·σ(z)` on a
//! linear scale and `exp(ln lo + (ln hi − ln lo)·σ(z))` on a log scale, σ the logistic
//! function, so every iterate is inside its range and never NaN.

use super::nnls::{solve_box, Gram};
use crate::data::SampleSet;
use crate::error::{Error, Result};
use crate::model::params::{ParamKind, Scale};
use crate::{Brdf, Rgb};

/// The least fraction of a range (in the parameter's scale) between a starting value and
/// either bound (`Free::to_unconstrained_start`).
pub const START_INSIDE: f64 = 0.005;
use glam::DVec3;
use rayon::prelude::*;
use serde::{Deserialize, Serialize};
use std::sync::atomic::{AtomicU64, Ordering};
use std::sync::Mutex;

/// The loss to minimize.
#[derive(Clone, Copy, Debug, PartialEq, Serialize, Deserialize)]
#[serde(rename_all = "lowercase", tag = "kind")]
pub enum Loss {
    L2,
    Cosine { cutoff_deg: f64 },
    Log,
    Relative,
}

impl Loss {
    /// Parses a loss name; `cosine` takes the cutoff in degrees.
    pub fn parse(name: &str, cutoff_deg: f64) -> Result<Loss> {
        match name {
            "l2" => Ok(Loss::L2),
            "cosine" => Ok(Loss::Cosine { cutoff_deg }),
            "log" => Ok(Loss::Log),
            "relative" => Ok(Loss::Relative),
            _ => Err(Error::argument(
                "loss",
                format!(
                    "'{}': expected one of: l2, cosine, log, relative",
                    crate::error::excerpt(name)
                ),
            )),
        }
    }

    /// Checks the loss's own setting: the cosine cutoff must be degrees in (0, 90].
    pub fn validate(&self) -> Result<()> {
        match *self {
            Loss::Cosine { cutoff_deg } if !(cutoff_deg > 0.0 && cutoff_deg <= 90.0) => {
                Err(Error::argument(
                    "cutoff",
                    format!("{cutoff_deg}: expected degrees in (0, 90]"),
                ))
            }
            _ => Ok(()),
        }
    }

    /// The name used on the command line.
    #[must_use]
    pub fn name(&self) -> &'static str {
        match self {
            Loss::L2 => "l2",
            Loss::Cosine { .. } => "cosine",
            Loss::Log => "log",
            Loss::Relative => "relative",
        }
    }
}

/// Samples ready for fitting: invalid ones handled, below-horizon and (for `cosine`) grazing
/// ones dropped, per-sample residual scales precomputed.
#[derive(Clone, Debug)]
pub struct Prepared {
    pub pairs: Vec<[DVec3; 2]>,
    pub y: Vec<Rgb>,
    pub w: Vec<f64>,
    /// `cos θi` per sample (for the cosine and log losses).
    pub cos_i: Vec<f64>,
    /// Per-sample, per-channel scale of the linear residual (`cos θi`, `1/max(f_d, ε)`, 1).
    pub scale: Vec<Rgb>,
    pub loss: Loss,
    pub channel_weights: Rgb,
    /// Σ w.
    pub wsum: f64,
    /// Samples dropped as invalid (NaN, infinite, negative), below the horizon, beyond the cutoff.
    pub dropped_invalid: usize,
    pub dropped_horizon: usize,
    pub dropped_cutoff: usize,
}

impl Prepared {
    /// Prepares a sample set. Invalid values are an error that counts them, unless
    /// `drop_invalid`.
    pub fn new(
        set: &SampleSet,
        loss: Loss,
        channel_weights: Rgb,
        drop_invalid: bool,
    ) -> Result<Prepared> {
        set.validate()?;
        // Invalid means not a number: negative values are kept, because a spectral → sRGB
        // conversion legitimately yields slightly negative channels for out-of-gamut colours
        // (Cornell's blue paints), and the least-squares losses handle them.
        let is_invalid =
            |i: usize, v: &Rgb| !v.is_finite() || !set.weight(i).is_finite() || set.weight(i) < 0.0;
        let invalid: Vec<usize> = (0..set.len())
            .filter(|&i| is_invalid(i, &set.values[i]))
            .collect();
        if !invalid.is_empty() && !drop_invalid {
            let i = invalid[0];
            return Err(bad_sample(
                set,
                i,
                format!(
                    "{} of {} samples are NaN or infinite (or have a negative weight), the first value {}; drop_invalid fits without them",
                    invalid.len(),
                    set.len(),
                    show_rgb(set.values[i])
                ),
            ));
        }
        loss.validate()?;
        if !channel_weights.is_finite() || channel_weights.min_element() < 0.0 {
            return Err(Error::argument(
                "channel_weights",
                format!("expected three finite numbers >= 0, got {channel_weights}"),
            ));
        }
        let cutoff_cos = match loss {
            Loss::Cosine { cutoff_deg } => cutoff_deg.to_radians().cos(),
            _ => 0.0,
        };
        let mut p = Prepared {
            pairs: Vec::with_capacity(set.len()),
            y: Vec::with_capacity(set.len()),
            w: Vec::with_capacity(set.len()),
            cos_i: Vec::with_capacity(set.len()),
            scale: Vec::new(),
            loss,
            channel_weights,
            wsum: 0.0,
            dropped_invalid: 0,
            dropped_horizon: 0,
            dropped_cutoff: 0,
        };
        for (i, (&[wi, wo], &v)) in set.pairs.iter().zip(&set.values).enumerate() {
            let w = set.weight(i);
            if !v.is_finite() || !w.is_finite() || w < 0.0 {
                p.dropped_invalid += 1;
                continue;
            }
            if wi.z <= 0.0 || wo.z <= 0.0 {
                p.dropped_horizon += 1;
                continue;
            }
            if wi.z < cutoff_cos || wo.z < cutoff_cos {
                p.dropped_cutoff += 1;
                continue;
            }
            // The fit sums weighted squares of the values (loss, RMSE, relative error): a
            // value that is finite but whose square is not (1e200) cannot be fitted.
            let square = w * (v * v).element_sum();
            if !square.is_finite() {
                return Err(bad_sample(
                    set,
                    i,
                    format!(
                        "value {} with weight {w:?}: its weighted square is not finite, so no loss can be computed",
                        show_rgb(v)
                    ),
                ));
            }
            p.pairs.push([wi, wo]);
            p.y.push(v);
            p.w.push(w);
            p.cos_i.push(wi.z);
        }
        p.wsum = p.w.iter().sum();
        let sum_sq: f64 =
            p.y.iter()
                .zip(&p.w)
                .map(|(v, w)| w * (*v * *v).element_sum())
                .sum();
        if !p.wsum.is_finite() || !sum_sq.is_finite() {
            return Err(data_error(
                set,
                "weights",
                format!(
                    "the weights sum to {:?} and the weighted squares of the values to {sum_sq:?}: too large to fit",
                    p.wsum
                ),
            ));
        }
        let all_zero = p.y.iter().all(|v| *v == Rgb::ZERO);
        if p.pairs.is_empty() || p.wsum <= 0.0 || all_zero {
            return Err(data_error(
                set,
                "samples",
                format!(
                    "nothing to fit: {} samples, {} usable ({} invalid, {} below the horizon, {} beyond the cutoff){}",
                    set.len(),
                    p.pairs.len(),
                    p.dropped_invalid,
                    p.dropped_horizon,
                    p.dropped_cutoff,
                    if all_zero && !p.pairs.is_empty() { ", and every value is zero" } else { "" }
                ),
            ));
        }
        p.compute_scales();
        Ok(p)
    }

    fn compute_scales(&mut self) {
        let n = self.y.len() as f64;
        let mean = self.y.iter().fold(Rgb::ZERO, |a, v| a + *v) / n;
        let eps = (mean * 1e-3).max(Rgb::splat(1e-12));
        self.scale = match self.loss {
            Loss::L2 | Loss::Log => vec![Rgb::ONE; self.y.len()],
            Loss::Cosine { .. } => self.cos_i.iter().map(|c| Rgb::splat(*c)).collect(),
            Loss::Relative => self.y.iter().map(|v| Rgb::ONE / v.max(eps)).collect(),
        };
    }

    /// The number of samples.
    #[must_use]
    pub fn len(&self) -> usize {
        self.pairs.len()
    }

    /// True when empty (never, after [`Prepared::new`]).
    #[must_use]
    pub fn is_empty(&self) -> bool {
        self.pairs.is_empty()
    }

    /// A deterministic random subset of `k` samples (all of them when `k >= len`).
    #[must_use]
    pub fn subsample(&self, k: usize, seed: u64) -> Prepared {
        if k >= self.len() {
            return self.clone();
        }
        let mut idx: Vec<usize> = (0..self.len()).collect();
        let mut rng = crate::geometry::SplitMix64::new(seed);
        for i in 0..k {
            let j = i + (rng.next_u64() % (self.len() - i) as u64) as usize;
            idx.swap(i, j);
        }
        let mut idx = idx[..k].to_vec();
        idx.sort_unstable();
        let pick = |v: &Vec<_>| idx.iter().map(|&i| v[i]).collect::<Vec<_>>();
        let mut p = Prepared {
            pairs: idx.iter().map(|&i| self.pairs[i]).collect(),
            y: pick(&self.y),
            w: idx.iter().map(|&i| self.w[i]).collect(),
            cos_i: idx.iter().map(|&i| self.cos_i[i]).collect(),
            scale: Vec::new(),
            ..self.clone_header()
        };
        p.wsum = p.w.iter().sum();
        p.compute_scales();
        p
    }

    fn clone_header(&self) -> Prepared {
        Prepared {
            pairs: Vec::new(),
            y: Vec::new(),
            w: Vec::new(),
            cos_i: Vec::new(),
            scale: Vec::new(),
            loss: self.loss,
            channel_weights: self.channel_weights,
            wsum: 0.0,
            dropped_invalid: self.dropped_invalid,
            dropped_horizon: self.dropped_horizon,
            dropped_cutoff: self.dropped_cutoff,
        }
    }
}

/// Bad content of a sample set at `location`: a file error when the set came from a file,
/// otherwise a data error.
fn data_error(set: &SampleSet, location: &str, message: String) -> Error {
    match &set.provenance.file {
        Some(path) => Error::format(path, location, message),
        None => Error::data(location, message),
    }
}

/// An RGB value for a message: `[1e308, 0.5, 0.5]` (shortest round-trip form, so a huge
/// value does not print as 300 digits).
fn show_rgb(v: Rgb) -> String {
    format!("[{:?}, {:?}, {:?}]", v.x, v.y, v.z)
}

/// Bad sample `i` of a sample set.
fn bad_sample(set: &SampleSet, i: usize, message: String) -> Error {
    let location = match &set.provenance.file {
        Some(_) => format!("sample {i}"),
        None => format!("samples[{i}]"),
    };
    data_error(set, &location, message)
}

/// One searched slot of the flat parameter vector and its transform.
#[derive(Clone, Copy, Debug)]
pub struct FreeSlot {
    pub slot: usize,
    pub lo: f64,
    pub hi: f64,
    pub scale: Scale,
}

impl FreeSlot {
    /// Natural value of an unconstrained coordinate.
    #[must_use]
    pub fn to_natural(&self, z: f64) -> f64 {
        let s = 1.0 / (1.0 + (-z).exp());
        let x = match self.scale {
            Scale::Linear => self.lo + (self.hi - self.lo) * s,
            Scale::Log => (self.lo.ln() + (self.hi.ln() - self.lo.ln()) * s).exp(),
        };
        x.clamp(self.lo, self.hi)
    }

    /// Unconstrained coordinate of a natural value (pulled a hair inside the range).
    #[must_use]
    pub fn to_unconstrained(&self, x: f64) -> f64 {
        self.logit_within(x, 1e-9)
    }

    /// Unconstrained coordinate of a starting value, at least `START_INSIDE` of the range
    /// inside either bound. The logistic map's slope at the fraction `t` of the range is
    /// `t (1 − t)`: a start on a bound (held 1e-9 inside by `to_unconstrained`) cannot move,
    /// and Levenberg-Marquardt then found no decreasing step for the other parameters either
    /// (lafortune's defaults `cxy = −1`, `cz = 1` froze its exponent at 20 on sharp MERL
    /// metals: loss 6233 against 470 from 0.5 % inside).
    #[must_use]
    pub fn to_unconstrained_start(&self, x: f64) -> f64 {
        self.logit_within(x, START_INSIDE)
    }

    fn logit_within(&self, x: f64, margin: f64) -> f64 {
        let t = match self.scale {
            Scale::Linear => (x - self.lo) / (self.hi - self.lo),
            Scale::Log => (x.ln() - self.lo.ln()) / (self.hi.ln() - self.lo.ln()),
        };
        let t = if t.is_finite() {
            t.clamp(margin, 1.0 - margin)
        } else {
            0.5
        };
        (t / (1.0 - t)).ln()
    }

    /// Natural value at a point `u ∈ [0, 1]` of the range on its own scale (for starts).
    #[must_use]
    pub fn at_fraction(&self, u: f64) -> f64 {
        match self.scale {
            Scale::Linear => self.lo + (self.hi - self.lo) * u,
            Scale::Log => (self.lo.ln() + (self.hi.ln() - self.lo.ln()) * u).exp(),
        }
    }
}

/// The albedos solved per channel: `x[c] = [kd_c, ks_c]`.
pub type Linear = [[f64; 2]; 3];

/// The variable-projection objective over one prepared data set.
pub struct Problem<'a> {
    pub template: Box<dyn Brdf>,
    pub free: Vec<FreeSlot>,
    pub data: &'a Prepared,
    /// Offsets of kd and ks in the flat vector, when they are solved linearly.
    kd_slot: Option<usize>,
    ks_slot: Option<usize>,
    kd_max: f64,
    ks_max: f64,
    varpro: bool,
    evals: AtomicU64,
    /// Per sample `(diffuse, lobe, offset)` of [`Brdf::affine_basis`].
    basis: Mutex<Vec<(Rgb, Rgb, Rgb)>>,
}

impl<'a> Problem<'a> {
    /// Sets up the search for `model` (its current parameters are the template) on `data`.
    pub fn new(model: &dyn Brdf, data: &'a Prepared) -> Problem<'a> {
        let specs = model.param_specs();
        let probe = data.pairs[0];
        let varpro = model.affine_basis(probe[0], probe[1]).is_some();
        let (mut kd_slot, mut ks_slot) = (None, None);
        let (mut kd_max, mut ks_max) = (0.0, 0.0);
        let mut free = Vec::new();
        let mut offset = 0;
        for s in &specs {
            if varpro && s.linear && s.kind == ParamKind::Rgb {
                // `ks` scales the lobe; the other linear colour (`kd`, glTF's `base_color`)
                // the diffuse column of the basis.
                if s.name == "ks" {
                    ks_slot = Some(offset);
                    ks_max = s.max;
                } else {
                    kd_slot = Some(offset);
                    kd_max = s.max;
                }
            } else {
                for k in 0..s.width() {
                    free.push(FreeSlot {
                        slot: offset + k,
                        lo: s.min,
                        hi: s.max,
                        scale: s.scale,
                    });
                }
            }
            offset += s.width();
        }
        Problem {
            template: model.clone_box(),
            free,
            data,
            kd_slot,
            ks_slot,
            kd_max,
            ks_max,
            varpro,
            evals: AtomicU64::new(0),
            basis: Mutex::new(Vec::new()),
        }
    }

    /// Holds the named parameters at the template's values (they leave the search).
    #[must_use]
    pub fn with_fixed(mut self, names: &[String]) -> Self {
        if names.is_empty() {
            return self;
        }
        let specs = self.template.param_specs();
        let mut held = Vec::new();
        let mut offset = 0;
        for s in &specs {
            if names.iter().any(|n| n == s.name) {
                held.extend(offset..offset + s.width());
            }
            offset += s.width();
        }
        self.free.retain(|f| !held.contains(&f.slot));
        self
    }

    /// Loss evaluations so far.
    pub fn evals(&self) -> u64 {
        self.evals.load(Ordering::Relaxed)
    }

    /// The model with the free parameters at `z` (albedos not yet solved).
    pub fn model_at(&self, z: &[f64]) -> Result<Box<dyn Brdf>> {
        let mut m = self.template.clone_box();
        let mut p = m.params();
        for (f, &zi) in self.free.iter().zip(z) {
            p[f.slot] = f.to_natural(zi);
        }
        m.set_params(&p)?;
        Ok(m)
    }

    /// The unconstrained coordinates of the template's current parameters, the first start
    /// (`START_INSIDE` of the range inside a bound at least).
    pub fn z_of_template(&self) -> Vec<f64> {
        let p = self.template.params();
        self.free
            .iter()
            .map(|f| f.to_unconstrained_start(p[f.slot]))
            .collect()
    }

    /// Fills the basis buffer `(d_i, s_i)` for `model` and returns the per-channel Gram sums
    /// of the linear residual.
    fn basis_pass(&self, model: &dyn Brdf, keep: bool) -> [Gram; 3] {
        let d = self.data;
        let cw = d.channel_weights;
        thread_local! {
            /// The basis of one chunk when it is not kept.
            static SCRATCH: std::cell::RefCell<Vec<(Rgb, Rgb, Rgb)>> =
                const { std::cell::RefCell::new(Vec::new()) };
        }
        let zero = (Rgb::ZERO, Rgb::ZERO, Rgb::ZERO);
        let grams = |range: std::ops::Range<usize>, buf: Option<&mut [(Rgb, Rgb, Rgb)]>| {
            let mut g = [Gram::default(); 3];
            SCRATCH.with(|scratch| {
                let mut scratch = scratch.borrow_mut();
                let b: &mut [(Rgb, Rgb, Rgb)] = match buf {
                    Some(b) => b,
                    None => {
                        scratch.resize(range.len(), zero);
                        &mut scratch[..]
                    }
                };
                // The whole chunk on the vector path where the model has one (no rayon inside,
                // so the scratch borrow cannot be re-entered), else per pair below.
                let batched = model.affine_basis_batch(&d.pairs[range.clone()], b);
                for (k, i) in range.enumerate() {
                    let (bd, bs, off) = if batched {
                        b[k]
                    } else {
                        let [wi, wo] = d.pairs[i];
                        let v = model.affine_basis(wi, wo).unwrap_or(zero);
                        b[k] = v;
                        v
                    };
                    let a = match d.loss {
                        Loss::Log => {
                            // First-order linearization of ln(1 + f c) at the data.
                            let c = d.cos_i[i];
                            Rgb::splat(c) / (Rgb::ONE + d.y[i] * c)
                        }
                        _ => d.scale[i],
                    };
                    for ch in 0..3 {
                        let w = d.w[i] * cw[ch] * a[ch] * a[ch];
                        // The offset moves to the data side: kd·d + ks·s ≈ y − offset.
                        g[ch].add(w, bd[ch], bs[ch], d.y[i][ch] - off[ch]);
                    }
                }
            });
            g
        };
        let merge =
            |a: [Gram; 3], b: [Gram; 3]| [a[0].merge(b[0]), a[1].merge(b[1]), a[2].merge(b[2])];
        const CHUNK: usize = 8192;
        let n = d.len();
        if keep {
            let mut buf = self.basis.lock().unwrap_or_else(|e| e.into_inner());
            buf.resize(n, (Rgb::ZERO, Rgb::ZERO, Rgb::ZERO));
            buf.par_chunks_mut(CHUNK)
                .enumerate()
                .map(|(c, b)| grams(c * CHUNK..(c * CHUNK + b.len()), Some(b)))
                .reduce(|| [Gram::default(); 3], merge)
        } else {
            (0..n.div_ceil(CHUNK))
                .into_par_iter()
                .map(|c| grams(c * CHUNK..((c + 1) * CHUNK).min(n), None))
                .reduce(|| [Gram::default(); 3], merge)
        }
    }

    fn solve_linear(&self, grams: &[Gram; 3]) -> Linear {
        let use_ = [self.kd_slot.is_some(), self.ks_slot.is_some()];
        let hi = [self.kd_max, self.ks_max];
        [
            solve_box(&grams[0], hi, use_),
            solve_box(&grams[1], hi, use_),
            solve_box(&grams[2], hi, use_),
        ]
    }

    /// Projected Gauss-Newton steps of the albedos on the true log loss (basis buffer filled).
    fn refine_log(&self, x: &mut Linear) {
        let d = self.data;
        let buf = self.basis.lock().unwrap_or_else(|e| e.into_inner());
        let use_ = [self.kd_slot.is_some(), self.ks_slot.is_some()];
        let hi = [self.kd_max, self.ks_max];
        for _ in 0..3 {
            let xs = *x;
            let grams = buf
                .par_iter()
                .enumerate()
                .with_min_len(8192)
                .fold(
                    || [Gram::default(); 3],
                    |mut g, (i, &(bd, bs, off))| {
                        let c = d.cos_i[i];
                        for ch in 0..3 {
                            let f = xs[ch][0] * bd[ch] + xs[ch][1] * bs[ch] + off[ch];
                            let r0 = (f * c).ln_1p() - (d.y[i][ch] * c).ln_1p();
                            let j = c / (1.0 + f * c);
                            let (jd, js) = (bd[ch] * j, bs[ch] * j);
                            let target = jd * xs[ch][0] + js * xs[ch][1] - r0;
                            g[ch].add(d.w[i] * d.channel_weights[ch], jd, js, target);
                        }
                        g
                    },
                )
                .reduce(
                    || [Gram::default(); 3],
                    |a, b| [a[0].merge(b[0]), a[1].merge(b[1]), a[2].merge(b[2])],
                );
            for ch in 0..3 {
                x[ch] = solve_box(&grams[ch], hi, use_);
            }
        }
    }

    /// The full parameter vector for shape `z` with the albedos solved, and the loss.
    pub fn solve(&self, z: &[f64]) -> Result<(Vec<f64>, f64)> {
        self.solve_inner(z, self.data.loss == Loss::Log)
    }

    /// As [`Problem::solve`]; `keep` leaves the basis of every sample in the buffer.
    fn solve_inner(&self, z: &[f64], keep: bool) -> Result<(Vec<f64>, f64)> {
        self.evals.fetch_add(1, Ordering::Relaxed);
        let model = self.model_at(z)?;
        let mut p = model.params();
        if !self.varpro {
            let loss = self.direct_loss(model.as_ref());
            return Ok((p, loss));
        }
        let grams = self.basis_pass(model.as_ref(), keep);
        let mut x = self.solve_linear(&grams);
        let loss = if self.data.loss == Loss::Log {
            self.refine_log(&mut x);
            self.log_loss_from_basis(&x)
        } else {
            // The Gram objective is exactly the weighted sum of squared linear residuals.
            (grams[0].objective(x[0]) + grams[1].objective(x[1]) + grams[2].objective(x[2]))
                / self.data.wsum
        };
        for (ch, xc) in x.iter().enumerate() {
            if let Some(o) = self.kd_slot {
                p[o + ch] = xc[0];
            }
            if let Some(o) = self.ks_slot {
                p[o + ch] = xc[1];
            }
        }
        Ok((p, loss))
    }

    fn log_loss_from_basis(&self, x: &Linear) -> f64 {
        let d = self.data;
        let buf = self.basis.lock().unwrap_or_else(|e| e.into_inner());
        let sum: f64 = buf
            .par_iter()
            .enumerate()
            .with_min_len(8192)
            .map(|(i, &(bd, bs, off))| {
                let c = d.cos_i[i];
                let mut s = 0.0;
                for ch in 0..3 {
                    let f = x[ch][0] * bd[ch] + x[ch][1] * bs[ch] + off[ch];
                    let r = (f * c).ln_1p() - (d.y[i][ch] * c).ln_1p();
                    s += d.channel_weights[ch] * r * r;
                }
                d.w[i] * s
            })
            .sum();
        sum / d.wsum
    }

    /// The loss of a complete model, evaluated directly (no projection).
    #[must_use]
    pub fn direct_loss(&self, model: &dyn Brdf) -> f64 {
        let d = self.data;
        let sum: f64 = (0..d.len())
            .into_par_iter()
            .with_min_len(8192)
            .map(|i| {
                let r = residual(d, i, model.eval(d.pairs[i][0], d.pairs[i][1]));
                d.w[i] * (r * r * d.channel_weights).element_sum()
            })
            .sum();
        sum / d.wsum
    }

    /// The loss at `z` (what the solvers minimize). Non-finite values become +∞ so a solver
    /// steps back instead of carrying NaN forward.
    pub fn loss(&self, z: &[f64]) -> f64 {
        match self.solve(z) {
            Ok((_, l)) if l.is_finite() => l,
            _ => f64::INFINITY,
        }
    }

    /// The scaled residual vector at `z` (length 3N, `Σ r² = loss`), for Levenberg-Marquardt.
    /// With projection the model is evaluated once per sample (its basis is kept and reused).
    pub fn residuals(&self, z: &[f64], out: &mut Vec<f64>) -> Result<f64> {
        let (p, _) = self.solve_inner(z, true)?;
        let d = self.data;
        out.resize(3 * d.len(), 0.0);
        let norm = 1.0 / d.wsum;
        let scale = |i: usize, r: Rgb, r3: &mut [f64]| {
            for ch in 0..3 {
                r3[ch] = r[ch] * (d.w[i] * d.channel_weights[ch] * norm).sqrt();
            }
        };
        const CHUNK: usize = 4096;
        if self.varpro {
            let buf = self.basis.lock().unwrap_or_else(|e| e.into_inner());
            let kd = self
                .kd_slot
                .map_or(Rgb::ZERO, |o| Rgb::new(p[o], p[o + 1], p[o + 2]));
            let ks = self
                .ks_slot
                .map_or(Rgb::ZERO, |o| Rgb::new(p[o], p[o + 1], p[o + 2]));
            out.par_chunks_mut(3 * CHUNK)
                .enumerate()
                .for_each(|(c, o)| {
                    for (k, r3) in o.chunks_mut(3).enumerate() {
                        let i = c * CHUNK + k;
                        let (bd, bs, off) = buf[i];
                        scale(i, residual(d, i, kd * bd + ks * bs + off), r3);
                    }
                });
        } else {
            let mut model = self.template.clone_box();
            model.set_params(&p)?;
            out.par_chunks_mut(3 * CHUNK)
                .enumerate()
                .for_each(|(c, o)| {
                    for (k, r3) in o.chunks_mut(3).enumerate() {
                        let i = c * CHUNK + k;
                        let [wi, wo] = d.pairs[i];
                        scale(i, residual(d, i, model.eval(wi, wo)), r3);
                    }
                });
        }
        Ok(out.par_iter().map(|r| r * r).sum())
    }
}

/// The unscaled residual of sample `i` for a model value `f`.
#[inline]
#[must_use]
pub fn residual(d: &Prepared, i: usize, f: Rgb) -> Rgb {
    match d.loss {
        Loss::Log => {
            let c = d.cos_i[i];
            let ln1p = |v: Rgb| Rgb::new(v.x.ln_1p(), v.y.ln_1p(), v.z.ln_1p());
            ln1p(f * c) - ln1p(d.y[i] * c)
        }
        _ => (f - d.y[i]) * d.scale[i],
    }
}
