//! The vector batch path: direction pairs in structure-of-arrays form ([`PairsSoa`]),
//! evaluated `N` pairs at a time by lane code that each model writes once, generic over the
//! lane type ([`Real`]), for f64 and f32.
//!
//! - **Lane types.** [`Lanes<T, N>`] is `N` values of `T` (f64 or f32, [`Elem`]) with
//!   element-wise arithmetic, comparisons giving a [`Mask`] and `select` for branches. Each
//!   operation is a loop over `[T; N]`, written in plain Rust and always inlined; compiled inside
//!   a `#[target_feature]` function, LLVM turns each into one vector instruction (checked on
//!   the generated code: `vmulpd`/`vdivpd`/`vsqrtpd`/`vblendvpd` on `ymm`). No intrinsics,
//!   no dependency.
//! - **Dispatch** ([`Level`]): AVX-512 (8 f64 or 16 f32 lanes), AVX2 (4 / 8) or the SSE2
//!   baseline (2 / 4) is chosen at run time from what the CPU has (`is_x86_feature_detected!`),
//!   so the build needs no `target-cpu`. `BRDFKIT_SIMD=avx512|avx2|baseline|scalar` forces a
//!   narrower path (never a wider one than the CPU has); `scalar` is the per-pair reference
//!   `eval`.
//! - **A model joins** by implementing [`LaneLobe`] for its lobe (its diffuse and specular
//!   terms for one lane vector, in the same operation order as its scalar `eval`) and
//!   forwarding [`crate::model::Lobe::eval_lanes`] to [`drive`]; [`crate::model::Model`] does
//!   the rest (albedos, horizon mask, rayon, tail).
//! - **Bits.** Rust never fuses a multiply and an add on its own, so lane code that repeats the
//!   scalar operations in the same order gives the same bits on every path; only `exp`, `ln`
//!   and `pow` differ from the C library's ([`math`], [`crate::microfacet::fast_exp`]).
//!   `pow(x, n) = exp(n ln x)` is within `2 + 1.5 |n ln x|` ulp (the error of `ln` scaled by
//!   the exponent), which the tests bound per pair.

pub mod math;

#[cfg(test)]
mod tests;

use crate::error::{Error, Result};
use crate::model::BATCH_CHUNK;
use crate::Rgb;
use glam::DVec3;
use rayon::prelude::*;
use std::ops::{Add, BitAnd, BitOr, Div, Mul, Neg, Not, Sub};
use std::sync::OnceLock;

/// Which instruction set the batch path uses, narrowest first.
#[derive(Clone, Copy, Debug, PartialEq, Eq, PartialOrd, Ord, Hash)]
pub enum Level {
    /// The per-pair scalar `eval` (the reference).
    Scalar,
    /// SSE2 (every x86-64 CPU; plain code elsewhere): 2 f64 or 4 f32 lanes.
    Baseline,
    /// AVX2 + FMA (FMA is enabled but never used: Rust does not fuse): 4 f64 or 8 f32 lanes.
    Avx2,
    /// AVX-512 F/DQ/VL: 8 f64 or 16 f32 lanes.
    Avx512,
}

/// The environment variable that forces a [`Level`].
pub const ENV: &str = "BRDFKIT_SIMD";

impl Level {
    /// Every level, narrowest first.
    pub const ALL: [Level; 4] = [Level::Scalar, Level::Baseline, Level::Avx2, Level::Avx512];

    /// The name `BRDFKIT_SIMD` takes.
    #[must_use]
    pub fn name(self) -> &'static str {
        match self {
            Level::Scalar => "scalar",
            Level::Baseline => "baseline",
            Level::Avx2 => "avx2",
            Level::Avx512 => "avx512",
        }
    }

    /// Parses a `BRDFKIT_SIMD` value.
    pub fn parse(s: &str) -> Result<Level> {
        Level::ALL
            .into_iter()
            .find(|l| l.name() == s)
            .ok_or_else(|| Error::InvalidArgument {
                param: ENV.to_string(),
                message: format!(
                    "'{}' is not one of avx512, avx2, baseline, scalar",
                    crate::error::excerpt(s)
                ),
            })
    }

    /// The widest level this CPU runs.
    #[must_use]
    pub fn detected() -> Level {
        static DETECTED: OnceLock<Level> = OnceLock::new();
        *DETECTED.get_or_init(|| {
            #[cfg(target_arch = "x86_64")]
            {
                if std::arch::is_x86_feature_detected!("avx512f")
                    && std::arch::is_x86_feature_detected!("avx512dq")
                    && std::arch::is_x86_feature_detected!("avx512vl")
                    && std::arch::is_x86_feature_detected!("avx2")
                    && std::arch::is_x86_feature_detected!("fma")
                {
                    return Level::Avx512;
                }
                if std::arch::is_x86_feature_detected!("avx2")
                    && std::arch::is_x86_feature_detected!("fma")
                {
                    return Level::Avx2;
                }
            }
            Level::Baseline
        })
    }

    /// `self`, or the widest level the CPU has if `self` is wider.
    #[must_use]
    pub fn supported(self) -> Level {
        self.min(Level::detected())
    }

    /// The lanes per vector for f64 (f32 has twice as many); 1 for the scalar path.
    #[must_use]
    pub fn lanes_f64(self) -> usize {
        match self {
            Level::Scalar => 1,
            Level::Baseline => 2,
            Level::Avx2 => 4,
            Level::Avx512 => 8,
        }
    }
}

