//! Ashikhmin-Shirley (2000): an anisotropic Phong-like lobe with Schlick Fresnel, plus a
//! diffuse term that takes what the specular layer lets through.
//!
//! `f_r = kd · diffuse + ks · spec`, with
//!
//! `diffuse = 28/(23π) (1 − f0) (1 − (1 − cos θi/2)^5) (1 − (1 − cos θo/2)^5)`,
//!
//! `spec = sqrt((nu+1)(nv+1))/(8π) · (n·h)^((nu (h·x)² + nv (h·y)²)/(1 − (n·h)²))
//!         / ((h·wi) max(cos θi, cos θo)) · F(wi·h)`,
//!
//! (the paper's eq. 4; the exponent is `nu cos²φh + nv sin²φh`. The form sometimes quoted,
//! `(nu cos²φh + nv sin²φh)/(1 − (n·h)²)`, divides by `sin²θh` twice),
//!
//! `F(c) = f0 + (1 − f0)(1 − c)^5` (Schlick; written here until the merge points it at
//! `fresnel.rs`). The exponent is evaluated as `(nu hx² + nv hy²)/(hx² + hy²)` (the same
//! number, without the cancellation of `1 − (n·h)²`); at `h = n` exactly it is 0/0 while
//! `(n·h)^e = 1` for every finite e, so any finite value is the continuous limit.
//!
//! The paper's model with diffuse reflectance `Rd` and specular reflectance `Rs` is
//! `ks = 1, kd = Rd, f0 = Rs`; `ks ≠ 1` scales the specular layer (useful to the fitter),
//! and `kd` enters linearly, so the fitter can still solve both albedos.
//!
//! | parameter | range | default | scale | meaning |
//! |---|---|---|---|---|
//! | `kd` | [0, 1] RGB | 0 | linear | diffuse reflectance `Rd` |
//! | `ks` | [0, 10] RGB | 1 | linear | specular scale (1 in the paper) |
//! | `nu` | [1, 2e6] | 20 | log | exponent along the tangent x (2e6: see `N_MAX`) |
//! | `nv` | [1, 2e6] | 20 | log | exponent along the bitangent y |
//! | `f0` | [0, 1] | 0.05 | linear | specular reflectance at normal incidence `Rs` |
//!
//! Variant `isotropic`: one exponent `n` (nu = nv, range and default as above), what isotropic
//! data can determine; the lobe is then `(n·h)^n` with the norm `(n+1)/(8π)`.
//!
//! Claims: reciprocal (h·wi = h·wo, and max, F(wi·h) and the diffuse product are symmetric).
//! Energy-conserving by measurement (tests, θo to 89.9°, φo = 0°, 45°, 90°, nu, nv from 1 to
//! 1e4 including nu ≠ nv): the specular lobe alone with F = 1 (f0 = 1, the worst case) has
//! max ρ = 0.9996 (nu = nv = 1e4, θo = 0; → 1 as n → ∞); the diffuse term alone (kd = 1,
//! f0 = 0) 0.9687 (θo = 0); the coupled model kd = ks = 1 at most 0.992. This is a
//! measurement on a grid, not a proof for every parameter; `check` re-measures it over the
//! whole range (0.999998 at nu = nv = 2e6, the end of the range).
//!
//! Sampling (the paper's half-vector sampler): `φh = atan2(√(nu+1) sin 2πu, √(nv+1) cos 2πu)`,
//! `cos θh = u'^(1/(nu cos²φh + nv sin²φh + 1))`; density of h per solid angle
//! `sqrt((nu+1)(nv+1))/(2π) (n·h)^(nu cos²φh + nv sin²φh)`, and pdf(wi) = pdf(h)/(4 wo·h).
//!
//! Guard: the pdf's `1/(4 wo·h)` diverges for opposite grazing directions; a `|wi + wo|`
//! below 1e-150 (`geometry::MIN_COS`, down to the subnormal 5e-324) is taken as 1e-150.
//! Unchanged above it.
//!
//! References: M. Ashikhmin, P. Shirley, "An anisotropic Phong BRDF model", Journal of
//! Graphics Tools 5(2), 2000; C. Schlick, "An inexpensive BRDF model for physically-based
//! rendering", CGF 1994.

