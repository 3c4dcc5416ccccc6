//! Synthetic measurements: a [`SampleSet`] drawn from any [`Brdf`] on a measurement
//! pattern, with optional multiplicative Gaussian noise, reproducible from a seed.
//!
//! | pattern | directions |
//! |---|---|
//! | `merl` | every MERL bin centre above the horizon (docs/data-formats.md §1), ≈1.1 M pairs; `count` keeps a seeded random subset |
//! | `cornell` | the exact direction layout of the Cornell PCG files (docs/data-formats.md §3): θi = 10°…80°, φi = 0, ten θs rings, ring k with φs = −180° + j·45°/k, 1439 pairs |
//! | `uniform` | `count` pairs (default 10 000), each direction uniform on the hemisphere |
//! | `inplane` | θi on `count` (default 9) steps in [0°, 80°] × θo on 2·count+1 steps in [−80°, 80°] in the plane of incidence (θo < 0 means φo = φi + 180°, the mirror side) |
//!
//! The Cornell layout: the ten θs values are 0, 8.11, 16.26, 24.495, 32.86, 41.41, 50.21,
//! 59.34, 68.9 and 79.05° (the files' radians); ring `k ≥ 1` has the 4k+1 azimuths of the
//! half plane φs ∈ [−180°, 0°] (−180° written as +180°). The files leave out a few points
//! near the retro direction of each θi (81 of the full 1520); which ones is recorded per
//! (θi, ring) in a bit mask taken from the files (all four files share one layout).
//!
//! Noise: each channel is multiplied by `max(0, 1 + noise·z)` with `z` standard normal from
//! [`SplitMix64`] and Box–Muller, so noise is relative and values stay non-negative.

use super::echo;
use super::merl::{bin_centre_directions, split_index, N};
use super::{Provenance, SampleSet, DEFAULT_MAX_SAMPLES};
use crate::error::{Error, Result};
use crate::geometry::{spherical_direction, SplitMix64};
use crate::model::Brdf;
use crate::Rgb;
use glam::DVec3;
use std::f64::consts::TAU;

/// A measurement pattern.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub enum Pattern {
    Merl,
    Cornell,
    Uniform,
    InPlane,
}

impl Pattern {
    /// The names the CLI accepts.
    pub const NAMES: [&'static str; 4] = ["merl", "cornell", "uniform", "inplane"];

    /// Parses a pattern name.
    pub fn parse(name: &str) -> Result<Self> {
        match name {
            "merl" => Ok(Pattern::Merl),
            "cornell" => Ok(Pattern::Cornell),
            "uniform" => Ok(Pattern::Uniform),
            "inplane" | "in-plane" => Ok(Pattern::InPlane),
            _ => Err(Error::argument(
                "pattern",
                format!(
                    "unknown pattern '{}'; expected one of: {}",
                    echo(name),
                    Self::NAMES.join(", ")
                ),
            )),
        }
    }

    /// The pattern's name.
    #[must_use]
    pub fn name(self) -> &'static str {
        match self {
            Pattern::Merl => "merl",
            Pattern::Cornell => "cornell",
            Pattern::Uniform => "uniform",
            Pattern::InPlane => "inplane",
        }
    }
}

/// How to synthesise a measurement.
#[derive(Clone, Debug, PartialEq)]
pub struct SynthOptions {
    pub pattern: Pattern,
    /// Pattern size (see the module table); `None` for the pattern's default.
    pub count: Option<usize>,
    /// Relative noise standard deviation (0 for none).
    pub noise: f64,
    pub seed: u64,
    /// The most samples the pattern may make ([`DEFAULT_MAX_SAMPLES`] by default); checked
    /// from the pattern's size before anything is allocated.
    pub max_samples: u64,
}

impl Default for SynthOptions {
    fn default() -> Self {
        SynthOptions {
            pattern: Pattern::Uniform,
            count: None,
            noise: 0.0,
            seed: 1,
            max_samples: DEFAULT_MAX_SAMPLES,
        }
    }
}

/// Bin centres of the MERL grid above the horizon (what the `merl` pattern has at most).
pub const MERL_PAIRS: u64 = 1_096_216;
/// Pairs of the Cornell layout.
pub const CORNELL_PAIRS: u64 = 1439;

/// How many pairs a pattern makes with `count` (saturating at `u64::MAX`), known before
/// any is made.
#[must_use]
pub fn pattern_size(pattern: Pattern, count: Option<usize>) -> u64 {
    let count = count.map(|c| c as u64);
    match pattern {
        Pattern::Merl => count.map_or(MERL_PAIRS, |c| c.min(MERL_PAIRS)),
        Pattern::Cornell => count.map_or(CORNELL_PAIRS, |c| c.min(CORNELL_PAIRS)),
        Pattern::Uniform => count.unwrap_or(10_000),
        Pattern::InPlane => {
            let n = count.unwrap_or(9).max(2);
            n.saturating_mul(n.saturating_mul(2).saturating_add(1))
        }
    }
}