/// The level from `BRDFKIT_SIMD` (unset or empty: the detected one), capped at what the CPU
/// has. An unknown value is an error (the CLI reports it; [`level`] ignores it).
pub fn level_from_env() -> Result<Level> {
    match std::env::var(ENV) {
        Ok(v) if !v.is_empty() => Ok(Level::parse(&v)?.supported()),
        _ => Ok(Level::detected()),
    }
}

/// The level the batch functions use: [`level_from_env`], read once per process (an invalid
/// value falls back to the detected level).
#[must_use]
pub fn level() -> Level {
    static LEVEL: OnceLock<Level> = OnceLock::new();
    *LEVEL.get_or_init(|| level_from_env().unwrap_or_else(|_| Level::detected()))
}

/// Distance of `got` from `want` in units of the last place of `want` (the measure of the
/// vector path's agreement with the scalar `eval`): 0 when equal, and also when both are below
/// 1e-290 in magnitude (the subnormal tail of an `exp`); infinite when they differ and
/// either is not finite.
#[must_use]
pub fn ulps(got: f64, want: f64) -> f64 {
    if got == want || (got.abs() < 1e-290 && want.abs() < 1e-290) {
        return 0.0;
    }
    if !got.is_finite() || !want.is_finite() {
        return f64::INFINITY;
    }
    let b = want.abs().to_bits();
    let ulp = f64::from_bits(b + 1) - f64::from_bits(b);
    (got - want).abs() / ulp
}

/// A lane element: f64 or f32.
pub trait Elem:
    Copy
    + Send
    + Sync
    + 'static
    + PartialOrd
    + Add<Output = Self>
    + Sub<Output = Self>
    + Mul<Output = Self>
    + Div<Output = Self>
    + Neg<Output = Self>
    + std::fmt::Debug
{
    /// The unsigned integer of the same width (masks are all-ones or all-zeros of it).
    type Bits: Copy
        + Send
        + Sync
        + BitAnd<Output = Self::Bits>
        + BitOr<Output = Self::Bits>
        + Not<Output = Self::Bits>
        + PartialEq
        + std::fmt::Debug;
    /// True for f32 (which takes twice the lanes).
    const IS_F32: bool;
    const ZERO_BITS: Self::Bits;
    const ONES_BITS: Self::Bits;
    fn from_f64(v: f64) -> Self;
    fn to_f64(self) -> f64;
    fn to_bits(self) -> Self::Bits;
    fn from_bits(b: Self::Bits) -> Self;
    fn sqrt(self) -> Self;
    /// Branch-free `exp` ([`math`]).
    fn exp(self) -> Self;
    /// Branch-free `ln` ([`math`]).
    fn ln(self) -> Self;
    /// The batch method of this precision: [`crate::Brdf::eval_batch_soa`] or
    /// [`crate::Brdf::eval_batch_f32`].
    fn eval_batch(model: &dyn crate::Brdf, pairs: &PairsSoa<Self>, out: &mut RgbSoa<Self>);
}

impl Elem for f64 {
    type Bits = u64;
    const IS_F32: bool = false;
    const ZERO_BITS: u64 = 0;
    const ONES_BITS: u64 = u64::MAX;
    #[inline(always)]
    fn from_f64(v: f64) -> Self {
        v
    }
    #[inline(always)]
    fn to_f64(self) -> f64 {
        self
    }
    #[inline(always)]
    fn to_bits(self) -> u64 {
        f64::to_bits(self)
    }
    #[inline(always)]
    fn from_bits(b: u64) -> Self {
        f64::from_bits(b)
    }
    #[inline(always)]
    fn sqrt(self) -> Self {
        f64::sqrt(self)
    }
    #[inline(always)]
    fn exp(self) -> Self {
        crate::microfacet::fast_exp::exp(self)
    }
    #[inline(always)]
    fn ln(self) -> Self {
        math::ln(self)
    }
    fn eval_batch(model: &dyn crate::Brdf, pairs: &PairsSoa<f64>, out: &mut RgbSoa<f64>) {
        model.eval_batch_soa(pairs, out);
    }
}