use super::blinn_phong::{half_sum, N_MAX};
use super::params::{ChoiceSpec, ParamSpec, Scale};
use super::registry::ModelEntry;
use super::{Brdf, Claims, Lobe, Model, ModelInfo};
use crate::error::Result;
use crate::geometry::guard_cos;
use crate::simd::{self, LaneLobe, Real, Terms, V3};
use crate::Rgb;
use glam::{DVec2, DVec3};
use std::f64::consts::PI;

/// What the model claims, decided by the albedo measurements in the tests.
pub const CLAIMS: Claims = Claims::BOTH;

/// Schlick's Fresnel `f0 + (1 − f0)(1 − c)^5` (the paper's eq. 5).
#[inline]
fn schlick(f0: f64, cos: f64) -> f64 {
    crate::fresnel::schlick(f0, cos, 5.0)
}

/// The Ashikhmin-Shirley lobe and diffuse term.
#[derive(Clone, Copy, Debug)]
pub struct AshikhminShirley {
    pub nu: f64,
    pub nv: f64,
    pub f0: f64,
    /// The `isotropic` variant: one exponent `n`.
    pub isotropic: bool,
}

impl Default for AshikhminShirley {
    fn default() -> Self {
        AshikhminShirley {
            nu: 20.0,
            nv: 20.0,
            f0: 0.05,
            isotropic: false,
        }
    }
}

impl AshikhminShirley {
    /// `nu cos²φh + nv sin²φh` of a (not necessarily unit) half vector.
    #[inline]
    fn exponent(&self, h: DVec3) -> f64 {
        let (x2, y2) = (h.x * h.x, h.y * h.y);
        let s2 = x2 + y2;
        if s2 > 0.0 {
            (self.nu * x2 + self.nv * y2) / s2
        } else {
            // h = n: (n·h)^e = 1 for any e.
            self.nu
        }
    }

    /// `sqrt((nu+1)(nv+1))`.
    #[inline]
    fn norm(&self) -> f64 {
        ((self.nu + 1.0) * (self.nv + 1.0)).sqrt()
    }
}

impl Lobe for AshikhminShirley {
    crate::lane_lobe_methods!();

    fn info(&self) -> ModelInfo {
        ModelInfo {
            name: "ashikhmin-shirley",
            variant: self.isotropic.then_some("isotropic"),
            isotropic: self.isotropic,
            claims: CLAIMS,
        }
    }

    fn shape_specs(&self) -> Vec<ParamSpec> {
        let f0 = ParamSpec::scalar(
            "f0",
            0.0,
            1.0,
            0.05,
            Scale::Linear,
            "specular reflectance at normal incidence (Schlick F0, the paper's Rs)",
        );
        if self.isotropic {
            let n = ParamSpec::scalar("n", 1.0, N_MAX, 20.0, Scale::Log, "exponent (nu = nv)");
            return vec![n, f0];
        }
        vec![
            ParamSpec::scalar(
                "nu",
                1.0,
                N_MAX,
                20.0,
                Scale::Log,
                "exponent along the tangent x",
            ),
            ParamSpec::scalar(
                "nv",
                1.0,
                N_MAX,
                20.0,
                Scale::Log,
                "exponent along the bitangent y",
            ),
            f0,
        ]
    }

    fn shape_values(&self) -> Vec<Rgb> {
        if self.isotropic {
            return vec![Rgb::splat(self.nu), Rgb::splat(self.f0)];
        }
        vec![
            Rgb::splat(self.nu),
            Rgb::splat(self.nv),
            Rgb::splat(self.f0),
        ]
    }

    fn set_shape(&mut self, values: &[Rgb]) {
        self.nu = values[0].x;
        if self.isotropic {
            self.nv = values[0].x;
            self.f0 = values[1].x;
        } else {
            self.nv = values[1].x;
            self.f0 = values[2].x;
        }
    }

    #[inline]
    fn diffuse(&self, kd: Rgb, wi: DVec3, wo: DVec3) -> Rgb {
        let p5 = |c: f64| {
            let m = 1.0 - 0.5 * c.clamp(0.0, 1.0);
            let m2 = m * m;
            1.0 - m2 * m2 * m
        };
        kd * (28.0 / (23.0 * PI) * (1.0 - self.f0) * p5(wi.z) * p5(wo.z))
    }

