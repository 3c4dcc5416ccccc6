//! Oren-Nayar: diffuse reflection from a surface of rough Lambertian V-cavities.
//!
//! Default, the qualitative model (Oren & Nayar 1994, their simplified eq.):
//!
//! `f_r = kd/π (A + B max(0, s) / max(cos θi, cos θo))`, `s = wi·wo − cos θi cos θo`,
//! `A = 1 − 0.5σ²/(σ² + 0.33)`, `B = 0.45σ²/(σ² + 0.09)`.
//!
//! (`s / max(cos θi, cos θo) = cos(φi − φo) sin α tan β`, α = max(θi, θo), β = min.)
//!
//! Variant `full`: the 1994 model with the C1..C3 terms and the two-bounce
//! interreflection term,
//!
//! `f_r = kd/π [C1 + cos Δφ C2 tan β + (1 − |cos Δφ|) C3 tan((α+β)/2)]
//!      + 0.17 kd²/π σ²/(σ² + 0.13) [1 − cos Δφ (2β/π)²]`,
//!
//! `C1 = A`, `C2 = 0.45σ²/(σ²+0.09) sin α` if `cos Δφ ≥ 0`, else
//! `0.45σ²/(σ²+0.09) (sin α − (2β/π)³)`, `C3 = 0.125σ²/(σ²+0.09) (4αβ/π²)²`.
//! Its `kd²` term makes it nonlinear in `kd` (the fitter then searches `kd`).
//!
//! Variant `eon`: Portsmouth, Kutz & Hill 2024, "EON: A practical energy-preserving rough
//! diffuse BRDF" (JCGT 14(1), 2025): Fujii's Oren-Nayar (FON) single-scattering lobe plus an
//! analytic multiple-scattering lobe that restores the energy the FON lobe loses, with
//! the paper's exact FON albedo `E_FON` (their Listing 1, `exact = true`):
//!
//! `f_ss = kd/π A_F (1 + r s/t)`, `t = max(cos θi, cos θo)` if `s > 0`, else `s/t = s`,
//! `A_F = 1/(1 + c1 r)`, `c1 = 1/2 − 2/(3π)`, `c2 = 2/3 − 28/(15π)`,
//! `E_FON(μ) = A_F + r A_F/π G(μ)`, `G(μ) = sinθ (θ − sinθ μ) + 2/3 (sinθ/μ (1 − sin³θ) − sinθ)`,
//! `Ē = A_F (1 + c2 r)`, `ρ_ms = kd² Ē / (1 − kd (1 − Ē))`,
//! `f_ms = ρ_ms/π (1 − E_FON(μo)) (1 − E_FON(μi)) / (1 − Ē)`, `f_r = f_ss + f_ms`.
//!
//! Its roughness `r ∈ [0, 1]` is not the slope angle σ of the 1994 models (the paper says
//! so), hence its own parameter name. `sinθ/μ (1 − sin³θ)` is evaluated as
//! `sinθ μ (1 + sinθ + sin²θ)/(1 + sinθ)` (same number, no 0/0 at μ → 0), and the
//! paper's float guard `eps = 1e-7` on the three `1 − E` factors is 1e-12 here (in f64 the
//! factors are accurate to ~1e-16; with 1e-7 `r = 0` would leave a `1e-7/π` lobe).
//!
//! | parameter | variants | range | default | scale | meaning |
//! |---|---|---|---|---|---|
//! | `kd` | all | [0, 1] RGB | 1 | linear | albedo of the facets (`ρ`) |
//! | `sigma` | default, `full` | [0, π/2] rad | 0.3 | linear | RMS facet slope angle |
//! | `r` | `eon` | [0, 1] | 0.3 | linear | EON roughness |
//!
//! Claims (measured in the tests, kd = 1, θo up to 89.9°):
//! - default: reciprocal only. It is an approximation and reflects more than it receives
//!   near grazing: ρ/kd reaches 1.005 at σ = 0.3, θo = 89.9° (docs/models.md; measured 1.0055).
//! - `full`: reciprocal only ([`FULL_CLAIMS`]): with kd = 1 its albedo exceeds 1 near
//!   grazing, max ρ = 1.050 at σ = 0.3, θo = 89.9° on the grid σ = 0.1 … π/2 (the
//!   interreflection term adds energy on top of an already approximate single bounce).
//! - `eon`: both; ρ(wo) = 1 exactly at kd = 1 for every wo by construction (the
//!   multiple-scattering lobe is the complement of the FON albedo), measured to 1e-3.
//!
//! Sampling: cosine-weighted (the lobes are close to Lambertian); `sigma = 0` and `r = 0`
//! give Lambert exactly.
//!
//! References: M. Oren, S. K. Nayar, "Generalization of Lambert's reflectance model",
//! SIGGRAPH 1994; Y. Fujii, "A tiny improvement of Oren-Nayar reflectance model", 2013;
//! J. Portsmouth, P. Kutz, S. Hill, "EON: A practical energy-preserving rough diffuse
//! BRDF", JCGT 14(1), 2025 (arXiv:2410.18026).