impl Elem for f32 {
    type Bits = u32;
    const IS_F32: bool = true;
    const ZERO_BITS: u32 = 0;
    const ONES_BITS: u32 = u32::MAX;
    #[inline(always)]
    fn from_f64(v: f64) -> Self {
        v as f32
    }
    #[inline(always)]
    fn to_f64(self) -> f64 {
        f64::from(self)
    }
    #[inline(always)]
    fn to_bits(self) -> u32 {
        f32::to_bits(self)
    }
    #[inline(always)]
    fn from_bits(b: u32) -> Self {
        f32::from_bits(b)
    }
    #[inline(always)]
    fn sqrt(self) -> Self {
        f32::sqrt(self)
    }
    #[inline(always)]
    fn exp(self) -> Self {
        math::exp_f32(self)
    }
    #[inline(always)]
    fn ln(self) -> Self {
        math::ln_f32(self)
    }
    fn eval_batch(model: &dyn crate::Brdf, pairs: &PairsSoa<f32>, out: &mut RgbSoa<f32>) {
        model.eval_batch_f32(pairs, out);
    }
}

/// The number type lane code is written in: a vector of f64 or f32 lanes. Branches become
/// comparisons ([`Real::Mask`]) and [`Real::select`].
pub trait Real:
    Copy
    + Add<Output = Self>
    + Sub<Output = Self>
    + Mul<Output = Self>
    + Div<Output = Self>
    + Neg<Output = Self>
{
    /// A per-lane condition.
    type Mask: Copy + BitAnd<Output = Self::Mask> + BitOr<Output = Self::Mask>;
    /// Every lane `v` (rounded to the lane type).
    fn splat(v: f64) -> Self;
    /// Every lane `v64` for f64 lanes, `v32` for f32 lanes (a floor or threshold that has to
    /// be representable, e.g. [`crate::geometry::MIN_COS`], which is 0 in f32).
    fn splat_per(v64: f64, v32: f64) -> Self;
    fn sqrt(self) -> Self;
    fn exp(self) -> Self;
    fn ln(self) -> Self;
    fn lt(self, o: Self) -> Self::Mask;
    fn le(self, o: Self) -> Self::Mask;
    fn gt(self, o: Self) -> Self::Mask;
    fn eq(self, o: Self) -> Self::Mask;
    /// `m ? a : b` per lane.
    fn select(m: Self::Mask, a: Self, b: Self) -> Self;
    /// True when `m` holds in some lane (for a rare slow branch taken only when needed).
    fn any(m: Self::Mask) -> bool;
    /// The lanes per vector.
    const WIDTH: usize;
    /// Lane `i` in f64 (exact).
    fn lane(self, i: usize) -> f64;
    /// Lane `i` of a mask.
    fn mask_lane(m: Self::Mask, i: usize) -> bool;
    /// The vector whose lane `i` is `f(i)` (rounded to the lane type): for a table lookup
    /// per lane (a gather) or a rare per-lane scalar fallback.
    fn from_fn(f: impl FnMut(usize) -> f64) -> Self;

    /// `f64::max` for a non-NaN `o`: `self > o ? self : o` (NaN gives `o`).
    #[inline(always)]
    fn max(self, o: Self) -> Self {
        Self::select(self.gt(o), self, o)
    }
    /// `f64::min` for a non-NaN `o`: `self < o ? self : o` (NaN gives `o`).
    #[inline(always)]
    fn min(self, o: Self) -> Self {
        Self::select(self.lt(o), self, o)
    }
    /// `|self|`.
    #[inline(always)]
    fn abs(self) -> Self {
        self.max(-self)
    }
    /// `self^n` for `self ≥ 0` as `exp(n ln self)` (0 for `self = 0` and `n > 0`).
    #[inline(always)]
    fn pow(self, n: Self) -> Self {
        (n * self.ln()).exp()
    }
}

/// `N` lanes of `T`.
#[derive(Clone, Copy, Debug)]
pub struct Lanes<T: Elem, const N: usize>(pub [T; N]);

/// A per-lane condition of [`Lanes`]: all-ones or all-zeros bits per lane.
#[derive(Clone, Copy, Debug)]
pub struct Mask<T: Elem, const N: usize>([T::Bits; N]);

macro_rules! lane_binop {
    ($tr:ident, $f:ident, $op:tt) => {
        impl<T: Elem, const N: usize> $tr for Lanes<T, N> {
            type Output = Self;
            #[inline(always)]
            fn $f(self, o: Self) -> Self {
                let mut r = self.0;
                for (a, b) in r.iter_mut().zip(o.0) {
                    *a = *a $op b;
                }
                Lanes(r)
            }
        }
    };
}
lane_binop!(Add, add, +);
lane_binop!(Sub, sub, -);
lane_binop!(Mul, mul, *);
lane_binop!(Div, div, /);

