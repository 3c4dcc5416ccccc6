//! Blinn-Phong: a cosine-power lobe of the half vector.
//!
//! Default (exact normalization):
//!
//! `f_r = kd/π + ks C(n) max(0, n·h)^n`, `h = normalize(wi + wo)`,
//! `C(n) = (n+2)(n+4) / (8π (2^(−n/2) + n))`.
//!
//! `C(n)` is the constant that makes the albedo exactly `ks` at normal incidence: with
//! `wo = n`, `n·h = cos(θi/2)` and `∫ cos^n(θi/2) cos θi dωi = 8π (2^(−n/2) + n) / ((n+2)(n+4))`
//! (F. Giesen, "The Blinn-Phong normalization zoo", 2009).
//!
//! Variants: `approx` uses the common `(n+8)/(8π)` (Akenine-Möller et al., Real-Time
//! Rendering), which overshoots slightly; `lecture` is the lighting-equation form
//! `ks (n·h)^n / cos θi` (no normalization).
//!
//! | parameter | range | default | scale | meaning |
//! |---|---|---|---|---|
//! | `kd` | [0, 1] RGB | 0 | linear | diffuse albedo |
//! | `ks` | [0, 10] RGB | 1 | linear | specular albedo at normal incidence (default form) |
//! | `n` | [1, 2e6] | 20 | log | exponent; Ngan et al. 2005 fit 1.45–121 000 to MERL; 2e6 matches α = 0.001 |
//!
//! Claims (measured in the tests with ks = 1 over θo to 89.9° and n = 1 … 1e4):
//! - default: reciprocal (h is symmetric) and energy-conserving: ρ = 1 at θo = 0 and less
//!   elsewhere, because the lobe widens in wi-space and tilts under the horizon.
//! - `approx`: reciprocal only; ρ(θo = 0) = 1.024, 1.075, 1.018 at n = 1, 10, 100.
//! - `lecture`: neither (the `1/cos θi` breaks the symmetry).
//!
//! Sampling: `cos θh = u^(1/(n+1))`, `φh = 2π u'`, pdf `(n+1)/(2π) cos^n θh` per solid angle
//! of h, reflected about h: pdf(wi) = pdf(h) / (4 wo·h). Draws below the horizon are `None`.
//!
//! Guards: `lecture`'s `1/cos θi` and the pdf's `1/(4 wo·h)` diverge (grazing `wi`; opposite
//! grazing directions); a divisor below 1e-150 (`geometry::MIN_COS`, down to the subnormal
//! 5e-324) is taken as 1e-150 so that both stay finite. Unchanged above it.
//!
//! References: J. F. Blinn, "Models of light reflection for computer synthesized pictures",
//! SIGGRAPH 1977; F. Giesen, "The Blinn-Phong normalization zoo", 2009; Ngan, Durand,
//! Matusik, "Experimental analysis of BRDF models", EGSR 2005.

use super::params::{ChoiceSpec, ParamSpec, Scale};
use super::registry::ModelEntry;
use super::{Brdf, Claims, Lobe, Model, ModelInfo};
use crate::error::Result;
use crate::geometry::guard_cos;
use crate::simd::{self, LaneLobe, Real, Terms, V3};
use crate::Rgb;
use glam::{DVec2, DVec3};
use std::f64::consts::PI;

/// The largest exponent: as sharp as the microfacet models' sharpest lobe (α = 0.001,
/// `n = 2/α² − 2 ≈ 2e6`), so that the sharpest measured highlights are in range.
pub const N_MAX: f64 = 2e6;

/// Which Blinn-Phong normalization.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub enum BlinnPhongVariant {
    /// `(n+2)(n+4) / (8π (2^(−n/2) + n))`.
    Exact,
    /// `(n+8)/(8π)`.
    Approx,
    /// none, and `/cos θi`.
    Lecture,
}

/// The Blinn-Phong lobe. The normalization is cached: `set_shape` recomputes it.
#[derive(Clone, Copy, Debug)]
pub struct BlinnPhong {
    pub variant: BlinnPhongVariant,
    n: f64,
    norm: f64,
}

impl BlinnPhong {
    /// A lobe with exponent `n`.
    #[must_use]
    pub fn new(variant: BlinnPhongVariant, n: f64) -> Self {
        let norm = match variant {
            // 2^(−n/2) underflows to 0 for large n, which is the right limit.
            BlinnPhongVariant::Exact => {
                (n + 2.0) * (n + 4.0) / (8.0 * PI * ((-0.5 * n).exp2() + n))
            }
            BlinnPhongVariant::Approx => (n + 8.0) / (8.0 * PI),
            BlinnPhongVariant::Lecture => 1.0,
        };
        BlinnPhong { variant, n, norm }
    }