use super::params::{ChoiceSpec, ParamSpec, Scale};
use super::registry::ModelEntry;
use super::{Brdf, Claims, Lobe, Model, ModelInfo};
use crate::error::Result;
use crate::simd::{LaneLobe, Real, Terms, V3};
use crate::Rgb;
use glam::DVec3;
use std::f64::consts::{FRAC_1_PI, FRAC_PI_2, PI};

/// What `full` claims, decided by the albedo measurements in the tests.
pub const FULL_CLAIMS: Claims = Claims::RECIPROCAL;

/// EON's `c1 = 1/2 − 2/(3π)`.
const EON_C1: f64 = 0.5 - 2.0 / (3.0 * PI);
/// EON's `c2 = 2/3 − 28/(15π)`.
const EON_C2: f64 = 2.0 / 3.0 - 28.0 / (15.0 * PI);
/// Guard on EON's `1 − E` factors (the paper's float code uses 1e-7).
const EON_EPS: f64 = 1e-12;

/// Which Oren-Nayar form.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub enum OrenNayarVariant {
    /// The qualitative model (A, B).
    Qualitative,
    /// The 1994 model with C1..C3 and interreflection.
    Full,
    /// Portsmouth et al. 2024.
    Eon,
}

/// The Oren-Nayar diffuse term. `roughness` is σ (rad) or, for `eon`, `r`; the constants
/// derived from it are cached by [`OrenNayar::new`].
#[derive(Clone, Copy, Debug)]
pub struct OrenNayar {
    pub variant: OrenNayarVariant,
    roughness: f64,
    /// Qualitative/full: `A` (= C1); eon: `A_F`.
    a: f64,
    /// Qualitative/full: `B = 0.45σ²/(σ²+0.09)`; eon: `Ē`.
    b: f64,
    /// Full: `0.125σ²/(σ²+0.09)`.
    c3: f64,
    /// Full: `0.17σ²/(σ²+0.13)`.
    l2: f64,
}

impl OrenNayar {
    /// A diffuse term with roughness σ (or `r` for `eon`).
    #[must_use]
    pub fn new(variant: OrenNayarVariant, roughness: f64) -> Self {
        let s2 = roughness * roughness;
        let (a, b) = match variant {
            OrenNayarVariant::Eon => {
                let af = 1.0 / (1.0 + EON_C1 * roughness);
                (af, af * (1.0 + EON_C2 * roughness))
            }
            _ => (1.0 - 0.5 * s2 / (s2 + 0.33), 0.45 * s2 / (s2 + 0.09)),
        };
        OrenNayar {
            variant,
            roughness,
            a,
            b,
            c3: 0.125 * s2 / (s2 + 0.09),
            l2: 0.17 * s2 / (s2 + 0.13),
        }
    }

