//! Cook-Torrance microfacet reflection (Cook & Torrance 1982), with a choice of D, G and F.
//!
//! `f_r = kd/π + ks · D(h) F G(wi, wo, h) / (4 cos θi cos θo)` — 4, as in Walter et al. 2007,
//! not Cook & Torrance's π (their π came from a different normalization of D); the lecture's
//! `DFG/(E·N)` is this `f_r · cos θi`.
//!
//! | choice | options (default first) |
//! |---|---|
//! | `d` | `beckmann`, `ggx`, `gaussian` (see [`crate::microfacet`]) |
//! | `g` | `vcavity` (Cook-Torrance 1982), `smith` (height-correlated), `smith-separable` |
//! | `fresnel` | `schlick` (at wi·h), `dielectric` (exact, at wi·h), `conductor` (exact per channel, at wi·h), `lecture` (`(1 − cos θo)^λ`), `none` |
//!
//! | parameter | range | default | scale | present with |
//! |---|---|---|---|---|
//! | `kd` | [0, 1] RGB | 0 | linear | always |
//! | `ks` | [0, 10] RGB | 1 | linear | always |
//! | `m` | [1e-3, 1] | 0.3 | log | always (Beckmann m, GGX α, Gaussian width) |
//! | `f0` | [0, 1] | 0.04 | linear | `fresnel=schlick` |
//! | `ior` | [1, 3] | 1.5 | linear | `fresnel=dielectric` |
//! | `eta` | [0.01, 10] RGB | 0.18, 0.42, 1.37 | linear | `fresnel=conductor` |
//! | `kappa` | [0, 20] RGB | 3.42, 2.35, 1.77 | linear | `fresnel=conductor` |
//! | `lambda` | [0, 20] | 5 | linear | `fresnel=lecture` |
//!
//! `d=gaussian` has no closed-form Smith Λ: it is accepted with `g=vcavity` only (building
//! it with a Smith G is an error, rather than a silently approximate G).
//!
//! Claims: reciprocal and energy-conserving (normalized D, a G with `G ≤ G1(wo)` that passes
//! the weak white furnace, F ≤ 1 evaluated at `wi·h = wo·h`), except with `fresnel=lecture`,
//! which depends on θo alone: that combination claims nothing.
//!
//! Sampling: the distribution's sampler (visible normals for Beckmann and GGX, the
//! θ-Gaussian for `gaussian`), reflected about `wo`.
//!
//! Guard (`geometry::MIN_COS`, see `microfacet`): in `G/(4 cos θi cos θo)` a cosine below
//! 1e-150 (down to the subnormal 5e-324 and 0) is taken as 1e-150. Where both directions
//! graze, f really diverges (GGX) or `∞ · 0` would be NaN (Beckmann, whose D underflows);
//! with the guard every value is finite. Unchanged above it.
//!
//! References: Cook & Torrance 1982; Walter et al. 2007; Heitz 2014; Schlick 1994.

use super::params::{ChoiceSpec, ParamSpec, Scale};
use super::registry::ModelEntry;
use super::{parse_choice, Brdf, Claims, Lobe, Model, ModelInfo};
use crate::error::{Error, Result};
use crate::fresnel::{FresnelTerm, FRESNEL_OPTIONS_ALL};
use crate::microfacet::{lanes, GaussianNorm, Masking, Microfacet, Ndf};
use crate::simd::{LaneLobe, Real, Terms, V3};
use crate::Rgb;
use glam::{DVec2, DVec3};

fn d_spec() -> ChoiceSpec {
    ChoiceSpec {
        name: "d",
        options: &["beckmann", "ggx", "gaussian"],
        default: "beckmann",
        doc: "normal distribution: beckmann, ggx, gaussian",
    }
}

fn g_spec() -> ChoiceSpec {
    ChoiceSpec {
        name: "g",
        options: &["vcavity", "smith", "smith-separable"],
        default: "vcavity",
        doc: "masking-shadowing: vcavity (Cook-Torrance 1982), smith (height-correlated), smith-separable",
    }
}

fn fresnel_spec() -> ChoiceSpec {
    FresnelTerm::choice_spec(FRESNEL_OPTIONS_ALL, "schlick")
}

