//! Microfacet distributions (Beckmann, GGX, Gaussian): D, Λ, G1, G and sampling.
//!
//! Local frame: normal `+z`, tangent `x` (`alpha_x` runs along it), bitangent `y`. Every
//! direction points away from the surface. Formulas (docs/models.md, "Microfacet pieces"):
//!
//! - Beckmann (anisotropic, Walter et al. 2007 / Heitz 2014):
//!   `D = exp(-((hx/αx)² + (hy/αy)²)/hz²) / (π αx αy hz⁴)`; with `ρ(w) = |(αx wx, αy wy)|`
//!   and `a = wz/ρ`, `Λ = (erf(a) − 1)/2 + exp(−a²)/(2 a √π)` (exact).
//! - GGX / Trowbridge-Reitz: `D = 1 / (π αx αy ((hx/αx)² + (hy/αy)² + hz²)²)`,
//!   `Λ = (−1 + sqrt(1 + ρ²/wz²)) / 2`.
//! - Gaussian in θ (the lecture's "Gaussian"): `D = exp(−(θh/m)²) / Z(m)` with
//!   `Z(m) = 2π ∫_0^{π/2} exp(−θ²/m²) cos θ sin θ dθ`, integrated by composite Gauss-Legendre.
//!   It has no closed-form Λ; the Smith forms use the Beckmann Λ of the same `m` as an
//!   approximation (the two NDFs agree to first order in θ), which is why the models pair it
//!   with the V-cavity G.
//!
//! Numerical form: every Smith term is computed through `C(w) = cos θ (1 + Λ(w))`, which is
//! finite and non-zero for every upper-hemisphere `w` including the horizon (GGX:
//! `(wz + sqrt(wz² + ρ²))/2`, Beckmann: `wz erfc(−a)/2 + ρ exp(−a²)/(2√π)`). Then
//! `G1 = wz / C`, the height-correlated visibility `G/(4 cos θi cos θo)` is
//! `1/(4 (cos θo C(wi) + cos θi C(wo) − cos θi cos θo))`, and the visible-normal pdf is
//! `max(0, wo·wm) D / C(wo)`: no `1/cos θ` that blows up at grazing, no `0 · ∞`.
//! `tan² θ` is never formed from `1 − z²`: only the x/y components are used.
//! The one guard: [`Microfacet::visibility`] takes a cosine below 1e-150
//! (`geometry::MIN_COS`, down to the subnormal 5e-324) as 1e-150. Without it `cos θi cos θo`
//! and the correlated denominator underflow to 0 when both directions graze, V is ∞, and
//! `D · V` is ∞ (GGX) or NaN (Beckmann, whose D underflows there too). The Gaussian's
//! `1/(4 wo·h)` in [`Microfacet::pdf_reflect`] is guarded the same way.
//!
//! Sampling: GGX visible normals by Dupuy & Benyoub 2023 (spherical caps); Beckmann visible
//! normals by Heitz & d'Eon 2014 / Jakob (the 1-D slope CDFs inverted by bracketed Newton on ln CDF
//! to full double precision, so the density is exactly `D_wo`); Gaussian: θ from the density
//! `∝ θ exp(−θ²/m²)` on `[0, π/2]` (inverted in closed form) and φ uniform, whose solid-angle
//! pdf is `θ exp(−θ²/m²) / (π m² (1 − exp(−π²/(4m²))) sin θ)`.
//!
//! References: Cook & Torrance 1982; Walter, Marschner, Li, Torrance 2007 ("Microfacet models
//! for refraction"); Heitz 2014 ("Understanding the masking-shadowing function"); Heitz &
//! d'Eon 2014 ("Importance sampling microfacet-based BSDFs using the distribution of visible
//! normals"); Heitz 2018 (JCGT 7(4)); Dupuy & Benyoub 2023 ("Sampling visible GGX normals
//! with spherical caps"); pbrt-v4 `TrowbridgeReitzDistribution`; Mitsuba 3 `microfacet.h`.

pub mod beckmann_batch;
pub mod fast_exp;
pub mod lanes;

use crate::geometry::guard_cos;
use glam::{DVec2, DVec3};
use std::cell::Cell;
use std::f64::consts::{FRAC_1_PI, FRAC_PI_2, PI};

/// `1/√π`.
const FRAC_1_SQRT_PI: f64 = 0.564_189_583_547_756_3;

/// The normal distribution function's family.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub enum Ndf {
    Beckmann,
    Ggx,
    Gaussian,
}

/// The masking-shadowing form.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub enum Masking {
    /// Smith height-correlated `1/(1 + Λ(wi) + Λ(wo))`.
    SmithCorrelated,
    /// Smith separable `G1(wi) G1(wo)`.
    SmithSeparable,
    /// Separable product of Walter 2007's rational Beckmann G1 (Mitsuba 3).
    SmithRational,
    /// Cook-Torrance 1982 V-cavity.
    VCavity,
}

impl Ndf {
    /// The `d=` choice value (`beckmann`, `ggx`, `gaussian`).
    #[must_use]
    pub fn name(self) -> &'static str {
        match self {
            Ndf::Beckmann => "beckmann",
            Ndf::Ggx => "ggx",
            Ndf::Gaussian => "gaussian",
        }
    }

    /// The NDF of a `d=` choice value.
    #[must_use]
    pub fn from_name(name: &str) -> Option<Self> {
        [Ndf::Beckmann, Ndf::Ggx, Ndf::Gaussian]
            .into_iter()
            .find(|n| n.name() == name)
    }
}

impl Masking {
    /// The `g=` choice value (`smith`, `smith-separable`, `smith-rational`, `vcavity`).
    #[must_use]
    pub fn name(self) -> &'static str {
        match self {
            Masking::SmithCorrelated => "smith",
            Masking::SmithSeparable => "smith-separable",
            Masking::SmithRational => "smith-rational",
            Masking::VCavity => "vcavity",
        }
    }

    /// The masking form of a `g=` choice value.
    #[must_use]
    pub fn from_name(name: &str) -> Option<Self> {
        [
            Masking::SmithCorrelated,
            Masking::SmithSeparable,
            Masking::SmithRational,
            Masking::VCavity,
        ]
        .into_iter()
        .find(|m| m.name() == name)
    }
}

/// A microfacet distribution with its roughness and masking form.
///
/// The fields may be set directly (roughness below the models' 1e-3 is allowed and stays
/// finite). For Beckmann and Gaussian `alpha_x = alpha_y = m` is the usual choice; Beckmann
/// also accepts `alpha_x != alpha_y` (the anisotropic form). The Gaussian uses `alpha_x`.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct Microfacet {
    pub ndf: Ndf,
    pub alpha_x: f64,
    pub alpha_y: f64,
    pub masking: Masking,
}

/// 10-point Gauss-Legendre nodes and weights on [−1, 1] (positive half; symmetric).
const GL10_X: [f64; 5] = [
    0.148_874_338_981_631_2,
    0.433_395_394_129_247_2,
    0.679_409_568_299_024_4,
    0.865_063_366_688_984_5,
    0.973_906_528_517_171_7,
];
const GL10_W: [f64; 5] = [
    0.295_524_224_714_752_9,
    0.269_266_719_309_996_4,
    0.219_086_362_515_982,
    0.149_451_349_150_580_6,
    0.066_671_344_308_688_1,
];

/// `Z(m) = 2π ∫_0^{π/2} exp(−θ²/m²) cos θ sin θ dθ`, the Gaussian NDF's normalization
/// (`→ π m²` as `m → 0`).
///
/// Composite 10-point Gauss-Legendre on 16 panels over `[0, min(π/2, 10 m)]`: beyond
/// `10 m` the integrand is below `e^−100` of its peak. The integrand is entire and each panel
/// is at most `m·0.63` wide, so the rule is exact to rounding (checked against the docs/models.md
/// values in the tests). Costs 160 `exp`: compute it once per `m` (see [`GaussianNorm`]).
#[must_use]
pub fn gaussian_norm(m: f64) -> f64 {
    let m = m.max(f64::MIN_POSITIVE.sqrt());
    let upper = FRAC_PI_2.min(10.0 * m);
    const PANELS: usize = 16;
    let width = upper / PANELS as f64;
    let inv_m2 = 1.0 / (m * m);
    let mut sum = 0.0;
    for p in 0..PANELS {
        let mid = (p as f64 + 0.5) * width;
        let half = 0.5 * width;
        for (x, w) in GL10_X.iter().zip(GL10_W) {
            for t in [mid - half * x, mid + half * x] {
                // cos θ sin θ = sin(2θ)/2.
                sum += w * half * (-t * t * inv_m2).exp() * 0.5 * (2.0 * t).sin();
            }
        }
    }
    2.0 * PI * sum
}