    #[inline]
    fn specular(&self, wi: DVec3, wo: DVec3) -> Rgb {
        if wi.z <= 0.0 || wo.z <= 0.0 {
            return Rgb::ZERO;
        }
        let (s, len) = half_sum(wi, wo);
        let h = s / len;
        // h·wi = h·wo = |wi + wo| / 2 > 0.
        let h_dot_wi = 0.5 * len;
        let lobe = h.z.min(1.0).powf(self.exponent(h));
        // The denominator really goes to 0 for opposite grazing directions (f ~ 1/cos²);
        // the floor keeps f finite when it would underflow.
        let denom = (h_dot_wi * wi.z.max(wo.z)).max(1e-300);
        let f = self.norm() / (8.0 * PI) * lobe / denom * schlick(self.f0, h_dot_wi);
        Rgb::splat(f)
    }

    #[inline]
    fn sample_specular(&self, wo: DVec3, u: DVec2) -> Option<DVec3> {
        let (sp, cp) = (2.0 * PI * u.x).sin_cos();
        // φh in the quadrant of 2πu (the paper samples one quadrant and mirrors it).
        let (a, b) = ((self.nv + 1.0).sqrt() * cp, (self.nu + 1.0).sqrt() * sp);
        let r = a.hypot(b);
        let (cos_phi, sin_phi) = (a / r, b / r);
        let e = self.nu * cos_phi * cos_phi + self.nv * sin_phi * sin_phi;
        let cos_h = u.y.powf(1.0 / (e + 1.0));
        let sin_h = (1.0 - cos_h * cos_h).max(0.0).sqrt();
        let h = DVec3::new(sin_h * cos_phi, sin_h * sin_phi, cos_h);
        let wi = 2.0 * wo.dot(h) * h - wo;
        (wi.z > 0.0).then_some(wi)
    }

    #[inline]
    fn pdf_specular(&self, wi: DVec3, wo: DVec3) -> f64 {
        if wi.z <= 0.0 || wo.z <= 0.0 {
            return 0.0;
        }
        let (s, len) = half_sum(wi, wo);
        let h = s / len;
        let pdf_h = self.norm() / (2.0 * PI) * h.z.min(1.0).powf(self.exponent(h));
        // 4 (wo·h) = 2 |wi + wo|, which goes to 0 for opposite grazing directions where the
        // density really diverges: guarded (geometry::MIN_COS).
        pdf_h / (2.0 * guard_cos(len))
    }
}

impl LaneLobe for AshikhminShirley {
    #[inline(always)]
    fn terms<R: Real>(&self, wi: V3<R>, wo: V3<R>) -> Terms<R> {
        let (zero, one) = (R::splat(0.0), R::splat(1.0));
        let (s, len) = simd::half_sum(wi, wo);
        let h = s.div_by(len);
        let h_dot_wi = R::splat(0.5) * len;
        let (x2, y2) = (h.x * h.x, h.y * h.y);
        let s2 = x2 + y2;
        let exponent = R::select(
            s2.gt(zero),
            (R::splat(self.nu) * x2 + R::splat(self.nv) * y2) / s2,
            R::splat(self.nu),
        );
        let lobe = h.z.min(one).pow(exponent);
        let denom = (h_dot_wi * wi.z.max(wo.z)).max(R::splat_per(1e-300, 1e-38));
        let m = one - h_dot_wi.max(zero).min(one);
        let m2 = m * m;
        let f0 = R::splat(self.f0);
        let schlick = f0 + (one - f0) * (m2 * m2 * m);
        let specular = R::splat(self.norm() / (8.0 * PI)) * lobe / denom * schlick;
        let p5 = |c: R| {
            let m = one - R::splat(0.5) * c.max(zero).min(one);
            let m2 = m * m;
            one - m2 * m2 * m
        };
        let diffuse = R::splat(28.0 / (23.0 * PI) * (1.0 - self.f0)) * p5(wi.z) * p5(wo.z);
        Terms { diffuse, specular }
    }
}