/// The Cook-Torrance lobe for `ks = 1`.
#[derive(Clone, Copy, Debug)]
pub struct CookTorrance {
    pub mf: Microfacet,
    /// `Z(m)` for `d=gaussian` (kept current by [`Lobe::set_shape`]).
    pub gaussian: GaussianNorm,
    pub fresnel: FresnelTerm,
}

impl CookTorrance {
    /// A lobe with roughness `m`.
    #[must_use]
    pub fn new(ndf: Ndf, m: f64, masking: Masking, fresnel: FresnelTerm) -> Self {
        CookTorrance {
            mf: Microfacet::isotropic(ndf, m, masking),
            gaussian: GaussianNorm::new(m),
            fresnel,
        }
    }

    #[inline]
    fn d(&self, h: DVec3) -> f64 {
        match self.mf.ndf {
            // The lobe's cached Z instead of Microfacet's per-thread cache.
            Ndf::Gaussian => self.gaussian.d(h),
            Ndf::Beckmann | Ndf::Ggx => self.mf.d(h),
        }
    }
}

impl Lobe for CookTorrance {
    crate::lane_lobe_methods!(|s| lanes::has_lanes(&s.mf)
        && matches!(s.fresnel, FresnelTerm::None | FresnelTerm::Schlick { .. }));

    fn info(&self) -> ModelInfo {
        ModelInfo {
            name: "cook-torrance",
            variant: None,
            isotropic: true,
            claims: if self.fresnel.is_reciprocal() {
                Claims::BOTH
            } else {
                Claims::NONE
            },
        }
    }

    fn shape_specs(&self) -> Vec<ParamSpec> {
        let mut specs = vec![ParamSpec::scalar(
            "m",
            1e-3,
            1.0,
            0.3,
            Scale::Log,
            "roughness (Beckmann RMS slope, GGX α, Gaussian width)",
        )];
        specs.extend(self.fresnel.specs());
        specs
    }

    fn shape_values(&self) -> Vec<Rgb> {
        let mut v = vec![Rgb::splat(self.mf.alpha_x)];
        v.extend(self.fresnel.values());
        v
    }

    fn set_shape(&mut self, values: &[Rgb]) {
        let m = values[0].x;
        self.mf.alpha_x = m;
        self.mf.alpha_y = m;
        if self.mf.ndf == Ndf::Gaussian && self.gaussian.m != m {
            self.gaussian = GaussianNorm::new(m);
        }
        self.fresnel.set(&values[1..]);
    }

