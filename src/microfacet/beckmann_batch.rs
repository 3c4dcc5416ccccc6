//! The Beckmann specular lobe `D(h) G(wi, wo) / (4 cos θi cos θo)` (F = 1) fused into one
//! branch-free expression per pair, so a loop over many pairs runs as vector code.
//!
//! With `s = wi + wo` (unnormalized; `h = s/|s|`), `tan²θh` along each axis needs no square
//! root and `D = exp(−((sx/αx)² + (sy/αy)²)/sz²) |s|⁴ / (π αx αy sz⁴)`. The Smith areas
//! `C(w) = wz + ρ L(wz/ρ)` (see [`super::Microfacet::smith_projected_area`]) use the same
//! Chebyshev table of `L`, its 9 coefficients gathered per lane. Everything then meets in one
//! division:
//!
//! | `g` | `f = scale · D · V` with `V =` | as one quotient |
//! |---|---|---|
//! | `smith` | `1 / (4 (cos θo C(wi) + cos θi C(wo) − cos θi cos θo))` | `e |s|⁴ / (4 π αx αy sz⁴ (…))` |
//! | `smith-separable` | `1 / (4 C(wi) C(wo))` | likewise |
//! | `smith-rational` | `(n_i/d_i)(n_o/d_o)/4`, Walter's G1 over cos θ | likewise |
//!
//! The `exp` is [`super::fast_exp::exp`] (≤ 2 ulp, plain arithmetic). The batch is
//! compiled three times, for AVX-512, AVX2 and the baseline (SSE2), and the level of
//! [`crate::simd::level`] (the widest the CPU has, or narrower by `BRDFKIT_SIMD`) is chosen at
//! run time: no `target-cpu` is needed to build, and since Rust never fuses
//! a multiply and an add on its own, all three give the same bits as the scalar
//! [`BeckmannFused::eval`].
//!
//! The fused form holds for *regular* pairs: both cosines above `1e-20` and finite
//! components (then nothing in the quotient can overflow or underflow for `1e-8 ≤ α ≤ 1e8`).
//! The rest (below the horizon, grazing to 1e-20, NaN) go through the step-by-step
//! [`super::Microfacet::d`] and [`super::Microfacet::visibility`], which handle every limit.

use super::fast_exp::exp;
use super::{l_table_ref, LTable, Masking, Microfacet, Ndf, L_HI, L_INTERVALS, L_PER_UNIT};
use crate::Rgb;
use glam::DVec3;
use std::f64::consts::PI;

/// Below this cosine a pair is not regular (see the module docs).
const MIN_COS: f64 = 1e-20;
/// The roughness range over which the fused quotient cannot overflow or underflow.
const ALPHA_RANGE: (f64, f64) = (1e-8, 1e8);

/// The masking form as a const generic parameter, so each loop holds only its own.
const CORRELATED: u8 = 0;
const SEPARABLE: u8 = 1;
const RATIONAL: u8 = 2;

/// The Smith forms the fused expression covers (the V-cavity needs `h` itself).
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
enum FusedMasking {
    Correlated,
    Separable,
    Rational,
}

/// A Beckmann lobe's constants for the fused evaluation.
#[derive(Clone, Copy, Debug)]
pub struct BeckmannFused {
    mf: Microfacet,
    alpha_x: f64,
    alpha_y: f64,
    inv_alpha_x: f64,
    inv_alpha_y: f64,
    /// `π αx αy`.
    pi_alpha_xy: f64,
    /// The lobe's constant factor (π/4 for the lecture form) times the 1/4 of `V`.
    quarter_scale: f64,
    masking: FusedMasking,
}

impl BeckmannFused {
    /// The fused form of a Beckmann distribution times `scale`; `None` when it does not
    /// apply (another NDF, the V-cavity, or roughness outside `[1e-8, 1e8]`).
    #[must_use]
    pub fn new(mf: &Microfacet, scale: f64) -> Option<Self> {
        let masking = match mf.masking {
            Masking::SmithCorrelated => FusedMasking::Correlated,
            Masking::SmithSeparable => FusedMasking::Separable,
            Masking::SmithRational => FusedMasking::Rational,
            Masking::VCavity => return None,
        };
        let in_range = |a: f64| a >= ALPHA_RANGE.0 && a <= ALPHA_RANGE.1;
        if mf.ndf != Ndf::Beckmann || !in_range(mf.alpha_x) || !in_range(mf.alpha_y) {
            return None;
        }
        Some(BeckmannFused {
            mf: *mf,
            alpha_x: mf.alpha_x,
            alpha_y: mf.alpha_y,
            inv_alpha_x: 1.0 / mf.alpha_x,
            inv_alpha_y: 1.0 / mf.alpha_y,
            pi_alpha_xy: PI * mf.alpha_x * mf.alpha_y,
            quarter_scale: 0.25 * scale,
            masking,
        })
    }