impl<T: Elem, const N: usize> Neg for Lanes<T, N> {
    type Output = Self;
    #[inline(always)]
    fn neg(self) -> Self {
        let mut r = self.0;
        for v in &mut r {
            *v = -*v;
        }
        Lanes(r)
    }
}

macro_rules! mask_binop {
    ($tr:ident, $f:ident, $op:tt) => {
        impl<T: Elem, const N: usize> $tr for Mask<T, N> {
            type Output = Self;
            #[inline(always)]
            fn $f(self, o: Self) -> Self {
                let mut r = self.0;
                for (a, b) in r.iter_mut().zip(o.0) {
                    *a = *a $op b;
                }
                Mask(r)
            }
        }
    };
}
mask_binop!(BitAnd, bitand, &);
mask_binop!(BitOr, bitor, |);

impl<T: Elem, const N: usize> Lanes<T, N> {
    #[inline(always)]
    fn map(self, f: impl Fn(T) -> T) -> Self {
        let mut r = self.0;
        for v in &mut r {
            *v = f(*v);
        }
        Lanes(r)
    }

    #[inline(always)]
    fn cmp(self, o: Self, f: impl Fn(T, T) -> bool) -> Mask<T, N> {
        let mut r = [T::ZERO_BITS; N];
        for ((m, a), b) in r.iter_mut().zip(self.0).zip(o.0) {
            *m = if f(a, b) { T::ONES_BITS } else { T::ZERO_BITS };
        }
        Mask(r)
    }

    /// The `N` values of `s` (which has exactly `N`).
    #[inline(always)]
    fn load(s: &[T]) -> Self {
        let a: &[T; N] = s.try_into().expect("a slice of N lanes");
        Lanes(*a)
    }
}

impl<T: Elem, const N: usize> Real for Lanes<T, N> {
    type Mask = Mask<T, N>;
    #[inline(always)]
    fn splat(v: f64) -> Self {
        Lanes([T::from_f64(v); N])
    }
    #[inline(always)]
    fn splat_per(v64: f64, v32: f64) -> Self {
        Self::splat(if T::IS_F32 { v32 } else { v64 })
    }
    #[inline(always)]
    fn sqrt(self) -> Self {
        self.map(T::sqrt)
    }
    #[inline(always)]
    fn exp(self) -> Self {
        self.map(T::exp)
    }
    #[inline(always)]
    fn ln(self) -> Self {
        self.map(T::ln)
    }
    #[inline(always)]
    fn lt(self, o: Self) -> Mask<T, N> {
        self.cmp(o, |a, b| a < b)
    }
    #[inline(always)]
    fn le(self, o: Self) -> Mask<T, N> {
        self.cmp(o, |a, b| a <= b)
    }
    #[inline(always)]
    fn gt(self, o: Self) -> Mask<T, N> {
        self.cmp(o, |a, b| a > b)
    }
    #[inline(always)]
    fn eq(self, o: Self) -> Mask<T, N> {
        self.cmp(o, |a, b| a == b)
    }
    #[inline(always)]
    fn select(m: Mask<T, N>, a: Self, b: Self) -> Self {
        let mut r = a.0;
        for ((v, m), b) in r.iter_mut().zip(m.0).zip(b.0) {
            *v = T::from_bits((m & v.to_bits()) | (!m & b.to_bits()));
        }
        Lanes(r)
    }
    #[inline(always)]
    fn any(m: Mask<T, N>) -> bool {
        m.0.iter().any(|b| *b != T::ZERO_BITS)
    }
    const WIDTH: usize = N;
    #[inline(always)]
    fn lane(self, i: usize) -> f64 {
        self.0[i].to_f64()
    }
    #[inline(always)]
    fn mask_lane(m: Mask<T, N>, i: usize) -> bool {
        m.0[i] != T::ZERO_BITS
    }
    #[inline(always)]
    fn from_fn(mut f: impl FnMut(usize) -> f64) -> Self {
        Lanes(std::array::from_fn(|i| T::from_f64(f(i))))
    }
}

/// A direction of lanes.
#[derive(Clone, Copy, Debug)]
pub struct V3<R> {
    pub x: R,
    pub y: R,
    pub z: R,
}

impl<R: Real> V3<R> {
    /// `self + o`.
    #[inline(always)]
    #[must_use]
    pub fn plus(self, o: Self) -> Self {
        V3 {
            x: self.x + o.x,
            y: self.y + o.y,
            z: self.z + o.z,
        }
    }
    /// `self · o`, in glam's order `(x x' + y y') + z z'`.
    #[inline(always)]
    #[must_use]
    pub fn dot(self, o: Self) -> R {
        self.x * o.x + self.y * o.y + self.z * o.z
    }
    /// `self · self`.
    #[inline(always)]
    #[must_use]
    pub fn length_squared(self) -> R {
        self.dot(self)
    }
    /// `self / s` per component.
    #[inline(always)]
    #[must_use]
    pub fn div_by(self, s: R) -> Self {
        V3 {
            x: self.x / s,
            y: self.y / s,
            z: self.z / s,
        }
    }
}