    /// The exponent.
    #[must_use]
    pub fn n(&self) -> f64 {
        self.n
    }
}

/// `wi + wo` and its length `|wi + wo|`, accurate even for opposite grazing directions,
/// where the squared length underflows and `length()` would return 0. For two
/// upper-hemisphere directions the sum has z > 0, so the length is never 0.
#[inline]
#[must_use]
pub(crate) fn half_sum(wi: DVec3, wo: DVec3) -> (DVec3, f64) {
    let s = wi + wo;
    let len2 = s.length_squared();
    if len2 > 1e-280 {
        (s, len2.sqrt())
    } else {
        let m = s.abs().max_element();
        (s, m * (s / m).length())
    }
}

impl Lobe for BlinnPhong {
    crate::lane_lobe_methods!();

    fn info(&self) -> ModelInfo {
        let (variant, claims) = match self.variant {
            BlinnPhongVariant::Exact => (None, Claims::BOTH),
            BlinnPhongVariant::Approx => (Some("approx"), Claims::RECIPROCAL),
            BlinnPhongVariant::Lecture => (Some("lecture"), Claims::NONE),
        };
        ModelInfo {
            name: "blinn-phong",
            variant,
            isotropic: true,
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
            "Blinn-Phong exponent of n·h",
        )]
    }

    fn shape_values(&self) -> Vec<Rgb> {
        vec![Rgb::splat(self.n)]
    }

    fn set_shape(&mut self, values: &[Rgb]) {
        *self = BlinnPhong::new(self.variant, values[0].x);
    }

    #[inline]
    fn specular(&self, wi: DVec3, wo: DVec3) -> Rgb {
        if wi.z <= 0.0 || wo.z <= 0.0 {
            return Rgb::ZERO;
        }
        let (s, len) = half_sum(wi, wo);
        let lobe = self.norm * (s.z / len).min(1.0).powf(self.n);
        let f = match self.variant {
            // cos θi guarded (geometry::MIN_COS): the lecture's 1/cos θi really diverges.
            BlinnPhongVariant::Lecture => lobe / guard_cos(wi.z),
            _ => lobe,
        };
        Rgb::splat(f)
    }

    #[inline]
    fn sample_specular(&self, wo: DVec3, u: DVec2) -> Option<DVec3> {
        let cos_h = u.x.powf(1.0 / (self.n + 1.0));
        let sin_h = (1.0 - cos_h * cos_h).max(0.0).sqrt();
        let (sp, cp) = (2.0 * PI * u.y).sin_cos();
        let h = DVec3::new(sin_h * cp, sin_h * sp, cos_h);
        // A facet facing away from wo reflects below the horizon.
        let wi = 2.0 * wo.dot(h) * h - wo;
        (wi.z > 0.0).then_some(wi)
    }

    #[inline]
    fn pdf_specular(&self, wi: DVec3, wo: DVec3) -> f64 {
        if wi.z <= 0.0 || wo.z <= 0.0 {
            return 0.0;
        }
        let (s, len) = half_sum(wi, wo);
        let cos_h = (s.z / len).min(1.0);
        // wo·h = (1 + wi·wo)/|wi + wo| = |wi + wo|/2.
        let wo_dot_h = 0.5 * len;
        // wo·h → 0 for opposite grazing directions, where the density really diverges:
        // guarded (geometry::MIN_COS) so it stays finite.
        (self.n + 1.0) / (2.0 * PI) * cos_h.powf(self.n) / (4.0 * guard_cos(wo_dot_h))
    }
}

impl LaneLobe for BlinnPhong {
    #[inline(always)]
    fn terms<R: Real>(&self, wi: V3<R>, wo: V3<R>) -> Terms<R> {
        let (s, len) = simd::half_sum(wi, wo);
        let lobe = R::splat(self.norm) * (s.z / len).min(R::splat(1.0)).pow(R::splat(self.n));
        let specular = match self.variant {
            BlinnPhongVariant::Lecture => lobe / simd::guard_cos(wi.z),
            _ => lobe,
        };
        Terms {
            diffuse: R::splat(std::f64::consts::FRAC_1_PI),
            specular,
        }
    }
}

fn build(variant: Option<&str>, _choices: &[(&str, &str)]) -> Result<Box<dyn Brdf>> {
    let v = match variant {
        Some("approx") => BlinnPhongVariant::Approx,
        Some("lecture") => BlinnPhongVariant::Lecture,
        _ => BlinnPhongVariant::Exact,
    };
    Ok(Box::new(Model::new(BlinnPhong::new(v, 20.0))))
}

/// Registry entry.
pub static ENTRY: ModelEntry = ModelEntry {
    name: "blinn-phong",
    summary: "Blinn-Phong (n·h)^n, exactly normalized (approx: (n+8)/8π; lecture: /cos θi)",
    variants: &["approx", "lecture"],
    choices: Vec::<ChoiceSpec>::new,
    build,
};