    /// Whether the fused expression holds for this pair.
    #[inline(always)]
    fn regular(wi: DVec3, wo: DVec3) -> bool {
        let s = wi + wo;
        wi.z > MIN_COS && wo.z > MIN_COS && s.length_squared() < f64::INFINITY
    }

    /// The step-by-step form for every pair (the reference the fused one is tested on).
    #[inline]
    fn stepwise(&self, wi: DVec3, wo: DVec3) -> f64 {
        if wi.z <= 0.0 || wo.z <= 0.0 {
            return 0.0;
        }
        let Some(h) = (wi + wo).try_normalize() else {
            return 0.0;
        };
        4.0 * self.quarter_scale * self.mf.d(h) * self.mf.visibility(wi, wo, h)
    }

    /// `(numerator, denominator)` of the Smith factor of one direction: the projected area
    /// `C(w)` over 1 for the exact forms, Walter's `G1/cos θ` as `n/d` for the rational one.
    #[inline(always)]
    fn smith_factor<const M: u8>(&self, table: &LTable, w: DVec3) -> (f64, f64) {
        let wz = w.z;
        let (px, py) = (self.alpha_x * w.x, self.alpha_y * w.y);
        let rho = (px * px + py * py).sqrt();
        // ∞ at the pole (ρ = 0): both forms then select their far branch.
        let a = wz / rho;
        match M {
            CORRELATED | SEPARABLE => {
                let near = a < L_HI;
                let x = if near { a } else { L_HI } * L_PER_UNIT;
                let k = (x as i32).clamp(0, L_INTERVALS as i32 - 1);
                let t = 2.0 * (x - f64::from(k)) - 1.0;
                let c = &table[k as usize];
                // Estrin's scheme, as in beckmann_l.
                let t2 = t * t;
                let t4 = t2 * t2;
                let p01 = c[0] + c[1] * t;
                let p23 = c[2] + c[3] * t;
                let p45 = c[4] + c[5] * t;
                let l = (p01 + p23 * t2) + t4 * (p45 + c[6] * t2);
                (if near { wz + rho * l } else { wz }, 1.0)
            }
            _ => {
                // G1/cos θ = 1/wz for a ≥ 1.6, else (3.535 + 2.181 a)/(ρ (1 + 2.276 a + 2.577 a²)).
                let far = a >= 1.6;
                let n = if far { 1.0 } else { 3.535 + 2.181 * a };
                let d = if far {
                    wz
                } else {
                    rho * (1.0 + 2.276 * a + 2.577 * a * a)
                };
                (n, d)
            }
        }
    }

    /// The fused expression (valid for regular pairs only).
    #[inline(always)]
    fn fused<const M: u8>(&self, table: &LTable, wi: DVec3, wo: DVec3) -> f64 {
        let s = wi + wo;
        let len2 = s.length_squared();
        let sz2 = s.z * s.z;
        let (tx, ty) = (s.x * self.inv_alpha_x, s.y * self.inv_alpha_y);
        let e = exp(-(tx * tx + ty * ty) / sz2);
        let num_d = self.quarter_scale * e * len2 * len2;
        let den_d = self.pi_alpha_xy * sz2 * sz2;
        let (ni, di) = self.smith_factor::<M>(table, wi);
        let (no, d_o) = self.smith_factor::<M>(table, wo);
        match M {
            CORRELATED => {
                let (ci, co) = (wi.z, wo.z);
                num_d / (den_d * (co * ni + ci * no - ci * co))
            }
            SEPARABLE => num_d / (den_d * ni * no),
            _ => num_d * ni * no / (den_d * di * d_o),
        }
    }

    /// [`BeckmannFused::fused`] with the masking form as a run-time value.
    #[inline(always)]
    fn fused_dyn(&self, table: &LTable, wi: DVec3, wo: DVec3) -> f64 {
        match self.masking {
            FusedMasking::Correlated => self.fused::<CORRELATED>(table, wi, wo),
            FusedMasking::Separable => self.fused::<SEPARABLE>(table, wi, wo),
            FusedMasking::Rational => self.fused::<RATIONAL>(table, wi, wo),
        }
    }

    /// One pair: the fused expression when it holds, else the step-by-step form.
    #[inline(always)]
    #[must_use]
    pub fn eval(&self, wi: DVec3, wo: DVec3) -> f64 {
        if Self::regular(wi, wo) {
            self.fused_dyn(l_table_ref(), wi, wo)
        } else {
            self.stepwise(wi, wo)
        }
    }

