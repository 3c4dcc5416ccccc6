//! Heidrich-Seidel: the anisotropic lobe of a surface made of fibres along the tangent `t`.
//!
//! Default (normalized):
//!
//! `f_r = kd/π + ks max(0, sin(wi,t) sin(wo,t) − cos(wi,t) cos(wo,t))^n / A(n)`,
//! `t = x`, `cos(w,t) = w·t`, `sin(w,t) = sqrt(1 − (w·t)²)`,
//! `A(n) = 2√π Γ((n+3)/2) / Γ(n/2 + 2)`.
//!
//! The lobe is `cos^n(θt_i + θt_o − π)` with `θt` the angle from `t`: the light reflected by
//! a fibre leaves on the cone of directions at angle `π − θt_o` to it. `A(n)` is the albedo of
//! the unnormalized lobe at normal incidence (and for any `wo ⟂ t`), so the normalized lobe
//! reflects exactly `ks` there; A(1) = 8/3, A(10) = 1.41740, A(100) = 0.495171. It is
//! computed with `lgamma` so that it stays finite over the whole range (to 5e5, where the
//! difference of the two `lgamma` values loses about 5e-11 of its relative accuracy).
//!
//! Variant `lecture`: the lecture's form without `1/A(n)`.
//!
//! | parameter | range | default | scale | meaning |
//! |---|---|---|---|---|
//! | `kd` | [0, 1] RGB | 0 | linear | diffuse albedo |
//! | `ks` | [0, 10] RGB | 1 | linear | specular albedo (at normal incidence, default form) |
//! | `n` | [1, 5e5] | 20 | log | exponent of the fibre lobe (5e5: see `N_MAX`) |
//!
//! Claims (measured in the tests with ks = 1, θo to 89.9°, φo = 0°, 45°, 90°, n = 1 … 1e4):
//! - default: reciprocal (symmetric in wi, wo) and energy-conserving: ρ = 1 at θo = 0 and for
//!   every wo ⟂ t, less elsewhere (the cone of reflected light tilts under the horizon).
//! - `lecture`: reciprocal only; its albedo is A(n), 8/3 at n = 1.
//!
//! Sampling: in tangent-aligned spherical coordinates (θt from t, φt around t, with
//! `w = (cos θt, sin θt cos φt, sin θt sin φt)`) the lobe depends on `Δ = θt − θ0`,
//! `θ0 = π − θt_o`, only. Δ is drawn from a logistic density of scale `s = √3/(π√n)`
//! (the variance of `cos^n Δ ≈ exp(−nΔ²/2)`, but with heavier tails, so that `f/pdf` stays
//! bounded: `cos^n Δ ≤ exp(−nΔ²/2)` everywhere), φt uniformly in (0, π) (the upper
//! hemisphere). The pdf per solid angle is `logistic(Δ) / (π sin θt)`; draws with
//! `θt ∉ [0, π]` are `None`. (docs/models.md suggests a Gaussian in Δ; the logistic has a
//! closed-form inverse CDF, so the pdf is exact with no erf⁻¹ approximation.)
//!
//! Guard: the pdf's `1/sin θt` diverges at the tangent; a `sin θt` below 1e-150
//! (`geometry::MIN_COS`, down to the subnormal 5e-324) is taken as 1e-150. Unchanged above it.
//!
//! References: W. Heidrich, H.-P. Seidel, "Efficient rendering of anisotropic surfaces using
//! computer graphics hardware", Image and Multi-dimensional Digital Signal Processing
//! Workshop, 1998; D. Banks, "Illumination in diverse codimensions", SIGGRAPH 1994.

use super::params::{ChoiceSpec, ParamSpec, Scale};
use super::phong::N_MAX;
use super::registry::ModelEntry;
use super::{Brdf, Claims, Lobe, Model, ModelInfo};
use crate::error::Result;
use crate::geometry::guard_cos;
use crate::simd::{LaneLobe, Real, Terms, V3};
use crate::Rgb;
use glam::{DVec2, DVec3};
use std::f64::consts::PI;

