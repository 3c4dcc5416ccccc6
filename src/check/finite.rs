//! Finiteness at the hard cases: `f_r`, the pdf and the sampler must stay finite and
//! non-negative at `cos θ = 0`, the subnormals `5e-324` (the smallest positive double) and
//! `1e-310`, `1e-300`, `1e-16`, `1e-12`, `1e-8`, `1e-6`, `1e-3`, up to exactly 1 and
//! `1 + ε`, a hair below the horizon, `wi = wo`, `wo = mirror(wi)`, `wi + wo ≈ 0`, `h = n`
//! exactly, directions exactly along `x` and `y`, at the ends of every parameter range and
//! for every combination of the discrete choices; zero below the horizon; and `eval_batch`
//! equal to `eval` over the same pairs: to the bit, or on the vector path (a model with a
//! lane form) within [`crate::simd::allowed_ulps`].

use super::{CheckSettings, Point};
use crate::geometry::{mirror, SplitMix64};
use glam::{DVec2, DVec3};
use rayon::prelude::*;

/// What the scan found.
#[derive(Clone, Debug, Default)]
pub struct FiniteReport {
    pub nonfinite: usize,
    pub negative: usize,
    pub horizon: usize,
    pub pdf_mismatch: usize,
    /// Pairs where `eval_batch` differs from `eval`: bit for bit (NaN equals NaN), or by more
    /// than [`crate::simd::allowed_ulps`] on the vector path.
    pub batch_mismatch: usize,
    /// The first offending case, described.
    pub first: String,
}

impl FiniteReport {
    fn merge(mut self, o: FiniteReport) -> FiniteReport {
        if self.first.is_empty() {
            self.first = o.first;
        }
        self.nonfinite += o.nonfinite;
        self.negative += o.negative;
        self.horizon += o.horizon;
        self.pdf_mismatch += o.pdf_mismatch;
        self.batch_mismatch += o.batch_mismatch;
        self
    }

    fn note(&mut self, what: impl FnOnce() -> String) {
        if self.first.is_empty() {
            self.first = what();
        }
    }
}

/// A direction with `cos θ = c` at azimuth `(cx, cy)` (a unit 2-vector), built so that the
/// x/y part is exact where it can be (`sin θ` from `√(1 − c²)`, clamped).
fn dir(c: f64, cx: f64, cy: f64) -> DVec3 {
    let s = (1.0 - c * c).max(0.0).sqrt();
    DVec3::new(s * cx, s * cy, c)
}

/// The hard-case directions: every listed `cos θ` at azimuths exactly along ±x, ±y and in
/// between, the pole, a direction rounded to `z = 1 + ε`, and a hair below the horizon.
#[must_use]
pub fn hard_directions() -> Vec<DVec3> {
    // 5e-324 is the smallest positive double; 1e-310 is subnormal too. Below 1e-150 a
    // product of two cosines underflows, below 2.2e-308 one alone is subnormal.
    let cosines = [
        0.0, 5e-324, 1e-310, 1e-300, 1e-16, 1e-12, 1e-8, 1e-6, 1e-3, 0.2, 0.5, 0.8, 0.999_999, 1.0,
    ];
    let s = std::f64::consts::FRAC_1_SQRT_2;
    let azimuths = [
        (1.0, 0.0),
        (0.0, 1.0),
        (-1.0, 0.0),
        (0.0, -1.0),
        (s, s),
        (0.6, -0.8),
    ];
    let mut v = Vec::new();
    for &c in &cosines {
        for &(cx, cy) in &azimuths {
            v.push(dir(c, cx, cy));
        }
    }
    // 1 + 1e-16 rounds to 1 in f64; the nearest value above 1 is what a normalization
    // rounding error produces.
    v.push(DVec3::new(0.0, 0.0, 1.0 + f64::EPSILON));
    v.push(DVec3::new(1e-9, 0.0, 1.0 + f64::EPSILON));
    // A hair below the horizon.
    v.push(dir(-1e-12, 1.0, 0.0));
    v.push(dir(-1e-6, 0.0, 1.0));
    v
}

