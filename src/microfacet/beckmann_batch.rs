//! The Beckmann specular lobe `D(h) G(wi, wo) / (4 cos θi cos θo)` (F = 1) fused into one
//! branch-free expression per pair, so a loop over many pairs runs as vector code.
//!
//! With `s = wi + wo` (unnormalized; `h = s/|s|`), `tan²θh` along each axis needs no square
//! root and `D = exp(−((sx/αx)² + (sy/αy)²)/sz²) |s|⁴ / (π αx αy sz⁴)`. The Smith areas
//! `C(w) = wz + ρ L(wz/ρ)` (see [`super::Microfacet::smith_projected_area`]) use the same
//! Chebyshev table of `L`, its 7 coefficients gathered per lane. Everything then meets in one
//! division:
//!
//! | `g` | `f = scale · D · V` with `V =` | as one quotient |
//! |---|---|---|
//! | `smith` | `1 / (4 (cos θo C(wi) + cos θi C(wo) − cos θi cos θo))` | `e |s|⁴ / (4 π αx αy sz⁴ (…))` |
//! | `smith-separable` | `1 / (4 C(wi) C(wo))` | likewise |
//! | `smith-rational` | `(n_i/d_i)(n_o/d_o)/4`, Walter's G1 over cos θ | likewise |
//!
//! The expression is written once in lane form ([`crate::simd::Real`]): the `exp` is the
//! lanes' branch-free one ([`super::fast_exp::exp`] in f64, ≤ 2 ulp), the table coefficients
//! are gathered per lane. The scalar [`BeckmannFused::eval`] runs it at one f64 lane and the
//! Beckmann lobe's [`crate::simd::LaneLobe`] form at every vector width, so (Rust never fuses
//! a multiply and an add) the vector path of the Smith forms gives the bits of the scalar
//! `eval` on every level.
//!
//! The fused form holds for *regular* pairs: both cosines above `1e-20` and finite
//! components (then nothing in the quotient can overflow or underflow for `1e-8 ≤ α ≤ 1e8`).
//! The rest (below the horizon, grazing to 1e-20, NaN) go through the step-by-step
//! [`super::Microfacet::d`] and [`super::Microfacet::visibility`], which handle every limit.

use super::{lanes, Masking, Microfacet, Ndf, L_HI};
use crate::simd::{Lanes, Real, V3};
use glam::DVec3;
use std::f64::consts::PI;

