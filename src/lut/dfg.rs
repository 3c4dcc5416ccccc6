//! The split-sum DFG / environment-BRDF table (Karis 2013, "Real Shading in Unreal Engine
//! 4"; Filament's `cmgen --ibl-dfg`).
//!
//! For a microfacet lobe with Schlick Fresnel `F = F0 + (1 − F0) Fc`, `Fc = (1 − wo·h)⁵`, the
//! directional albedo splits into a scale and a bias on F0:
//!
//! ```text
//! ∫ f cos θi dωi = F0 · A(μ, r) + B(μ, r)
//! A = ∫ (1 − Fc) D G / (4 cos θi cos θo) cos θi dωi      (channel 0, "scale")
//! B = ∫ Fc       D G / (4 cos θi cos θo) cos θi dωi      (channel 1, "bias")
//! E = A + B                                              (channel 2, optional)
//! ```
//!
//! with `μ = cos θo = N·V`, perceptual roughness `r`, `α = r²`, and the height-correlated
//! Smith G. `E` is the single-scattering albedo with `F = 1`, what the multiple-scattering
//! compensation needs (Kulla & Conty 2017; Filament: `1 + F0 (1/E − 1)`).
//!
//! Integration: `h` is drawn from the visible normals of `wo` (`Microfacet::sample_wm`,
//! Heitz 2018 / Dupuy & Benyoub 2023) with the Hammersley points `geometry::hammersley`;
//! the weight `f cos θi / pdf = G2/G1(wo)` lies in `[0, 1]`. Karis's original `D cos θh`
//! sampling was tried first: its weight grows like `1/cos θo`, and at 1024 samples it missed
//! the 16384-sample reference by 1.1e-2 near grazing (μ ≈ 0.07, r ≈ 0.57).
//!
//! GGX: the cap coordinate is remapped, `a = t²` with weight `2t` (`t = 1 − u.y`), before
//! `z = a (1 + s) − s`. Where the error was: with plain points the worst texels were at
//! mid N·V and smooth-to-medium roughness (128² × 1024: max 1.52e-3 at μ = 0.38, r = 0.25,
//! RMS 2.3e-4, against a 65536-point reference). Two features of the integrand lie at the
//! bottom of the cap (`a → 0`): the cap's pole, where `sin θ = sqrt(1 − z²)` behaves like
//! `sqrt(a)` (a derivative singularity, for small α where `s → 1`), and the band of grazing
//! normals whose reflection falls below the horizon, `a ≲ α/2` wide, where the weight drops
//! to 0. Uniform `a` puts ~α n/2 points in that band; `a = t²` makes `sqrt(a) = t` smooth and
//! puts ~sqrt(α/2) n there. Measured at 128² × 1024 against the same reference: max
//! 3.70e-4 (RMS 6.2e-5). Tried and not taken (same test): the φ range halved by the
//! table's mirror symmetry (1.80e-3), Owen-scrambled Sobol points, fixed or per texel
//! (1.85e-3 to 3.3e-3), rank-1 lattices (1.75e-3 to 4.2e-3), 32 × 32 product grids
//! (1.1e-2), `a = t³` (3.3e-4, no better than `t²` in RMS and less principled), smoothstep
//! maps (6.5e-4).
//!
//! Beckmann: the sampler inverts the visible-slope CDFs, so `u.x, u.y → 0, 1` map to slopes
//! `→ ±∞` and the integrand has steep ends on all four sides of the square. Both coordinates
//! go through smoothstep `g(t) = 3t² − 2t³` (weight `g'(u.x) g'(u.y)`), flat at both ends.
//! Measured at 32² × 1024 against 65536 points: plain max 1.90e-3 (RMS 2.2e-4), smoothstep
//! on both 3.91e-4 (7.4e-5); on u.y only 8.5e-4, on u.x only 1.0e-3, quintic smoothstep
//! 4.6e-4, `t²` at either end alone 1.2e-3 to 3.6e-3.
//!
//! Axes (see [`super`]): `u = N·V` at `(i + 0.5)/W`, `v = r` at `(j + 0.5)/H`, row 0 the
//! smoothest. GLSL: `shaders/dfg.glsl`.