/// A Gaussian NDF's `m` with its normalization computed once: what a model stores so that
/// its hot `eval` never integrates.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct GaussianNorm {
    pub m: f64,
    /// `Z(m)`.
    pub z: f64,
}

impl GaussianNorm {
    /// Computes `Z(m)`.
    #[must_use]
    pub fn new(m: f64) -> Self {
        GaussianNorm {
            m,
            z: gaussian_norm(m),
        }
    }

    /// `D(wm) = exp(−(θm/m)²) / Z(m)`; 0 below the horizon. `θm = atan2(|(x, y)|, z)` keeps
    /// full precision at the pole.
    #[inline]
    #[must_use]
    pub fn d(&self, wm: DVec3) -> f64 {
        if wm.z <= 0.0 {
            return 0.0;
        }
        let theta = theta_of(wm);
        let t = theta / self.m;
        (-t * t).exp() / self.z
    }
}

thread_local! {
    /// The last `(m, Z(m))` [`Microfacet::d`] used for a Gaussian, per thread: the struct's
    /// fields are public and may change at any time, so it cannot hold `Z` itself.
    static GAUSSIAN_NORM_CACHE: Cell<(f64, f64)> = const { Cell::new((f64::NAN, f64::NAN)) };
}

/// `Z(m)` through the per-thread cache (recomputed only when `m` changes).
#[inline]
fn gaussian_norm_cached(m: f64) -> f64 {
    GAUSSIAN_NORM_CACHE.with(|c| {
        let (cached_m, z) = c.get();
        if cached_m == m {
            z
        } else {
            let z = gaussian_norm(m);
            c.set((m, z));
            z
        }
    })
}

/// `θ` of a unit direction, exact near the pole (no `acos`).
#[inline]
fn theta_of(w: DVec3) -> f64 {
    (w.x * w.x + w.y * w.y).sqrt().atan2(w.z)
}

/// `θ / sin θ` for `θ ∈ [0, π/2]`, continuous at 0 (`1 + θ²/6` where `sin θ` has no digits
/// to spare).
#[inline]
fn theta_over_sin(theta: f64) -> f64 {
    if theta < 1e-4 {
        1.0 + theta * theta / 6.0
    } else {
        theta / theta.sin()
    }
}

/// The complementary error function, accurate in the tails (musl's, via libm).
#[inline]
fn erfc(x: f64) -> f64 {
    libm::erfc(x)
}

/// `L(a) = Λ(a)·a = exp(−a²)/(2√π) − a·erfc(a)/2`, the Beckmann Smith term, from which the
/// projected area is `wz + ρ·L(a)` and `Λ = ρ·L(a)/wz` (a = wz/ρ = cot θ/α). Evaluated
/// directly with musl's erfc and exp it costs two transcendental calls per direction, more
/// than the rest of a Beckmann evaluation; `L` is an entire function, so piecewise Chebyshev
/// interpolation converges fast: degree 6 on 192 intervals of width 1/32 over [0, 6] is within
/// 6.4e-16 of the direct form relative to the area it enters (measured; 5e-15 asserted; the
/// direct form rounds at a few 1e-16 itself), with the coefficients computed once, from that
/// form, on first use. Seven coefficients (10.8 KB in all) rather than degree 8 on width 1/16:
/// the fused batch gathers each coefficient per lane, and two fewer gathers per direction made
/// it 12–19 % faster (median of 20 alternating single-thread runs).
#[inline]
fn beckmann_l(a: f64) -> f64 {
    if a >= L_HI {
        // L(6) = 1.4e-18: below half an ulp of the 1 it is added to (in units of wz).
        return 0.0;
    }
    let table = L_TABLE.get_or_init(l_table);
    let x = a.max(0.0) * L_PER_UNIT;
    let k = (x as usize).min(L_INTERVALS - 1);
    // t ∈ [−1, 1] across the interval.
    let t = 2.0 * (x - k as f64) - 1.0;
    let c = &table[k];
    // Estrin's scheme: independent pairs, so the FMAs overlap instead of waiting on
    // one another as in Horner's (or Clenshaw's) chain.
    let t2 = t * t;
    let t4 = t2 * t2;
    let p01 = c[0] + c[1] * t;
    let p23 = c[2] + c[3] * t;
    let p45 = c[4] + c[5] * t;
    (p01 + p23 * t2) + t4 * (p45 + c[6] * t2)
}

/// [`beckmann_l`] of two arguments as two-lane vector arithmetic (`a < 6` in both lanes;
/// the caller selects the lanes beyond).
#[inline(always)]
fn beckmann_l2(a: DVec2) -> DVec2 {
    let table = L_TABLE.get_or_init(l_table);
    let x = a.max(DVec2::ZERO) * L_PER_UNIT;
    let ki = (x.x as usize).min(L_INTERVALS - 1);
    let ko = (x.y as usize).min(L_INTERVALS - 1);
    let t = 2.0 * (x - DVec2::new(ki as f64, ko as f64)) - DVec2::ONE;
    let (ci, co) = (&table[ki], &table[ko]);
    let c = |j: usize| DVec2::new(ci[j], co[j]);
    let t2 = t * t;
    let t4 = t2 * t2;
    let p01 = c(0) + c(1) * t;
    let p23 = c(2) + c(3) * t;
    let p45 = c(4) + c(5) * t;
    (p01 + p23 * t2) + t4 * (p45 + c(6) * t2)
}

/// The direct form of [`beckmann_l`] (the reference the table is built from and tested on).
fn beckmann_l_direct(a: f64) -> f64 {
    0.5 * FRAC_1_SQRT_PI * (-a * a).exp() - 0.5 * a * erfc(a)
}

const L_HI: f64 = 6.0;
const L_PER_UNIT: f64 = 32.0;
const L_INTERVALS: usize = 192;
const L_COEFFS: usize = 7;
/// The monomial coefficients of [`beckmann_l`] per interval (a fixed-size array, so that an
/// index clamped to `L_INTERVALS − 1` needs no bounds check and a batch loop can gather).
type LTable = [[f64; L_COEFFS]; L_INTERVALS];
static L_TABLE: std::sync::OnceLock<LTable> = std::sync::OnceLock::new();

/// The table, built on first use.
#[inline(always)]
fn l_table_ref() -> &'static LTable {
    L_TABLE.get_or_init(l_table)
}

fn l_table() -> LTable {
    let mut table = [[0.0; L_COEFFS]; L_INTERVALS];
    for (k, row) in table.iter_mut().enumerate() {
        *row = l_interval(k);
    }
    table
}

/// The coefficients of interval `k`, `[k/16, (k+1)/16]`.
fn l_interval(k: usize) -> [f64; L_COEFFS] {
    let n = L_COEFFS;
    let (lo, hi) = (k as f64 / L_PER_UNIT, (k + 1) as f64 / L_PER_UNIT);
    let (mid, half) = (0.5 * (lo + hi), 0.5 * (hi - lo));
    let f: Vec<f64> = (0..n)
        .map(|j| {
            let x = (PI * (j as f64 + 0.5) / n as f64).cos();
            beckmann_l_direct(mid + half * x)
        })
        .collect();
    let mut cheb = [0.0; L_COEFFS];
    for (i, ci) in cheb.iter_mut().enumerate() {
        let sum: f64 = (0..n)
            .map(|j| f[j] * (PI * i as f64 * (j as f64 + 0.5) / n as f64).cos())
            .sum();
        *ci = 2.0 * sum / n as f64;
    }
    cheb[0] *= 0.5;
    // Monomial coefficients in t: T_0 = 1, T_1 = t, T_k = 2t T_(k−1) − T_(k−2).
    let mut mono = [0.0; L_COEFFS];
    let (mut prev, mut cur) = ([0.0; L_COEFFS], [0.0; L_COEFFS]);
    prev[0] = 1.0;
    cur[1] = 1.0;
    mono[0] += cheb[0];
    for (m, c) in mono.iter_mut().zip(cur) {
        *m += cheb[1] * c;
    }
    for ck in cheb.iter().skip(2) {
        let mut next = [0.0; L_COEFFS];
        for j in 0..L_COEFFS {
            next[j] = if j > 0 { 2.0 * cur[j - 1] } else { 0.0 } - prev[j];
        }
        for (m, c) in mono.iter_mut().zip(next) {
            *m += ck * c;
        }
        prev = cur;
        cur = next;
    }
    mono
}

/// Walter 2007's rational approximation of the Beckmann `G1` as a function of
/// `a = cos θ / ρ` (≤ 0.35 % error; exactly 1 for `a ≥ 1.6`, as Mitsuba 3).
#[inline]
fn rational_g1(a: f64) -> f64 {
    if a >= 1.6 {
        1.0
    } else {
        (3.535 * a + 2.181 * a * a) / (1.0 + 2.276 * a + 2.577 * a * a)
    }
}