fn build(variant: Option<&str>, _choices: &[(&str, &str)]) -> Result<Box<dyn Brdf>> {
    Ok(Box::new(Model::new(AshikhminShirley {
        isotropic: variant == Some("isotropic"),
        ..AshikhminShirley::default()
    })))
}

/// Registry entry.
pub static ENTRY: ModelEntry = ModelEntry {
    name: "ashikhmin-shirley",
    summary: "anisotropic Phong (Ashikhmin & Shirley 2000) with Schlick f0 and coupled diffuse",
    variants: &["isotropic"],
    choices: Vec::<ChoiceSpec>::new,
    build,
};

#[cfg(test)]
mod tests {
    use super::super::phong::testkit::*;
    use super::*;

    fn model(nu: f64, nv: f64, f0: f64, kd: f64, ks: f64) -> Model<AshikhminShirley> {
        let mut m = Model::new(AshikhminShirley {
            nu,
            nv,
            f0,
            isotropic: false,
        });
        m.kd = Rgb::splat(kd);
        m.ks = Rgb::splat(ks);
        m
    }

    #[test]
    fn reference_values() {
        // Independent values, Python stdlib, typed from the paper's equations (4) and (5)
        // with the exponent written as (nu (h·u)² + nv (h·v)²)/(1 − (n·h)²):
        // nu = 100, nv = 10, Rs = f0 = 0.05, wi = (50°,10°), wo = (45°,200°), and the
        // diffuse term for Rd = 1 at the same pair.
        let (wi, wo) = (dir(50.0, 10.0), dir(45.0, 200.0));
        assert_rel(
            model(100.0, 10.0, 0.05, 0.0, 1.0).eval(wi, wo).x,
            AS_SPEC,
            1e-9,
            "spec",
        );
        assert_rel(
            model(100.0, 10.0, 0.05, 1.0, 0.0).eval(wi, wo).x,
            AS_DIFF,
            1e-9,
            "diffuse",
        );
        // A near-mirror pair for a second spec value (nu = nv = 20, f0 = 0.5).
        let f = model(20.0, 20.0, 0.5, 0.0, 1.0)
            .eval(dir(30.0, 0.0), dir(32.0, 175.0))
            .x;
        assert_rel(f, AS_SPEC2, 1e-9, "spec near mirror");
    }

    const AS_SPEC: f64 = 0.114_276_601_142;
    const AS_DIFF: f64 = 0.279_576_165_723;
    const AS_SPEC2: f64 = 0.557_093_394_894;

    #[test]
    fn albedo_measurements() {
        let phis = [0.0, 45.0, 90.0];
        let mut worst_spec = (0.0, [0.0; 3], 0.0, 0.0);
        for (nu, nv) in [
            (1.0, 1.0),
            (10.0, 10.0),
            (100.0, 100.0),
            (1e4, 1e4),
            (1.0, 1e3),
            (1e3, 10.0),
        ] {
            // f0 = 1 (F = 1) bounds every f0 from above.
            let m = model(nu, nv, 1.0, 0.0, 1.0);
            let (a, t, p) = max_albedo(&m, &phis, 1 << 14);
            if a > worst_spec.0 {
                worst_spec = (a, [nu, nv, 1.0], t, p);
            }
        }
        eprintln!(
            "ashikhmin-shirley spec max ρ = {:.4} at (nu, nv, f0) = {:?}, θo = {}, φo = {}",
            worst_spec.0, worst_spec.1, worst_spec.2, worst_spec.3
        );
        // Diffuse alone (kd = 1, f0 = 0): ρ(θo = 0) = 28/23 (1 − 2^-5) ∫... < 1.
        let m = model(20.0, 20.0, 0.0, 1.0, 0.0);
        let (d, t, _) = max_albedo(&m, &[0.0], 1 << 14);
        eprintln!("ashikhmin-shirley diffuse max ρ = {d:.4} at θo = {t}");
        assert!(d <= 1.0 + 1e-3, "diffuse ρ = {d}");
        // The paper's coupled model, kd = ks = 1 (Rd = 1).
        let mut worst_sum = (0.0, [0.0; 3], 0.0);
        for (nu, nv) in [(1.0, 1.0), (10.0, 10.0), (1e3, 1e3), (1.0, 1e3)] {
            for f0 in [0.0, 0.05, 0.5, 1.0] {
                let (a, t, _) = max_albedo(&model(nu, nv, f0, 1.0, 1.0), &[0.0, 90.0], 1 << 14);
                if a > worst_sum.0 {
                    worst_sum = (a, [nu, nv, f0], t);
                }
            }
        }
        eprintln!(
            "ashikhmin-shirley kd = ks = 1: max ρ = {:.4} at (nu, nv, f0) = {:?}, θo = {}",
            worst_sum.0, worst_sum.1, worst_sum.2
        );
        // The claim in CLAIMS follows these numbers.
        let holds = worst_spec.0 <= 1.0 + 1e-3 && worst_sum.0 <= 1.0 + 1e-3;
        assert_eq!(CLAIMS.energy_conserving, holds);
    }

