//! The microfacet pieces in lane form ([`crate::simd::Real`]): the half vector, `D` and the
//! visibility `G / (4 cos θi cos θo)` of [`Microfacet`], operation by operation as the scalar
//! [`Microfacet::d`] and [`Microfacet::visibility`] (branches as selects), so a lobe built
//! from them (Cook-Torrance, Beckmann's V-cavity) joins the vector path. Only `exp` differs
//! from the scalar form (≤ 2 ulp). The Gaussian NDF (an `atan2`) has none ([`has_lanes`]).

use super::{l_table_ref, Masking, Microfacet, Ndf, L_HI, L_INTERVALS, L_PER_UNIT};
use crate::simd::{guard_cos, Real, V3};
use std::f64::consts::{FRAC_1_PI, PI};

/// True when `mf`'s D and visibility have a lane form.
#[must_use]
pub fn has_lanes(mf: &Microfacet) -> bool {
    mf.ndf != Ndf::Gaussian
}

/// glam's `(wi + wo).try_normalize()`: `h = s · (1/|s|)` and the lanes where it exists
/// (`1/|s|` finite and positive).
#[inline(always)]
pub fn half<R: Real>(wi: V3<R>, wo: V3<R>) -> (V3<R>, R::Mask) {
    let s = wi.plus(wo);
    let rcp = R::splat(1.0) / s.length_squared().sqrt();
    let ok = rcp.gt(R::splat(0.0)) & rcp.lt(R::splat(f64::INFINITY));
    let h = V3 {
        x: s.x * rcp,
        y: s.y * rcp,
        z: s.z * rcp,
    };
    (h, ok)
}

/// [`Microfacet::d`] (Beckmann or GGX).
#[inline(always)]
pub fn d<R: Real>(mf: &Microfacet, h: V3<R>) -> R {
    let zero = R::splat(0.0);
    let (ax, ay) = (mf.alpha_x, mf.alpha_y);
    let z2 = h.z * h.z;
    let (sx, sy) = (h.x / R::splat(ax), h.y / R::splat(ay));
    let v = match mf.ndf {
        Ndf::Ggx => {
            let t = sx * sx + sy * sy + z2;
            R::splat(FRAC_1_PI) / (R::splat(ax * ay) * t * t)
        }
        _ => {
            let e = (-(sx * sx + sy * sy) / z2).exp();
            let denom = R::splat(PI * ax * ay) * z2 * z2;
            R::select(denom.gt(zero), e / denom, zero)
        }
    };
    R::select(h.z.le(zero), zero, v)
}

/// `ρ(w)² = (αx wx)² + (αy wy)²`.
#[inline(always)]
fn rho2<R: Real>(mf: &Microfacet, w: V3<R>) -> R {
    let (px, py) = (R::splat(mf.alpha_x) * w.x, R::splat(mf.alpha_y) * w.y);
    px * px + py * py
}

/// The most lanes a vector has (f32 on AVX-512, two registers' worth).
const MAX_LANES: usize = 32;

/// The Beckmann Smith term `L(a)` from its Chebyshev table, the coefficients gathered per
/// lane (as the scalar `beckmann_l2`: `a` clamped to `[0, ∞)`, the interval to the last).
#[inline(always)]
pub fn beckmann_l<R: Real>(a: R) -> R {
    let table = l_table_ref();
    let x = a.max(R::splat(0.0)) * R::splat(L_PER_UNIT);
    // The interval of each lane, once (truncation as the scalar `x as usize`; x ≥ 0 or NaN,
    // which gives 0 both ways).
    let mut k = [0usize; MAX_LANES];
    for (i, k) in k.iter_mut().enumerate().take(R::WIDTH) {
        *k = (x.lane(i) as i32).clamp(0, L_INTERVALS as i32 - 1) as usize;
    }
    let t = R::splat(2.0) * (x - R::from_fn(|i| k[i] as f64)) - R::splat(1.0);
    let c = |j: usize| R::from_fn(|i| table[k[i]][j]);
    let t2 = t * t;
    let t4 = t2 * t2;
    let p01 = c(0) + c(1) * t;
    let p23 = c(2) + c(3) * t;
    let p45 = c(4) + c(5) * t;
    (p01 + p23 * t2) + t4 * (p45 + c(6) * t2)
}

/// [`Microfacet::smith_projected_area`] of one direction.
#[inline(always)]
fn area<R: Real>(mf: &Microfacet, w: V3<R>) -> R {
    let wz = w.z.abs();
    let rho2 = rho2(mf, w);
    match mf.ndf {
        Ndf::Ggx => R::splat(0.5) * (wz + (wz * wz + rho2).sqrt()),
        _ => {
            // As smith_projected_areas: beyond a = 6 (or at the pole) the area is wz.
            let far = (wz * wz).gt(R::splat(L_HI * L_HI) * rho2);
            let rho = rho2.sqrt();
            let a = wz / R::select(far, R::splat(1.0), rho);
            let l = beckmann_l(R::select(far, R::splat(L_HI), a));
            wz + R::select(far, R::splat(0.0), rho * l)
        }
    }
}

/// [`Microfacet::visibility`] for pairs above the horizon and their half vector.
#[inline(always)]
pub fn visibility<R: Real>(mf: &Microfacet, wi: V3<R>, wo: V3<R>, h: V3<R>) -> R {
    let (ci, co) = (guard_cos(wi.z), guard_cos(wo.z));
    let (quarter, one) = (R::splat(0.25), R::splat(1.0));
    match mf.masking {
        Masking::SmithCorrelated => quarter / (co * area(mf, wi) + ci * area(mf, wo) - ci * co),
        Masking::SmithSeparable => quarter / (area(mf, wi) * area(mf, wo)),
        Masking::SmithRational => {
            let per_cos = |w: V3<R>| match mf.ndf {
                Ndf::Ggx => one / area(mf, w),
                _ => {
                    let rho = rho2(mf, w).sqrt();
                    let a = w.z / rho;
                    let near = (R::splat(3.535) + R::splat(2.181) * a)
                        / (rho * (one + R::splat(2.276) * a + R::splat(2.577) * a * a));
                    // `a >= 1.6` as the scalar form tests it (a NaN `a` takes `near`).
                    R::select(R::splat(1.6).le(a), one / w.z, near)
                }
            };
            quarter * per_cos(wi) * per_cos(wo)
        }
        Masking::VCavity => {
            let d = R::splat(0.5) * (wi.dot(h) + wo.dot(h));
            let a = quarter / (ci * co);
            let b = R::splat(0.5) * h.z / (ci * d);
            let c = R::splat(0.5) * h.z / (co * d);
            // `a.min(b).min(c)` of f64, which ignores a NaN operand: `x.min(y)` here gives
            // `y` for a NaN `x`, and `a` is never NaN.
            c.min(b.min(a))
        }
    }
}
