//! Beckmann microfacet reflection (Beckmann & Spizzichino 1963; Walter et al. 2007), with an
//! anisotropic variant (Heitz 2014).
//!
//! `f_r = kd/π + ks · D(h) G(wi, wo, h) / (4 cos θi cos θo)`, F = 1, with
//! `D = exp(−tan²θh / m²) / (π m² cos⁴θh)` (m = RMS slope) and G chosen by `g`:
//!
//! | `g` | G |
//! |---|---|
//! | `smith` (default) | height-correlated `1/(1 + Λ(wi) + Λ(wo))`, exact Λ with erf |
//! | `smith-separable` | `G1(wi) G1(wo)`, `G1 = 1/(1 + Λ)` |
//! | `smith-rational` | product of Walter 2007's rational G1 (Mitsuba 3's `roughconductor`) |
//! | `vcavity` | Cook-Torrance 1982 `min(1, 2(n·h)(n·wo)/(wo·h), 2(n·h)(n·wi)/(wo·h))` |
//!
//! | parameter | range | default | scale | meaning |
//! |---|---|---|---|---|
//! | `kd` | [0, 1] RGB | 0 | linear | diffuse albedo |
//! | `ks` | [0, 10] RGB | 1 | linear | specular scale |
//! | `m` | [1e-3, 1] | 0.3 | log | RMS microfacet slope (Ngan et al. fits: 0.005–0.94) |
//!
//! Variant `lecture`: the lecture's constant `1/(4 m² cos⁴θh)` in front of the exponential
//! instead of `1/(π m² cos⁴θh)` (the whole lobe times π/4).
//!
//! Variant `anisotropic`: parameters `m_x` (along the tangent x, Mitsuba's `alpha_u`) and
//! `m_y` (along the bitangent y, `alpha_v`) instead of `m`, each with `m`'s range, default
//! and log scale. `D = exp(−tan²θh (cos²φh/m_x² + sin²φh/m_y²)) / (π m_x m_y cos⁴θh)`, and
//! every Smith form uses the projected roughness of each direction,
//! `m(φ) = sqrt(cos²φ m_x² + sin²φ m_y²)`, in the isotropic `Λ` (and in Walter's rational
//! G1): `a = 1/(m(φ) tan θ)`. The V-cavity G does not depend on the roughness. With
//! `m_x = m_y = m` it is the default variant to the bit.
//!
//! Claims: the default is reciprocal (D and every G are symmetric in wi, wo) and
//! energy-conserving (a normalized D with a masking term satisfying `G ≤ G1(wo)` and the
//! weak white furnace gives `ρ(wo) ≤ 1`, Heitz 2014); so is `anisotropic`, for the same
//! reasons (the anisotropic D is normalized and its Smith Λ is exact). `lecture` is
//! reciprocal; as a lecture form it claims no energy conservation.
//!
//! Sampling: Beckmann visible normals (Heitz & d'Eon 2014; for `anisotropic` in the
//! configuration stretched by `(m_x, m_y)`) reflected about `wo`, so
//! `f cos θi / pdf = G / G1(wo)` ≤ 1 for the Smith forms.
//!
//! Guard (`geometry::MIN_COS`, see `microfacet`): in `G/(4 cos θi cos θo)` a cosine below
//! 1e-150 (down to the subnormal 5e-324 and 0) is taken as 1e-150. Where both directions
//! graze, f really diverges (GGX) or `∞ · 0` would be NaN (Beckmann, whose D underflows);
//! with the guard every value is finite. Unchanged above it.
//!
//! References: Walter, Marschner, Li, Torrance 2007; Heitz 2014; Heitz & d'Eon 2014;
//! Mitsuba 3 `src/bsdfs/roughconductor.cpp`.

use super::params::{ChoiceSpec, ParamSpec, Scale};
use super::registry::ModelEntry;
use super::{parse_choice, Brdf, Claims, Lobe, Model, ModelInfo};
use crate::error::Result;
use crate::microfacet::beckmann_batch::BeckmannFused;
use crate::microfacet::lanes;
use crate::microfacet::{Masking, Microfacet, Ndf};
use crate::simd::{LaneLobe, Real, Terms, V3};
use crate::Rgb;
use glam::{DVec2, DVec3};
use std::f64::consts::FRAC_PI_4;

/// The `g` choice.
fn g_spec() -> ChoiceSpec {
    ChoiceSpec {
        name: "g",
        options: &["smith", "smith-separable", "smith-rational", "vcavity"],
        default: "smith",
        doc: "masking-shadowing: smith (height-correlated), smith-separable, smith-rational (Mitsuba 3), vcavity",
    }
}