/// Inverts a log-concave CDF: finds `x ∈ [lo, hi]` with `cdf(x) = target` by Newton steps
/// on `ln cdf(x) − ln target` (fast in the exponential tails, where Newton on the CDF itself
/// crawls), falling back to bisection whenever a step leaves the bracket. `cdf_pdf` returns
/// `(cdf, pdf)`. Converges to full double precision.
#[inline]
fn invert_cdf(cdf_pdf: impl Fn(f64) -> (f64, f64), target: f64, lo: f64, hi: f64, x0: f64) -> f64 {
    if target <= 0.0 {
        return lo;
    }
    let ln_target = target.ln();
    let (mut lo, mut hi) = (lo, hi);
    // A NaN guess (e.g. from an infinite initial approximation) starts at the midpoint.
    let mut x = if x0.is_nan() {
        0.5 * (lo + hi)
    } else {
        x0.clamp(lo, hi)
    };
    for _ in 0..200 {
        let (c, p) = cdf_pdf(x);
        let v = c.ln() - ln_target;
        if v == 0.0 {
            return x;
        }
        if v < 0.0 {
            lo = x;
        } else {
            hi = x;
        }
        let newton = x - v * c / p;
        let next = if p > 0.0 && newton > lo && newton < hi {
            newton
        } else {
            0.5 * (lo + hi)
        };
        if (next - x).abs() <= 1e-15 * (1.0 + x.abs()) || hi - lo <= 1e-15 * (1.0 + x.abs()) {
            return next;
        }
        x = next;
    }
    x
}

/// Beyond this slope `exp(−s²)` is subnormal: the slope CDFs are flat to rounding.
const SLOPE_LIMIT: f64 = 27.0;

/// Giles 2010's single-precision `erfinv` (≈ 1e-7 relative): only the starting point of the
/// double-precision Newton solves below, so its tails need not be exact.
#[inline]
fn erfinv_approx(x: f64) -> f64 {
    let w = -((1.0 - x) * (1.0 + x)).ln();
    let p = if w < 5.0 {
        let w = w - 2.5;
        [
            2.810_226_36e-08,
            3.432_739_39e-07,
            -3.523_387_7e-06,
            -4.391_506_54e-06,
            0.000_218_580_87,
            -0.001_253_725_03,
            -0.004_177_681_64,
            0.246_640_727,
            1.501_409_41,
        ]
        .iter()
        .fold(0.0, |p, c| c + p * w)
    } else {
        let w = w.sqrt() - 3.0;
        [
            -0.000_200_214_257,
            0.000_100_950_558,
            0.001_349_343_22,
            -0.003_673_428_44,
            0.005_739_507_73,
            -0.007_622_461_3,
            0.009_438_870_47,
            1.001_674_06,
            2.832_976_82,
        ]
        .iter()
        .fold(0.0, |p, c| c + p * w)
    };
    p * x
}

/// A standard normal-like slope: `s` with `erfc(−s)/2 = u` (density `exp(−s²)/√π`).
/// Solved in the lower half (`1 − u` is exact there) so both tails keep their digits.
#[inline]
fn standard_slope(u: f64) -> f64 {
    let lower = |u: f64| {
        invert_cdf(
            |s| (0.5 * erfc(-s), FRAC_1_SQRT_PI * (-s * s).exp()),
            u,
            -SLOPE_LIMIT,
            0.0,
            erfinv_approx(2.0 * u - 1.0),
        )
    };
    if u <= 0.5 {
        lower(u)
    } else {
        -lower(1.0 - u)
    }
}

/// The x slope of the standard (α = 1) Beckmann visible-slope distribution for a view at
/// `cot θ = cot` along +x: density `∝ max(0, cot − s) exp(−s²)`, CDF
/// `cot erfc(−s) + exp(−s²)/√π` (finite at the horizon, `cot = 0`; log-concave). Inverted
/// exactly.
#[inline]
fn beckmann_visible_slope_x(cot: f64, u: f64) -> f64 {
    let hi = cot.min(SLOPE_LIMIT);
    let cdf_pdf = |s: f64| {
        let e = (-s * s).exp();
        (
            cot * erfc(-s) + FRAC_1_SQRT_PI * e,
            2.0 * FRAC_1_SQRT_PI * e * (cot - s),
        )
    };
    // Normalized through the value at the upper end so the scale is exactly the CDF's.
    let total = cdf_pdf(hi).0;
    let max_erf = libm::erf(hi);
    invert_cdf(
        cdf_pdf,
        u * total,
        -SLOPE_LIMIT,
        hi,
        // Mitsuba 3's starting point, in the erf domain: exact at both ends of [0, 1].
        erfinv_approx(max_erf - (max_erf + 1.0) * libm::erf((-u.ln()).sqrt())),
    )
}

impl Microfacet {
    /// A distribution with the given roughnesses along x and y.
    #[must_use]
    pub fn new(ndf: Ndf, alpha_x: f64, alpha_y: f64, masking: Masking) -> Self {
        Microfacet {
            ndf,
            alpha_x,
            alpha_y,
            masking,
        }
    }

    /// An isotropic distribution (`alpha_x = alpha_y = alpha`, Beckmann and Gaussian `m`).
    #[must_use]
    pub fn isotropic(ndf: Ndf, alpha: f64, masking: Masking) -> Self {
        Microfacet::new(ndf, alpha, alpha, masking)
    }

    /// `ρ(w)² = (αx wx)² + (αy wy)²`: the projected roughness times `sin θ`.
    #[inline]
    fn rho2(&self, w: DVec3) -> f64 {
        let (ax, ay) = match self.ndf {
            Ndf::Gaussian => (self.alpha_x, self.alpha_x),
            _ => (self.alpha_x, self.alpha_y),
        };
        (ax * w.x) * (ax * w.x) + (ay * w.y) * (ay * w.y)
    }

    /// D(wm), normalized so that ∫ D(wm) cos θm dωm = 1. Zero for `wm.z <= 0`.
    #[inline(always)]
    pub fn d(&self, wm: DVec3) -> f64 {
        if wm.z <= 0.0 {
            return 0.0;
        }
        let (ax, ay) = (self.alpha_x, self.alpha_y);
        let z2 = wm.z * wm.z;
        let sx = wm.x / ax;
        let sy = wm.y / ay;
        match self.ndf {
            Ndf::Beckmann => {
                // exp(−tan²/α²) underflows long before cos⁴ does, except when cos⁴ itself
                // underflows (z < 1e-77): then both are 0 and D's limit is 0.
                let e = (-(sx * sx + sy * sy) / z2).exp();
                let denom = PI * ax * ay * z2 * z2;
                if denom > 0.0 {
                    e / denom
                } else {
                    0.0
                }
            }
            Ndf::Ggx => {
                let t = sx * sx + sy * sy + z2;
                FRAC_1_PI / (ax * ay * t * t)
            }
            Ndf::Gaussian => {
                let m = self.alpha_x;
                let t = theta_of(wm) / m;
                (-t * t).exp() / gaussian_norm_cached(m)
            }
        }
    }

    /// `C(w) = |cos θ| (1 + Λ(w))`, the Smith projected area of the visible microsurface:
    /// finite and positive for every direction (at the horizon GGX gives `ρ/2`, Beckmann
    /// `ρ/(2√π)`).
    #[inline]
    pub fn smith_projected_area(&self, w: DVec3) -> f64 {
        let wz = w.z.abs();
        let rho2 = self.rho2(w);
        match self.ndf {
            Ndf::Ggx => 0.5 * (wz + (wz * wz + rho2).sqrt()),
            Ndf::Beckmann | Ndf::Gaussian => {
                // wz erfc(−a)/2 + ρ exp(−a²)/(2√π) = wz + ρ L(a), a = cot θ/α (∞ at the
                // pole). For a > 6, ρ L(a) < 1e-18·wz: the area is wz to the last bit.
                if wz * wz > L_HI * L_HI * rho2 {
                    return wz;
                }
                let rho = rho2.sqrt();
                wz + rho * beckmann_l(wz / rho)
            }
        }
    }

    /// [`Microfacet::smith_projected_area`] of two directions at once. For Beckmann the
    /// square roots, the division and the polynomial of both run as two-lane vector
    /// operations (one `sqrtpd` instead of two `sqrtsd`, ...): the pair is what every
    /// evaluation of a Smith G needs, and this is most of a Beckmann evaluation's cost.
    #[inline(always)]
    pub fn smith_projected_areas(&self, wi: DVec3, wo: DVec3) -> (f64, f64) {
        if self.ndf == Ndf::Ggx {
            return (self.smith_projected_area(wi), self.smith_projected_area(wo));
        }
        let wz = DVec2::new(wi.z.abs(), wo.z.abs());
        let rho2 = DVec2::new(self.rho2(wi), self.rho2(wo));
        // a > 6 (or the pole): the area is wz to the last bit (see smith_projected_area).
        let far = (wz * wz).cmpgt(L_HI * L_HI * rho2);
        let rho = DVec2::new(rho2.x.sqrt(), rho2.y.sqrt());
        let a = wz / DVec2::select(far, DVec2::ONE, rho);
        let l = beckmann_l2(DVec2::select(far, DVec2::splat(L_HI), a));
        let area = wz + DVec2::select(far, DVec2::ZERO, rho * l);
        (area.x, area.y)
    }