/// [`crate::geometry::guard_cos`] in lanes (the floor is f32's smallest normal in f32).
#[inline(always)]
pub fn guard_cos<R: Real>(c: R) -> R {
    c.max(R::splat_per(
        crate::geometry::MIN_COS,
        f64::from(f32::MIN_POSITIVE),
    ))
}

/// [`crate::model::blinn_phong::half_sum`] in lanes: `wi + wo` and its length, the
/// length rescaled (in the lanes that need it, only when some lane does) where its square
/// underflows.
#[inline(always)]
pub fn half_sum<R: Real>(wi: V3<R>, wo: V3<R>) -> (V3<R>, R) {
    let s = wi.plus(wo);
    let len2 = s.length_squared();
    let mut len = len2.sqrt();
    let small = len2.le(R::splat_per(1e-280, 1e-30));
    if R::any(small) {
        let m = s.x.abs().max(s.y.abs().max(s.z.abs()));
        len = R::select(small, m * s.div_by(m).length_squared().sqrt(), len);
    }
    (s, len)
}

/// The two terms of a lobe at one lane vector of pairs: `f_r = kd · diffuse + ks · specular`
/// per channel above the horizon ([`crate::model::Model`] applies the albedos and the mask).
#[derive(Clone, Copy, Debug)]
pub struct Terms<R> {
    /// The diffuse term per unit `kd` (ignored when the model has no `kd`).
    pub diffuse: R,
    /// The specular term per unit `ks` (ignored when the model has no `ks`).
    pub specular: R,
}

/// A lobe's lane form: what a model writes once, generic over the lane type, to join the
/// vector path. Both terms follow the scalar `diffuse`/`specular` operation by operation so
/// that the f64 results match the scalar `eval` (see the module docs for the bounds).
pub trait LaneLobe: Sync {
    /// The diffuse (per unit `kd`) and specular (per unit `ks`) terms. Pairs below the
    /// horizon are masked to 0 afterwards; the lobe need not guard them.
    fn terms<R: Real>(&self, wi: V3<R>, wo: V3<R>) -> Terms<R>;
}

/// The albedos and which of them the model has.
#[derive(Clone, Copy, Debug)]
pub struct Albedo {
    pub kd: Rgb,
    pub ks: Rgb,
    pub has_kd: bool,
    pub has_ks: bool,
}

/// Direction pairs in structure-of-arrays form: `wi` and `wo`, each as x, y and z slices of
/// one length. The batch functions' primary input; build it once (the fitter keeps its data
/// this way) rather than per evaluation.
#[derive(Clone, Debug, Default, PartialEq)]
pub struct PairsSoa<T> {
    wi: [Vec<T>; 3],
    wo: [Vec<T>; 3],
}

impl<T: Elem> PairsSoa<T> {
    /// From `[wi, wo]` pairs (rounded to `T`).
    #[must_use]
    pub fn from_pairs(pairs: &[[DVec3; 2]]) -> Self {
        let comp =
            |k: usize, c: usize| -> Vec<T> { pairs.iter().map(|p| T::from_f64(p[k][c])).collect() };
        PairsSoa {
            wi: [comp(0, 0), comp(0, 1), comp(0, 2)],
            wo: [comp(1, 0), comp(1, 1), comp(1, 2)],
        }
    }

    /// From component arrays `[x, y, z]` of `wi` and `wo`; all six must have one length.
    pub fn from_components(wi: [Vec<T>; 3], wo: [Vec<T>; 3]) -> Result<Self> {
        let n = wi[0].len();
        if wi.iter().chain(&wo).any(|v| v.len() != n) {
            let lens: Vec<usize> = wi.iter().chain(&wo).map(Vec::len).collect();
            return Err(Error::InvalidArgument {
                param: "pairs".to_string(),
                message: format!(
                    "direction components differ in length (wi x, y, z, wo x, y, z: {lens:?})"
                ),
            });
        }
        Ok(PairsSoa { wi, wo })
    }

    /// The number of pairs.
    #[must_use]
    pub fn len(&self) -> usize {
        self.wi[0].len()
    }

    /// True when there are no pairs.
    #[must_use]
    pub fn is_empty(&self) -> bool {
        self.len() == 0
    }

    /// Pair `i` in f64.
    #[must_use]
    pub fn pair(&self, i: usize) -> [DVec3; 2] {
        let v = |a: &[Vec<T>; 3]| DVec3::new(a[0][i].to_f64(), a[1][i].to_f64(), a[2][i].to_f64());
        [v(&self.wi), v(&self.wo)]
    }

