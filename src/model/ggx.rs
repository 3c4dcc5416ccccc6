//! GGX / Trowbridge-Reitz microfacet reflection (Trowbridge & Reitz 1975; Walter et al.
//! 2007), anisotropic.
//!
//! `f_r = kd/π + ks · D(h) F(wi·h) G(wi, wo, h) / (4 cos θi cos θo)` with
//! `D = 1 / (π αx αy ((hx/αx)² + (hy/αy)² + hz²)²)` and
//! `Λ(w) = (−1 + sqrt(1 + ((wx αx)² + (wy αy)²)/wz²)) / 2`.
//!
//! | parameter | range | default | scale | meaning |
//! |---|---|---|---|---|
//! | `kd` | [0, 1] RGB | 0 | linear | diffuse albedo |
//! | `ks` | [0, 10] RGB | 1 | linear | specular scale |
//! | `alpha_x` | [1e-3, 1] | 0.3 | log | roughness along the tangent x (`alpha=` sets both) |
//! | `alpha_y` | [1e-3, 1] | 0.3 | log | roughness along the bitangent y |
//! | `f0` | [0, 1] | 0.04 | linear | only with `fresnel=schlick` |
//! | `ior` | [1, 3] | 1.5 | linear | only with `fresnel=dielectric` |
//! | `eta`, `kappa` | [0.01, 10], [0, 20] RGB | gold-like | linear | only with `fresnel=conductor` |
//!
//! Choices: `g` ∈ {`smith` (height-correlated, default), `smith-separable` (what Mitsuba 3's
//! `roughconductor` uses)}; `fresnel` ∈ {`none` (default), `schlick`, `dielectric`,
//! `conductor`}. Variant `isotropic`: one parameter `alpha` (αx = αy).
//!
//! Claims: reciprocal (D, G symmetric; F at `wi·h = wo·h`) and energy-conserving (normalized
//! D, Smith G ≤ G1(wo), F ≤ 1). The default variant is reported as anisotropic.
//!
//! Sampling: GGX visible normals by spherical caps (Dupuy & Benyoub 2023), reflected about
//! `wo`: `f cos θi / pdf = F G / G1(wo)`.
//!
//! Guard (`geometry::MIN_COS`, see `microfacet`): in `G/(4 cos θi cos θo)` a cosine below
//! 1e-150 (down to the subnormal 5e-324 and 0) is taken as 1e-150. Where both directions
//! graze, f really diverges (GGX) or `∞ · 0` would be NaN (Beckmann, whose D underflows);
//! with the guard every value is finite. Unchanged above it.
//!
//! References: Walter et al. 2007; Heitz 2014, 2018; Dupuy & Benyoub 2023; pbrt-v4
//! `TrowbridgeReitzDistribution`.

use super::params::{ChoiceSpec, ParamSpec, Scale};
use super::registry::ModelEntry;
use super::{parse_choice, Brdf, Claims, Lobe, Model, ModelInfo};
use crate::error::Result;
use crate::fresnel::FresnelTerm;
use crate::microfacet::{Masking, Microfacet, Ndf};
use crate::simd::{self, LaneLobe, Real, Terms, V3};
use crate::Rgb;
use glam::{DVec2, DVec3};

fn g_spec() -> ChoiceSpec {
    ChoiceSpec {
        name: "g",
        options: &["smith", "smith-separable"],
        default: "smith",
        doc: "masking-shadowing: smith (height-correlated), smith-separable (Mitsuba 3)",
    }
}

fn fresnel_spec() -> ChoiceSpec {
    FresnelTerm::choice_spec(&["none", "schlick", "dielectric", "conductor"], "none")
}

/// The GGX lobe for `ks = 1`.
#[derive(Clone, Copy, Debug)]
pub struct Ggx {
    pub mf: Microfacet,
    pub fresnel: FresnelTerm,
    /// The `isotropic` variant: one parameter `alpha`.
    pub isotropic: bool,
}

impl Ggx {
    /// A lobe with roughnesses `alpha_x`, `alpha_y`.
    #[must_use]
    pub fn new(alpha_x: f64, alpha_y: f64, masking: Masking, fresnel: FresnelTerm) -> Self {
        Ggx {
            mf: Microfacet::new(Ndf::Ggx, alpha_x, alpha_y, masking),
            fresnel,
            isotropic: false,
        }
    }
}

impl Lobe for Ggx {
    crate::lane_lobe_methods!(|s| s.mf.masking != Masking::VCavity
        && matches!(s.fresnel, FresnelTerm::None | FresnelTerm::Schlick { .. }));

