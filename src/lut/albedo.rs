//! Directional albedo `E(μ, r)` and average albedo `E_avg(r)` of a microfacet lobe with
//! `F = 1` (Kulla & Conty 2017, "Revisiting physically based shading at Imageworks"):
//!
//! ```text
//! E(μ, r)  = ∫ D G / (4 cos θi cos θo) cos θi dωi,     cos θo = μ, α = r²
//! E_avg(r) = 2 ∫_0^1 E(μ, r) μ dμ
//! ```
//!
//! for any distribution (GGX, Beckmann, Gaussian) and masking form (Smith correlated,
//! separable, rational, V-cavity) of `crate::microfacet`. The energy a single-scattering
//! lobe loses is `1 − E`; Kulla-Conty's multiple-scattering lobe is
//! `(1 − E(μo))(1 − E(μi)) / (π (1 − E_avg))`.
//!
//! Integration: `wi` from the crate's sampler for the distribution
//! ([`Microfacet::sample_reflect`], visible normals for GGX and Beckmann) with the centred
//! Hammersley points of the DFG bake ([`centred_hammersley`]); the estimator is
//! `f cos θi / pdf`. `E_avg` is the midpoint rule over the table's
//! own texel centres in μ (error `O(1/W²)`; the texel-centre μ are exactly the rule's nodes).
//!
//! Layout: channel 0 = `E(μ, r)`, channel 1 = `E_avg(r)` repeated along the row, so one
//! fetch at `(μ, r)` gives both. Axes as the DFG table: `u = μ`, `v = r`, row 0 smoothest.
//! GLSL: `shaders/albedo.glsl`.

use super::dfg::{check_samples, view_direction};
use super::{check_size, texel_centre, Baked, Lut, Manifest, Progress};
use crate::error::Result;
use crate::geometry::hammersley;
use crate::microfacet::{Masking, Microfacet, Ndf};
use glam::DVec2;
use rayon::prelude::*;
use std::time::Instant;

/// What to bake.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct AlbedoSettings {
    pub ndf: Ndf,
    pub masking: Masking,
    pub width: usize,
    pub height: usize,
    pub samples: u32,
}

impl Default for AlbedoSettings {
    fn default() -> Self {
        AlbedoSettings {
            ndf: Ndf::Ggx,
            masking: Masking::SmithCorrelated,
            width: 32,
            height: 32,
            samples: 1024,
        }
    }
}

/// The distribution of a row: `α = r²` (Beckmann and Gaussian: `m = r²`).
#[must_use]
pub fn row_distribution(ndf: Ndf, masking: Masking, roughness: f64) -> Microfacet {
    Microfacet::isotropic(ndf, roughness * roughness, masking)
}

/// The first `n` Hammersley points shifted by half a point spacing in both coordinates (see
/// `dfg::SamplePoints::hammersley`: removes the plain set's `O(1/n)` bias).
#[must_use]
pub fn centred_hammersley(n: u32) -> Vec<DVec2> {
    let half = 0.5 / f64::from(n);
    (0..n)
        .map(|k| hammersley(k, n) + DVec2::splat(half))
        .collect()
}

/// `E(μ)` of one distribution with the given sample points.
#[inline]
fn integrate(mf: &Microfacet, mu: f64, points: &[DVec2]) -> f64 {
    let wo = view_direction(mu);
    let mut sum = 0.0;
    for &u in points {
        if let Some(wi) = mf.sample_reflect(wo, u) {
            let pdf = mf.pdf_reflect(wi, wo);
            let h = (wi + wo).normalize();
            let f = mf.d(h) * mf.visibility(wi, wo, h);
            if pdf > 0.0 {
                sum += f * wi.z / pdf;
            }
        }
    }
    sum / points.len() as f64
}

/// `E(μ, r)` with `samples` Hammersley points, at any point.
pub fn albedo_at(ndf: Ndf, masking: Masking, mu: f64, roughness: f64, samples: u32) -> Result<f64> {
    check_samples(samples)?;
    let points = centred_hammersley(samples);
    let mf = row_distribution(ndf, masking, roughness);
    Ok(integrate(&mf, mu.clamp(0.0, 1.0), &points))
}