/// θs of the Cornell rings, radians, as written in the files.
const CORNELL_THETA_S: [f64; 10] = [
    0.0, 0.141539, 0.283794, 0.427512, 0.573513, 0.722734, 0.876298, 1.035612, 1.202528, 1.379634,
];

/// Bit `j` of `CORNELL_MASKS[θi index][ring]` is set when the file has the point
/// φs = −180° + j·45°/ring (j = 0 is written as +180°; ring 0 has the one point φs = 0).
const CORNELL_MASKS: [[u64; 10]; 8] = [
    [
        0x0,
        0x1,
        0x1f,
        0x3ff,
        0x1_ffff,
        0x1f_ffff,
        0x1ff_ffff,
        0x1fff_ffff,
        0x1_ffff_ffff,
        0x1f_ffff_ffff,
    ],
    [
        0x1,
        0x7,
        0x3f,
        0x3ff,
        0x3fff,
        0x1f_ffff,
        0x1ff_ffff,
        0x1fff_ffff,
        0x1_ffff_ffff,
        0x1f_ffff_ffff,
    ],
    [
        0x1,
        0x1f,
        0x7f,
        0x3ff,
        0x3fff,
        0x3_ffff,
        0x1ff_ffff,
        0x1fff_ffff,
        0x1_ffff_ffff,
        0x1f_ffff_ffff,
    ],
    [
        0x1,
        0x1f,
        0x1ff,
        0xfff,
        0x3fff,
        0x3_ffff,
        0x3f_ffff,
        0x1fff_ffff,
        0x1_ffff_ffff,
        0x1f_ffff_ffff,
    ],
    [
        0x1,
        0x1f,
        0x1ff,
        0x1fff,
        0x1_ffff,
        0x3_ffff,
        0x3f_ffff,
        0x3ff_ffff,
        0x1_ffff_ffff,
        0x1f_ffff_ffff,
    ],
    [
        0x1,
        0x1f,
        0x1ff,
        0x1fff,
        0x1_ffff,
        0x1f_ffff,
        0x3f_ffff,
        0x1ff_ffff,
        0x3fff_ffff,
        0x1f_ffff_ffff,
    ],
    [
        0x1,
        0x1f,
        0x1ff,
        0x1fff,
        0x1_ffff,
        0x1f_ffff,
        0x1ff_ffff,
        0x3ff_ffff,
        0x1fff_ffff,
        0x3_ffff_ffff,
    ],
    [
        0x1,
        0x1f,
        0x1ff,
        0x1fff,
        0x1_ffff,
        0x1f_ffff,
        0x1ff_ffff,
        0x1fff_ffff,
        0x3fff_ffff,
        0x1_ffff_fffd,
    ],
];

/// The Cornell direction pairs (1439), in (θi, ring, j) order.
#[must_use]
pub fn cornell_pairs() -> Vec<[DVec3; 2]> {
    let mut out = Vec::with_capacity(1439);
    for (ti, rings) in CORNELL_MASKS.iter().enumerate() {
        let theta_i = (10.0 * (ti + 1) as f64).to_radians();
        let wi = spherical_direction(theta_i, 0.0);
        for (k, &mask) in rings.iter().enumerate() {
            let points = if k == 0 { 1 } else { 4 * k + 1 };
            for j in 0..points {
                if mask >> j & 1 == 0 {
                    continue;
                }
                let phi_s = if k == 0 {
                    0.0
                } else if j == 0 {
                    180.0
                } else {
                    -180.0 + j as f64 * 45.0 / k as f64
                };
                out.push([
                    wi,
                    spherical_direction(CORNELL_THETA_S[k], phi_s.to_radians()),
                ]);
            }
        }
    }
    out
}

/// All MERL bin-centre pairs above the horizon.
#[must_use]
pub fn merl_pairs() -> Vec<[DVec3; 2]> {
    (0..N)
        .filter_map(|i| {
            let (a, b, c) = split_index(i);
            let (wi, wo) = bin_centre_directions(a, b, c);
            (wi.z > 0.0 && wo.z > 0.0).then_some([wi, wo])
        })
        .collect()
}

/// A standard normal number (Box–Muller; one of the pair is discarded for simplicity).
#[inline]
fn gaussian(rng: &mut SplitMix64) -> f64 {
    // 1 − u ∈ (0, 1] keeps the log finite.
    let u1 = 1.0 - rng.next_f64();
    let u2 = rng.next_f64();
    (-2.0 * u1.ln()).sqrt() * (TAU * u2).cos()
}