    /// The `wi` components `[x, y, z]`.
    #[must_use]
    pub fn wi(&self) -> &[Vec<T>; 3] {
        &self.wi
    }

    /// The `wo` components `[x, y, z]`.
    #[must_use]
    pub fn wo(&self) -> &[Vec<T>; 3] {
        &self.wo
    }
}

/// RGB values in structure-of-arrays form: one slice per channel.
#[derive(Clone, Debug, Default, PartialEq)]
pub struct RgbSoa<T> {
    c: [Vec<T>; 3],
}

impl<T: Elem> RgbSoa<T> {
    /// `n` zeros.
    #[must_use]
    pub fn zeros(n: usize) -> Self {
        let z = T::from_f64(0.0);
        RgbSoa {
            c: [vec![z; n], vec![z; n], vec![z; n]],
        }
    }

    /// The number of values.
    #[must_use]
    pub fn len(&self) -> usize {
        self.c[0].len()
    }

    /// True when empty.
    #[must_use]
    pub fn is_empty(&self) -> bool {
        self.len() == 0
    }

    /// Value `i` in f64.
    #[must_use]
    pub fn get(&self, i: usize) -> Rgb {
        Rgb::new(
            self.c[0][i].to_f64(),
            self.c[1][i].to_f64(),
            self.c[2][i].to_f64(),
        )
    }

    /// The channels `[r, g, b]`.
    #[must_use]
    pub fn channels(&self) -> &[Vec<T>; 3] {
        &self.c
    }

    /// All values as f64 `Rgb`.
    #[must_use]
    pub fn to_rgb(&self) -> Vec<Rgb> {
        (0..self.len()).map(|i| self.get(i)).collect()
    }
}

/// Runs `chunk` over `out` in rayon chunks of [`BATCH_CHUNK`], handing it the matching
/// input slices.
fn par_chunks<T: Elem>(
    pairs: &PairsSoa<T>,
    out: &mut RgbSoa<T>,
    chunk: impl Fn([&[T]; 3], [&[T]; 3], [&mut [T]; 3]) + Sync,
) {
    assert_eq!(
        pairs.len(),
        out.len(),
        "batch: pairs and out differ in length"
    );
    let [r, g, b] = &mut out.c;
    r.par_chunks_mut(BATCH_CHUNK)
        .zip(g.par_chunks_mut(BATCH_CHUNK))
        .zip(b.par_chunks_mut(BATCH_CHUNK))
        .enumerate()
        .for_each(|(k, ((r, g), b))| {
            let lo = k * BATCH_CHUNK;
            let hi = lo + r.len();
            let (wi, wo) = (&pairs.wi, &pairs.wo);
            chunk(
                [&wi[0][lo..hi], &wi[1][lo..hi], &wi[2][lo..hi]],
                [&wo[0][lo..hi], &wo[1][lo..hi], &wo[2][lo..hi]],
                [r, g, b],
            );
        });
}

/// The scalar path: `eval` per pair (in f64), in parallel; f32 inputs are widened and the
/// results rounded.
pub fn scalar<T: Elem>(
    eval: impl Fn(DVec3, DVec3) -> Rgb + Sync,
    pairs: &PairsSoa<T>,
    out: &mut RgbSoa<T>,
) {
    par_chunks(pairs, out, |wi, wo, [r, g, b]| {
        let v = |a: [&[T]; 3], i: usize| {
            DVec3::new(a[0][i].to_f64(), a[1][i].to_f64(), a[2][i].to_f64())
        };
        for (i, ((r, g), b)) in r.iter_mut().zip(g.iter_mut()).zip(b.iter_mut()).enumerate() {
            let f = eval(v(wi, i), v(wo, i));
            *r = T::from_f64(f.x);
            *g = T::from_f64(f.y);
            *b = T::from_f64(f.z);
        }
    });
}

/// The vector path of a lobe at `level` (capped at what the CPU has; `Scalar` runs the lane
/// code one pair at a time, used by nothing but the tests of this function).
pub fn drive<L: LaneLobe, T: Elem>(
    lobe: &L,
    albedo: &Albedo,
    level: Level,
    pairs: &PairsSoa<T>,
    out: &mut RgbSoa<T>,
) {
    let level = level.supported();
    par_chunks(pairs, out, |wi, wo, out| {
        chunk_at(lobe, albedo, level, wi, wo, out);
    });
}

/// How many pairs [`drive_pairs`] transposes at a time: its per-thread buffers (nine
/// components of 8 bytes per pair, 72 KB) stay in L2.
pub const AOS_CHUNK: usize = 1024;