    /// `out[k] = Rgb::splat(self.eval(pairs[k]))` with the widest vector unit the CPU has.
    pub fn eval_into(&self, pairs: &[[DVec3; 2]], out: &mut [Rgb]) {
        assert_eq!(pairs.len(), out.len(), "eval_into: lengths differ");
        // The level of the vector path (`BRDFKIT_SIMD`, capped at what the CPU has), so one
        // variable forces every batch kernel; all levels give the same bits.
        #[cfg(target_arch = "x86_64")]
        match crate::simd::level() {
            crate::simd::Level::Avx512 => {
                // SAFETY: the level is capped at the detected one, so the CPU has AVX-512.
                unsafe { self.eval_into_avx512(pairs, out) };
                return;
            }
            crate::simd::Level::Avx2 => {
                // SAFETY: as above, AVX2.
                unsafe { self.eval_into_avx2(pairs, out) };
                return;
            }
            _ => {}
        }
        self.eval_into_body(pairs, out);
    }

    #[cfg(target_arch = "x86_64")]
    #[target_feature(enable = "avx512f,avx512dq,avx512vl,avx2")]
    fn eval_into_avx512(&self, pairs: &[[DVec3; 2]], out: &mut [Rgb]) {
        self.eval_into_body(pairs, out);
    }

    #[cfg(target_arch = "x86_64")]
    #[target_feature(enable = "avx2")]
    fn eval_into_avx2(&self, pairs: &[[DVec3; 2]], out: &mut [Rgb]) {
        self.eval_into_body(pairs, out);
    }

    /// The loop itself, one per masking form: every pair through the fused expression (a
    /// straight loop the vectorizer takes whole), then the few irregular pairs again, step
    /// by step.
    #[inline(always)]
    fn eval_into_body(&self, pairs: &[[DVec3; 2]], out: &mut [Rgb]) {
        match self.masking {
            FusedMasking::Correlated => self.eval_into_loop::<CORRELATED>(pairs, out),
            FusedMasking::Separable => self.eval_into_loop::<SEPARABLE>(pairs, out),
            FusedMasking::Rational => self.eval_into_loop::<RATIONAL>(pairs, out),
        }
    }