/// The direction pairs of a pattern (before evaluation).
pub fn pattern_pairs(opts: &SynthOptions) -> Result<Vec<[DVec3; 2]>> {
    let mut rng = SplitMix64::new(opts.seed);
    if opts.count == Some(0) {
        return Err(Error::argument("count", "must be at least 1"));
    }
    Error::check_limit(
        &format!("samples of the {} pattern", opts.pattern.name()),
        pattern_size(opts.pattern, opts.count),
        opts.max_samples,
        "max_samples",
    )?;
    Ok(match opts.pattern {
        Pattern::Merl | Pattern::Cornell => {
            let mut all = if opts.pattern == Pattern::Merl {
                merl_pairs()
            } else {
                cornell_pairs()
            };
            if let Some(n) = opts.count.filter(|&n| n < all.len()) {
                // Partial Fisher–Yates: a seeded subset without repeats, then grid order.
                let mut idx: Vec<usize> = (0..all.len()).collect();
                for k in 0..n {
                    let r = k + (rng.next_u64() % (idx.len() - k) as u64) as usize;
                    idx.swap(k, r);
                }
                let mut keep = idx[..n].to_vec();
                keep.sort_unstable();
                all = keep.into_iter().map(|i| all[i]).collect();
            }
            all
        }
        Pattern::Uniform => (0..opts.count.unwrap_or(10_000))
            .map(|_| [rng.next_hemisphere(), rng.next_hemisphere()])
            .collect(),
        Pattern::InPlane => {
            let n = opts.count.unwrap_or(9).max(2);
            let max = 80f64.to_radians();
            let mut out = Vec::with_capacity(n * (2 * n + 1));
            for a in 0..n {
                let theta_i = max * a as f64 / (n - 1) as f64;
                let wi = spherical_direction(theta_i, 0.0);
                for b in 0..=2 * n {
                    let s = -max + 2.0 * max * b as f64 / (2 * n) as f64;
                    // Signed θo: negative on the mirror side (φo = 180°).
                    let wo = spherical_direction(
                        s.abs(),
                        if s < 0.0 { std::f64::consts::PI } else { 0.0 },
                    );
                    out.push([wi, wo]);
                }
            }
            out
        }
    })
}