use super::{check_size, texel_centre, Baked, Lut, Manifest, Progress};
use crate::error::{Error, Result};
use crate::geometry::hammersley;
use crate::microfacet::{Masking, Microfacet, Ndf};
use crate::simd::Level;
use glam::{DVec2, DVec3};
use rayon::prelude::*;
use std::f64::consts::PI;
use std::time::Instant;

/// What to bake.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct DfgSettings {
    /// GGX or Beckmann (the Gaussian has no closed-form Smith Λ).
    pub ndf: Ndf,
    pub width: usize,
    pub height: usize,
    /// Hammersley samples per texel.
    pub samples: u32,
    /// Adds channel 2 = `E = scale + bias` for multiple-scattering compensation.
    pub multiscatter: bool,
}

impl Default for DfgSettings {
    fn default() -> Self {
        DfgSettings {
            ndf: Ndf::Ggx,
            width: 128,
            height: 128,
            samples: 1024,
            multiscatter: false,
        }
    }
}

/// The distribution of one row: isotropic, `α = r²`, height-correlated Smith.
#[must_use]
pub fn row_distribution(ndf: Ndf, roughness: f64) -> Microfacet {
    Microfacet::isotropic(ndf, roughness * roughness, Masking::SmithCorrelated)
}

/// The view direction with `cos θo = μ` in the x-z plane (the table is isotropic).
#[inline]
#[must_use]
pub fn view_direction(mu: f64) -> DVec3 {
    DVec3::new((1.0 - mu * mu).max(0.0).sqrt(), 0.0, mu)
}

/// The Hammersley points of a bake with what the GGX sampler needs of them precomputed:
/// `φ = 2π u.x` enters only through `cos φ`, `sin φ`, which are the same for every texel,
/// so no trigonometry is left in the inner loop.
pub struct SamplePoints {
    u: Vec<DVec2>,
    cos_phi: Vec<f64>,
    sin_phi: Vec<f64>,
    /// The cap coordinate `a = g(1 − u.y)` of the GGX sampler (`z = a (1 + s) − s`).
    cap: Vec<f64>,
    /// `g'(1 − u.y)`, the Jacobian of the remapping, which weights the sample.
    jacobian: Vec<f64>,
    /// The points of the Beckmann sampler after its remapping of both coordinates.
    slopes: Vec<DVec2>,
    /// Their Jacobians.
    slope_weight: Vec<f64>,
}

/// `(g(t), g'(t))` of the identity.
fn identity(t: f64) -> (f64, f64) {
    (t, 1.0)
}

/// The GGX cap map `a = t²` (module docs).
fn square(t: f64) -> (f64, f64) {
    (t * t, 2.0 * t)
}

/// Smoothstep `3t² − 2t³`, flat at both ends: the Beckmann map of each coordinate.
fn smoothstep(t: f64) -> (f64, f64) {
    (t * t * (3.0 - 2.0 * t), 6.0 * t * (1.0 - t))
}

impl SamplePoints {
    /// The first `n` Hammersley points, centred: both coordinates shifted by half a point
    /// spacing, `((k + 0.5)/n, radical_inverse(k) + 0.5/n)`. The plain set starts at `(0, 0)`
    /// and has mean `(n − 1)/(2n)` in each coordinate, an `O(1/n)` bias toward the centre of
    /// the visible-normal cap (unmasked normals): at 1024 points every texel came out high,
    /// by up to 1.4e-3. Centring keeps the net structure and removes the bias. The GGX cap
    /// coordinate is `a = t²`, weighted `2t`; the Beckmann sampler's coordinates go through
    /// smoothstep (module docs).
    #[must_use]
    pub fn hammersley(n: u32) -> Self {
        let half = 0.5 / f64::from(n);
        Self::with_maps(
            (0..n)
                .map(|k| hammersley(k, n) + DVec2::splat(half))
                .collect(),
            square,
            smoothstep,
        )
    }

    /// Any points in `[0, 1)²` (u.x → φ, u.y → the cap height), without remapping.
    #[must_use]
    pub fn new(u: Vec<DVec2>) -> Self {
        Self::with_maps(u, identity, identity)
    }