/// Below this cosine a pair is not regular (see the module docs).
const MIN_COS: f64 = 1e-20;
/// The same in f32 lanes: `sz⁴ π αx αy` times the Smith denominator stays normal above it.
const MIN_COS_F32: f64 = 1e-4;
/// The roughness range over which the fused quotient cannot overflow or underflow.
const ALPHA_RANGE: (f64, f64) = (1e-8, 1e8);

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
    fn smith_factor<R: Real>(&self, w: V3<R>) -> (R, R) {
        let one = R::splat(1.0);
        let wz = w.z;
        let (px, py) = (R::splat(self.alpha_x) * w.x, R::splat(self.alpha_y) * w.y);
        let rho = (px * px + py * py).sqrt();
        // ∞ at the pole (ρ = 0): both forms then select their far branch.
        let a = wz / rho;
        match self.masking {
            FusedMasking::Correlated | FusedMasking::Separable => {
                let near = a.lt(R::splat(L_HI));
                let l = lanes::beckmann_l(R::select(near, a, R::splat(L_HI)));
                (R::select(near, wz + rho * l, wz), one)
            }
            FusedMasking::Rational => {
                // G1/cos θ = 1/wz for a ≥ 1.6, else (3.535 + 2.181 a)/(ρ (1 + 2.276 a + 2.577 a²)).
                let far = R::splat(1.6).le(a);
                let n = R::select(far, one, R::splat(3.535) + R::splat(2.181) * a);
                let d = R::select(
                    far,
                    wz,
                    rho * (one + R::splat(2.276) * a + R::splat(2.577) * a * a),
                );
                (n, d)
            }
        }
    }

    /// The fused expression (valid for regular lanes only).
    #[inline(always)]
    fn fused<R: Real>(&self, wi: V3<R>, wo: V3<R>) -> R {
        let s = wi.plus(wo);
        let len2 = s.length_squared();
        let sz2 = s.z * s.z;
        let (tx, ty) = (
            s.x * R::splat(self.inv_alpha_x),
            s.y * R::splat(self.inv_alpha_y),
        );
        let e = (-(tx * tx + ty * ty) / sz2).exp();
        let num_d = R::splat(self.quarter_scale) * e * len2 * len2;
        let den_d = R::splat(self.pi_alpha_xy) * sz2 * sz2;
        let (ni, di) = self.smith_factor(wi);
        let (no, d_o) = self.smith_factor(wo);
        match self.masking {
            FusedMasking::Correlated => {
                let (ci, co) = (wi.z, wo.z);
                num_d / (den_d * (co * ni + ci * no - ci * co))
            }
            FusedMasking::Separable => num_d / (den_d * ni * no),
            FusedMasking::Rational => num_d * ni * no / (den_d * di * d_o),
        }
    }

    /// The lobe at one lane vector of pairs above the horizon: the fused expression where it
    /// holds (*regular* lanes: both cosines above `1e-20`, `1e-4` in f32, whose quotient
    /// would underflow sooner, and a finite `|wi + wo|²`), the step-by-step form in f64 for
    /// the other lanes, only when some lane needs it.
    #[inline(always)]
    pub fn lanes<R: Real>(&self, wi: V3<R>, wo: V3<R>) -> R {
        let v = self.fused(wi, wo);
        let min_cos = R::splat_per(MIN_COS, MIN_COS_F32);
        let len2 = wi.plus(wo).length_squared();
        let regular = wi.z.gt(min_cos) & wo.z.gt(min_cos) & len2.lt(R::splat(f64::INFINITY));
        if (0..R::WIDTH).all(|i| R::mask_lane(regular, i)) {
            return v;
        }
        let dir = |w: V3<R>, i: usize| DVec3::new(w.x.lane(i), w.y.lane(i), w.z.lane(i));
        R::from_fn(|i| {
            if R::mask_lane(regular, i) {
                v.lane(i)
            } else {
                self.stepwise(dir(wi, i), dir(wo, i))
            }
        })
    }

    /// One pair: [`BeckmannFused::lanes`] at one f64 lane (so the scalar `eval` and every
    /// vector path run the same operations).
    #[inline(always)]
    #[must_use]
    pub fn eval(&self, wi: DVec3, wo: DVec3) -> f64 {
        let v = |w: DVec3| V3 {
            x: Lanes([w.x]),
            y: Lanes([w.y]),
            z: Lanes([w.z]),
        };
        let f: Lanes<f64, 1> = self.lanes(v(wi), v(wo));
        f.0[0]
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::geometry::SplitMix64;
    use crate::microfacet::testing::hard_directions;
    use crate::simd::Level;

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
    fn every_vector_level_is_the_scalar_eval_bit_for_bit() {
        // The Beckmann lobe's lane form is the fused expression at every width: the SoA
        // path at each level the CPU runs, and eval_batch, give eval's bits (irregular
        // pairs included, through the per-lane step-by-step form).
        let pairs = test_pairs();
        let soa = crate::simd::PairsSoa::<f64>::from_pairs(&pairs);
        for (mf, scale) in all_forms() {
            let mut lobe =
                crate::model::beckmann::Beckmann::anisotropic(mf.alpha_x, mf.alpha_y, mf.masking);
            lobe.lecture = scale != 1.0;
            let model = crate::model::Model::new(lobe);
            use crate::Brdf;
            assert!(model.simd_path());
            let mut batch = vec![crate::Rgb::splat(-1.0); pairs.len()];
            model.eval_batch(&pairs, &mut batch);
            for level in [Level::Baseline, Level::Avx2, Level::Avx512] {
                let mut out = crate::simd::RgbSoa::zeros(pairs.len());
                model.eval_soa_at(level, &soa, &mut out);
                for (i, [wi, wo]) in pairs.iter().enumerate() {
                    let want = model.eval(*wi, *wo);
                    let same = |g: crate::Rgb| {
                        g.to_array()
                            .iter()
                            .zip(want.to_array())
                            .all(|(a, b)| a.to_bits() == b.to_bits() || (a.is_nan() && b.is_nan()))
                    };
                    assert!(same(out.get(i)), "{mf:?} {level:?}: pair {i} {wi} {wo}");
                    assert!(same(batch[i]), "{mf:?} eval_batch: pair {i} {wi} {wo}");
                }
            }
        }
    }

    #[test]
    fn a_wrong_fused_term_is_caught() {
        // Dropping the |s|⁴ of D (i.e. using sz⁴ for hz⁴) must fail the comparison above.
        let mf = Microfacet::isotropic(Ndf::Beckmann, 0.3, Masking::SmithCorrelated);
        let k = BeckmannFused::new(&mf, 1.0).unwrap();
        let mut rng = SplitMix64::new(4);
        let mut worst: f64 = 0.0;
        for _ in 0..100 {
            let (wi, wo) = (rng.next_hemisphere(), rng.next_hemisphere());
            let len2 = (wi + wo).length_squared();
            let broken = k.eval(wi, wo) / (len2 * len2);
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