/// Evaluates `brdf` on a pattern and adds noise.
pub fn synthesize(brdf: &dyn Brdf, opts: &SynthOptions) -> Result<SampleSet> {
    if !opts.noise.is_finite() || opts.noise < 0.0 {
        return Err(Error::argument(
            "noise",
            format!("{} must be finite and ≥ 0", opts.noise),
        ));
    }
    let pairs = pattern_pairs(opts)?;
    let mut values = vec![Rgb::ZERO; pairs.len()];
    brdf.eval_batch(&pairs, &mut values);
    if opts.noise > 0.0 {
        // A generator separate from the pattern's, so noise does not change the directions.
        let mut rng = SplitMix64::new(opts.seed ^ 0x6E6F_6973_6500_0000);
        for v in &mut values {
            for c in 0..3 {
                v[c] *= (1.0 + opts.noise * gaussian(&mut rng)).max(0.0);
            }
        }
    }
    let info = brdf.info();
    let model = match info.variant {
        Some(v) => format!("{} ({v})", info.name),
        None => info.name.to_string(),
    };
    let params: Vec<String> = brdf.params().iter().map(|p| format!("{p}")).collect();
    Ok(SampleSet {
        pairs,
        values,
        weights: None,
        spectral: None,
        provenance: Provenance {
            file: None,
            format: "synthetic".into(),
            colour: None,
            isotropic: false,
            notes: vec![format!(
                "synthetic: model {model}, params [{}], pattern {}, noise {}, seed {}",
                params.join(", "),
                opts.pattern.name(),
                opts.noise,
                opts.seed
            )],
        },
    })
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::model::lambert::Lambert;
    use crate::model::Model;

    #[test]
    fn cornell_layout_matches_data_md() {
        let pairs = cornell_pairs();
        assert_eq!(pairs.len(), 1439);
        let mut per_theta = [0usize; 8];
        let (mut neg, mut pos, mut zero) = (0, 0, 0);
        for [wi, wo] in &pairs {
            let ti = (wi.z.acos().to_degrees() / 10.0).round() as usize - 1;
            per_theta[ti] += 1;
            let phi = wo.y.atan2(wo.x);
            let on_axis = wo.y.abs() < 1e-12;
            if on_axis && wo.x >= 0.0 {
                zero += 1;
            } else if on_axis || phi > 0.0 {
                pos += 1;
            } else {
                neg += 1;
            }
        }
        assert_eq!(per_theta, [178, 179, 179, 180, 181, 180, 180, 182]);
        assert_eq!((neg, pos, zero), (1314, 72, 53));
    }

    #[test]
    fn patterns_are_seeded_and_noise_is_relative() {
        let m = Model::new(Lambert);
        let opts = SynthOptions {
            pattern: Pattern::Uniform,
            count: Some(500),
            noise: 0.1,
            seed: 42,
            ..SynthOptions::default()
        };
        let a = synthesize(&m, &opts).unwrap();
        let b = synthesize(&m, &opts).unwrap();
        assert_eq!(a, b);
        assert_eq!(a.len(), 500);
        let c = synthesize(
            &m,
            &SynthOptions {
                seed: 43,
                ..opts.clone()
            },
        )
        .unwrap();
        assert_ne!(a.pairs, c.pairs);
        // Relative noise 0.1 on kd/π: sample mean and deviation of the ratio.
        let ratios: Vec<f64> = a
            .values
            .iter()
            .map(|v| v.x * std::f64::consts::PI)
            .collect();
        let mean = ratios.iter().sum::<f64>() / 500.0;
        let sd = (ratios.iter().map(|r| (r - mean).powi(2)).sum::<f64>() / 499.0).sqrt();
        assert!((mean - 1.0).abs() < 0.02, "{mean}");
        assert!((sd - 0.1).abs() < 0.015, "{sd}");
        let clean = synthesize(&m, &SynthOptions { noise: 0.0, ..opts }).unwrap();
        assert!(clean
            .values
            .iter()
            .all(|v| (v.x - std::f64::consts::FRAC_1_PI).abs() < 1e-15));
    }

    #[test]
    fn pattern_sizes_are_known_and_limited_before_allocating() {
        assert_eq!(merl_pairs().len() as u64, MERL_PAIRS);
        assert_eq!(cornell_pairs().len() as u64, CORNELL_PAIRS);
        for (pattern, count) in [
            (Pattern::Uniform, Some(17)),
            (Pattern::InPlane, Some(6)),
            (Pattern::InPlane, None),
            (Pattern::Cornell, Some(10)),
        ] {
            let opts = SynthOptions {
                pattern,
                count,
                ..SynthOptions::default()
            };
            assert_eq!(
                pattern_pairs(&opts).unwrap().len() as u64,
                pattern_size(pattern, count)
            );
        }
        let m = Model::new(Lambert);
        let t = std::time::Instant::now();
        for (pattern, count) in [
            (Pattern::Uniform, 100_000_000_000usize),
            (Pattern::InPlane, 100_000),
            (Pattern::InPlane, usize::MAX),
        ] {
            let e = synthesize(
                &m,
                &SynthOptions {
                    pattern,
                    count: Some(count),
                    ..SynthOptions::default()
                },
            )
            .unwrap_err();
            assert_eq!(e.kind(), crate::error::ErrorKind::Limit, "{e}");
            assert!(e.to_string().contains("max_samples"), "{e}");
        }
        assert!(t.elapsed().as_secs_f64() < 1.0);
        let small = SynthOptions {
            pattern: Pattern::Uniform,
            count: Some(11),
            max_samples: 10,
            ..SynthOptions::default()
        };
        assert!(synthesize(&m, &small).is_err());
        assert_eq!(
            synthesize(
                &m,
                &SynthOptions {
                    max_samples: 11,
                    ..small
                }
            )
            .unwrap()
            .len(),
            11
        );
    }

    #[test]
    fn inplane_and_subsets() {
        let pairs = pattern_pairs(&SynthOptions {
            pattern: Pattern::InPlane,
            count: Some(5),
            ..SynthOptions::default()
        })
        .unwrap();
        assert_eq!(pairs.len(), 5 * 11);
        assert!(pairs
            .iter()
            .all(|[wi, wo]| wi.y.abs() < 1e-15 && wo.y.abs() < 1e-15));
        let sub = pattern_pairs(&SynthOptions {
            pattern: Pattern::Cornell,
            count: Some(100),
            ..SynthOptions::default()
        })
        .unwrap();
        assert_eq!(sub.len(), 100);
        let all = cornell_pairs();
        assert!(sub.iter().all(|p| all.contains(p)));
        assert!(Pattern::parse("spiral")
            .unwrap_err()
            .to_string()
            .contains("uniform"));
        assert!(pattern_pairs(&SynthOptions {
            count: Some(0),
            ..SynthOptions::default()
        })
        .is_err());
    }
}