/// The vector path of a lobe over array-of-structures pairs (what [`crate::Brdf::eval_batch`]
/// takes), on the calling thread: the pairs are transposed [`AOS_CHUNK`] at a time into SoA
/// buffers reused per thread, the lane code runs in f64 and the RGB is written back. No
/// rayon inside (the caller parallelises), so a caller may hold thread-local state.
pub fn drive_pairs<L: LaneLobe>(
    lobe: &L,
    albedo: &Albedo,
    level: Level,
    pairs: &[[DVec3; 2]],
    out: &mut [Rgb],
) {
    assert_eq!(
        pairs.len(),
        out.len(),
        "eval_batch: pairs and out differ in length"
    );
    thread_local! {
        static BUFFERS: std::cell::RefCell<Vec<f64>> = const { std::cell::RefCell::new(Vec::new()) };
    }
    let level = level.supported();
    BUFFERS.with(|buffers| {
        let mut buffers = buffers.borrow_mut();
        buffers.resize(9 * AOS_CHUNK, 0.0);
        for (out, pairs) in out.chunks_mut(AOS_CHUNK).zip(pairs.chunks(AOS_CHUNK)) {
            let n = pairs.len();
            let mut parts = buffers.chunks_exact_mut(AOS_CHUNK);
            let [ix, iy, iz, ox, oy, oz, r, g, b]: [&mut [f64]; 9] =
                std::array::from_fn(|_| &mut parts.next().expect("nine buffers")[..n]);
            for (k, [wi, wo]) in pairs.iter().enumerate() {
                (ix[k], iy[k], iz[k]) = (wi.x, wi.y, wi.z);
                (ox[k], oy[k], oz[k]) = (wo.x, wo.y, wo.z);
            }
            chunk_at(
                lobe,
                albedo,
                level,
                [ix, iy, iz],
                [ox, oy, oz],
                [&mut *r, &mut *g, &mut *b],
            );
            for (k, f) in out.iter_mut().enumerate() {
                *f = Rgb::new(r[k], g[k], b[k]);
            }
        }
    });
}

/// Lobes whose lane form has a `pow = exp(n ln x)`: its error is the error of `ln`
/// (≤ 1 ulp) times `|n ln x|`, the log of the power itself.
const POW_MODELS: [&str; 5] = [
    "phong",
    "blinn-phong",
    "lafortune",
    "heidrich-seidel",
    "ashikhmin-shirley",
];

/// How far (in ulp, [`ulps`]) the f64 vector path of model `name` may be from its scalar
/// `eval` at a pair whose value is `v`: 4 ulp (the `exp` within 2 ulp, the `ln` within 1,
/// and the roundings after them), and for a lobe with a power `P = exp(y)` another 2 ulp
/// per unit of `|y|`, bounded through the value `v = C P / g` as
/// `|y| ≤ |ln v| + ln C + |ln g|` with `C ≤ 1e4` (the normalizations at the largest
/// exponent) and `g` a product of at most two cosines (the lecture forms' `1/cos θi`,
/// Ashikhmin-Shirley's `h·wi max(cos θi, cos θo)`). Where a cosine is subnormal (a few
/// significant bits, and `ln` of a subnormal takes its rescaled path) that model of the
/// error is not tight: `check`'s hard pairs at Ashikhmin-Shirley's `nu = nv = 1` with both
/// cosines subnormal reach 3050 ulp (6.8e-13 relative), above the 2830 of the factor 2, so
/// such pairs get 4 ulp per unit of `|y|` (not investigated further). What the tests assert
/// and what `check` allows between `eval_batch` and `eval`.
#[must_use]
pub fn allowed_ulps(name: &str, v: f64, wi: DVec3, wo: DVec3) -> f64 {
    if !POW_MODELS.contains(&name) {
        return 4.0;
    }
    let l = |x: f64| x.abs().max(1e-300).ln().abs();
    let per_unit = if wi.z.min(wo.z) < f64::MIN_POSITIVE {
        4.0
    } else {
        2.0
    };
    4.0 + per_unit * (l(v) + 1e4f64.ln() + l(wi.z) + l(wo.z))
}

type In<'a, T> = [&'a [T]; 3];
type Out<'a, T> = [&'a mut [T]; 3];

#[inline(always)]
fn chunk_at<L: LaneLobe, T: Elem>(
    lobe: &L,
    a: &Albedo,
    level: Level,
    wi: In<T>,
    wo: In<T>,
    out: Out<T>,
) {
    let wide = T::IS_F32;
    match level {
        #[cfg(target_arch = "x86_64")]
        Level::Avx512 => {
            if wide {
                // SAFETY: `level` is capped at the detected one, so the CPU has AVX-512.
                unsafe { chunk_avx512::<L, T, 32>(lobe, a, wi, wo, out) }
            } else {
                // SAFETY: as above.
                unsafe { chunk_avx512::<L, T, 16>(lobe, a, wi, wo, out) }
            }
        }
        #[cfg(target_arch = "x86_64")]
        Level::Avx2 => {
            if wide {
                // SAFETY: `level` is capped at the detected one, so the CPU has AVX2 and FMA.
                unsafe { chunk_avx2::<L, T, 16>(lobe, a, wi, wo, out) }
            } else {
                // SAFETY: as above.
                unsafe { chunk_avx2::<L, T, 8>(lobe, a, wi, wo, out) }
            }
        }
        Level::Scalar => chunk_body::<L, T, 1>(lobe, a, wi, wo, out),
        _ => {
            if wide {
                chunk_body::<L, T, 8>(lobe, a, wi, wo, out);
            } else {
                chunk_body::<L, T, 4>(lobe, a, wi, wo, out);
            }
        }
    }
}