    #[inline(always)]
    fn eval_into_loop<const M: u8>(&self, pairs: &[[DVec3; 2]], out: &mut [Rgb]) {
        let table = l_table_ref();
        // Counted in the vector loop, so the scalar pass below runs only when needed.
        let mut irregular = 0usize;
        for (o, [wi, wo]) in out.iter_mut().zip(pairs) {
            *o = Rgb::splat(self.fused::<M>(table, *wi, *wo));
            irregular += usize::from(!Self::regular(*wi, *wo));
        }
        if irregular == 0 {
            return;
        }
        for (o, [wi, wo]) in out.iter_mut().zip(pairs) {
            if !Self::regular(*wi, *wo) {
                *o = Rgb::splat(self.stepwise(*wi, *wo));
            }
        }
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::geometry::SplitMix64;
    use crate::microfacet::testing::hard_directions;

    fn rel(a: f64, b: f64) -> f64 {
        if a == b {
            0.0
        } else {
            (a - b).abs() / b.abs()
        }
    }

    /// Random pairs, hard pairs (grazing, the pole, opposite azimuths) and a few irregular
    /// ones (below the horizon, NaN, cos θ below 1e-20).
    fn test_pairs() -> Vec<[DVec3; 2]> {
        let mut rng = SplitMix64::new(21);
        let mut pairs: Vec<[DVec3; 2]> = (0..20_000)
            .map(|_| [rng.next_hemisphere(), rng.next_hemisphere()])
            .collect();
        let dirs = hard_directions();
        for &a in &dirs {
            for &b in &dirs {
                pairs.push([a, b]);
            }
        }
        pairs.push([DVec3::new(1.0, 0.0, 1e-30), DVec3::new(-1.0, 0.0, 1e-30)]);
        pairs.push([DVec3::new(f64::NAN, 0.0, 0.5), DVec3::Z]);
        pairs.push([DVec3::new(0.0, 0.0, -1.0), DVec3::Z]);
        // An odd count: the vector loop's remainder runs too.
        pairs.push([DVec3::Z, DVec3::Z]);
        pairs
    }

    fn all_forms() -> Vec<(Microfacet, f64)> {
        let mut out = Vec::new();
        for masking in [
            Masking::SmithCorrelated,
            Masking::SmithSeparable,
            Masking::SmithRational,
        ] {
            for (ax, ay) in [
                (0.3, 0.3),
                (1e-3, 1e-3),
                (1.0, 1.0),
                (0.5, 0.05),
                (1e-6, 0.2),
            ] {
                for scale in [1.0, std::f64::consts::FRAC_PI_4] {
                    out.push((Microfacet::new(Ndf::Beckmann, ax, ay, masking), scale));
                }
            }
        }
        out
    }

    #[test]
    fn fused_matches_the_stepwise_form() {
        let pairs = test_pairs();
        for (mf, scale) in all_forms() {
            let k = BeckmannFused::new(&mf, scale).unwrap();
            let mut worst: f64 = 0.0;
            for [wi, wo] in &pairs {
                let (got, want) = (k.eval(*wi, *wo), k.stepwise(*wi, *wo));
                assert!(
                    got.is_finite() && got >= 0.0,
                    "{mf:?}: f({wi}, {wo}) = {got}"
                );
                // exp(−t) turns a rounding of t into a relative error t times as large:
                // measured per unit of 1 + t (t = tan²θh/α² along each axis; ~1e-16 each).
                let h = (*wi + *wo).normalize();
                let t = ((h.x / mf.alpha_x).powi(2) + (h.y / mf.alpha_y).powi(2)) / (h.z * h.z);
                // Values below 1e-290 are the exp's subnormal tail: absolute there.
                if want.abs() > 1e-290 {
                    worst = worst.max(rel(got, want) / (1.0 + t));
                } else {
                    assert!(got < 1e-289, "{mf:?}: {got} vs {want}");
                }
            }
            println!("{mf:?} scale {scale}: worst {worst:e}");
            assert!(
                worst < 1e-14,
                "{mf:?}: worst relative difference per (1 + t) {worst:e}"
            );
        }
    }

    #[test]
    fn batch_is_the_scalar_eval_bit_for_bit() {
        let pairs = test_pairs();
        for (mf, scale) in all_forms() {
            let k = BeckmannFused::new(&mf, scale).unwrap();
            let mut out = vec![Rgb::splat(-1.0); pairs.len()];
            k.eval_into(&pairs, &mut out);
            // The baseline body as well (on an AVX machine eval_into takes a wider one).
            let mut base = vec![Rgb::splat(-1.0); pairs.len()];
            k.eval_into_body(&pairs, &mut base);
            // And the AVX2 one, which this machine's dispatch (AVX-512) skips.
            #[cfg(target_arch = "x86_64")]
            if std::arch::is_x86_feature_detected!("avx2") {
                let mut avx2 = vec![Rgb::splat(-1.0); pairs.len()];
                // SAFETY: the CPU has AVX2.
                unsafe { k.eval_into_avx2(&pairs, &mut avx2) };
                assert_eq!(avx2, base, "{mf:?}: AVX2 and baseline differ");
            }
            for (i, [wi, wo]) in pairs.iter().enumerate() {
                let want = k.eval(*wi, *wo);
                assert_eq!(out[i], Rgb::splat(want), "{mf:?}: pair {i} {wi} {wo}");
                assert_eq!(base[i], Rgb::splat(want), "{mf:?}: pair {i} (baseline)");
            }
        }
    }

    #[test]
    fn a_wrong_fused_term_is_caught() {
        // Dropping the |s|⁴ of D (i.e. using sz⁴ for hz⁴) must fail the comparison above.
        let mf = Microfacet::isotropic(Ndf::Beckmann, 0.3, Masking::SmithCorrelated);
        let k = BeckmannFused::new(&mf, 1.0).unwrap();
        let table = l_table_ref();
        let mut rng = SplitMix64::new(4);
        let mut worst: f64 = 0.0;
        for _ in 0..100 {
            let (wi, wo) = (rng.next_hemisphere(), rng.next_hemisphere());
            let len2 = (wi + wo).length_squared();
            let broken = k.fused_dyn(table, wi, wo) / (len2 * len2);
            worst = worst.max(rel(broken, k.stepwise(wi, wo)));
        }
        assert!(worst > 1e-13);
        // Forms the fusion does not cover are refused.
        let vcavity = Microfacet::isotropic(Ndf::Beckmann, 0.3, Masking::VCavity);
        assert!(BeckmannFused::new(&vcavity, 1.0).is_none());
        let ggx = Microfacet::isotropic(Ndf::Ggx, 0.3, Masking::SmithCorrelated);
        assert!(BeckmannFused::new(&ggx, 1.0).is_none());
        let tiny = Microfacet::isotropic(Ndf::Beckmann, 1e-9, Masking::SmithCorrelated);
        assert!(BeckmannFused::new(&tiny, 1.0).is_none());
    }
}