/// Hard-case pairs: every pair of hard directions, plus for each direction `wi = wo`,
/// `wo = mirror(wi)` (h = n exactly) and `wo ≈ −wi` mirrored into the upper hemisphere
/// (opposite grazing, `wi + wo ≈ 0`).
#[must_use]
pub fn hard_pairs() -> Vec<[DVec3; 2]> {
    let dirs = hard_directions();
    let mut pairs = Vec::with_capacity(dirs.len() * dirs.len() + 3 * dirs.len() + 4);
    for &a in &dirs {
        for &b in &dirs {
            pairs.push([a, b]);
        }
        pairs.push([a, mirror(a)]);
        pairs.push([mirror(a), a]);
        pairs.push([a, DVec3::new(-a.x, -a.y, a.z.abs())]);
    }
    // Exactly representable h = n pairs (0.6² + 0.8² = 1 in binary to the last bit).
    pairs.push([DVec3::new(0.6, 0.0, 0.8), DVec3::new(-0.6, 0.0, 0.8)]);
    pairs.push([DVec3::new(0.0, 0.6, 0.8), DVec3::new(0.0, -0.6, 0.8)]);
    // Opposite grazing: wi + wo = (0, 0, 2e-12).
    pairs.push([DVec3::new(1.0, 0.0, 1e-12), DVec3::new(-1.0, 0.0, 1e-12)]);
    pairs.push([DVec3::new(0.0, 1.0, 1e-12), DVec3::new(0.0, -1.0, 1e-12)]);
    pairs
}

/// The random numbers at which the sampler is probed: the corners and middle of the unit
/// square and the largest value below 1, with the lobe choice at both ends.
fn probe_randoms() -> Vec<(f64, DVec2)> {
    let below_one = 1.0 - f64::EPSILON / 2.0;
    let us = [0.0, 0.5, below_one, 1e-12];
    let mut v = Vec::new();
    for &uc in &[0.0, 0.5, below_one] {
        for &ux in &us {
            for &uy in &us {
                v.push((uc, DVec2::new(ux, uy)));
            }
        }
    }
    v
}

fn rgb_str(f: DVec3) -> String {
    format!("({:e}, {:e}, {:e})", f.x, f.y, f.z)
}