    /// σ, or `r` for `eon`.
    #[must_use]
    pub fn roughness(&self) -> f64 {
        self.roughness
    }

    /// The exact directional albedo of the FON lobe at kd = 1 (EON's `E_FON_exact`).
    #[inline]
    fn e_fon(&self, mu: f64) -> f64 {
        let mu = mu.clamp(0.0, 1.0);
        let si = (1.0 - mu * mu).max(0.0).sqrt();
        // sinθ/μ (1 − sin³θ) without the 0/0 at μ = 0: 1 − s = μ²/(1 + s).
        let ratio = si * mu * (1.0 + si + si * si) / (1.0 + si);
        let g = si * (mu.acos() - si * mu) + (2.0 / 3.0) * (ratio - si);
        self.a + self.roughness * self.a * FRAC_1_PI * g
    }

    #[inline]
    fn qualitative(&self, kd: Rgb, wi: DVec3, wo: DVec3) -> Rgb {
        let s = wi.x * wo.x + wi.y * wo.y;
        // max(cos θi, cos θo) > 0 above the horizon; the floor keeps a direct call finite.
        let t = wi.z.max(wo.z).max(f64::MIN_POSITIVE);
        kd * (FRAC_1_PI * (self.a + self.b * s.max(0.0) / t))
    }

    #[inline]
    fn full(&self, kd: Rgb, wi: DVec3, wo: DVec3) -> Rgb {
        let (ci, co) = (wi.z.clamp(0.0, 1.0), wo.z.clamp(0.0, 1.0));
        let (si, so) = (wi.x.hypot(wi.y), wo.x.hypot(wo.y));
        // cos Δφ is undefined at the pole; there β = 0 and every term it multiplies vanishes.
        let ss = si * so;
        let cos_dphi = if ss > 0.0 {
            ((wi.x * wo.x + wi.y * wo.y) / ss).clamp(-1.0, 1.0)
        } else {
            0.0
        };
        let (cos_alpha, cos_beta) = (ci.min(co), ci.max(co).max(f64::MIN_POSITIVE));
        let (alpha, beta) = (cos_alpha.acos(), cos_beta.acos());
        let sin_alpha = (1.0 - cos_alpha * cos_alpha).max(0.0).sqrt();
        let tan_beta = (1.0 - cos_beta * cos_beta).max(0.0).sqrt() / cos_beta;
        let two_beta_pi = 2.0 * beta / PI;
        let c2 = if cos_dphi >= 0.0 {
            self.b * sin_alpha
        } else {
            self.b * (sin_alpha - two_beta_pi * two_beta_pi * two_beta_pi)
        };
        let q = 4.0 * alpha * beta / (PI * PI);
        let c3 = self.c3 * q * q;
        // With cos Δφ < 0 the C2 term is −∞·tan β at grazing: for large σ the published
        // single-scattering sum goes negative there (found by tests/properties.rs: −0.0046 at
        // σ = 1.47, θo = 89.4°, back-scattering). Radiance cannot be negative: clamp at 0.
        let l1 = (self.a
            + cos_dphi * c2 * tan_beta
            + (1.0 - cos_dphi.abs()) * c3 * (0.5 * (alpha + beta)).tan())
        .max(0.0);
        let l2 = self.l2 * (1.0 - cos_dphi * two_beta_pi * two_beta_pi);
        FRAC_1_PI * (kd * l1 + kd * kd * l2)
    }