    /// Points with the GGX cap coordinate `cap(t)`, `t = 1 − u.y`, and the Beckmann
    /// sampler's coordinates `slope(u.x)`, `slope(u.y)`; each map returns `(g(t), g'(t))`,
    /// must map `[0, 1]` onto itself increasingly, and its `g'` weights the sample.
    #[must_use]
    pub fn with_maps(
        u: Vec<DVec2>,
        cap: impl Fn(f64) -> (f64, f64),
        slope: impl Fn(f64) -> (f64, f64),
    ) -> Self {
        let (sin_phi, cos_phi) = u.iter().map(|p| (2.0 * PI * p.x).sin_cos()).unzip();
        let (cap_a, jacobian) = u.iter().map(|p| cap(1.0 - p.y)).unzip();
        let (slopes, mut slope_weight): (Vec<DVec2>, Vec<f64>) = u
            .iter()
            .map(|p| {
                let ((x, wx), (y, wy)) = (slope(p.x), slope(p.y));
                (DVec2::new(x, y), wx * wy)
            })
            .unzip();
        // Normalized to mean 1, so that a constant integrates exactly: the product of two
        // smoothsteps' g' over the Hammersley pairs has mean 1 + 9.8e-4 at 256 points and
        // 1 + 9.8e-5 at 1024 (the cap's 2t has mean 1 exactly at the centred points).
        let mean = slope_weight.iter().sum::<f64>() / slope_weight.len().max(1) as f64;
        if mean > 0.0 {
            for w in &mut slope_weight {
                *w /= mean;
            }
        }
        SamplePoints {
            u,
            cos_phi,
            sin_phi,
            cap: cap_a,
            jacobian,
            slopes,
            slope_weight,
        }
    }

    /// How many points.
    #[must_use]
    pub fn len(&self) -> usize {
        self.u.len()
    }

    /// True when there are none.
    #[must_use]
    pub fn is_empty(&self) -> bool {
        self.u.is_empty()
    }
}

/// The estimator's weight and Fresnel split for one visible normal `h` of `wo`, or zeros
/// when the reflected direction is below the horizon.
///
/// With `h` from the visible normals `D_wo(h) = G1(wo) (wo·h) D(h) / cos θo` the pdf of
/// `wi` is `D_wo / (4 wo·h)` and `f cos θi / pdf = cos θi · C(wo) / (cos θo C(wi) +
/// cos θi C(wo) − cos θi cos θo)` for the height-correlated Smith G (D cancels; the weight is
/// `G2/G1(wo) ∈ [0, 1]`, hence the low variance). `C(w) = cos θ (1 + Λ(w))` is
/// `Microfacet::smith_projected_area`; the denominator is `Microfacet::visibility`'s.
#[inline(always)]
fn contribution(mf: &Microfacet, wo: DVec3, area_o: f64, h: DVec3) -> (f64, f64) {
    contribution_with(|w| mf.smith_projected_area(w), wo, area_o, h)
}

/// [`contribution`] with the Smith area `C(w)` given: the GGX loop passes its closed form, so
/// the loop has no call and no `match` on the distribution left in it.
#[inline(always)]
fn contribution_with(area: impl Fn(DVec3) -> f64, wo: DVec3, area_o: f64, h: DVec3) -> (f64, f64) {
    let wo_dot_h = wo.dot(h);
    let wi = 2.0 * wo_dot_h * h - wo;
    let mu = wo.z;
    let area_i = area(wi);
    // Below the horizon the weight is 0: clamping cos θi to 0 gives exactly that with a
    // positive denominator (μ C(wi) > 0), so every lane computes the same straight-line code
    // (no branch, no NaN to mask) and the loop vectorizes.
    let cos_i = wi.z.max(0.0);
    let weight = cos_i * area_o / (mu * area_i + cos_i * (area_o - mu));
    let x = (1.0 - wo_dot_h).max(0.0);
    let x2 = x * x;
    let fc = x2 * x2 * x;
    (weight - fc * weight, fc * weight)
}

/// `(scale, bias)` at one `μ`.
#[inline]
fn integrate(mf: &Microfacet, mu: f64, pts: &SamplePoints) -> (f64, f64) {
    let wo = view_direction(mu);
    match mf.ndf {
        Ndf::Ggx => integrate_ggx(
            &Microfacet {
                ndf: Ndf::Ggx,
                ..*mf
            },
            wo,
            pts,
        ),
        _ => {
            let area_o = mf.smith_projected_area(wo);
            let (mut scale, mut bias) = (0.0, 0.0);
            for (&u, &w) in pts.slopes.iter().zip(&pts.slope_weight) {
                let (a, b) = contribution(mf, wo, area_o, mf.sample_wm(wo, u));
                scale += w * a;
                bias += w * b;
            }
            let n = pts.len() as f64;
            (scale / n, bias / n)
        }
    }
}