    fn info(&self) -> ModelInfo {
        ModelInfo {
            name: "ggx",
            variant: self.isotropic.then_some("isotropic"),
            isotropic: self.isotropic,
            claims: Claims::BOTH,
        }
    }

    fn shape_specs(&self) -> Vec<ParamSpec> {
        let alpha = |name, doc| ParamSpec::scalar(name, 1e-3, 1.0, 0.3, Scale::Log, doc);
        let mut specs = if self.isotropic {
            vec![alpha("alpha", "GGX roughness α (αx = αy)")]
        } else {
            vec![
                alpha("alpha_x", "GGX roughness along the tangent x"),
                alpha("alpha_y", "GGX roughness along the bitangent y"),
            ]
        };
        specs.extend(self.fresnel.specs());
        specs
    }

    fn shape_values(&self) -> Vec<Rgb> {
        let mut v = if self.isotropic {
            vec![Rgb::splat(self.mf.alpha_x)]
        } else {
            vec![Rgb::splat(self.mf.alpha_x), Rgb::splat(self.mf.alpha_y)]
        };
        v.extend(self.fresnel.values());
        v
    }

    fn set_shape(&mut self, values: &[Rgb]) {
        let rest = if self.isotropic {
            self.mf.alpha_x = values[0].x;
            self.mf.alpha_y = values[0].x;
            &values[1..]
        } else {
            self.mf.alpha_x = values[0].x;
            self.mf.alpha_y = values[1].x;
            &values[2..]
        };
        self.fresnel.set(rest);
    }

    fn choices(&self) -> Vec<(ChoiceSpec, String)> {
        vec![
            (g_spec(), self.mf.masking.name().to_string()),
            (fresnel_spec(), self.fresnel.name().to_string()),
        ]
    }

    #[inline]
    fn specular(&self, wi: DVec3, wo: DVec3) -> Rgb {
        if wi.z <= 0.0 || wo.z <= 0.0 {
            return Rgb::ZERO;
        }
        let Some(h) = (wi + wo).try_normalize() else {
            return Rgb::ZERO;
        };
        // wi·h = wo·h in exact arithmetic; their mean keeps F (and so f_r) bit-for-bit
        // reciprocal where 1 − cos cancels (Schlick with f0 = 0 near normal incidence).
        let f = self.fresnel.eval(0.5 * (wi.dot(h) + wo.dot(h)), wo.z);
        f * (self.mf.d(h) * self.mf.visibility(wi, wo, h))
    }

    #[inline]
    fn sample_specular(&self, wo: DVec3, u: DVec2) -> Option<DVec3> {
        self.mf.sample_reflect(wo, u)
    }

    #[inline]
    fn pdf_specular(&self, wi: DVec3, wo: DVec3) -> f64 {
        self.mf.pdf_reflect(wi, wo)
    }

    fn microfacet(&self) -> Option<Microfacet> {
        Some(self.mf)
    }
}

/// The lane form for the Smith maskings with no Fresnel or Schlick's (the V-cavity, the
/// dielectric and the conductor terms have none: [`Lobe::has_lanes`]).
impl LaneLobe for Ggx {
    #[inline(always)]
    fn terms<R: Real>(&self, wi: V3<R>, wo: V3<R>) -> Terms<R> {
        let (zero, one) = (R::splat(0.0), R::splat(1.0));
        let s = wi.plus(wo);
        // glam's try_normalize: h = s · (1/|s|), none (f = 0) unless 1/|s| is finite and > 0.
        let rcp = one / s.length_squared().sqrt();
        let normal = rcp.gt(zero) & rcp.lt(R::splat(f64::INFINITY));
        let h = V3 {
            x: s.x * rcp,
            y: s.y * rcp,
            z: s.z * rcp,
        };
        let (ax, ay) = (self.mf.alpha_x, self.mf.alpha_y);
        let z2 = h.z * h.z;
        let (sx, sy) = (h.x / R::splat(ax), h.y / R::splat(ay));
        let t = sx * sx + sy * sy + z2;
        let d = R::splat(std::f64::consts::FRAC_1_PI) / (R::splat(ax * ay) * t * t);
        let d = R::select(h.z.le(zero), zero, d);
        let (ci, co) = (simd::guard_cos(wi.z), simd::guard_cos(wo.z));
        let area = |w: V3<R>| {
            let wz = w.z.abs();
            let (px, py) = (R::splat(ax) * w.x, R::splat(ay) * w.y);
            R::splat(0.5) * (wz + (wz * wz + (px * px + py * py)).sqrt())
        };
        let (area_i, area_o) = (area(wi), area(wo));
        let quarter = R::splat(0.25);
        let v = match self.mf.masking {
            Masking::SmithSeparable => quarter / (area_i * area_o),
            Masking::SmithRational => quarter * (one / area_i) * (one / area_o),
            _ => quarter / (co * area_i + ci * area_o - ci * co),
        };
        let fresnel = match self.fresnel {
            FresnelTerm::Schlick { f0 } => {
                let c = R::splat(0.5) * (wi.dot(h) + wo.dot(h));
                let m = one - c.max(zero).min(one);
                let m2 = m * m;
                R::splat(f0) + R::splat(1.0 - f0) * (m2 * m2 * m)
            }
            _ => one,
        };
        Terms {
            diffuse: R::splat(std::f64::consts::FRAC_1_PI),
            specular: R::select(normal, fresnel * (d * v), zero),
        }
    }
}