/// The Beckmann lobe for `ks = 1`.
#[derive(Clone, Copy, Debug)]
pub struct Beckmann {
    pub mf: Microfacet,
    /// The lecture's `1/(4 m²)` constant instead of `1/(π m²)`.
    pub lecture: bool,
    /// The `anisotropic` variant: parameters `m_x`, `m_y` (`mf.alpha_x`, `mf.alpha_y`).
    pub anisotropic: bool,
}

impl Beckmann {
    /// A lobe with roughness `m` and masking form `masking`.
    #[must_use]
    pub fn new(m: f64, masking: Masking, lecture: bool) -> Self {
        Beckmann {
            mf: Microfacet::isotropic(Ndf::Beckmann, m, masking),
            lecture,
            anisotropic: false,
        }
    }

    /// The `anisotropic` variant with roughness `m_x` along x and `m_y` along y.
    #[must_use]
    pub fn anisotropic(m_x: f64, m_y: f64, masking: Masking) -> Self {
        Beckmann {
            mf: Microfacet::new(Ndf::Beckmann, m_x, m_y, masking),
            lecture: false,
            anisotropic: true,
        }
    }
}

impl Beckmann {
    /// The lecture's 1/(4 m²) is π/4 times the normalized 1/(π m²).
    #[inline(always)]
    fn scale(&self) -> f64 {
        if self.lecture {
            FRAC_PI_4
        } else {
            1.0
        }
    }

    /// The fused (vectorizable) form of the lobe: every Smith `g`, roughness in [1e-8, 1e8].
    #[inline(always)]
    fn fused(&self) -> Option<BeckmannFused> {
        BeckmannFused::new(&self.mf, self.scale())
    }
}

impl Lobe for Beckmann {
    crate::lane_lobe_methods!(|s| s.fused().is_some() || s.mf.masking == Masking::VCavity);

    fn info(&self) -> ModelInfo {
        ModelInfo {
            name: "beckmann",
            variant: if self.lecture {
                Some("lecture")
            } else if self.anisotropic {
                Some("anisotropic")
            } else {
                None
            },
            isotropic: !self.anisotropic,
            claims: if self.lecture {
                Claims::RECIPROCAL
            } else {
                Claims::BOTH
            },
        }
    }

    fn shape_specs(&self) -> Vec<ParamSpec> {
        let slope = |name, doc| ParamSpec::scalar(name, 1e-3, 1.0, 0.3, Scale::Log, doc);
        if self.anisotropic {
            vec![
                slope("m_x", "RMS microfacet slope along the tangent x"),
                slope("m_y", "RMS microfacet slope along the bitangent y"),
            ]
        } else {
            vec![slope("m", "RMS microfacet slope")]
        }
    }

    fn shape_values(&self) -> Vec<Rgb> {
        if self.anisotropic {
            vec![Rgb::splat(self.mf.alpha_x), Rgb::splat(self.mf.alpha_y)]
        } else {
            vec![Rgb::splat(self.mf.alpha_x)]
        }
    }

    fn set_shape(&mut self, values: &[Rgb]) {
        self.mf.alpha_x = values[0].x;
        self.mf.alpha_y = if self.anisotropic {
            values[1].x
        } else {
            values[0].x
        };
    }

    fn choices(&self) -> Vec<(ChoiceSpec, String)> {
        vec![(g_spec(), self.mf.masking.name().to_string())]
    }

    #[inline(always)]
    fn specular(&self, wi: DVec3, wo: DVec3) -> Rgb {
        if wi.z <= 0.0 || wo.z <= 0.0 {
            return Rgb::ZERO;
        }
        if let Some(fused) = self.fused() {
            return Rgb::splat(fused.eval(wi, wo));
        }
        let Some(h) = (wi + wo).try_normalize() else {
            return Rgb::ZERO;
        };
        Rgb::splat(self.scale() * self.mf.d(h) * self.mf.visibility(wi, wo, h))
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
        // The lecture form's D is not normalized: the NDF checks do not apply to it.
        (!self.lecture).then_some(self.mf)
    }
}