/// The GGX inner loop at the instruction set of [`crate::simd::level`] (`BRDFKIT_SIMD`
/// forces one): the same code and the same order of sums at every level, so the table is
/// the same to the bit; only the width of the instructions LLVM picks differs.
#[inline]
fn integrate_ggx(mf: &Microfacet, wo: DVec3, pts: &SamplePoints) -> (f64, f64) {
    integrate_ggx_at(crate::simd::level(), mf, wo, pts)
}

/// [`integrate_ggx`] at a given level (capped at what the CPU has); for tests.
#[inline(always)]
fn integrate_ggx_at(level: Level, mf: &Microfacet, wo: DVec3, pts: &SamplePoints) -> (f64, f64) {
    match level.supported() {
        #[cfg(target_arch = "x86_64")]
        // SAFETY: `supported` caps the level at the detected one, so the CPU has AVX2 and FMA
        // (an AVX-512 CPU has both).
        Level::Avx512 | Level::Avx2 => unsafe { integrate_ggx_avx2(mf, wo, pts) },
        _ => integrate_ggx_body(mf, wo, pts),
    }
}

#[cfg(target_arch = "x86_64")]
#[target_feature(enable = "avx2,fma")]
fn integrate_ggx_avx2(mf: &Microfacet, wo: DVec3, pts: &SamplePoints) -> (f64, f64) {
    integrate_ggx_body(mf, wo, pts)
}

/// Independent accumulators of the GGX loop: two AVX2 registers of four f64 (a floating-point
/// sum is not reassociated by the compiler, so one accumulator would serialize the loop).
const ACC: usize = 8;

/// The GGX inner loop: the visible-normal sampler of `Microfacet::sample_wm` (Dupuy &
/// Benyoub 2023, spherical caps) with its per-texel part (the stretched view) hoisted and its
/// trigonometry precomputed in [`SamplePoints`]; the test `ggx_sampler_matches_microfacet`
/// holds it to the crate's sampler. No allocation, no branch but the mask; `ndf` is a
/// constant here so the Smith area's `match` folds away.
#[inline(always)]
fn integrate_ggx_body(mf: &Microfacet, wo: DVec3, pts: &SamplePoints) -> (f64, f64) {
    let (ax, ay) = (mf.alpha_x, mf.alpha_y);
    // `Microfacet::smith_projected_area` of GGX, the same operations in the same order.
    let ggx_area = |w: DVec3| {
        let wz = w.z.abs();
        let rho2 = (ax * w.x) * (ax * w.x) + (ay * w.y) * (ay * w.y);
        0.5 * (wz + (wz * wz + rho2).sqrt())
    };
    let area_o = ggx_area(wo);
    let wo_std = DVec3::new(ax * wo.x, ay * wo.y, wo.z)
        .try_normalize()
        .unwrap_or(DVec3::Z);
    let s = wo_std.z;
    let one = |cp: f64, sp: f64, a: f64, jac: f64| {
        // z uniform on the cap z > −s.
        let z = a * (1.0 + s) - s;
        let sin_theta = (1.0 - z * z).max(0.0).sqrt();
        let hs = DVec3::new(sin_theta * cp + wo_std.x, sin_theta * sp + wo_std.y, z + s);
        let h = DVec3::new(ax * hs.x, ay * hs.y, hs.z.max(0.0));
        let (da, db) = contribution_with(ggx_area, wo, area_o, h * (1.0 / h.length()));
        (da * jac, db * jac)
    };
    let (cp8, cp_rest) = pts.cos_phi.as_chunks::<ACC>();
    let (sp8, sp_rest) = pts.sin_phi.as_chunks::<ACC>();
    let (a8, a_rest) = pts.cap.as_chunks::<ACC>();
    let (j8, j_rest) = pts.jacobian.as_chunks::<ACC>();
    let (mut acc_a, mut acc_b) = ([0.0; ACC], [0.0; ACC]);
    for (((cp, sp), a), jac) in cp8.iter().zip(sp8).zip(a8).zip(j8) {
        for l in 0..ACC {
            let (da, db) = one(cp[l], sp[l], a[l], jac[l]);
            acc_a[l] += da;
            acc_b[l] += db;
        }
    }
    let pairwise =
        |v: [f64; ACC]| ((v[0] + v[1]) + (v[2] + v[3])) + ((v[4] + v[5]) + (v[6] + v[7]));
    let (mut scale, mut bias) = (pairwise(acc_a), pairwise(acc_b));
    for (((&cp, &sp), &a), &jac) in cp_rest.iter().zip(sp_rest).zip(a_rest).zip(j_rest) {
        let (da, db) = one(cp, sp, a, jac);
        scale += da;
        bias += db;
    }
    let n = pts.len() as f64;
    (scale / n, bias / n)
}