fn build(variant: Option<&str>, choices: &[(&str, &str)]) -> Result<Box<dyn Brdf>> {
    let (g, fr) = (g_spec(), fresnel_spec());
    let mut masking = Masking::SmithCorrelated;
    let mut fresnel = FresnelTerm::None;
    for (name, value) in choices {
        if *name == g.name {
            let v = parse_choice("ggx", &g, value)?;
            masking = Masking::from_name(v).unwrap_or(Masking::SmithCorrelated);
        } else if *name == fr.name {
            let v = parse_choice("ggx", &fr, value)?;
            fresnel = FresnelTerm::from_choice(v).unwrap_or(FresnelTerm::None);
        }
    }
    let mut lobe = Ggx::new(0.3, 0.3, masking, fresnel);
    lobe.isotropic = variant == Some("isotropic");
    Ok(Box::new(Model::new(lobe)))
}

/// Registry entry.
pub static ENTRY: ModelEntry = ModelEntry {
    name: "ggx",
    summary: "GGX / Trowbridge-Reitz microfacet lobe, anisotropic, Smith G, optional Fresnel",
    variants: &["isotropic"],
    choices: || vec![g_spec(), fresnel_spec()],
    build,
};

#[cfg(test)]
mod tests {
    use super::*;
    use crate::geometry::spherical_direction;
    use crate::microfacet::testing::{
        assert_rel, check_hard_cases, check_sampling, p4, reference_pairs,
    };
    use crate::registry;

    fn build_kv(variant: Option<&str>, kv: &[(&str, &str)]) -> Box<dyn Brdf> {
        let kv: Vec<(String, String)> = kv
            .iter()
            .map(|(k, v)| (k.to_string(), v.to_string()))
            .collect();
        registry::build("ggx", variant, &kv).unwrap()
    }

    #[test]
    fn models_md_reference_values() {
        let pairs = reference_pairs();
        for (kv, row) in [
            (vec![("alpha", "0.3")], [1.16163, 0.288124, 0.631077]),
            (
                vec![("alpha_x", "0.5"), ("alpha_y", "0.1")],
                [2.03881, 0.430953, 0.0185184],
            ),
        ] {
            let m = build_kv(None, &kv);
            for ((wi, wo), want) in pairs.iter().zip(row) {
                assert_rel(m.eval(*wi, *wo).x, want, 1e-5, &format!("{kv:?}"));
                assert_rel(m.eval(*wo, *wi).x, want, 1e-5, "reciprocal");
            }
        }
        let iso = build_kv(Some("isotropic"), &[]);
        assert_rel(
            iso.eval(pairs[0].0, pairs[0].1).x,
            1.16163,
            1e-5,
            "isotropic",
        );
        assert_eq!(iso.param_specs().last().unwrap().name, "alpha");
    }

    #[test]
    fn independent_values() {
        // python3 at P4 = (40,10)→(55,200), from the formulas with the textbook Λ form
        // (−1 + sqrt(1 + tan²θ α²))/2 and pbrt-v4's FrComplex written with cmath:
        // αx = 0.2, αy = 0.6, height-correlated, conductor gold-like → per channel
        // 0.8413795074743383, 0.693044674991093, 0.34433836963173287.
        let (wi, wo) = p4();
        let m = build_kv(
            None,
            &[
                ("alpha_x", "0.2"),
                ("alpha_y", "0.6"),
                ("fresnel", "conductor"),
            ],
        );
        let f = m.eval(wi, wo);
        assert_rel(f.x, 0.841_379_507_474_338_3, 1e-9, "R");
        assert_rel(f.y, 0.693_044_674_991_093, 1e-9, "G");
        assert_rel(f.z, 0.344_338_369_631_732_87, 1e-9, "B");
        // Isotropic α = 0.5, separable, exact dielectric ior 1.5 → 0.028602725025313372.
        let m = build_kv(
            Some("isotropic"),
            &[
                ("alpha", "0.5"),
                ("g", "smith-separable"),
                ("fresnel", "dielectric"),
            ],
        );
        assert_rel(
            m.eval(wi, wo).x,
            0.028_602_725_025_313_372,
            1e-9,
            "dielectric",
        );
        // Schlick with f0 = 1 is F = 1.
        let a = build_kv(None, &[("fresnel", "schlick"), ("f0", "1")]);
        let b = build_kv(None, &[]);
        assert_rel(a.eval(wi, wo).x, b.eval(wi, wo).x, 1e-15, "f0 = 1");
    }