    /// Smith `Λ(w)` (exact for Beckmann with erf, closed form for GGX; the Beckmann Λ of
    /// `m` for the Gaussian, an approximation). `+∞` at the horizon.
    #[inline]
    pub fn lambda(&self, w: DVec3) -> f64 {
        let wz = w.z.abs();
        let rho2 = self.rho2(w);
        match self.ndf {
            // (−1 + sqrt(1 + ρ²/wz²))/2 without the cancellation at small ρ.
            Ndf::Ggx => rho2 / (2.0 * wz * (wz + (wz * wz + rho2).sqrt())),
            Ndf::Beckmann | Ndf::Gaussian => {
                if wz * wz > L_HI * L_HI * rho2 {
                    return 0.0;
                }
                let rho = rho2.sqrt();
                rho * beckmann_l(wz / rho) / wz
            }
        }
    }

    /// Smith `G1 = 1/(1 + Λ)` with the sidedness guard `(w·wm)/(w·n) > 0`, regardless of
    /// [`Microfacet::masking`]. This is the masking the visible-normal samplers follow.
    #[inline]
    pub fn g1_smith(&self, w: DVec3, wm: DVec3) -> f64 {
        if w.dot(wm) * w.z <= 0.0 {
            return 0.0;
        }
        w.z.abs() / self.smith_projected_area(w)
    }

    /// Walter's rational G1 for Beckmann (exact G1 for GGX, as Mitsuba 3), with the guard.
    #[inline]
    fn g1_rational(&self, w: DVec3, wm: DVec3) -> f64 {
        if w.dot(wm) * w.z <= 0.0 {
            return 0.0;
        }
        match self.ndf {
            Ndf::Ggx => w.z.abs() / self.smith_projected_area(w),
            Ndf::Beckmann | Ndf::Gaussian => rational_g1(w.z.abs() / self.rho2(w).sqrt()),
        }
    }

    /// V-cavity `G1 = min(1, 2 (n·wm)(n·w)/(w·wm))`, 0 on the back of the facet.
    #[inline]
    fn g1_vcavity(w: DVec3, wm: DVec3) -> f64 {
        let w_dot_m = w.dot(wm);
        if w_dot_m * w.z <= 0.0 || wm.z <= 0.0 {
            return 0.0;
        }
        (2.0 * wm.z * w.z.abs() / w_dot_m.abs()).min(1.0)
    }

    /// G1(w, wm) of this masking form (V-cavity for `VCavity`), used by the weak white furnace.
    #[inline]
    pub fn g1(&self, w: DVec3, wm: DVec3) -> f64 {
        match self.masking {
            Masking::SmithCorrelated | Masking::SmithSeparable => self.g1_smith(w, wm),
            Masking::SmithRational => self.g1_rational(w, wm),
            Masking::VCavity => Self::g1_vcavity(w, wm),
        }
    }

    /// G(wi, wo, wm) of this masking form. The V-cavity term is
    /// `min(1, G1(wo), G1(wi))`, which for the half vector (`wi·h = wo·h`) is docs/models.md's
    /// `min(1, 2(n·h)(n·wo)/(wo·h), 2(n·h)(n·wi)/(wo·h))`.
    #[inline]
    pub fn g(&self, wi: DVec3, wo: DVec3, wm: DVec3) -> f64 {
        match self.masking {
            Masking::SmithCorrelated => {
                if wi.dot(wm) * wi.z <= 0.0 || wo.dot(wm) * wo.z <= 0.0 {
                    return 0.0;
                }
                let (ci, co) = (wi.z.abs(), wo.z.abs());
                // 1/(1 + Λi + Λo) = ci co / (co C(wi) + ci C(wo) − ci co).
                ci * co
                    / (co * self.smith_projected_area(wi) + ci * self.smith_projected_area(wo)
                        - ci * co)
            }
            Masking::SmithSeparable => self.g1_smith(wi, wm) * self.g1_smith(wo, wm),
            Masking::SmithRational => self.g1_rational(wi, wm) * self.g1_rational(wo, wm),
            Masking::VCavity => Self::g1_vcavity(wi, wm).min(Self::g1_vcavity(wo, wm)),
        }
    }

    /// The visibility term `G(wi, wo, h) / (4 cos θi cos θo)` for upper-hemisphere `wi`, `wo`
    /// and their half vector `h`, written so that it stays finite (and continuous) as either
    /// cosine goes to 0. `f = D F · visibility`.
    #[inline(always)]
    pub fn visibility(&self, wi: DVec3, wo: DVec3, h: DVec3) -> f64 {
        // Cosines below MIN_COS (1e-150, down to the subnormal 5e-324) are taken as 1e-150:
        // `ci co` and `co C(wi) + ci C(wo) − ci co` would underflow to 0 and make V = ∞
        // (and ∞ · D = NaN where D underflows). Unchanged above it.
        let (ci, co) = (guard_cos(wi.z), guard_cos(wo.z));
        match self.masking {
            Masking::SmithCorrelated => {
                let (area_i, area_o) = self.smith_projected_areas(wi, wo);
                0.25 / (co * area_i + ci * area_o - ci * co)
            }
            Masking::SmithSeparable => {
                let (area_i, area_o) = self.smith_projected_areas(wi, wo);
                0.25 / (area_i * area_o)
            }
            Masking::SmithRational => {
                let per_cos = |w: DVec3| match self.ndf {
                    Ndf::Ggx => 1.0 / self.smith_projected_area(w),
                    Ndf::Beckmann | Ndf::Gaussian => {
                        let rho = self.rho2(w).sqrt();
                        let a = w.z / rho;
                        if a >= 1.6 {
                            1.0 / w.z
                        } else {
                            // G1/cos θ with the factor a = cos θ/ρ cancelled: finite at 0.
                            (3.535 + 2.181 * a) / (rho * (1.0 + 2.276 * a + 2.577 * a * a))
                        }
                    }
                };
                0.25 * per_cos(wi) * per_cos(wo)
            }
            Masking::VCavity => {
                // wi·h = wo·h exactly, but not in floating point at opposite grazing: the
                // mean of the two keeps f(wi, wo) = f(wo, wi) to the last bit.
                let d = 0.5 * (wi.dot(h) + wo.dot(h));
                // min(1, 2 hz co/(wo·h), 2 hz ci/(wo·h)) / (4 ci co), term by term.
                let a = 0.25 / (ci * co);
                let b = 0.5 * h.z / (ci * d);
                let c = 0.5 * h.z / (co * d);
                a.min(b).min(c)
            }
        }
    }

    /// Samples a microfacet normal wm for the view direction wo.
    ///
    /// `wo.z >= 0` is expected (the models reject the lower hemisphere first). GGX and
    /// Beckmann draw the Smith visible normals `D_wo(wm) = G1(wo, wm) max(0, wo·wm) D(wm) /
    /// cos θo` whatever the [`Masking`]; the Gaussian draws the θ-Gaussian described in the
    /// module docs, independent of `wo`.
    pub fn sample_wm(&self, wo: DVec3, u: DVec2) -> DVec3 {
        match self.ndf {
            Ndf::Ggx => self.sample_ggx_visible(wo, u),
            Ndf::Beckmann => self.sample_beckmann_visible(wo, u),
            Ndf::Gaussian => self.sample_gaussian(u),
        }
    }

    /// Dupuy & Benyoub 2023: in the stretched (α = 1) configuration the visible normals are
    /// `wo + c` for `c` uniform on the spherical cap `z > −wo.z`.
    #[inline]
    fn sample_ggx_visible(&self, wo: DVec3, u: DVec2) -> DVec3 {
        let wo_std = DVec3::new(self.alpha_x * wo.x, self.alpha_y * wo.y, wo.z.max(0.0))
            .try_normalize()
            .unwrap_or(DVec3::Z);
        let phi = 2.0 * PI * u.x;
        let z = (1.0 - u.y) * (1.0 + wo_std.z) - wo_std.z;
        let sin_theta = (1.0 - z * z).max(0.0).sqrt();
        let (sp, cp) = phi.sin_cos();
        let h = DVec3::new(sin_theta * cp, sin_theta * sp, z) + wo_std;
        // h = 0 only for the single sample c = −wo_std (measure zero): fall back to n.
        DVec3::new(self.alpha_x * h.x, self.alpha_y * h.y, h.z.max(0.0))
            .try_normalize()
            .unwrap_or(DVec3::Z)
    }