/// Bakes `E` (channel 0) and `E_avg` (channel 1).
pub fn bake_albedo_lut(s: &AlbedoSettings, progress: Progress) -> Result<Lut> {
    check_samples(s.samples)?;
    check_size("width", s.width)?;
    check_size("height", s.height)?;
    let mut lut = Lut::new(s.width, s.height, 2)?;
    let points = centred_hammersley(s.samples);
    let (w, h) = (s.width, s.height);
    lut.data
        .par_chunks_mut(w * 2)
        .enumerate()
        .for_each(|(j, row)| {
            let mf = row_distribution(s.ndf, s.masking, texel_centre(j, h));
            let mut avg = 0.0;
            for i in 0..w {
                let mu = texel_centre(i, w);
                let e = integrate(&mf, mu, &points);
                row[2 * i] = e as f32;
                avg += 2.0 * e * mu / w as f64;
            }
            for i in 0..w {
                row[2 * i + 1] = avg as f32;
            }
            progress(1);
        });
    Ok(lut)
}

/// Bakes the table and its manifest.
pub fn bake_albedo(s: &AlbedoSettings, progress: Progress) -> Result<Baked> {
    let start = Instant::now();
    let lut = bake_albedo_lut(s, progress)?;
    let seconds = start.elapsed().as_secs_f64();
    let mut manifest = Manifest::new(
        "albedo",
        "directional albedo E(mu, r) and average albedo E_avg(r) of a microfacet lobe, F = 1",
        &lut,
        "shaders/albedo.glsl",
    )
    .with_param("d", s.ndf.name())
    .with_param("g", s.masking.name())
    .with_param("alpha", "roughness^2")
    .with_param(
        "sampling",
        "Hammersley, the distribution's own sampler (visible normals)",
    )
    .with_param("e_avg_rule", "midpoint over the texel-centre mu of the row");
    manifest.channels = vec![
        "E(mu, r)".to_string(),
        "E_avg(r) = 2 * integral of E mu dmu (same in every column)".to_string(),
    ];
    manifest.set_mu_roughness_table(
        "mu = cos theta_o",
        (s.width, s.height),
        s.ndf.name(),
        s.samples,
        seconds,
    );
    Ok(Baked { lut, manifest })
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::lut::dfg::dfg_at;
    use crate::lut::no_progress;

    #[test]
    fn visible_normal_albedo_agrees_with_the_dfg_sum() {
        // Two estimators (the generic albedo path here, the DFG bake's own loop) of the
        // same integral.
        for ndf in [Ndf::Ggx, Ndf::Beckmann] {
            for (mu, r) in [(0.3, 0.8), (0.7, 0.4), (0.95, 0.1)] {
                let e = albedo_at(ndf, Masking::SmithCorrelated, mu, r, 4096).unwrap();
                let (a, b) = dfg_at(ndf, mu, r, 4096).unwrap();
                assert!(
                    (e - (a + b)).abs() < 1e-3,
                    "{ndf:?} μ={mu} r={r}: {e} vs {}",
                    a + b
                );
            }
        }
    }

    #[test]
    fn e_avg_decreases_with_roughness() {
        for (ndf, masking) in [
            (Ndf::Ggx, Masking::SmithCorrelated),
            (Ndf::Beckmann, Masking::SmithCorrelated),
            (Ndf::Beckmann, Masking::VCavity),
        ] {
            let s = AlbedoSettings {
                ndf,
                masking,
                width: 16,
                height: 16,
                samples: 256,
            };
            let lut = bake_albedo_lut(&s, &no_progress).unwrap();
            let avg: Vec<f32> = (0..16).map(|j| lut.get(0, j, 1)).collect();
            assert!(avg[0] > 0.99 && avg[0] <= 1.0 + 1e-6, "{ndf:?}: {avg:?}");
            for w in avg.windows(2) {
                assert!(
                    w[1] < w[0],
                    "{ndf:?} {masking:?}: E_avg not decreasing: {avg:?}"
                );
            }
            assert!(lut.data.iter().all(|v| (0.0..=1.0 + 1e-6).contains(v)));
        }
    }
}