/// The lane form: the fused Smith expression where it applies (then the vector path is the
/// scalar `eval` to the bit), else (the V-cavity) `D · visibility` from the microfacet lanes.
impl LaneLobe for Beckmann {
    #[inline(always)]
    fn terms<R: Real>(&self, wi: V3<R>, wo: V3<R>) -> Terms<R> {
        let zero = R::splat(0.0);
        let specular = match self.fused() {
            Some(fused) => fused.lanes(wi, wo),
            None => {
                let (h, ok) = lanes::half(wi, wo);
                let v = R::splat(self.scale())
                    * lanes::d(&self.mf, h)
                    * lanes::visibility(&self.mf, wi, wo, h);
                R::select(ok, v, zero)
            }
        };
        Terms {
            diffuse: R::splat(std::f64::consts::FRAC_1_PI),
            specular,
        }
    }
}

fn build(variant: Option<&str>, choices: &[(&str, &str)]) -> Result<Box<dyn Brdf>> {
    let spec = g_spec();
    let mut masking = Masking::SmithCorrelated;
    for (name, value) in choices {
        if *name == spec.name {
            let v = parse_choice("beckmann", &spec, value)?;
            masking = Masking::from_name(v).unwrap_or(Masking::SmithCorrelated);
        }
    }
    let lobe = match variant {
        Some("anisotropic") => Beckmann::anisotropic(0.3, 0.3, masking),
        v => Beckmann::new(0.3, masking, v == Some("lecture")),
    };
    Ok(Box::new(Model::new(lobe)))
}

/// Registry entry.
pub static ENTRY: ModelEntry = ModelEntry {
    name: "beckmann",
    summary: "Beckmann microfacet lobe, Smith G (height-correlated by default), F = 1",
    variants: &["lecture", "anisotropic"],
    choices: || vec![g_spec()],
    build,
};

#[cfg(test)]
mod tests {
    use super::*;
    use crate::geometry::{spherical_direction, SplitMix64};
    use crate::microfacet::testing::{
        assert_rel, check_hard_cases, check_sampling, p4, reference_pairs,
    };
    use crate::registry;

    fn model(g: &str, variant: Option<&str>) -> Box<dyn Brdf> {
        registry::build("beckmann", variant, &[("g".to_string(), g.to_string())]).unwrap()
    }

    #[test]
    fn models_md_reference_values() {
        let pairs = reference_pairs();
        // D row: D(h) at P1–P3.
        let mf = Microfacet::isotropic(Ndf::Beckmann, 0.3, Masking::SmithCorrelated);
        for ((wi, wo), want) in pairs.iter().zip([3.53678, 0.726977, 0.202939]) {
            assert_rel(mf.d((*wi + *wo).normalize()), want, 1e-5, "D");
        }
        for (g, row) in [
            ("smith", [1.17893, 0.386676, 0.546250]),
            ("smith-separable", [1.17893, 0.386676, 0.546042]),
            ("vcavity", [1.17893, 0.386816, 0.573136]),
        ] {
            let m = model(g, None);
            for ((wi, wo), want) in pairs.iter().zip(row) {
                assert_rel(m.eval(*wi, *wo).x, want, 1e-5, g);
                assert_rel(m.eval(*wo, *wi).x, want, 1e-5, g);
            }
        }
    }

    #[test]
    fn mitsuba_roughconductor_row() {
        // Mitsuba 3 returns f·cos of its sampled direction. At P1 both cosines are cos 30°;
        // at P2 the reference 0.363489 is f times cos 20° (θ of wo), not cos 60° (which
        // gives 0.193408): python3 implementing D·G1r(wi)·G1r(wo)/(4 cos θi cos θo) with
        // Walter's rational G1 gives f(P2) = 0.3868164441, × cos 20° = 0.3634885581.
        let m = model("smith-rational", None);
        let [p1, p2, _] = reference_pairs();
        assert_rel(m.eval(p1.0, p1.1).x * p1.0.z, 1.02098, 1e-5, "P1 × cos 30°");
        assert_rel(m.eval(p2.0, p2.1).x * p2.1.z, 0.363489, 1e-5, "P2 × cos θo");
        // With the exact G1 Mitsuba's number would have been 0.363357.
        let exact = model("smith-separable", None);
        assert_rel(
            exact.eval(p2.0, p2.1).x * p2.1.z,
            0.363357,
            1e-5,
            "exact G1",
        );
    }