    /// Heitz & d'Eon 2014: stretch wo to α = 1, sample the standard visible slopes (x along
    /// the view azimuth, y independent), rotate back and unstretch.
    #[inline]
    fn sample_beckmann_visible(&self, wo: DVec3, u: DVec2) -> DVec3 {
        let wo_std = DVec3::new(self.alpha_x * wo.x, self.alpha_y * wo.y, wo.z.max(0.0))
            .try_normalize()
            .unwrap_or(DVec3::Z);
        let r = (wo_std.x * wo_std.x + wo_std.y * wo_std.y).sqrt();
        let (cos_phi, sin_phi, cot) = if r > 0.0 {
            (wo_std.x / r, wo_std.y / r, wo_std.z / r)
        } else {
            (1.0, 0.0, f64::INFINITY)
        };
        let sx = if cot.is_finite() {
            beckmann_visible_slope_x(cot, u.x)
        } else {
            // Normal incidence: the visible slopes are the slopes themselves.
            standard_slope(u.x)
        };
        let sy = standard_slope(u.y);
        let tx = cos_phi * sx - sin_phi * sy;
        let ty = sin_phi * sx + cos_phi * sy;
        DVec3::new(-self.alpha_x * tx, -self.alpha_y * ty, 1.0).normalize()
    }

    /// θ with density `∝ θ exp(−θ²/m²)` on `[0, π/2]`, φ uniform.
    #[inline]
    fn sample_gaussian(&self, u: DVec2) -> DVec3 {
        let m = self.alpha_x;
        // 1 − exp(−(π/2)²/m²), the truncated mass.
        let mass = -(-(FRAC_PI_2 * FRAC_PI_2) / (m * m)).exp_m1();
        let theta = (m * (-(-u.x * mass).ln_1p()).sqrt()).min(FRAC_PI_2);
        crate::geometry::spherical_direction(theta, 2.0 * PI * u.y)
    }

    /// Density of `sample_wm` per solid angle of wm.
    #[inline]
    pub fn pdf_wm(&self, wo: DVec3, wm: DVec3) -> f64 {
        if wm.z <= 0.0 {
            return 0.0;
        }
        match self.ndf {
            Ndf::Ggx | Ndf::Beckmann => {
                let wo_dot_m = wo.dot(wm);
                if wo.z < 0.0 || wo_dot_m <= 0.0 {
                    return 0.0;
                }
                wo_dot_m * self.d(wm) / self.smith_projected_area(wo)
            }
            Ndf::Gaussian => self.gaussian_sample_pdf(wm),
        }
    }

    /// The solid-angle density of [`Microfacet::sample_gaussian`].
    #[inline]
    fn gaussian_sample_pdf(&self, wm: DVec3) -> f64 {
        let m = self.alpha_x;
        let theta = theta_of(wm);
        let t = theta / m;
        let mass = -(-(FRAC_PI_2 * FRAC_PI_2) / (m * m)).exp_m1();
        // p(θ, φ) = 2θ e^{−t²}/(m² mass) · 1/(2π), per solid angle divided by sin θ.
        FRAC_1_PI * (-t * t).exp() * theta_over_sin(theta) / (m * m * mass)
    }

    /// `wi = reflect(wo about wm)` for a sampled normal; `None` below the horizon.
    #[inline]
    pub fn sample_reflect(&self, wo: DVec3, u: DVec2) -> Option<DVec3> {
        let wm = self.sample_wm(wo, u);
        let wi = 2.0 * wo.dot(wm) * wm - wo;
        (wi.z > 0.0 && wo.dot(wm) > 0.0).then_some(wi)
    }

    /// The density of [`Microfacet::sample_reflect`] per solid angle of `wi`:
    /// `pdf_wm(wo, h) / (4 |wo·h|)`, `h` the half vector. For visible normals this is
    /// `D(h) / (4 C(wo))`, written without the `wo·h` that cancels.
    #[inline]
    pub fn pdf_reflect(&self, wi: DVec3, wo: DVec3) -> f64 {
        if wi.z <= 0.0 || wo.z <= 0.0 {
            return 0.0;
        }
        let Some(h) = (wi + wo).try_normalize() else {
            return 0.0;
        };
        match self.ndf {
            Ndf::Ggx | Ndf::Beckmann => 0.25 * self.d(h) / self.smith_projected_area(wo),
            Ndf::Gaussian => {
                let wo_dot_h = wo.dot(h);
                if wo_dot_h <= 0.0 {
                    0.0
                } else {
                    // The Jacobian 1/(4 wo·h) really grows without bound as wo·h → 0
                    // (opposite grazing directions); guarded so it stays finite.
                    self.gaussian_sample_pdf(h) / (4.0 * guard_cos(wo_dot_h))
                }
            }
        }
    }
}

#[cfg(test)]
mod tests {
    use super::testing::{hard_directions, hemisphere_integral};
    use super::*;
    use crate::geometry::{spherical_direction, SplitMix64};

    const ALL_NDFS: [Ndf; 3] = [Ndf::Beckmann, Ndf::Ggx, Ndf::Gaussian];
    const ALL_MASKINGS: [Masking; 4] = [
        Masking::SmithCorrelated,
        Masking::SmithSeparable,
        Masking::SmithRational,
        Masking::VCavity,
    ];

    /// Relative error, 0 when both are equal (including both 0).
    fn rel_err(a: f64, b: f64) -> f64 {
        if a == b {
            0.0
        } else {
            (a - b).abs() / b.abs()
        }
    }

    #[test]
    fn gaussian_norm_matches_models_md() {
        for (m, want) in [
            (0.01, 3.14138e-4),
            (0.1, 0.0312073),
            (0.3, 0.266374),
            (0.5, 0.666705),
            (1.0, 1.72061),
        ] {
            let z = gaussian_norm(m);
            assert!(rel_err(z, want) < 1e-5, "Z({m}) = {z}, want {want}");
        }
        // → π m² as m → 0 (the truncation and the sin 2θ ≈ 2θ error both vanish).
        assert!(rel_err(gaussian_norm(1e-6), PI * 1e-12) < 1e-9);
        // Python, independently (midpoint rule, 2e6 steps): python3 -c 'import math;
        // m=0.7; n=2000000; h=math.pi/2/n; print(2*math.pi*sum(math.exp(-((i+.5)*h/m)**2)*
        // math.cos((i+.5)*h)*math.sin((i+.5)*h) for i in range(n))*h)' → 1.1233996352654587
        assert!(rel_err(gaussian_norm(0.7), 1.123_399_635_265_458_7) < 1e-10);
    }

    #[test]
    fn ndf_is_normalized() {
        for ndf in ALL_NDFS {
            for (ax, ay) in [(0.05, 0.05), (0.3, 0.3), (1.0, 1.0), (0.5, 0.1)] {
                if ndf == Ndf::Gaussian && ax != ay {
                    continue;
                }
                let mf = Microfacet::new(ndf, ax, ay, Masking::SmithCorrelated);
                let total = hemisphere_integral(|wm| mf.d(wm) * wm.z, 200, 128);
                // GGX's 1/t⁴ tail leaves a little mass near the horizon for the rule.
                assert!((total - 1.0).abs() < 1e-5, "{ndf:?} {ax},{ay}: {total}");
            }
        }
    }

    #[test]
    fn weak_white_furnace() {
        // ∫ G1(wo, wm) max(0, wo·wm) D(wm) dωm = cos θo (Heitz 2014), for the exact Smith G1
        // of Beckmann and GGX and for the V-cavity G1 of every NDF.
        let cases = [
            (Ndf::Beckmann, Masking::SmithSeparable),
            (Ndf::Ggx, Masking::SmithSeparable),
            (Ndf::Beckmann, Masking::VCavity),
            (Ndf::Ggx, Masking::VCavity),
            (Ndf::Gaussian, Masking::VCavity),
        ];
        for (ndf, masking) in cases {
            for (ax, ay) in [(0.1, 0.1), (0.4, 0.4), (0.9, 0.9), (0.5, 0.15)] {
                if ax != ay && (ndf == Ndf::Gaussian || masking == Masking::VCavity) {
                    continue;
                }
                let mf = Microfacet::new(ndf, ax, ay, masking);
                for (theta_o, phi_o) in [(0.0, 0.0), (0.6, 0.3), (1.2, 1.0), (1.5, 2.0)] {
                    let wo = spherical_direction(theta_o, phi_o);
                    let got = hemisphere_integral(
                        |wm| mf.g1(wo, wm) * wo.dot(wm).max(0.0) * mf.d(wm),
                        300,
                        256,
                    );
                    let want = wo.z;
                    assert!(
                        (got - want).abs() < 2e-4 * want.max(0.1),
                        "{ndf:?} {masking:?} α {ax},{ay} θo {theta_o}: {got} vs {want}"
                    );
                }
            }
        }
    }