    #[inline]
    fn eon(&self, kd: Rgb, wi: DVec3, wo: DVec3) -> Rgb {
        let (mu_i, mu_o) = (wi.z, wo.z);
        let s = wi.x * wo.x + wi.y * wo.y;
        let s_over_t = if s > 0.0 {
            s / mu_i.max(mu_o).max(f64::MIN_POSITIVE)
        } else {
            s
        };
        // 1 + r·s/t ≥ 0 for r ≤ 1 and s ≥ −1; at opposite grazing (s = −1, r = 1) rounding
        // leaves −5e-17, hence the clamp.
        let f_ss = kd * (FRAC_1_PI * self.a * (1.0 + self.roughness * s_over_t).max(0.0));
        let avg = self.b;
        let rho_ms = kd * kd * avg / (Rgb::ONE - kd * (1.0 - avg));
        if avg >= 1.0 {
            // r = 0: FON is Lambert and loses nothing; the lobe below is O(r) → 0.
            return f_ss;
        }
        let ms = (1.0 - self.e_fon(mu_o)).max(EON_EPS) * (1.0 - self.e_fon(mu_i)).max(EON_EPS)
            / (1.0 - avg).max(EON_EPS);
        f_ss + rho_ms * (FRAC_1_PI * ms)
    }
}

impl Lobe for OrenNayar {
    crate::lane_lobe_methods!(|s| s.variant == OrenNayarVariant::Qualitative);

    fn info(&self) -> ModelInfo {
        let (variant, claims) = match self.variant {
            OrenNayarVariant::Qualitative => (None, Claims::RECIPROCAL),
            OrenNayarVariant::Full => (Some("full"), FULL_CLAIMS),
            OrenNayarVariant::Eon => (Some("eon"), Claims::BOTH),
        };
        ModelInfo {
            name: "oren-nayar",
            variant,
            isotropic: true,
            claims,
        }
    }

    fn has_ks(&self) -> bool {
        false
    }

    fn shape_specs(&self) -> Vec<ParamSpec> {
        vec![match self.variant {
            OrenNayarVariant::Eon => ParamSpec::scalar(
                "r",
                0.0,
                1.0,
                0.3,
                Scale::Linear,
                "EON roughness (not the slope angle sigma of the 1994 model)",
            ),
            _ => ParamSpec::scalar(
                "sigma",
                0.0,
                FRAC_PI_2,
                0.3,
                Scale::Linear,
                "RMS slope angle of the V-cavities, radians",
            ),
        }]
    }

    fn shape_values(&self) -> Vec<Rgb> {
        vec![Rgb::splat(self.roughness)]
    }

    fn set_shape(&mut self, values: &[Rgb]) {
        *self = OrenNayar::new(self.variant, values[0].x);
    }

    #[inline]
    fn diffuse(&self, kd: Rgb, wi: DVec3, wo: DVec3) -> Rgb {
        match self.variant {
            OrenNayarVariant::Qualitative => self.qualitative(kd, wi, wo),
            OrenNayarVariant::Full => self.full(kd, wi, wo),
            OrenNayarVariant::Eon => self.eon(kd, wi, wo),
        }
    }

    fn diffuse_is_linear(&self) -> bool {
        self.variant == OrenNayarVariant::Qualitative
    }

    #[inline]
    fn specular(&self, _wi: DVec3, _wo: DVec3) -> Rgb {
        Rgb::ZERO
    }
}

/// The lane form of the qualitative variant (the others have none: [`Lobe::has_lanes`]).
impl LaneLobe for OrenNayar {
    #[inline(always)]
    fn terms<R: Real>(&self, wi: V3<R>, wo: V3<R>) -> Terms<R> {
        let s = wi.x * wo.x + wi.y * wo.y;
        let t = wi.z.max(wo.z).max(R::splat_per(
            f64::MIN_POSITIVE,
            f64::from(f32::MIN_POSITIVE),
        ));
        let diffuse =
            R::splat(FRAC_1_PI) * (R::splat(self.a) + R::splat(self.b) * s.max(R::splat(0.0)) / t);
        Terms {
            diffuse,
            specular: R::splat(0.0),
        }
    }
}

fn build(variant: Option<&str>, _choices: &[(&str, &str)]) -> Result<Box<dyn Brdf>> {
    let v = match variant {
        Some("full") => OrenNayarVariant::Full,
        Some("eon") => OrenNayarVariant::Eon,
        _ => OrenNayarVariant::Qualitative,
    };
    Ok(Box::new(Model::new(OrenNayar::new(v, 0.3))))
}