    #[test]
    fn independent_values() {
        // python3, formulas from Walter 2007 with acos/tan (not this crate's form):
        // D = exp(-tan²θh/m²)/(π m² cos⁴θh), Λ(w) = (erf(a)-1)/2 + exp(-a²)/(2a√π),
        // a = 1/(m tan θ), f = D/(4 cos θi cos θo (1 + Λi + Λo)); V-cavity
        // min(1, 2 hz wo.z/(wo·h), 2 hz wi.z/(wo·h)); P4 = (40,10)→(55,200).
        let (wi, wo) = p4();
        let kv = |pairs: &[(&str, &str)]| -> Vec<(String, String)> {
            pairs
                .iter()
                .map(|(k, v)| (k.to_string(), v.to_string()))
                .collect()
        };
        let m = registry::build("beckmann", None, &kv(&[("m", "0.5")])).unwrap();
        assert_rel(
            m.eval(wi, wo).x,
            0.683_821_999_587_455_9,
            1e-9,
            "m=0.5 smith",
        );
        let m = registry::build("beckmann", None, &kv(&[("g", "vcavity")])).unwrap();
        assert_rel(
            m.eval(wi, wo).x,
            1.583_251_808_781_045_7,
            1e-9,
            "m=0.3 vcavity",
        );
        // Lecture: the same times π/4.
        let m = model("smith", Some("lecture"));
        assert_rel(m.eval(wi, wo).x, 1.243_435_266_636_018_7, 1e-9, "lecture");
    }

    #[test]
    fn sampling_matches_pdf_and_value() {
        for g in ["smith", "vcavity", "smith-rational"] {
            let m = model(g, None);
            for theta_o in [0.2, 1.0, 1.4] {
                let (_, albedo) =
                    check_sampling(m.as_ref(), spherical_direction(theta_o, 0.4), 100_000, 3);
                assert!(albedo <= 1.0, "{g} θo {theta_o}: albedo {albedo}");
            }
        }
        // A diffuse part mixes in cosine sampling.
        let kv = vec![("kd".to_string(), "0.5".to_string())];
        let m = registry::build("beckmann", None, &kv).unwrap();
        check_sampling(m.as_ref(), spherical_direction(0.8, 0.0), 100_000, 4);
    }

    #[test]
    fn hard_cases_and_claims() {
        for g in ["smith", "smith-separable", "smith-rational", "vcavity"] {
            let mut m = model(g, None);
            for rough in [1e-3, 0.3, 1.0] {
                let mut p = m.params();
                *p.last_mut().unwrap() = rough;
                m.set_params(&p).unwrap();
                check_hard_cases(m.as_ref(), Some(rough));
            }
            // Below the model range, through the lobe directly.
            for rough in [1e-4, 1e-6] {
                let lobe = Beckmann::new(rough, Masking::from_name(g).unwrap(), false);
                check_hard_cases(&Model::new(lobe), Some(rough));
            }
        }
        let m = model("smith", Some("lecture"));
        assert_eq!(m.info().claims, Claims::RECIPROCAL);
        assert!(m.microfacet().is_none());
        assert_eq!(model("smith", None).info().claims, Claims::BOTH);
        let err = registry::build("beckmann", None, &[("g".into(), "torrance".into())])
            .err()
            .unwrap()
            .to_string();
        assert!(
            err.contains("smith-rational") && err.contains("vcavity"),
            "{err}"
        );
    }

    fn kv(pairs: &[(&str, &str)]) -> Vec<(String, String)> {
        pairs
            .iter()
            .map(|(k, v)| (k.to_string(), v.to_string()))
            .collect()
    }

    fn anisotropic(g: &str, m_x: f64, m_y: f64) -> Box<dyn Brdf> {
        let (mx, my) = (m_x.to_string(), m_y.to_string());
        let p = kv(&[("g", g), ("m_x", &mx), ("m_y", &my)]);
        registry::build("beckmann", Some("anisotropic"), &p).unwrap()
    }

    /// `(x, y, z) → (−y, x, z)`: φ + 90°.
    fn rotate_90(w: DVec3) -> DVec3 {
        DVec3::new(-w.y, w.x, w.z)
    }

    const SMITH_FORMS: [&str; 3] = ["smith", "smith-separable", "smith-rational"];