    #[test]
    fn sampler_matches_pdf() {
        for (nu, nv, t, p) in [
            (20.0, 20.0, 0.0, 0.0),
            (100.0, 5.0, 40.0, 30.0),
            (2.0, 2.0, 75.0, 0.0),
            (10.0, 300.0, 60.0, 90.0),
        ] {
            let lobe = AshikhminShirley {
                nu,
                nv,
                f0: 0.05,
                isotropic: false,
            };
            check_sampling(
                &lobe,
                dir(t, p),
                200_000,
                &format!("ashikhmin-shirley ({nu},{nv}) θo=({t},{p})"),
            );
        }
    }

    #[test]
    fn hard_cases() {
        for (nu, nv) in [
            (1.0, 1.0),
            (20.0, 20.0),
            (1e4, 1.0),
            (1e4, 1e4),
            (N_MAX, 1.0),
            (N_MAX, N_MAX),
        ] {
            for f0 in [0.0, 1.0] {
                assert_hard_cases(
                    &model(nu, nv, f0, 1.0, 1.0),
                    &format!("ashikhmin-shirley ({nu},{nv},{f0})"),
                );
            }
        }
        assert_continuous(&model(50.0, 5.0, 0.05, 0.5, 1.0), "ashikhmin-shirley");
        assert_reciprocity_matches_claim(&model(50.0, 5.0, 0.3, 0.5, 1.0), "ashikhmin-shirley");
        // h = n exactly: the exponent is 0/0, the lobe 1.
        let m = AshikhminShirley {
            nu: 100.0,
            nv: 3.0,
            f0: 1.0,
            isotropic: false,
        };
        let wi = dir(40.0, 0.0);
        let f = m.specular(wi, crate::geometry::mirror(wi)).x;
        let want = (101.0f64 * 4.0).sqrt() / (8.0 * PI) / (40f64.to_radians().cos().powi(2));
        assert_rel(f, want, 1e-12, "h = n");
    }

    #[test]
    fn isotropic_variant_is_the_default_with_nu_equal_to_nv() {
        let kv = |v: &str| crate::registry::parse_kv(&[v.to_string()]).unwrap();
        let mut iso_kv = kv("n=75");
        iso_kv.extend(kv("f0=0.3"));
        iso_kv.extend(kv("kd=0.2"));
        let iso = crate::registry::build("ashikhmin-shirley", Some("isotropic"), &iso_kv).unwrap();
        let mut kv_def = kv("nu=75");
        kv_def.extend(kv("nv=75"));
        kv_def.extend(kv("f0=0.3"));
        kv_def.extend(kv("kd=0.2"));
        let def = crate::registry::build("ashikhmin-shirley", None, &kv_def).unwrap();
        assert!(iso.info().isotropic && !def.info().isotropic);
        assert_eq!(iso.info().variant, Some("isotropic"));
        let names: Vec<_> = iso.param_specs().iter().map(|s| s.name).collect();
        assert_eq!(names, ["kd", "ks", "n", "f0"]);
        for (ti, to) in [(0.0, 30.0), (40.0, 35.0), (70.0, 85.0), (10.0, 89.9)] {
            for po in [0.0, 45.0, 130.0] {
                let (wi, wo) = (dir(ti, 0.0), dir(to, po));
                assert_eq!(
                    iso.eval(wi, wo),
                    def.eval(wi, wo),
                    "θi {ti} θo {to} φo {po}"
                );
            }
        }
    }
}