/// Registry entry.
pub static ENTRY: ModelEntry = ModelEntry {
    name: "oren-nayar",
    summary: "rough diffuse: qualitative Oren-Nayar 1994 (full: C1..C3 + interreflection; eon: energy-preserving)",
    variants: &["full", "eon"],
    choices: Vec::<ChoiceSpec>::new,
    build,
};

#[cfg(test)]
mod tests {
    use super::super::phong::testkit::*;
    use super::*;

    fn model(v: OrenNayarVariant, roughness: f64, kd: f64) -> Model<OrenNayar> {
        let mut m = Model::new(OrenNayar::new(v, roughness));
        m.kd = Rgb::splat(kd);
        m
    }

    #[test]
    fn reference_values() {
        let m = model(OrenNayarVariant::Qualitative, 0.5, 1.0);
        for ((ti, pi), (to, po), want) in [
            ((60.0, 0.0), (30.0, 20.0), 0.299194),
            ((80.0, 0.0), (80.0, 0.0), 0.837951),
            ((45.0, 0.0), (10.0, 90.0), 0.249709),
        ] {
            assert_rel(
                m.eval(dir(ti, pi), dir(to, po)).x,
                want,
                1e-5,
                &format!("ON σ=0.5 ({ti},{pi})->({to},{po})"),
            );
        }
        check_p123(&m, [0.249709; 3], "ON σ=0.5");
        // Independent values, Python stdlib, typed from the papers: ON 1994 full model
        // (C1..C3, L2 with ρ = 0.8) at σ = 0.5 for a forward pair (cos Δφ > 0) and a
        // backward pair, and EON (Listing 1, exact E_FON) at r = 0.7, kd = 0.8.
        let mf = model(OrenNayarVariant::Full, 0.5, 0.8);
        let me = model(OrenNayarVariant::Eon, 0.7, 0.8);
        for (i, (wi, wo)) in [
            (dir(60.0, 0.0), dir(30.0, 20.0)),
            (dir(50.0, 10.0), dir(45.0, 200.0)),
        ]
        .into_iter()
        .enumerate()
        {
            assert_rel(
                mf.eval(wi, wo).x,
                ON_FULL[i],
                1e-9,
                &format!("ON full pair {i}"),
            );
            assert_rel(me.eval(wi, wo).x, EON[i], 1e-9, &format!("EON pair {i}"));
        }
    }

    const ON_FULL: [f64; 2] = [0.259_830_515_519, 0.174_997_800_662];
    const EON: [f64; 2] = [0.306_965_313_09, 0.160_479_038_039];

    #[test]
    fn sigma_zero_is_lambert_and_rgb_channels_are_independent() {
        for v in [
            OrenNayarVariant::Qualitative,
            OrenNayarVariant::Full,
            OrenNayarVariant::Eon,
        ] {
            let mut m = model(v, 0.0, 1.0);
            m.kd = Rgb::new(0.2, 0.5, 0.9);
            let mut rng = crate::geometry::SplitMix64::new(3);
            for _ in 0..100 {
                let (wi, wo) = (rng.next_hemisphere(), rng.next_hemisphere());
                let f = m.eval(wi, wo);
                assert_eq!(f, m.kd / PI, "{v:?}");
            }
        }
    }

    #[test]
    fn registry_builds_each_variant_with_its_parameter() {
        let kv = |k: &str, v: &str| vec![(k.to_string(), v.to_string())];
        let m = crate::registry::build("oren-nayar", None, &kv("sigma", "0.5")).unwrap();
        assert_rel(
            m.eval(dir(60.0, 0.0), dir(30.0, 20.0)).x,
            0.299194,
            1e-5,
            "registry",
        );
        let mut m = crate::registry::build("oren-nayar", Some("eon"), &kv("r", "0.3")).unwrap();
        m.set_params(&[0.8, 0.8, 0.8, 0.7]).unwrap();
        assert_rel(
            m.eval(dir(60.0, 0.0), dir(30.0, 20.0)).x,
            EON[0],
            1e-9,
            "registry eon",
        );
        assert!(m.linear_basis(DVec3::Z, DVec3::Z).is_none());
        assert!(crate::registry::build("oren-nayar", Some("eon"), &kv("sigma", "0.5")).is_err());
        assert!(crate::registry::build("oren-nayar", None, &kv("sigma", "2")).is_err());
    }