    #[test]
    fn anisotropic_parameters_and_claims() {
        let m = registry::build_default("beckmann", Some("anisotropic")).unwrap();
        let names: Vec<&str> = m.param_specs().iter().map(|s| s.name).collect();
        assert_eq!(names, ["kd", "ks", "m_x", "m_y"]);
        for spec in &m.param_specs()[2..] {
            assert_eq!((spec.min, spec.max, spec.scale), (1e-3, 1.0, Scale::Log));
        }
        assert_eq!(m.params()[6..], [0.3, 0.3]);
        let info = m.info();
        assert_eq!(info.variant, Some("anisotropic"));
        assert!(!info.isotropic);
        assert_eq!(info.claims, Claims::BOTH);
        let mf = m.microfacet().unwrap();
        let m = anisotropic("smith", 0.5, 0.2);
        assert_eq!((m.params()[6], m.params()[7]), (0.5, 0.2));
        assert_eq!(
            (
                m.microfacet().unwrap().alpha_x,
                m.microfacet().unwrap().alpha_y
            ),
            (0.5, 0.2)
        );
        assert_eq!((mf.alpha_x, mf.alpha_y), (0.3, 0.3));
        // `m` sets both slopes (the registry's alias); out-of-range m_y names itself and
        // its range.
        let err = |p: &[(&str, &str)]| {
            registry::build("beckmann", Some("anisotropic"), &kv(p))
                .err()
                .unwrap()
                .to_string()
        };
        let e = err(&[("m_z", "0.3")]);
        assert!(e.contains("'m_z'") && e.contains("m_x, m_y"), "{e}");
        let e = err(&[("m_y", "2")]);
        assert!(e.contains("m_y = 2") && e.contains("[0.001, 1]"), "{e}");
    }

    #[test]
    fn anisotropic_independent_values() {
        // python3 from the textbook forms with acos/atan2/tan (not this crate's): at P4,
        // m_x = 0.5, m_y = 0.2, D = exp(−tan²θh (cos²φh/m_x² + sin²φh/m_y²))/(π m_x m_y
        // cos⁴θh); per direction m(φ) = sqrt(cos²φ m_x² + sin²φ m_y²), a = 1/(m(φ) tan θ),
        // Λ = (erf(a) − 1)/2 + exp(−a²)/(2a√π) (a = 2.414 for wi, 1.475 for wo, so the
        // rational G1 of wo is below its a ≥ 1.6 cut); f = D G/(4 cos θi cos θo).
        let (wi, wo) = p4();
        let h = (wi + wo).normalize();
        let m = anisotropic("smith", 0.5, 0.2);
        assert_rel(
            m.microfacet().unwrap().d(h),
            2.164_637_832_807_089,
            1e-12,
            "D",
        );
        for (g, want) in [
            ("smith", 1.227_638_228_328_712),
            ("smith-separable", 1.227_638_133_536_807),
            ("smith-rational", 1.231_067_162_505_541_8),
        ] {
            let m = anisotropic(g, 0.5, 0.2);
            assert_rel(m.eval(wi, wo).x, want, 1e-12, g);
            assert_rel(m.eval(wo, wi).x, want, 1e-12, g);
            // Swapping the roughnesses is another material: the check above can fail.
            let swapped = anisotropic(g, 0.2, 0.5).eval(wi, wo).x;
            assert!((swapped - want).abs() > 1e-3 * want, "{g}: {swapped}");
        }
    }

    #[test]
    fn anisotropic_with_equal_slopes_is_the_isotropic_model() {
        let mut rng = SplitMix64::new(31);
        for g in ["smith", "smith-separable", "smith-rational", "vcavity"] {
            for rough in [1e-3, 0.3, 1.0] {
                let r = rough.to_string();
                let iso = registry::build("beckmann", None, &kv(&[("g", g), ("m", &r)])).unwrap();
                let aniso = anisotropic(g, rough, rough);
                let near = anisotropic(g, rough, (rough * 0.95).max(1e-3));
                let mut differs = false;
                for _ in 0..2000 {
                    let (wi, wo) = (rng.next_hemisphere(), rng.next_hemisphere());
                    assert_eq!(iso.eval(wi, wo), aniso.eval(wi, wo), "{g} m {rough}");
                    assert_eq!(iso.pdf(wi, wo), aniso.pdf(wi, wo), "{g} m {rough}");
                    let (uc, u) = (rng.next_f64(), rng.next_2d());
                    assert_eq!(iso.sample(wo, uc, u), aniso.sample(wo, uc, u));
                    differs |= near.eval(wi, wo) != iso.eval(wi, wo);
                }
                // 5 % less roughness along y shows (at m = 1e-3 random pairs see D = 0).
                assert!(
                    differs || rough == 1e-3,
                    "{g} m {rough}: m_y = 0.95 m looks isotropic"
                );
            }
        }
    }

