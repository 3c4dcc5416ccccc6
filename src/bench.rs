//! Timing helpers behind `brdfkit bench`: batch-evaluation throughput on given or random
//! direction pairs, so that an outside implementation (Mitsuba 3, NumPy) can be timed on
//! exactly the same pairs in the same run.

use crate::error::{Error, Result};
use crate::geometry::SplitMix64;
use crate::simd::{self, Elem, PairsSoa, RgbSoa};
use crate::{Brdf, Rgb};
use glam::DVec3;
use serde::Serialize;
use std::path::Path;
use std::time::Instant;

/// The result of timing one model.
#[derive(Clone, Debug, Serialize)]
pub struct Timing {
    pub model: String,
    pub variant: String,
    pub evals: usize,
    pub repeats: usize,
    pub threads: usize,
    /// The batch function timed: `soa-<level>` (the vector path at that level; `soa-scalar`
    /// for a model without one) or `aos` ([`Brdf::eval_batch`] over `[wi, wo]` pairs).
    pub path: String,
    /// `f64` or `f32`.
    pub precision: &'static str,
    pub best_seconds: f64,
    pub median_seconds: f64,
    /// Evaluations per second of the best repeat (the least disturbed by other load).
    pub evals_per_second: f64,
    /// Sum of all channels of all results: lets a caller compare outputs cheaply.
    pub checksum: f64,
}

/// `n` pairs of directions drawn uniformly on the upper hemisphere.
#[must_use]
pub fn random_pairs(n: usize, seed: u64) -> Vec<[DVec3; 2]> {
    let mut rng = SplitMix64::new(seed);
    (0..n)
        .map(|_| [rng.next_hemisphere(), rng.next_hemisphere()])
        .collect()
}

/// Reads pairs from a raw little-endian f64 file: six numbers per pair,
/// `wi.x wi.y wi.z wo.x wo.y wo.z`.
pub fn read_pairs_f64(path: &Path) -> Result<Vec<[DVec3; 2]>> {
    let bytes = std::fs::read(path).map_err(|e| Error::io(path, e))?;
    if bytes.is_empty() || bytes.len() % 48 != 0 {
        return Err(Error::Format {
            path: path.to_path_buf(),
            location: format!("byte {}", bytes.len() - bytes.len() % 48),
            message: format!(
                "expected a non-empty multiple of 48 bytes (6 little-endian f64 per pair), got {} bytes",
                bytes.len()
            ),
        });
    }
    let f = |i: usize| {
        let mut b = [0u8; 8];
        b.copy_from_slice(&bytes[8 * i..8 * i + 8]);
        f64::from_le_bytes(b)
    };
    Ok((0..bytes.len() / 48)
        .map(|p| {
            let o = 6 * p;
            [
                DVec3::new(f(o), f(o + 1), f(o + 2)),
                DVec3::new(f(o + 3), f(o + 4), f(o + 5)),
            ]
        })
        .collect())
}

/// Times `repeats` runs of `run` (after one warm-up) over `n` pairs; `checksum` sums the
/// last output.
fn time_runs(
    model: &dyn Brdf,
    n: usize,
    repeats: usize,
    path: String,
    precision: &'static str,
    mut run: impl FnMut(),
    checksum: impl FnOnce() -> f64,
) -> Timing {
    run();
    let mut times: Vec<f64> = (0..repeats.max(1))
        .map(|_| {
            let t = Instant::now();
            run();
            t.elapsed().as_secs_f64()
        })
        .collect();
    times.sort_by(f64::total_cmp);
    let info = model.info();
    let best = times[0];
    Timing {
        model: info.name.to_string(),
        variant: info.variant.unwrap_or("default").to_string(),
        evals: n,
        repeats: times.len(),
        threads: rayon::current_num_threads(),
        path,
        precision,
        best_seconds: best,
        median_seconds: times[times.len() / 2],
        evals_per_second: n as f64 / best,
        checksum: checksum(),
    }
}

/// Times `repeats` batch evaluations of `model` over `pairs` with [`Brdf::eval_batch`]
/// (after one warm-up).
#[must_use]
pub fn time_batch(model: &dyn Brdf, pairs: &[[DVec3; 2]], repeats: usize) -> Timing {
    let mut out = vec![Rgb::ZERO; pairs.len()];
    let sum = |o: &[Rgb]| o.iter().map(|v| v.x + v.y + v.z).sum();
    let mut t = time_runs(
        model,
        pairs.len(),
        repeats,
        "aos".into(),
        "f64",
        || model.eval_batch(pairs, &mut out),
        || 0.0,
    );
    t.checksum = sum(&out);
    t
}

/// Times [`Brdf::eval_batch_soa`] (`T = f64`) or [`Brdf::eval_batch_f32`] (`T = f32`) over
/// pairs already in SoA form, at the process's [`simd::level`].
#[must_use]
pub fn time_batch_soa<T: Elem>(model: &dyn Brdf, pairs: &PairsSoa<T>, repeats: usize) -> Timing {
    let mut out = RgbSoa::<T>::zeros(pairs.len());
    let level = if model.simd_path() {
        simd::level()
    } else {
        simd::Level::Scalar
    };
    let precision = if T::IS_F32 { "f32" } else { "f64" };
    let mut t = time_runs(
        model,
        pairs.len(),
        repeats,
        format!("soa-{}", level.name()),
        precision,
        || T::eval_batch(model, pairs, &mut out),
        || 0.0,
    );
    t.checksum = out
        .channels()
        .iter()
        .flat_map(|c| c.iter().map(|v| v.to_f64()))
        .sum();
    t
}

/// Times a model's primary batch path in f64: the SoA vector path when it has one
/// ([`Brdf::simd_path`]), else [`Brdf::eval_batch`] (its own batch loop, as before the
/// vector path existed).
#[must_use]
pub fn time_primary(
    model: &dyn Brdf,
    pairs: &[[DVec3; 2]],
    soa: &PairsSoa<f64>,
    repeats: usize,
) -> Timing {
    if model.simd_path() {
        time_batch_soa(model, soa, repeats)
    } else {
        time_batch(model, pairs, repeats)
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn pairs_file_round_trip_and_errors() {
        let dir = tempfile::tempdir().unwrap();
        let p = dir.path().join("pairs.f64");
        let pairs = random_pairs(3, 1);
        let mut bytes = Vec::new();
        for [a, b] in &pairs {
            for v in [a.x, a.y, a.z, b.x, b.y, b.z] {
                bytes.extend_from_slice(&v.to_le_bytes());
            }
        }
        std::fs::write(&p, &bytes).unwrap();
        assert_eq!(read_pairs_f64(&p).unwrap(), pairs);
        std::fs::write(&p, &bytes[..50]).unwrap();
        let err = read_pairs_f64(&p).unwrap_err().to_string();
        assert!(
            err.contains("pairs.f64") && err.contains("multiple of 48"),
            "{err}"
        );
    }

    #[test]
    fn timing_counts_and_checksum() {
        let m = crate::registry::build_default("lambert", None).unwrap();
        let pairs = random_pairs(1000, 2);
        let t = time_batch(m.as_ref(), &pairs, 2);
        assert_eq!(t.evals, 1000);
        // Lambert kd = 1: every value is 1/π per channel.
        assert!((t.checksum - 3000.0 / std::f64::consts::PI).abs() < 1e-9);
    }
}