    #[test]
    fn mitsuba_anisotropic_axes() {
        // docs/models.md: Mitsuba's roughconductor (αu = 0.4 along x, αv = 0.1) matches the
        // separable Smith G and differs from height-correlated by up to 56 %: the two
        // differ most at grazing, and αx governs directions along x.
        let sep = build_kv(
            None,
            &[
                ("alpha_x", "0.4"),
                ("alpha_y", "0.1"),
                ("g", "smith-separable"),
            ],
        );
        let cor = build_kv(None, &[("alpha_x", "0.4"), ("alpha_y", "0.1")]);
        let wi = spherical_direction(85f64.to_radians(), 0.0);
        let wo = spherical_direction(85f64.to_radians(), std::f64::consts::PI);
        let (s, c) = (sep.eval(wi, wo).x, cor.eval(wi, wo).x);
        assert!(c > s * 1.2, "correlated {c} vs separable {s}");
        // Mirror pairs along y and along x share h = n (same D), but G masks less along y
        // (αy = 0.1 enters Λ) than along x (αx = 0.4).
        let wi_y = spherical_direction(30f64.to_radians(), std::f64::consts::FRAC_PI_2);
        let wo_y = spherical_direction(30f64.to_radians(), -std::f64::consts::FRAC_PI_2);
        let wi_x = spherical_direction(30f64.to_radians(), 0.0);
        let wo_x = spherical_direction(30f64.to_radians(), std::f64::consts::PI);
        let mf = cor.microfacet().unwrap();
        assert_eq!(
            mf.d((wi_y + wo_y).normalize()),
            mf.d((wi_x + wo_x).normalize())
        );
        assert!(cor.eval(wi_y, wo_y).x > cor.eval(wi_x, wo_x).x);
        assert!(!cor.info().isotropic);
    }

    #[test]
    fn sampling_matches_pdf_and_value() {
        for kv in [
            vec![("alpha", "0.3")],
            vec![("alpha_x", "0.5"), ("alpha_y", "0.08")],
            vec![("alpha", "0.8"), ("fresnel", "schlick")],
        ] {
            let m = build_kv(None, &kv);
            for (theta_o, phi_o) in [(0.1, 0.0), (1.0, 0.7), (1.45, 1.7)] {
                let wo = spherical_direction(theta_o, phi_o);
                let (_, albedo) = check_sampling(m.as_ref(), wo, 100_000, 8);
                assert!(albedo <= 1.0, "{kv:?} θo {theta_o}: albedo {albedo}");
            }
        }
    }

    #[test]
    fn hard_cases_and_errors() {
        for (kv, rough) in [
            (vec![("alpha", "0.001")], 1e-3),
            (vec![("alpha", "0.3"), ("fresnel", "conductor")], 0.3),
            (
                vec![
                    ("alpha_x", "1"),
                    ("alpha_y", "0.001"),
                    ("g", "smith-separable"),
                ],
                1e-3,
            ),
            (vec![("alpha", "1"), ("fresnel", "dielectric")], 1.0),
        ] {
            check_hard_cases(build_kv(None, &kv).as_ref(), Some(rough));
        }
        for (ax, ay) in [(1e-4, 1e-4), (1e-6, 1e-6), (1.0, 1e-6)] {
            let lobe = Ggx::new(ax, ay, Masking::SmithCorrelated, FresnelTerm::None);
            check_hard_cases(&Model::new(lobe), Some(ay));
        }
        let err = registry::build("ggx", None, &[("fresnel".into(), "lecture".into())])
            .err()
            .unwrap()
            .to_string();
        assert!(err.contains("conductor") && err.contains("none"), "{err}");
        // Fresnel parameters exist only when chosen.
        let kv = vec![("f0".to_string(), "0.5".to_string())];
        assert!(registry::build("ggx", None, &kv).is_err());
        let m = build_kv(None, &[("fresnel", "conductor"), ("eta", "0.2,0.4,1.4")]);
        assert_eq!(m.params().len(), 3 + 3 + 2 + 6);
    }
}