    #[test]
    fn tabulated_beckmann_term_matches_the_direct_form() {
        // Dense and random points, interval edges included, against erfc/exp directly.
        let mut rng = crate::geometry::SplitMix64::new(17);
        // The error is measured relative to the projected area it enters, wz + ρ L(a) =
        // ρ (a + L(a)): the direct form itself rounds at a few 1e-16 of that.
        let mut worst: f64 = 0.0;
        let grid = (0..=48_000).map(|i| i as f64 * 6.0 / 48_000.0);
        let random = (0..100_000).map(|_| 6.0 * rng.next_f64());
        for a in grid.chain(random) {
            let (t, d) = (beckmann_l(a), beckmann_l_direct(a));
            worst = worst.max((t - d).abs() / (a + d));
        }
        println!("L table: max relative error of the area {worst:e}");
        assert!(worst < 5e-15, "max relative error of the area {worst:e}");
        // Beyond the table the term is below 1.4e-18 and is dropped.
        assert!(beckmann_l_direct(6.0) < 1.5e-18);
        assert_eq!(beckmann_l(6.5), 0.0);
        // The two-lane form is the scalar one, lane by lane.
        for i in 0..1000 {
            let (a, b) = (i as f64 * 0.006, 5.999 - i as f64 * 0.005);
            let v = beckmann_l2(DVec2::new(a, b));
            assert_eq!((v.x, v.y), (beckmann_l(a), beckmann_l(b)));
        }
        let mf = Microfacet::isotropic(Ndf::Beckmann, 0.3, Masking::SmithCorrelated);
        for _ in 0..1000 {
            let (wi, wo) = (rng.next_hemisphere(), rng.next_hemisphere());
            let (ai, ao) = mf.smith_projected_areas(wi, wo);
            assert_eq!(
                (ai, ao),
                (mf.smith_projected_area(wi), mf.smith_projected_area(wo))
            );
        }
        // A broken table is caught: shifting one coefficient by 1e-13 exceeds the bound.
        let mut c = l_table()[10];
        c[1] += 1e-13;
        let t: f64 = 0.3;
        let direct: f64 = c.iter().rev().fold(0.0, |acc, cj| acc * t + cj);
        let a = (10.0 + 0.5 * (t + 1.0)) / L_PER_UNIT;
        assert!((direct - beckmann_l_direct(a)).abs() / (a + direct) > 5e-15);
    }

    #[test]
    fn lambda_matches_textbook_forms() {
        // Beckmann: a = 1/(m tan θ), Λ = (erf(a) − 1)/2 + exp(−a²)/(2 a √π). Python:
        // python3 -c 'import math; m=0.3; t=math.tan(math.radians(70)); a=1/(m*t);
        // print((math.erf(a)-1)/2+math.exp(-a*a)/(2*a*math.sqrt(math.pi)))' → 0.0408593...
        let w = spherical_direction(70f64.to_radians(), 0.4);
        let beck = Microfacet::isotropic(Ndf::Beckmann, 0.3, Masking::SmithCorrelated);
        let m = 0.3;
        let a = 1.0 / (m * 70f64.to_radians().tan());
        let want = (libm::erf(a) - 1.0) / 2.0 + (-a * a).exp() / (2.0 * a * PI.sqrt());
        assert!(rel_err(beck.lambda(w), want) < 1e-12);
        // GGX: (−1 + sqrt(1 + α² tan²θ))/2.
        let ggx = Microfacet::isotropic(Ndf::Ggx, 0.3, Masking::SmithCorrelated);
        let t2 = 70f64.to_radians().tan().powi(2);
        let want = (-1.0 + (1.0 + 0.09 * t2).sqrt()) / 2.0;
        assert!(rel_err(ggx.lambda(w), want) < 1e-12);
        assert_eq!(ggx.lambda(DVec3::Z), 0.0);
        assert_eq!(beck.lambda(DVec3::Z), 0.0);
        // The rational G1 stays within Walter's 0.35 % of the exact one.
        let rational = Microfacet::isotropic(Ndf::Beckmann, 0.3, Masking::SmithRational);
        for deg in [10.0, 50.0, 70.0, 80.0, 85.0, 89.0] {
            let w = spherical_direction(f64::to_radians(deg), 0.0);
            let exact = 1.0 / (1.0 + beck.lambda(w));
            let approx = rational.g1(w, DVec3::Z);
            assert!(
                rel_err(approx, exact) < 0.0035,
                "{deg}°: {approx} vs {exact}"
            );
        }
    }

    #[test]
    fn visibility_is_g_over_four_cosines() {
        let mut rng = SplitMix64::new(11);
        for ndf in [Ndf::Beckmann, Ndf::Ggx] {
            for masking in ALL_MASKINGS {
                let mf = Microfacet::new(ndf, 0.4, 0.2, masking);
                for _ in 0..200 {
                    let wi = rng.next_hemisphere();
                    let wo = rng.next_hemisphere();
                    let h = (wi + wo).normalize();
                    let want = mf.g(wi, wo, h) / (4.0 * wi.z * wo.z);
                    let got = mf.visibility(wi, wo, h);
                    assert!(
                        rel_err(got, want) < 1e-10,
                        "{ndf:?} {masking:?}: {got} vs {want}"
                    );
                }
            }
        }
    }

    /// χ² of `sample_wm` against `pdf_wm` on a 16 × 16 grid in `(v, φ)`, `θ = (π/2) v²`,
    /// cells with expected count < 5 pooled (as Mitsuba's chi2.py); also checks that the pdf
    /// integrates to 1.
    fn chi2_sample_wm(mf: &Microfacet, wo: DVec3, n: usize, seed: u64) -> (f64, usize, f64) {
        const NV: usize = 16;
        const NP: usize = 16;
        let cell = |w: DVec3| {
            let (theta, phi) = crate::geometry::spherical_angles(w);
            let v = (theta / FRAC_PI_2).sqrt();
            let iv = ((v * NV as f64) as usize).min(NV - 1);
            let phi = if phi < 0.0 { phi + 2.0 * PI } else { phi };
            let ip = ((phi / (2.0 * PI) * NP as f64) as usize).min(NP - 1);
            iv * NP + ip
        };
        let mut observed = vec![0.0; NV * NP];
        let mut rng = SplitMix64::new(seed);
        for _ in 0..n {
            let wm = mf.sample_wm(wo, rng.next_2d());
            assert!((wm.length() - 1.0).abs() < 1e-12 && wm.z >= 0.0, "{wm}");
            assert!(mf.pdf_wm(wo, wm) > 0.0, "sampled a zero-pdf normal {wm}");
            observed[cell(wm)] += 1.0;
        }
        let mut expected = vec![0.0; NV * NP];
        for iv in 0..NV {
            for ip in 0..NP {
                let mut s = 0.0;
                for (xv, wv) in GL10_X.iter().zip(GL10_W) {
                    for sv in [-1.0, 1.0] {
                        let v = (iv as f64 + 0.5 + 0.5 * sv * xv) / NV as f64;
                        let theta = FRAC_PI_2 * v * v;
                        let jac = theta.sin() * PI * v;
                        for (xp, wp) in GL10_X.iter().zip(GL10_W) {
                            for sp in [-1.0, 1.0] {
                                let phi = 2.0 * PI * (ip as f64 + 0.5 + 0.5 * sp * xp) / NP as f64;
                                let w = spherical_direction(theta, phi);
                                s += wv * wp * jac * mf.pdf_wm(wo, w);
                            }
                        }
                    }
                }
                // GL weights sum to 2 per axis: (1/2)(1/2) maps to the cell's size.
                expected[iv * NP + ip] = s * 0.25 / (NV * NP) as f64 * 2.0 * PI;
            }
        }
        let total: f64 = expected.iter().sum();
        let (mut chi2, mut dof) = (0.0, 0usize);
        let (mut pool_o, mut pool_e) = (0.0, 0.0);
        for (o, p) in observed.iter().zip(&expected) {
            let e = p * n as f64;
            if e < 5.0 {
                pool_o += o;
                pool_e += e;
            } else {
                chi2 += (o - e) * (o - e) / e;
                dof += 1;
            }
        }
        if pool_e >= 5.0 {
            chi2 += (pool_o - pool_e) * (pool_o - pool_e) / pool_e;
            dof += 1;
        }
        (chi2, dof.saturating_sub(1), total)
    }