    #[test]
    fn albedo_claims() {
        // Qualitative: overshoot 1.005 at σ = 0.3, θo = 89.9° (cosine sampling: f cos/pdf =
        // π f, a low-variance estimator).
        let q = albedo(
            &model(OrenNayarVariant::Qualitative, 0.3, 1.0),
            dir(89.9, 0.0),
            1 << 18,
        );
        eprintln!("oren-nayar qualitative σ=0.3 θo=89.9°: ρ = {q:.5}");
        assert!(
            (q - 1.005).abs() < 1.5e-3,
            "qualitative σ=0.3 θo=89.9°: ρ = {q}"
        );
        let mut worst_full = (0.0, 0.0, 0.0);
        for sigma in [0.1, 0.3, 0.5, 1.0, FRAC_PI_2] {
            let (a, t, _) = max_albedo(&model(OrenNayarVariant::Full, sigma, 1.0), &[0.0], 1 << 16);
            if a > worst_full.0 {
                worst_full = (a, sigma, t);
            }
        }
        eprintln!(
            "oren-nayar full: max ρ = {:.4} at σ = {}, θo = {}",
            worst_full.0, worst_full.1, worst_full.2
        );
        assert_eq!(FULL_CLAIMS.energy_conserving, worst_full.0 <= 1.0 + 1e-3);
        // EON: ρ = 1 at kd = 1 for every wo and r; < kd for kd < 1.
        for r in [0.0, 0.3, 0.7, 1.0] {
            for t in [0.0, 30.0, 60.0, 80.0, 89.0, 89.9] {
                let a = albedo(&model(OrenNayarVariant::Eon, r, 1.0), dir(t, 0.0), 1 << 16);
                assert!((a - 1.0).abs() < 1e-3, "EON r={r} θo={t}: ρ = {a}");
            }
            let a = albedo(
                &model(OrenNayarVariant::Eon, r, 0.5),
                dir(45.0, 0.0),
                1 << 16,
            );
            assert!(a < 0.5 + 1e-3, "EON r={r} kd=0.5: ρ = {a}");
        }
    }

    #[test]
    fn hard_cases() {
        for v in [
            OrenNayarVariant::Qualitative,
            OrenNayarVariant::Full,
            OrenNayarVariant::Eon,
        ] {
            for r in [0.0, 0.3, 1.0] {
                assert_hard_cases(&model(v, r, 1.0), &format!("oren-nayar {v:?} {r}"));
            }
            assert_continuous(&model(v, 0.5, 1.0), &format!("oren-nayar {v:?}"));
            assert_reciprocity_matches_claim(&model(v, 0.5, 0.7), &format!("oren-nayar {v:?}"));
            // Reciprocity.
            let m = model(v, 0.8, 0.7);
            let mut rng = crate::geometry::SplitMix64::new(8);
            for _ in 0..1000 {
                let (wi, wo) = (rng.next_hemisphere(), rng.next_hemisphere());
                let (a, b) = (m.eval(wi, wo).x, m.eval(wo, wi).x);
                assert!((a - b).abs() <= 1e-12 * a, "{v:?}: {a} vs {b}");
            }
        }
        // Both grazing: tan β grows without bound in the 1994 models, but stays finite.
        let wi = DVec3::new(1.0, 0.0, 1e-12).normalize();
        let f = model(OrenNayarVariant::Full, 1.0, 1.0).eval(wi, wi).x;
        assert!(f.is_finite() && f > 0.0);
    }
}