#[cfg(test)]
mod tests {
    use super::super::phong::testkit::*;
    use super::*;

    fn model(v: BlinnPhongVariant, n: f64) -> Model<BlinnPhong> {
        Model::new(BlinnPhong::new(v, n))
    }

    #[test]
    fn reference_values() {
        check_p123(
            &model(BlinnPhongVariant::Exact, 20.0),
            [1.05037, 0.217092, 0.0732298],
            "blinn-phong exact n=20",
        );
        check_p123(
            &model(BlinnPhongVariant::Approx, 20.0),
            [1.11408, 0.230261, 0.0776718],
            "blinn-phong approx n=20",
        );
        // Independent values, Python stdlib: h = normalize(wi + wo), C(n) as above,
        // wi = (50°,10°), wo = (45°,200°), n = 7: exact 0.53494773803, lecture (n·h)^7/cos 50° = 1.49760067387.
        let (wi, wo) = (dir(50.0, 10.0), dir(45.0, 200.0));
        assert_rel(
            model(BlinnPhongVariant::Exact, 7.0).eval(wi, wo).x,
            0.534_947_738_03,
            1e-9,
            "exact n=7",
        );
        assert_rel(
            model(BlinnPhongVariant::Lecture, 7.0).eval(wi, wo).x,
            1.497_600_673_87,
            1e-9,
            "lecture n=7",
        );
    }

    #[test]
    fn albedo_claims() {
        // Exact: ρ = 1 at normal incidence, ≤ 1 everywhere.
        for n in [1.0, 10.0, 100.0, 1e4] {
            let m = model(BlinnPhongVariant::Exact, n);
            assert_rel(
                albedo(&m, dir(0.0, 0.0), 1 << 16),
                1.0,
                2e-3,
                &format!("exact n={n}"),
            );
            let (a, t, _) = max_albedo(&m, &[0.0], 1 << 15);
            eprintln!("blinn-phong n={n}: max ρ = {a:.5} at θo = {t}");
            assert!(a <= 1.0 + 1e-3, "blinn-phong n={n}: albedo {a} at θo={t}");
        }
        // Approx: docs/models.md's overshoot at θo = 0.
        for (n, want) in [(1.0, 1.024), (10.0, 1.075), (100.0, 1.018)] {
            let a = albedo(&model(BlinnPhongVariant::Approx, n), dir(0.0, 0.0), 1 << 16);
            eprintln!("blinn-phong approx n={n}: ρ(0) = {a:.5}");
            assert_rel(a, want, 2e-3, &format!("approx n={n}"));
        }
        let m = model(BlinnPhongVariant::Lecture, 20.0);
        let (wi, wo) = (dir(60.0, 0.0), dir(20.0, 180.0));
        let (a, b) = (m.eval(wi, wo).x, m.eval(wo, wi).x);
        assert!(
            (a - b).abs() > 0.1 * a,
            "lecture should be non-reciprocal: {a} vs {b}"
        );
    }

    #[test]
    fn sampler_matches_pdf() {
        for (n, t) in [(20.0, 0.0), (20.0, 60.0), (2.0, 80.0), (300.0, 45.0)] {
            let lobe = BlinnPhong::new(BlinnPhongVariant::Exact, n);
            check_sampling(
                &lobe,
                dir(t, 100.0),
                200_000,
                &format!("blinn-phong n={n} θo={t}"),
            );
        }
    }

    #[test]
    fn hard_cases() {
        for n in [1.0, 20.0, 1e5, N_MAX] {
            for v in [
                BlinnPhongVariant::Exact,
                BlinnPhongVariant::Approx,
                BlinnPhongVariant::Lecture,
            ] {
                assert_hard_cases(&model(v, n), &format!("blinn-phong {v:?} n={n}"));
            }
        }
        assert_continuous(&model(BlinnPhongVariant::Exact, 20.0), "blinn-phong");
        for v in [
            BlinnPhongVariant::Exact,
            BlinnPhongVariant::Approx,
            BlinnPhongVariant::Lecture,
        ] {
            assert_reciprocity_matches_claim(&model(v, 20.0), &format!("blinn-phong {v:?}"));
        }
        // n = 1e5 at h = n: C(n) ≈ (n+6)/(8π), finite.
        let m = model(BlinnPhongVariant::Exact, 1e5);
        let wi = dir(30.0, 0.0);
        assert_rel(
            m.eval(wi, crate::geometry::mirror(wi)).x,
            (1e5 + 2.0) * (1e5 + 4.0) / (8.0 * PI * 1e5),
            1e-12,
            "n=1e5",
        );
    }
}