    #[test]
    fn sampling_follows_pdf() {
        let n = 100_000;
        let mut seed = 1;
        for ndf in ALL_NDFS {
            for (ax, ay) in [(0.15, 0.15), (0.6, 0.6), (0.5, 0.1)] {
                if ndf == Ndf::Gaussian && ax != ay {
                    continue;
                }
                let mf = Microfacet::new(ndf, ax, ay, Masking::SmithCorrelated);
                for (theta_o, phi_o) in [(0.0, 0.0), (0.8, 0.5), (1.45, 2.5)] {
                    let wo = spherical_direction(theta_o, phi_o);
                    seed += 1;
                    let (chi2, dof, total) = chi2_sample_wm(&mf, wo, n, seed);
                    assert!(
                        (total - 1.0).abs() < 1e-4,
                        "{ndf:?} α {ax},{ay}: ∫pdf = {total}"
                    );
                    // Mean dof, sd sqrt(2 dof): 6 sd is p ≈ 1e-8 for a correct sampler,
                    // while a wrong density (e.g. D cos θ instead of visible normals at
                    // θo = 1.45) gives χ² in the thousands.
                    let limit = dof as f64 + 6.0 * (2.0 * dof as f64).sqrt();
                    assert!(
                        chi2 < limit,
                        "{ndf:?} α {ax},{ay} θo {theta_o}: χ² {chi2:.1} > {limit:.1} (dof {dof})"
                    );
                }
            }
        }
    }

    #[test]
    fn slope_inversions_are_exact() {
        for u in [0.0, 1e-300, 1e-10, 0.3, 0.5, 0.9, 1.0 - 1e-10] {
            let s = standard_slope(u);
            let back = 0.5 * erfc(-s);
            assert!(s.is_finite());
            if u > 0.0 {
                assert!(rel_err(back, u) < 1e-12, "u {u}: s {s}, CDF {back}");
            }
        }
        for cot in [0.0, 0.1, 1.0, 5.0, 40.0] {
            let cdf = |s: f64| cot * erfc(-s) + FRAC_1_SQRT_PI * (-s * s).exp();
            let total = cdf(cot.min(SLOPE_LIMIT));
            for u in [1e-12, 0.01, 0.5, 0.99, 1.0 - 1e-12] {
                let s = beckmann_visible_slope_x(cot, u);
                assert!(s <= cot, "cot {cot}: slope {s} beyond the visible limit");
                assert!(rel_err(cdf(s) / total, u) < 1e-10, "cot {cot} u {u}: {s}");
            }
        }
    }

    #[test]
    fn reflected_pdf_is_pdf_wm_over_four_wo_dot_h() {
        let mut rng = SplitMix64::new(5);
        for ndf in ALL_NDFS {
            let mf = Microfacet::new(ndf, 0.3, 0.3, Masking::VCavity);
            for _ in 0..200 {
                let wi = rng.next_hemisphere();
                let wo = rng.next_hemisphere();
                let h = (wi + wo).normalize();
                let want = mf.pdf_wm(wo, h) / (4.0 * wo.dot(h));
                let got = mf.pdf_reflect(wi, wo);
                assert!(rel_err(got, want) < 1e-12, "{ndf:?}: {got} vs {want}");
            }
            // A sampled reflection reports the density it was drawn with.
            let wo = spherical_direction(0.9, 0.2);
            let mut hits = 0;
            for _ in 0..1000 {
                if let Some(wi) = mf.sample_reflect(wo, rng.next_2d()) {
                    assert!(wi.z > 0.0 && (wi.length() - 1.0).abs() < 1e-12);
                    assert!(mf.pdf_reflect(wi, wo) > 0.0);
                    hits += 1;
                }
            }
            assert!(
                hits > 800,
                "{ndf:?}: only {hits} of 1000 reflections above the horizon"
            );
        }
    }

    fn hard_distributions() -> Vec<Microfacet> {
        let mut out = Vec::new();
        for ndf in ALL_NDFS {
            for masking in ALL_MASKINGS {
                for (ax, ay) in [
                    (1e-6, 1e-6),
                    (1e-4, 1e-4),
                    (1e-3, 1e-3),
                    (0.3, 0.3),
                    (1.0, 1.0),
                ] {
                    out.push(Microfacet::new(ndf, ax, ay, masking));
                }
                if ndf != Ndf::Gaussian {
                    out.push(Microfacet::new(ndf, 1.0, 1e-4, masking));
                    out.push(Microfacet::new(ndf, 1e-4, 1.0, masking));
                }
            }
        }
        out
    }

    #[test]
    fn hard_cases_stay_finite_and_non_negative() {
        let dirs = hard_directions();
        let ok = |x: f64| x.is_finite() && x >= 0.0;
        let mut rng = SplitMix64::new(9);
        for mf in hard_distributions() {
            for &a in &dirs {
                assert!(ok(mf.d(a)), "{mf:?} D({a}) = {}", mf.d(a));
                assert!(ok(mf.smith_projected_area(a)) && mf.smith_projected_area(a) > 0.0);
                assert!(mf.lambda(a) >= 0.0, "{mf:?} Λ({a})");
                for &b in &dirs {
                    assert!(ok(mf.g1(a, b)) && mf.g1(a, b) <= 1.0, "{mf:?} G1({a}, {b})");
                    let g = mf.g(a, b, DVec3::Z);
                    assert!(ok(g) && g <= 1.0, "{mf:?} G({a}, {b}) = {g}");
                    assert!(ok(mf.pdf_wm(a, b)), "{mf:?} pdf_wm({a}, {b})");
                    assert!(ok(mf.pdf_reflect(a, b)), "{mf:?} pdf_reflect({a}, {b})");
                    if a.z > 0.0 && b.z > 0.0 {
                        if let Some(h) = (a + b).try_normalize() {
                            let v = mf.visibility(a, b, h);
                            assert!(ok(v), "{mf:?} V({a}, {b}) = {v}");
                        }
                    }
                }
                for _ in 0..8 {
                    let wm = mf.sample_wm(a, rng.next_2d());
                    assert!(
                        wm.is_finite() && (wm.length() - 1.0).abs() < 1e-12,
                        "{mf:?} {wm}"
                    );
                }
                for u in [DVec2::ZERO, DVec2::splat(1.0 - f64::EPSILON / 2.0)] {
                    let wm = mf.sample_wm(a, u);
                    assert!(
                        wm.is_finite() && (wm.length() - 1.0).abs() < 1e-12,
                        "{mf:?} {wm}"
                    );
                }
            }
        }
    }

    #[test]
    fn hard_cases_are_continuous() {
        // Values at cos θ = 1e-6 and 1e-12 agree, and the pole is approached smoothly.
        let grazing = |cos: f64, phi: f64| {
            let s = (1.0 - cos * cos).sqrt();
            DVec3::new(s * phi.cos(), s * phi.sin(), cos)
        };
        let wo = spherical_direction(0.6, 2.0);
        for ndf in ALL_NDFS {
            for masking in ALL_MASKINGS {
                let mf = Microfacet::new(ndf, 0.3, 0.3, masking);
                let (a, b) = (grazing(1e-6, 0.3), grazing(1e-12, 0.3));
                let (ha, hb) = ((a + wo).normalize(), (b + wo).normalize());
                let (va, vb) = (mf.visibility(a, wo, ha), mf.visibility(b, wo, hb));
                assert!(
                    rel_err(va, vb) < 1e-4,
                    "{ndf:?} {masking:?}: V {va} vs {vb}"
                );
                let (pa, pb) = (mf.pdf_reflect(wo, a), mf.pdf_reflect(wo, b));
                assert!(rel_err(pa, pb) < 1e-4, "{ndf:?}: pdf {pa} vs {pb}");
                let (ca, cb) = (mf.smith_projected_area(a), mf.smith_projected_area(b));
                assert!(rel_err(ca, cb) < 1e-5, "{ndf:?}: C {ca} vs {cb}");
                // D near the pole: tan θ = 1e-8 against exactly n.
                let near = DVec3::new(1e-8, 0.0, 1.0).normalize();
                assert!(rel_err(mf.d(near), mf.d(DVec3::Z)) < 1e-12);
                let g_pdf = mf.pdf_wm(wo, near);
                assert!(rel_err(g_pdf, mf.pdf_wm(wo, DVec3::Z)) < 1e-6, "{ndf:?}");
            }
        }
        // Tiny roughness: D at the pole is 1/(π α²) (Beckmann, GGX) and stays finite.
        for ndf in [Ndf::Beckmann, Ndf::Ggx] {
            let mf = Microfacet::isotropic(ndf, 1e-6, Masking::SmithCorrelated);
            assert!(rel_err(mf.d(DVec3::Z), 1.0 / (PI * 1e-12)) < 1e-12);
        }
        // Off the pole Beckmann underflows to 0; GGX keeps its tail α²/(π sin⁴θ).
        let off = spherical_direction(0.1, 0.0);
        let beck = Microfacet::isotropic(Ndf::Beckmann, 1e-6, Masking::SmithCorrelated);
        assert_eq!(beck.d(off), 0.0);
        let ggx = Microfacet::isotropic(Ndf::Ggx, 1e-6, Masking::SmithCorrelated);
        assert!(rel_err(ggx.d(off), 1e-12 / (PI * 0.1f64.sin().powi(4))) < 1e-9);
        // αx ≫ αy along the axes: D is the 1-D profile of the wide axis.
        let mf = Microfacet::new(Ndf::Ggx, 1.0, 1e-4, Masking::SmithCorrelated);
        let along_x = spherical_direction(0.5, 0.0);
        let t2 = 0.5f64.tan().powi(2);
        let want = 1.0 / (PI * 1e-4 * (t2 + 1.0).powi(2) * 0.5f64.cos().powi(4));
        assert!(rel_err(mf.d(along_x), want) < 1e-12);
        assert!(mf.d(spherical_direction(0.5, FRAC_PI_2)) < 1e-3);
    }
}