/// Which Heidrich-Seidel form.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub enum HeidrichSeidelVariant {
    /// Divided by `A(n)`.
    Normalized,
    /// The lecture's unnormalized lobe.
    Lecture,
}

/// `A(n) = 2√π Γ((n+3)/2) / Γ(n/2 + 2)`, the albedo of the unnormalized lobe at normal
/// incidence; in log space so that it does not overflow for large n.
#[must_use]
pub fn normalization(n: f64) -> f64 {
    2.0 * PI.sqrt() * (libm::lgamma(0.5 * (n + 3.0)) - libm::lgamma(0.5 * n + 2.0)).exp()
}

/// The Heidrich-Seidel lobe; `scale` caches `1/A(n)` (or 1).
#[derive(Clone, Copy, Debug)]
pub struct HeidrichSeidel {
    pub variant: HeidrichSeidelVariant,
    n: f64,
    scale: f64,
    /// The logistic scale `√3/(π√n)` of the sampler.
    s: f64,
}

impl HeidrichSeidel {
    /// A lobe with exponent `n`.
    #[must_use]
    pub fn new(variant: HeidrichSeidelVariant, n: f64) -> Self {
        let scale = match variant {
            HeidrichSeidelVariant::Normalized => 1.0 / normalization(n),
            HeidrichSeidelVariant::Lecture => 1.0,
        };
        let s = 3f64.sqrt() / (PI * n.sqrt());
        HeidrichSeidel {
            variant,
            n,
            scale,
            s,
        }
    }

    /// The exponent.
    #[must_use]
    pub fn n(&self) -> f64 {
        self.n
    }

    /// `sin(w, t)`, clamped so that `w·t = ±1` (or a rounding above) gives 0, not NaN.
    #[inline]
    fn sin_t(w: DVec3) -> f64 {
        (1.0 - w.x * w.x).max(0.0).sqrt()
    }

    /// The logistic density of scale `s` at Δ, written with `exp(−|Δ|/s)` so it cannot
    /// overflow.
    #[inline]
    fn logistic_pdf(&self, delta: f64) -> f64 {
        let e = (-delta.abs() / self.s).exp();
        e / (self.s * (1.0 + e) * (1.0 + e))
    }
}

impl Lobe for HeidrichSeidel {
    crate::lane_lobe_methods!();

    fn info(&self) -> ModelInfo {
        let (variant, claims) = match self.variant {
            HeidrichSeidelVariant::Normalized => (None, Claims::BOTH),
            HeidrichSeidelVariant::Lecture => (Some("lecture"), Claims::RECIPROCAL),
        };
        ModelInfo {
            name: "heidrich-seidel",
            variant,
            isotropic: false,
            claims,
        }
    }

    fn shape_specs(&self) -> Vec<ParamSpec> {
        vec![ParamSpec::scalar(
            "n",
            1.0,
            N_MAX,
            20.0,
            Scale::Log,
            "exponent of the fibre lobe (fibres along the tangent x)",
        )]
    }

    fn shape_values(&self) -> Vec<Rgb> {
        vec![Rgb::splat(self.n)]
    }

    fn set_shape(&mut self, values: &[Rgb]) {
        *self = HeidrichSeidel::new(self.variant, values[0].x);
    }

    #[inline]
    fn specular(&self, wi: DVec3, wo: DVec3) -> Rgb {
        let lobe = Self::sin_t(wi) * Self::sin_t(wo) - wi.x * wo.x;
        Rgb::splat(self.scale * lobe.clamp(0.0, 1.0).powf(self.n))
    }