/// `(scale, bias)` at any `(μ, r)` with `samples` Hammersley points (for references and
/// for limits the texel centres never reach, such as `μ = 1`).
pub fn dfg_at(ndf: Ndf, mu: f64, roughness: f64, samples: u32) -> Result<(f64, f64)> {
    check_ndf(ndf)?;
    check_samples(samples)?;
    let mf = row_distribution(ndf, roughness);
    let pts = SamplePoints::hammersley(samples);
    Ok(integrate(&mf, mu.clamp(0.0, 1.0), &pts))
}

/// `(scale, bias)` at any `(μ, r)` with the given points.
pub fn dfg_with(ndf: Ndf, mu: f64, roughness: f64, pts: &SamplePoints) -> Result<(f64, f64)> {
    check_ndf(ndf)?;
    let mf = row_distribution(ndf, roughness);
    Ok(integrate(&mf, mu.clamp(0.0, 1.0), pts))
}

fn check_ndf(ndf: Ndf) -> Result<()> {
    if ndf == Ndf::Gaussian {
        return Err(Error::argument(
            "ndf",
            "gaussian has no closed-form Smith term; expected ggx or beckmann",
        ));
    }
    Ok(())
}

/// Rejects 0 samples (and more than 2^24, beyond any useful convergence).
pub fn check_samples(samples: u32) -> Result<()> {
    if samples == 0 || samples > 1 << 24 {
        return Err(Error::argument(
            "samples",
            format!("got {samples}, expected 1 to 16777216"),
        ));
    }
    Ok(())
}

/// Bakes the table (rayon over rows). `progress` is called once per finished row.
pub fn bake_dfg_lut(s: &DfgSettings, progress: Progress) -> Result<Lut> {
    check_ndf(s.ndf)?;
    check_samples(s.samples)?;
    check_size("width", s.width)?;
    check_size("height", s.height)?;
    let channels = if s.multiscatter { 3 } else { 2 };
    let mut lut = Lut::new(s.width, s.height, channels)?;
    // The Hammersley points are the same for every texel: computed once.
    let pts = SamplePoints::hammersley(s.samples);
    let (w, h) = (s.width, s.height);
    lut.data
        .par_chunks_mut(w * channels)
        .enumerate()
        .for_each(|(j, row)| {
            let mf = row_distribution(s.ndf, texel_centre(j, h));
            for (i, texel) in row.chunks_exact_mut(channels).enumerate() {
                let (scale, bias) = integrate(&mf, texel_centre(i, w), &pts);
                texel[0] = scale as f32;
                texel[1] = bias as f32;
                if channels == 3 {
                    texel[2] = (scale + bias) as f32;
                }
            }
            progress(1);
        });
    Ok(lut)
}