    fn choices(&self) -> Vec<(ChoiceSpec, String)> {
        vec![
            (d_spec(), self.mf.ndf.name().to_string()),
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
        f * (self.d(h) * self.mf.visibility(wi, wo, h))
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

/// The lane form for D = Beckmann or GGX with no Fresnel or Schlick's: the microfacet lanes
/// in the scalar order. The Gaussian D (an `atan2`) and the dielectric, conductor (per
/// channel) and lecture Fresnel terms have none ([`Lobe::has_lanes`]).
impl LaneLobe for CookTorrance {
    #[inline(always)]
    fn terms<R: Real>(&self, wi: V3<R>, wo: V3<R>) -> Terms<R> {
        let (zero, one) = (R::splat(0.0), R::splat(1.0));
        let (h, ok) = lanes::half(wi, wo);
        let fresnel = match self.fresnel {
            FresnelTerm::Schlick { f0 } => {
                let c = R::splat(0.5) * (wi.dot(h) + wo.dot(h));
                let m = one - c.max(zero).min(one);
                let m2 = m * m;
                R::splat(f0) + R::splat(1.0 - f0) * (m2 * m2 * m)
            }
            _ => one,
        };
        let v = fresnel * (lanes::d(&self.mf, h) * lanes::visibility(&self.mf, wi, wo, h));
        Terms {
            diffuse: R::splat(std::f64::consts::FRAC_1_PI),
            specular: R::select(ok, v, zero),
        }
    }
}

fn build(_variant: Option<&str>, choices: &[(&str, &str)]) -> Result<Box<dyn Brdf>> {
    let (ds, gs, fs) = (d_spec(), g_spec(), fresnel_spec());
    let mut ndf = Ndf::Beckmann;
    let mut masking = Masking::VCavity;
    let mut fresnel = FresnelTerm::Schlick { f0: 0.04 };
    for (name, value) in choices {
        if *name == ds.name {
            ndf = Ndf::from_name(parse_choice("cook-torrance", &ds, value)?).unwrap_or(ndf);
        } else if *name == gs.name {
            let v = parse_choice("cook-torrance", &gs, value)?;
            masking = Masking::from_name(v).unwrap_or(masking);
        } else if *name == fs.name {
            let v = parse_choice("cook-torrance", &fs, value)?;
            fresnel = FresnelTerm::from_choice(v).unwrap_or(fresnel);
        }
    }
    if ndf == Ndf::Gaussian && masking != Masking::VCavity {
        return Err(Error::InvalidParam {
            model: "cook-torrance".to_string(),
            name: "g".to_string(),
            message: format!(
                "d=gaussian has no closed-form Smith Λ; use g=vcavity (got g={})",
                masking.name()
            ),
        });
    }
    Ok(Box::new(Model::new(CookTorrance::new(
        ndf, 0.3, masking, fresnel,
    ))))
}

/// Registry entry.
pub static ENTRY: ModelEntry = ModelEntry {
    name: "cook-torrance",
    summary: "Cook-Torrance D F G / (4 cos θi cos θo): Beckmann, V-cavity, Schlick by default",
    variants: &[],
    choices: || vec![d_spec(), g_spec(), fresnel_spec()],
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

    fn build_kv(kv: &[(&str, &str)]) -> Box<dyn Brdf> {
        let kv: Vec<(String, String)> = kv
            .iter()
            .map(|(k, v)| (k.to_string(), v.to_string()))
            .collect();
        registry::build("cook-torrance", None, &kv).unwrap()
    }

    #[test]
    fn models_md_reference_values() {
        let m = build_kv(&[]);
        for ((wi, wo), want) in reference_pairs()
            .iter()
            .zip([0.0472059, 0.0156689, 0.0901703])
        {
            assert_rel(m.eval(*wi, *wo).x, want, 1e-5, "cook-torrance default");
            assert_rel(m.eval(*wo, *wi).x, want, 1e-5, "reciprocal");
        }
    }

    #[test]
    fn independent_values() {
        // python3 at P4 = (40,10)→(55,200) with m = 0.2, from Cook & Torrance's terms written
        // with acos/tan: Beckmann D, V-cavity min(1, 2 hz wo.z/(wo·h), 2 hz wi.z/(wo·h)),
        // Schlick 0.04 + 0.96 (1 − wi·h)⁵, f = D F G/(4 wi.z wo.z) → 0.10711530251180942.
        let (wi, wo) = p4();
        let m = build_kv(&[("m", "0.2")]);
        assert_rel(
            m.eval(wi, wo).x,
            0.107_115_302_511_809_42,
            1e-9,
            "default m=0.2",
        );
        // GGX D, height-correlated Smith with (−1 + sqrt(1 + α² tan²θ))/2, lecture
        // (1 − cos θo)⁵ → 0.02386779893296645.
        let m = build_kv(&[
            ("m", "0.2"),
            ("d", "ggx"),
            ("g", "smith"),
            ("fresnel", "lecture"),
        ]);
        assert_rel(
            m.eval(wi, wo).x,
            0.023_867_798_932_966_45,
            1e-9,
            "ggx smith lecture",
        );
        assert_eq!(m.info().claims, Claims::NONE);
    }

    #[test]
    fn agrees_with_the_single_models() {
        // F = 1 reduces Cook-Torrance to the beckmann, ggx and gaussian models.
        let (wi, wo) = p4();
        let pairs = [
            (vec![("d", "beckmann"), ("g", "smith")], "beckmann", vec![]),
            (vec![("d", "ggx"), ("g", "smith")], "ggx", vec![]),
            (
                vec![("d", "ggx"), ("g", "smith-separable")],
                "ggx",
                vec![("g", "smith-separable")],
            ),
            (vec![("d", "gaussian")], "gaussian", vec![]),
            (vec![("d", "beckmann")], "beckmann", vec![("g", "vcavity")]),
        ];
        for (ct_kv, name, kv) in pairs {
            let mut ct_kv = ct_kv.clone();
            ct_kv.push(("fresnel", "none"));
            let ct = build_kv(&ct_kv);
            let kv: Vec<(String, String)> = kv
                .iter()
                .map(|(k, v)| (k.to_string(), v.to_string()))
                .collect();
            let single = registry::build(name, None, &kv).unwrap();
            assert_rel(ct.eval(wi, wo).x, single.eval(wi, wo).x, 1e-13, name);
        }
        // Exact dielectric and conductor Fresnel at wi·h.
        let h = (wi + wo).normalize();
        let base = build_kv(&[("fresnel", "none")]).eval(wi, wo).x;
        let die = build_kv(&[("fresnel", "dielectric"), ("ior", "2.417")])
            .eval(wi, wo)
            .x;
        assert_rel(
            die,
            base * crate::fresnel::dielectric(wi.dot(h), 2.417),
            1e-13,
            "ior",
        );
        let con = build_kv(&[("fresnel", "conductor")]).eval(wi, wo);
        let want = crate::fresnel::conductor_rgb(
            wi.dot(h),
            crate::fresnel::GOLD_ETA,
            crate::fresnel::GOLD_KAPPA,
        ) * base;
        assert!(
            (con - want).abs().max_element() < 1e-13 * base,
            "{con} vs {want}"
        );
    }

    #[test]
    fn choices_and_errors() {
        let err = registry::build("cook-torrance", None, &[("d".into(), "phong".into())])
            .err()
            .unwrap()
            .to_string();
        assert!(err.contains("beckmann, ggx, gaussian"), "{err}");
        let kv = vec![
            ("d".to_string(), "gaussian".to_string()),
            ("g".into(), "smith".into()),
        ];
        let err = registry::build("cook-torrance", None, &kv)
            .err()
            .unwrap()
            .to_string();
        assert!(err.contains("g=vcavity"), "{err}");
        let m = build_kv(&[("fresnel", "conductor")]);
        let names: Vec<_> = m.param_specs().iter().map(|s| s.name).collect();
        assert_eq!(names, ["kd", "ks", "m", "eta", "kappa"]);
        assert_eq!(m.params()[7..], [0.18, 0.42, 1.37, 3.42, 2.35, 1.77]);
        let m = build_kv(&[]);
        let names: Vec<_> = m.param_specs().iter().map(|s| s.name).collect();
        assert_eq!(names, ["kd", "ks", "m", "f0"]);
        assert_eq!(
            m.choices(),
            vec![
                ("d", "beckmann".to_string()),
                ("g", "vcavity".to_string()),
                ("fresnel", "schlick".to_string())
            ]
        );
    }

    #[test]
    fn gaussian_d_follows_m() {
        let mut m = build_kv(&[("d", "gaussian"), ("fresnel", "none")]);
        let mut p = m.params();
        p[6] = 0.5;
        m.set_params(&p).unwrap();
        let (wi, wo) = p4();
        // Same value as the gaussian model's independent check (m = 0.5, P4).
        assert_rel(
            m.eval(wi, wo).x,
            0.769_745_066_788_132_6,
            1e-9,
            "gaussian m=0.5",
        );
    }

    #[test]
    fn sampling_and_hard_cases() {
        for d in ["beckmann", "ggx", "gaussian"] {
            let m = build_kv(&[("d", d), ("fresnel", "conductor")]);
            let (_, albedo) =
                check_sampling(m.as_ref(), spherical_direction(0.9, 0.3), 100_000, 31);
            assert!(albedo <= 1.0, "{d}: albedo {albedo}");
            for rough in ["0.001", "1"] {
                check_hard_cases(build_kv(&[("d", d), ("m", rough)]).as_ref(), Some(1e-3));
            }
            for rough in [1e-4, 1e-6] {
                let lobe = CookTorrance::new(
                    Ndf::from_name(d).unwrap(),
                    rough,
                    Masking::VCavity,
                    FresnelTerm::Schlick { f0: 0.04 },
                );
                check_hard_cases(&Model::new(lobe), Some(rough));
            }
        }
        let lecture = build_kv(&[("fresnel", "lecture")]);
        check_hard_cases(lecture.as_ref(), Some(0.3));
        check_hard_cases(build_kv(&[("g", "smith")]).as_ref(), Some(0.3));
    }
}