    #[inline]
    fn sample_specular(&self, wo: DVec3, u: DVec2) -> Option<DVec3> {
        let theta0 = PI - wo.x.clamp(-1.0, 1.0).acos();
        // Inverse CDF of the logistic; u.x = 0 gives −∞, rejected below.
        let delta = self.s * (u.x / (1.0 - u.x)).ln();
        let theta_t = theta0 + delta;
        if !(0.0..=PI).contains(&theta_t) {
            return None;
        }
        let (st, ct) = theta_t.sin_cos();
        let (sp, cp) = (PI * u.y).sin_cos();
        let wi = DVec3::new(ct, st * cp, st * sp);
        (wi.z > 0.0).then_some(wi)
    }

    #[inline]
    fn pdf_specular(&self, wi: DVec3, wo: DVec3) -> f64 {
        if wi.z <= 0.0 {
            return 0.0;
        }
        let theta_t = wi.x.clamp(-1.0, 1.0).acos();
        let theta0 = PI - wo.x.clamp(-1.0, 1.0).acos();
        // sin θt from y and z: exact near the tangent, and > 0 since wi.z > 0; guarded
        // (geometry::MIN_COS): the density per solid angle really diverges at the tangent.
        let sin_t = wi.y.hypot(wi.z);
        self.logistic_pdf(theta_t - theta0) / (PI * guard_cos(sin_t))
    }
}

impl LaneLobe for HeidrichSeidel {
    #[inline(always)]
    fn terms<R: Real>(&self, wi: V3<R>, wo: V3<R>) -> Terms<R> {
        let (zero, one) = (R::splat(0.0), R::splat(1.0));
        let sin_t = |x: R| (one - x * x).max(zero).sqrt();
        let lobe = sin_t(wi.x) * sin_t(wo.x) - wi.x * wo.x;
        Terms {
            diffuse: R::splat(std::f64::consts::FRAC_1_PI),
            specular: R::splat(self.scale) * lobe.max(zero).min(one).pow(R::splat(self.n)),
        }
    }
}

fn build(variant: Option<&str>, _choices: &[(&str, &str)]) -> Result<Box<dyn Brdf>> {
    let v = match variant {
        Some("lecture") => HeidrichSeidelVariant::Lecture,
        _ => HeidrichSeidelVariant::Normalized,
    };
    Ok(Box::new(Model::new(HeidrichSeidel::new(v, 20.0))))
}

/// Registry entry.
pub static ENTRY: ModelEntry = ModelEntry {
    name: "heidrich-seidel",
    summary: "anisotropic fibre lobe along the tangent x, normalized by A(n) (lecture: none)",
    variants: &["lecture"],
    choices: Vec::<ChoiceSpec>::new,
    build,
};

#[cfg(test)]
mod tests {
    use super::super::phong::testkit::*;
    use super::*;

    fn model(v: HeidrichSeidelVariant, n: f64) -> Model<HeidrichSeidel> {
        Model::new(HeidrichSeidel::new(v, n))
    }

    #[test]
    fn reference_values() {
        assert_rel(normalization(1.0), 8.0 / 3.0, 1e-12, "A(1)");
        assert_rel(normalization(10.0), 1.41740, 1e-5, "A(10)");
        assert_rel(normalization(100.0), 0.495171, 1e-5, "A(100)");
        // Large n: A(n) = 2√π Γ(x)/Γ(x + 1/2) with x = (n+3)/2, whose asymptotic series is
        // x^(−1/2) (1 + 1/(8x) + 1/(128x²) + …); the lgamma difference keeps ~5e-11.
        for n in [1e4, N_MAX] {
            let x = 0.5 * (n + 3.0);
            let asymptotic =
                2.0 * PI.sqrt() / x.sqrt() * (1.0 + 1.0 / (8.0 * x) + 1.0 / (128.0 * x * x));
            assert_rel(normalization(n), asymptotic, 1e-9, &format!("A({n})"));
        }
        check_p123(
            &model(HeidrichSeidelVariant::Normalized, 20.0),
            [0.946291, 0.00195377, 0.563407],
            "heidrich-seidel n=20",
        );
        // Independent values, Python stdlib (math.lgamma for A, the lobe as in the module
        // doc), wi = (50°,10°), wo = (45°,200°), n = 7: normalized and lecture.
        let (wi, wo) = (dir(50.0, 10.0), dir(45.0, 200.0));
        let f = model(HeidrichSeidelVariant::Normalized, 7.0).eval(wi, wo).x;
        assert_rel(f, HS7, 1e-9, "normalized n=7");
        let f = model(HeidrichSeidelVariant::Lecture, 7.0).eval(wi, wo).x;
        assert_rel(f, HS7_LECTURE, 1e-9, "lecture n=7");
    }