/// Scans one configured point over the given pairs.
fn scan_point(p: &Point, pairs: &[[DVec3; 2]], probes: &[(f64, DVec2)]) -> FiniteReport {
    let m = p.model.as_ref();
    let mut r = FiniteReport::default();
    let choices: String = m
        .choices()
        .iter()
        .map(|(k, v)| format!("{k}={v} "))
        .collect();
    let at = |wi: DVec3, wo: DVec3| format!("{choices}{:?} at wi = {wi}, wo = {wo}", p.shape);
    let mut batch = vec![DVec3::ZERO; pairs.len()];
    m.eval_batch(pairs, &mut batch);
    // The vector path (eval_batch of a model with a lane form) may differ from eval by the
    // ulps its exp, ln and pow allow (simd::allowed_ulps); anything else must be eval's bits.
    let vector = m.simd_path() && crate::simd::level() != crate::simd::Level::Scalar;
    let name = m.info().name;
    for (&[wi, wo], &b) in pairs.iter().zip(&batch) {
        let f = m.eval(wi, wo);
        let same = |b: f64, f: f64| {
            b.to_bits() == f.to_bits()
                || (b.is_nan() && f.is_nan())
                || (vector && crate::simd::ulps(b, f) <= crate::simd::allowed_ulps(name, f, wi, wo))
        };
        if !(same(b.x, f.x) && same(b.y, f.y) && same(b.z, f.z)) {
            r.batch_mismatch += 1;
            r.note(|| {
                format!(
                    "eval_batch {} ≠ eval {}, {}",
                    rgb_str(b),
                    rgb_str(f),
                    at(wi, wo)
                )
            });
        }
        let pdf = m.pdf(wi, wo);
        if !f.is_finite() || !pdf.is_finite() {
            r.nonfinite += 1;
            r.note(|| format!("f = {}, pdf = {pdf:e}, {}", rgb_str(f), at(wi, wo)));
        } else if f.min_element() < 0.0 || pdf < 0.0 {
            r.negative += 1;
            r.note(|| format!("f = {}, pdf = {pdf:e}, {}", rgb_str(f), at(wi, wo)));
        }
        if (wi.z <= 0.0 || wo.z <= 0.0) && (f != DVec3::ZERO || pdf != 0.0) {
            r.horizon += 1;
            r.note(|| format!("f = {} below the horizon, {}", rgb_str(f), at(wi, wo)));
        }
    }
    // The sampler at each distinct wo of the pairs.
    let mut wos: Vec<DVec3> = pairs.iter().map(|p| p[1]).collect();
    wos.sort_by(|a, b| {
        a.to_array()
            .partial_cmp(&b.to_array())
            .unwrap_or(std::cmp::Ordering::Equal)
    });
    wos.dedup();
    for wo in wos {
        for &(uc, u) in probes {
            let Some(s) = m.sample(wo, uc, u) else {
                continue;
            };
            if !s.wi.is_finite() || !s.pdf.is_finite() {
                r.nonfinite += 1;
                r.note(|| format!("sample wi = {}, pdf = {:e} for wo = {wo}", s.wi, s.pdf));
                continue;
            }
            if s.pdf < 0.0 {
                r.negative += 1;
                r.note(|| format!("sample pdf = {:e} for wo = {wo}", s.pdf));
            }
            if s.wi.z <= 0.0 || wo.z <= 0.0 {
                r.horizon += 1;
                r.note(|| format!("sample wi = {} below the horizon for wo = {wo}", s.wi));
            }
            if !sample_consistent(m, wo, s.wi, s.pdf) {
                r.pdf_mismatch += 1;
                r.note(|| format!("sample pdf {:e} ≠ pdf(wi = {}, wo = {wo})", s.pdf, s.wi));
            }
        }
    }
    r
}

/// `sample()` returned a unit `wi` and the pdf that `pdf(wi, wo)` gives (relative 1e-9).
#[inline]
pub fn sample_consistent(m: &dyn crate::Brdf, wo: DVec3, wi: DVec3, pdf: f64) -> bool {
    let q = m.pdf(wi, wo);
    (wi.length() - 1.0).abs() <= 1e-9 && (pdf - q).abs() <= 1e-9 * pdf.abs().max(q.abs())
}

/// Scans every point over the hard pairs and `settings.random_pairs` random pairs (a tenth
/// of them below the horizon on one side).
pub fn scan(points: &[Point], settings: &CheckSettings) -> FiniteReport {
    scan_with_choices(points, &[], settings)
}

/// [`scan`], and the points of `other_choices` (the model with its other discrete choices)
/// over the hard pairs alone, the sampler probed at their `wo`s. Random pairs there would
/// add 2000 sampler positions per point and multiply the check's time by the number of
/// choice combinations, for directions the default choices already cover.
pub fn scan_with_choices(
    points: &[Point],
    other_choices: &[Point],
    settings: &CheckSettings,
) -> FiniteReport {
    let hard = hard_pairs();
    let mut pairs = hard.clone();
    let mut rng = SplitMix64::new(settings.seed ^ 0xf1_417e);
    for k in 0..settings.random_pairs {
        let wi = rng.next_hemisphere();
        let mut wo = rng.next_hemisphere();
        if k % 10 == 0 {
            wo.z = -wo.z;
        }
        pairs.push([wi, wo]);
    }
    let probes = probe_randoms();
    points
        .par_iter()
        .map(|p| scan_point(p, &pairs, &probes))
        .chain(
            other_choices
                .par_iter()
                .map(|p| scan_point(p, &hard, &probes)),
        )
        .reduce(FiniteReport::default, FiniteReport::merge)
}