/// Bakes the table and its manifest.
pub fn bake_dfg(s: &DfgSettings, progress: Progress) -> Result<Baked> {
    let start = Instant::now();
    let lut = bake_dfg_lut(s, progress)?;
    let seconds = start.elapsed().as_secs_f64();
    let mut channels = vec![
        "scale: A, with specular = F0 * A + B".to_string(),
        "bias: B".to_string(),
    ];
    if s.multiscatter {
        channels.push(
            "E = A + B: single-scattering albedo with F = 1; energy compensation 1 + F0 (1/E - 1)"
                .to_string(),
        );
    }
    let mut manifest = Manifest::new(
        "dfg",
        "split-sum environment BRDF (Karis 2013): scale and bias on F0 for Schlick Fresnel",
        &lut,
        "shaders/dfg.glsl",
    )
    .with_param("d", s.ndf.name())
    .with_param("g", Masking::SmithCorrelated.name())
    .with_param("alpha", "roughness^2")
    .with_param(
        "sampling",
        "centred Hammersley, h from the visible normals of wo (Microfacet::sample_wm); GGX: cap coordinate a = t^2, weight 2t; Beckmann: smoothstep on both coordinates, weight g'(u.x) g'(u.y)",
    )
    .with_param("multiscatter", s.multiscatter);
    manifest.channels = channels;
    manifest.set_mu_roughness_table(
        "N·V (cos theta_o)",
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
    use crate::geometry::spherical_direction;
    use crate::lut::no_progress;
    use std::f64::consts::{FRAC_PI_2, PI};

    #[test]
    fn every_instruction_set_gives_the_same_table_bits() {
        let pts = SamplePoints::hammersley(1000); // not a multiple of the accumulators: a tail
        for r in [0.02, 0.3, 0.9] {
            let mf = row_distribution(Ndf::Ggx, r);
            for mu in [0.01, 0.4, 1.0] {
                let wo = view_direction(mu);
                let want = integrate_ggx_at(Level::Scalar, &mf, wo, &pts);
                for level in [Level::Baseline, Level::Avx2, Level::Avx512] {
                    let got = integrate_ggx_at(level, &mf, wo, &pts);
                    assert_eq!(
                        (got.0.to_bits(), got.1.to_bits()),
                        (want.0.to_bits(), want.1.to_bits()),
                        "{level:?} r={r} mu={mu}"
                    );
                }
                // And the dispatched loop is the generic one through sample_wm, within rounding.
                let area_o = mf.smith_projected_area(wo);
                let (mut a, mut b) = (0.0, 0.0);
                for k in 0..pts.len() {
                    let u = DVec2::new(pts.u[k].x, 1.0 - pts.cap[k]);
                    let (da, db) = contribution(&mf, wo, area_o, mf.sample_wm(wo, u));
                    a += da * pts.jacobian[k];
                    b += db * pts.jacobian[k];
                }
                let n = pts.len() as f64;
                assert!((want.0 - a / n).abs() < 1e-12 && (want.1 - b / n).abs() < 1e-12);
            }
        }
    }

    #[test]
    fn ggx_sampler_matches_microfacet() {
        let n = 64;
        let pts = SamplePoints::hammersley(n);
        for (alpha, mu) in [(0.3, 0.5), (1e-4, 0.01), (1.0, 0.999), (0.05, 1.0)] {
            let mf = Microfacet::isotropic(Ndf::Ggx, alpha, Masking::SmithCorrelated);
            let wo = view_direction(mu);
            let wo_std = DVec3::new(alpha * wo.x, 0.0, wo.z).normalize();
            for k in 0..n as usize {
                let z = pts.cap[k] * (1.0 + wo_std.z) - wo_std.z;
                let st = (1.0 - z * z).max(0.0).sqrt();
                let hs = DVec3::new(
                    st * pts.cos_phi[k] + wo_std.x,
                    st * pts.sin_phi[k],
                    z + wo_std.z,
                );
                let h = DVec3::new(alpha * hs.x, alpha * hs.y, hs.z.max(0.0)).normalize();
                // The remapped cap coordinate a = 1 − u.y of the crate's sampler.
                let want = mf.sample_wm(wo, DVec2::new(pts.u[k].x, 1.0 - pts.cap[k]));
                assert!(
                    (h - want).length() < 1e-12,
                    "α={alpha} μ={mu} k={k}: {h} vs {want}"
                );
            }
            // And the loop as a whole against the generic path through sample_wm.
            let fast = integrate_ggx(&mf, wo, &pts);
            let area_o = mf.smith_projected_area(wo);
            let (mut a, mut b) = (0.0, 0.0);
            for k in 0..n as usize {
                let u = DVec2::new(pts.u[k].x, 1.0 - pts.cap[k]);
                let (da, db) = contribution(&mf, wo, area_o, mf.sample_wm(wo, u));
                a += pts.jacobian[k] * da;
                b += pts.jacobian[k] * db;
            }
            let slow = (a / f64::from(n), b / f64::from(n));
            assert!((fast.0 - slow.0).abs() < 1e-12 && (fast.1 - slow.1).abs() < 1e-12);
        }
    }

    #[test]
    fn inner_visibility_matches_microfacet_visibility() {
        for ndf in [Ndf::Ggx, Ndf::Beckmann] {
            let mf = row_distribution(ndf, 0.6);
            let wo = view_direction(0.4);
            let wi = spherical_direction(0.9, 2.0);
            let h = (wi + wo).normalize();
            let area_o = mf.smith_projected_area(wo);
            let ours = 0.25 / (wo.z * mf.smith_projected_area(wi) + wi.z * area_o - wi.z * wo.z);
            let theirs = mf.visibility(wi, wo, h);
            assert!(
                (ours - theirs).abs() <= 1e-14 * theirs,
                "{ours} vs {theirs}"
            );
        }
    }

    /// Scale and bias by deterministic quadrature over wi (no sampling at all), from the
    /// microfacet pieces: an independent check of the estimator and its weight.
    fn quadrature(ndf: Ndf, mu: f64, r: f64) -> (f64, f64) {
        let mf = row_distribution(ndf, r);
        let wo = view_direction(mu);
        let (nt, np) = (800, 400);
        let (mut a, mut b) = (0.0, 0.0);
        for it in 0..nt {
            // θ = (π/2) v², concentrating points near the mirror direction's pole.
            let v = (it as f64 + 0.5) / nt as f64;
            let theta = FRAC_PI_2 * v * v;
            let jac = theta.sin() * PI * v / nt as f64;
            for ip in 0..np {
                let phi = 2.0 * PI * (ip as f64 + 0.5) / np as f64;
                let wi = spherical_direction(theta, phi);
                let h = (wi + wo).normalize();
                let f = mf.d(h) * mf.visibility(wi, wo, h) * wi.z;
                let fc = (1.0 - wo.dot(h)).powi(5);
                let dw = jac * 2.0 * PI / np as f64;
                a += (1.0 - fc) * f * dw;
                b += fc * f * dw;
            }
        }
        (a, b)
    }

    #[test]
    fn matches_quadrature_at_rough_points() {
        for ndf in [Ndf::Ggx, Ndf::Beckmann] {
            for (mu, r) in [(0.5, 0.7), (0.9, 0.5), (0.2, 0.9)] {
                let (a, b) = dfg_at(ndf, mu, r, 4096).unwrap();
                let (qa, qb) = quadrature(ndf, mu, r);
                assert!(
                    (a - qa).abs() < 2e-3 && (b - qb).abs() < 2e-3,
                    "{ndf:?} μ={mu} r={r}: sampled ({a}, {b}), quadrature ({qa}, {qb})"
                );
            }
        }
    }

    #[test]
    fn smooth_normal_incidence_reflects_everything() {
        for ndf in [Ndf::Ggx, Ndf::Beckmann] {
            let (a, b) = dfg_at(ndf, 1.0, 1e-3, 256).unwrap();
            assert!((a + b - 1.0).abs() < 1e-6, "{ndf:?}: {a} + {b}");
            // At normal incidence wo·h = 1 for a mirror: no Fresnel bias.
            assert!(b < 1e-9, "{b}");
        }
    }

    #[test]
    fn rejects_gaussian_and_zero_samples() {
        let s = DfgSettings {
            ndf: Ndf::Gaussian,
            ..DfgSettings::default()
        };
        let err = bake_dfg_lut(&s, &no_progress).unwrap_err();
        assert_eq!(err.kind(), crate::error::ErrorKind::Argument);
        assert!(err.to_string().starts_with("ndf: gaussian"), "{err}");
        let s = DfgSettings {
            samples: 0,
            ..DfgSettings::default()
        };
        let err = bake_dfg_lut(&s, &no_progress).unwrap_err();
        assert!(
            matches!(&err, crate::Error::InvalidArgument { param, .. } if param == "samples"),
            "{err:?}"
        );
        let err = err.to_string();
        assert!(
            err.starts_with("samples: got 0") && !err.contains("--"),
            "{err}"
        );
    }

    #[test]
    fn third_channel_is_the_sum() {
        let s = DfgSettings {
            width: 8,
            height: 8,
            samples: 64,
            multiscatter: true,
            ..DfgSettings::default()
        };
        let lut = bake_dfg_lut(&s, &no_progress).unwrap();
        for t in lut.data.chunks_exact(3) {
            assert!((t[0] + t[1] - t[2]).abs() < 1e-6);
            // 64 samples: the estimator is unbiased, not bounded, so E may overshoot 1 by
            // its noise.
            assert!(t.iter().all(|v| (0.0..=1.0 + 1e-3).contains(v)), "{t:?}");
        }
    }
}