/// Shared test support for the microfacet model files: docs/models.md's reference pairs, a
/// hemisphere quadrature, and the sampling and hard-case checks every microfacet model runs.
#[cfg(test)]
pub(crate) mod testing {
    use super::{GL10_W, GL10_X};
    use crate::geometry::{spherical_direction, SplitMix64};
    use crate::model::Brdf;
    use glam::DVec3;
    use std::f64::consts::{FRAC_PI_2, PI};

    /// `(wi, wo)` of docs/models.md's P1, P2, P3: (30,0)→(30,180), (60,0)→(20,150), (75,0)→(70,200).
    pub fn reference_pairs() -> [(DVec3, DVec3); 3] {
        let d = |t: f64, p: f64| spherical_direction(t.to_radians(), p.to_radians());
        [
            (d(30.0, 0.0), d(30.0, 180.0)),
            (d(60.0, 0.0), d(20.0, 150.0)),
            (d(75.0, 0.0), d(70.0, 200.0)),
        ]
    }

    /// The extra pair P4 = (40,10)→(55,200) of the independently computed values.
    pub fn p4() -> (DVec3, DVec3) {
        let d = |t: f64, p: f64| spherical_direction(t.to_radians(), p.to_radians());
        (d(40.0, 10.0), d(55.0, 200.0))
    }

    /// Asserts `|got − want| <= rel |want|`, printing both.
    #[track_caller]
    pub fn assert_rel(got: f64, want: f64, rel: f64, what: &str) {
        assert!(
            (got - want).abs() <= rel * want.abs(),
            "{what}: got {got:e}, want {want:e} (rel tol {rel:e}, rel err {:e})",
            (got - want).abs() / want.abs()
        );
    }

    /// `∫_H f(w) dω`, Gauss-Legendre in `v` with `θ = (π/2) v²` and the trapezoid rule in φ.
    pub fn hemisphere_integral(f: impl Fn(DVec3) -> f64, panels: usize, n_phi: usize) -> f64 {
        let mut sum = 0.0;
        let half = 0.5 / panels as f64;
        for p in 0..panels {
            let mid = (p as f64 + 0.5) / panels as f64;
            for (x, w) in GL10_X.iter().zip(GL10_W) {
                for v in [mid - half * x, mid + half * x] {
                    let theta = FRAC_PI_2 * v * v;
                    let jac = theta.sin() * PI * v * w * half;
                    let mut ring = 0.0;
                    for k in 0..n_phi {
                        let phi = 2.0 * PI * (k as f64 + 0.5) / n_phi as f64;
                        ring += f(spherical_direction(theta, phi));
                    }
                    sum += jac * ring * 2.0 * PI / n_phi as f64;
                }
            }
        }
        sum
    }

    /// The model's sampler against its pdf and its value: (1) the fraction of draws that
    /// land above the horizon equals `∫ pdf dωi` (binomial 5σ), and (2) the importance-sampled
    /// albedo `mean(f cos θi / pdf)` equals the albedo by quadrature (5 standard errors).
    /// Returns the two albedos.
    pub fn check_sampling(brdf: &dyn Brdf, wo: DVec3, n: usize, seed: u64) -> (f64, f64) {
        let mut rng = SplitMix64::new(seed);
        let (mut hits, mut sum, mut sum2) = (0usize, 0.0, 0.0);
        for _ in 0..n {
            if let Some(s) = brdf.sample(wo, rng.next_f64(), rng.next_2d()) {
                let pdf = brdf.pdf(s.wi, wo);
                assert!(
                    (pdf - s.pdf).abs() <= 1e-12 * pdf,
                    "sample pdf {} vs pdf() {pdf}",
                    s.pdf
                );
                let w = brdf.eval(s.wi, wo).y * s.wi.z / s.pdf;
                assert!(w.is_finite() && w >= 0.0, "weight {w} at {}", s.wi);
                hits += 1;
                sum += w;
                sum2 += w * w;
            }
        }
        let mass = hemisphere_integral(|wi| brdf.pdf(wi, wo), 300, 512);
        let p = hits as f64 / n as f64;
        let sigma = (mass * (1.0 - mass) / n as f64).sqrt().max(1e-9);
        assert!(
            (p - mass).abs() < 5.0 * sigma + 1e-5,
            "accepted fraction {p} vs ∫pdf {mass} (σ {sigma:e})"
        );
        let mean = sum / n as f64;
        let var = (sum2 / n as f64 - mean * mean).max(0.0);
        let quad = hemisphere_integral(|wi| brdf.eval(wi, wo).y * wi.z, 300, 512);
        let err = (var / n as f64).sqrt();
        assert!(
            (mean - quad).abs() < 5.0 * err + 1e-4 * quad,
            "sampled albedo {mean} ± {err:e} vs quadrature {quad}"
        );
        (mean, quad)
    }

    /// The hard directions of docs/models.md (cos θ = 0, 1e-12, 1e-6, 1, rounded above 1; along
    /// x, along y; a hair below the horizon), and the subnormal cosines 5e-324 and 1e-310
    /// and 1e-300 (where a product of two cosines underflows).
    pub fn hard_directions() -> Vec<DVec3> {
        let mut out = Vec::new();
        for cos in [0.0_f64, 5e-324, 1e-310, 1e-300, 1e-12, 1e-6, 0.5, -1e-12] {
            let s = (1.0 - cos * cos).sqrt();
            out.push(DVec3::new(s, 0.0, cos));
            out.push(DVec3::new(0.0, s, cos));
            out.push(DVec3::new(-s, 0.0, cos));
            out.push(DVec3::new(s * 0.6, -s * 0.8, cos));
        }
        out.push(DVec3::Z);
        out.push(DVec3::new(0.0, 0.0, 1.0 + f64::EPSILON));
        out
    }

    /// `eval`, `pdf` and `sample` finite and non-negative for every hard pair (including
    /// `wi = wo`, mirror pairs and `wi = −wo`), and, given the model's smallest roughness
    /// `rough`, continuous between cos θi = 1e-9, 1e-6 and 1e-12 (`None` for the lecture
    /// forms, which divide by cos θi on purpose). The tolerance `1e-4 + 4 cos θi / rough`
    /// allows for the true slope: the Smith area `C(wi) ≈ (cos θi + ρ)/2`, ρ ≈ α at the
    /// horizon, changes by `cos θi/ρ` relative; a clamp or a jump to 0 still fails.
    pub fn check_hard_cases(brdf: &dyn Brdf, rough: Option<f64>) {
        let dirs = hard_directions();
        let mut rng = SplitMix64::new(77);
        for &a in &dirs {
            let mirror = DVec3::new(-a.x, -a.y, a.z);
            for &b in dirs.iter().chain([a, mirror, -a].iter()) {
                let f = brdf.eval(a, b);
                assert!(
                    f.is_finite() && f.min_element() >= 0.0,
                    "{:?}: f({a}, {b}) = {f}",
                    brdf.info()
                );
                let pdf = brdf.pdf(a, b);
                assert!(pdf.is_finite() && pdf >= 0.0, "pdf({a}, {b}) = {pdf}");
            }
            for _ in 0..4 {
                if let Some(s) = brdf.sample(a, rng.next_f64(), rng.next_2d()) {
                    assert!(
                        s.wi.is_finite() && s.pdf.is_finite() && s.pdf > 0.0,
                        "{s:?}"
                    );
                }
            }
        }
        let Some(rough) = rough else {
            return;
        };
        let wo = spherical_direction(0.7, 2.5);
        for phi in [0.0, FRAC_PI_2, 1.0] {
            let at = |cos: f64| {
                let s = (1.0 - cos * cos).sqrt();
                brdf.eval(DVec3::new(s * f64::cos(phi), s * f64::sin(phi), cos), wo)
            };
            let f12 = at(1e-12);
            for cos in [1e-9, 1e-6] {
                let f = at(cos);
                let tol = 1e-4 + 4.0 * cos / rough;
                let scale = f.max_element().max(f12.max_element());
                assert!(
                    (f - f12).abs().max_element() <= tol * scale.max(1e-300),
                    "{:?}: f at cos {cos:e} {f} vs 1e-12 {f12}",
                    brdf.info()
                );
            }
        }
    }
}