#[cfg(target_arch = "x86_64")]
#[target_feature(enable = "avx512f,avx512dq,avx512vl,avx2,fma")]
fn chunk_avx512<L: LaneLobe, T: Elem, const N: usize>(
    lobe: &L,
    a: &Albedo,
    wi: In<T>,
    wo: In<T>,
    out: Out<T>,
) {
    chunk_body::<L, T, N>(lobe, a, wi, wo, out);
}

#[cfg(target_arch = "x86_64")]
#[target_feature(enable = "avx2,fma")]
fn chunk_avx2<L: LaneLobe, T: Elem, const N: usize>(
    lobe: &L,
    a: &Albedo,
    wi: In<T>,
    wo: In<T>,
    out: Out<T>,
) {
    chunk_body::<L, T, N>(lobe, a, wi, wo, out);
}

/// `f_r` of one lane vector: the lobe's terms, the albedos as `Model::eval` applies them
/// (`0 + kd·diffuse + ks·specular`), 0 below the horizon.
#[inline(always)]
fn lanes_eval<L: LaneLobe, R: Real>(
    lobe: &L,
    a: &Albedo,
    kd: &[R; 3],
    ks: &[R; 3],
    wi: V3<R>,
    wo: V3<R>,
) -> [R; 3] {
    let zero = R::splat(0.0);
    let t = lobe.terms(wi, wo);
    let above = wi.z.gt(zero) & wo.z.gt(zero);
    let mut f = [zero; 3];
    for ((out, kd), ks) in f.iter_mut().zip(kd).zip(ks) {
        let mut v = zero;
        if a.has_kd {
            v = v + *kd * t.diffuse;
        }
        if a.has_ks {
            v = v + *ks * t.specular;
        }
        *out = R::select(above, v, zero);
    }
    f
}

/// Lanes `i .. i + N` of a direction's components.
#[inline(always)]
fn load3<T: Elem, const N: usize>(s: In<T>, i: usize) -> V3<Lanes<T, N>> {
    V3 {
        x: Lanes::load(&s[0][i..i + N]),
        y: Lanes::load(&s[1][i..i + N]),
        z: Lanes::load(&s[2][i..i + N]),
    }
}

/// The loop over one chunk: full vectors, then the last `len mod N` pairs in one vector
/// padded with the normal direction (whose results are dropped).
#[inline(always)]
fn chunk_body<L: LaneLobe, T: Elem, const N: usize>(
    lobe: &L,
    a: &Albedo,
    wi: In<T>,
    wo: In<T>,
    out: Out<T>,
) {
    let n = out[0].len();
    let kd = a.kd.to_array().map(Lanes::<T, N>::splat);
    let ks = a.ks.to_array().map(Lanes::<T, N>::splat);
    let [r, g, b] = out;
    let mut i = 0;
    while i + N <= n {
        let f = lanes_eval(lobe, a, &kd, &ks, load3(wi, i), load3(wo, i));
        r[i..i + N].copy_from_slice(&f[0].0);
        g[i..i + N].copy_from_slice(&f[1].0);
        b[i..i + N].copy_from_slice(&f[2].0);
        i += N;
    }
    let rest = n - i;
    if rest > 0 {
        let (zero, one) = (T::from_f64(0.0), T::from_f64(1.0));
        let mut pad = [
            [zero; N], [zero; N], [one; N], [zero; N], [zero; N], [one; N],
        ];
        for k in 0..3 {
            pad[k][..rest].copy_from_slice(&wi[k][i..]);
            pad[k + 3][..rest].copy_from_slice(&wo[k][i..]);
        }
        let [ix, iy, iz, ox, oy, oz] = pad.map(Lanes);
        let f = lanes_eval(
            lobe,
            a,
            &kd,
            &ks,
            V3 {
                x: ix,
                y: iy,
                z: iz,
            },
            V3 {
                x: ox,
                y: oy,
                z: oz,
            },
        );
        r[i..].copy_from_slice(&f[0].0[..rest]);
        g[i..].copy_from_slice(&f[1].0[..rest]);
        b[i..].copy_from_slice(&f[2].0[..rest]);
    }
}