    #[test]
    fn swapping_m_x_and_m_y_is_rotating_phi_by_90_degrees() {
        let mut rng = SplitMix64::new(32);
        for g in SMITH_FORMS.iter().chain(&["vcavity"]) {
            let a = anisotropic(g, 0.5, 0.08);
            let b = anisotropic(g, 0.08, 0.5);
            let mut worst: f64 = 0.0;
            let mut unrotated: f64 = 0.0;
            for _ in 0..5000 {
                let (wi, wo) = (rng.next_hemisphere(), rng.next_hemisphere());
                let (want, got) = (b.eval(wi, wo).x, a.eval(rotate_90(wi), rotate_90(wo)).x);
                let rel = |x: f64, y: f64| (x - y).abs() / y.abs().max(1e-300);
                worst = worst.max(rel(got, want));
                unrotated = unrotated.max(rel(a.eval(wi, wo).x, want));
                let (pa, pb) = (a.pdf(rotate_90(wi), rotate_90(wo)), b.pdf(wi, wo));
                assert!(rel(pa, pb) < 1e-12, "{g}: pdf {pa} vs {pb}");
            }
            assert!(worst < 1e-12, "{g}: worst {worst:e}");
            // Without the rotation the two differ: the test can fail.
            assert!(unrotated > 0.1, "{g}: unrotated {unrotated:e}");
        }
    }

    #[test]
    fn anisotropic_sampling_matches_pdf_and_value() {
        for g in SMITH_FORMS {
            let m = anisotropic(g, 0.6, 0.1);
            for (theta_o, phi_o) in [(0.2, 0.0), (1.0, 0.7), (1.4, 1.9)] {
                let (_, albedo) =
                    check_sampling(m.as_ref(), spherical_direction(theta_o, phi_o), 100_000, 5);
                assert!(albedo <= 1.0, "{g} θo {theta_o}: albedo {albedo}");
            }
        }
    }

    #[test]
    fn anisotropic_hard_cases() {
        for g in ["smith", "smith-separable", "smith-rational", "vcavity"] {
            for (mx, my) in [(1e-3, 1.0), (1.0, 1e-3), (0.3, 0.3), (1e-3, 1e-3)] {
                let m = anisotropic(g, mx, my);
                check_hard_cases(m.as_ref(), Some(f64::min(mx, my)));
            }
            let lobe = Beckmann::anisotropic(1e-6, 1e-4, Masking::from_name(g).unwrap());
            check_hard_cases(&Model::new(lobe), Some(1e-6));
        }
    }

    #[test]
    fn eval_batch_agrees_with_eval() {
        // Through Model's batch loop (the lobe's lane form, then the albedos), with coloured
        // albedos, for every variant and g, over random and hard pairs: the Smith forms (the
        // fused expression at every width) to the bit; the V-cavity, whose scalar D calls
        // the C library's exp, within the vector path's 4 ulp (simd::allowed_ulps).
        let mut rng = SplitMix64::new(33);
        let mut pairs: Vec<[DVec3; 2]> = (0..10_001)
            .map(|_| [rng.next_hemisphere(), rng.next_hemisphere()])
            .collect();
        let dirs = crate::microfacet::testing::hard_directions();
        for &a in &dirs {
            for &b in &dirs {
                pairs.push([a, b]);
            }
        }
        for variant in [None, Some("lecture"), Some("anisotropic")] {
            for g in ["smith", "smith-separable", "smith-rational", "vcavity"] {
                let mut p = kv(&[("g", g), ("kd", "0.2,0.5,0.1"), ("ks", "0.7,1,2")]);
                if variant == Some("anisotropic") {
                    p.extend(kv(&[("m_x", "0.4"), ("m_y", "0.05")]));
                }
                let m = registry::build("beckmann", variant, &p).unwrap();
                assert!(m.simd_path());
                let allowed = if g == "vcavity" { 4.0 } else { 0.0 };
                let mut out = vec![Rgb::splat(-1.0); pairs.len()];
                m.eval_batch(&pairs, &mut out);
                let mut worst: f64 = 0.0;
                for (k, [wi, wo]) in pairs.iter().enumerate() {
                    let want = m.eval(*wi, *wo).to_array();
                    for (got, want) in out[k].to_array().into_iter().zip(want) {
                        let u = crate::simd::ulps(got, want);
                        worst = worst.max(u);
                        assert!(u <= allowed, "{variant:?} {g}: {wi} {wo}: {got} vs {want}");
                    }
                }
                println!("{variant:?} {g}: worst {worst} ulp");
            }
        }
    }
}