    const HS7: f64 = 0.580_868_874_573;
    const HS7_LECTURE: f64 = 0.944_142_424_703;

    #[test]
    fn albedo_claims() {
        for n in [1.0, 20.0, 300.0, 1e4] {
            let m = model(HeidrichSeidelVariant::Normalized, n);
            assert_rel(
                albedo(&m, dir(0.0, 0.0), 1 << 16),
                1.0,
                3e-3,
                &format!("n={n} θo=0"),
            );
            assert_rel(
                albedo(&m, dir(70.0, 90.0), 1 << 16),
                1.0,
                3e-3,
                &format!("n={n} wo ⟂ t"),
            );
            let (a, t, p) = max_albedo(&m, &[0.0, 45.0, 90.0], 1 << 15);
            eprintln!("heidrich-seidel n={n}: max ρ = {a:.5} at θo = {t}, φo = {p}");
            assert!(
                a <= 1.0 + 1e-3,
                "heidrich-seidel n={n}: ρ = {a} at ({t}, {p})"
            );
        }
        let a = albedo(
            &model(HeidrichSeidelVariant::Lecture, 1.0),
            dir(0.0, 0.0),
            1 << 16,
        );
        assert_rel(a, 8.0 / 3.0, 3e-3, "lecture n=1");
    }

    #[test]
    fn sampler_matches_pdf() {
        for (n, t, p) in [
            (20.0, 0.0, 0.0),
            (20.0, 60.0, 30.0),
            (3.0, 45.0, 0.0),
            (200.0, 80.0, 120.0),
            (1.0, 30.0, 90.0),
        ] {
            let lobe = HeidrichSeidel::new(HeidrichSeidelVariant::Normalized, n);
            check_sampling(
                &lobe,
                dir(t, p),
                200_000,
                &format!("heidrich-seidel n={n} θo=({t},{p})"),
            );
        }
    }

    #[test]
    fn hard_cases() {
        for n in [1.0, 20.0, 1e4, N_MAX] {
            for v in [
                HeidrichSeidelVariant::Normalized,
                HeidrichSeidelVariant::Lecture,
            ] {
                assert_hard_cases(&model(v, n), &format!("heidrich-seidel {v:?} n={n}"));
            }
        }
        assert_continuous(
            &model(HeidrichSeidelVariant::Normalized, 20.0),
            "heidrich-seidel",
        );
        for v in [
            HeidrichSeidelVariant::Normalized,
            HeidrichSeidelVariant::Lecture,
        ] {
            assert_reciprocity_matches_claim(&model(v, 5.0), &format!("heidrich-seidel {v:?}"));
        }
        // wi·t = ±1 and a rounding above it: sin = 0, no NaN; the lobe is then −(wi·t)(wo·t).
        let m = HeidrichSeidel::new(HeidrichSeidelVariant::Normalized, 20.0);
        for x in [1.0, -1.0, 1.0 + 1e-16, -1.0 - 1e-16] {
            let wi = DVec3::new(x, 0.0, 0.0);
            let f = m.specular(wi, DVec3::new(-x.signum(), 0.0, 0.0)).x;
            assert!(f.is_finite() && f > 0.0, "wi·t = {x}: {f}");
            assert_eq!(m.specular(wi, DVec3::Z).x, 0.0);
        }
    }
}
