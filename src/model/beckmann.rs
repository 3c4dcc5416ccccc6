//! Beckmann microfacet reflection (Beckmann & Spizzichino 1963; Walter et al. 2007).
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
//! Claims: the default is reciprocal (D and every G are symmetric in wi, wo) and
//! energy-conserving (a normalized D with a masking term satisfying `G ≤ G1(wo)` and the
//! weak white furnace gives `ρ(wo) ≤ 1`, Heitz 2014). `lecture` is reciprocal; as a lecture
//! form it claims no energy conservation.
//!
//! Sampling: Beckmann visible normals (Heitz & d'Eon 2014) reflected about `wo`, so
//! `f cos θi / pdf = G / G1(wo)` ≤ 1 for the Smith forms.
//!
//! References: Walter, Marschner, Li, Torrance 2007; Heitz 2014; Heitz & d'Eon 2014;
//! Mitsuba 3 `src/bsdfs/roughconductor.cpp`.

use super::params::{ChoiceSpec, ParamSpec, Scale};
use super::registry::ModelEntry;
use super::{parse_choice, Brdf, Claims, Lobe, Model, ModelInfo};
use crate::error::Result;
use crate::microfacet::beckmann_batch::BeckmannFused;
use crate::microfacet::{Masking, Microfacet, Ndf};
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
}

impl Beckmann {
    /// A lobe with roughness `m` and masking form `masking`.
    #[must_use]
    pub fn new(m: f64, masking: Masking, lecture: bool) -> Self {
        Beckmann {
            mf: Microfacet::isotropic(Ndf::Beckmann, m, masking),
            lecture,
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
    fn info(&self) -> ModelInfo {
        ModelInfo {
            name: "beckmann",
            variant: self.lecture.then_some("lecture"),
            isotropic: true,
            claims: if self.lecture {
                Claims::RECIPROCAL
            } else {
                Claims::BOTH
            },
        }
    }

    fn shape_specs(&self) -> Vec<ParamSpec> {
        vec![ParamSpec::scalar(
            "m",
            1e-3,
            1.0,
            0.3,
            Scale::Log,
            "RMS microfacet slope",
        )]
    }

    fn shape_values(&self) -> Vec<Rgb> {
        vec![Rgb::splat(self.mf.alpha_x)]
    }

    fn set_shape(&mut self, values: &[Rgb]) {
        self.mf.alpha_x = values[0].x;
        self.mf.alpha_y = values[0].x;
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

    const BATCHED_SPECULAR: bool = true;

    fn specular_chunk(&self, pairs: &[[DVec3; 2]], out: &mut [Rgb]) {
        match self.fused() {
            Some(fused) => fused.eval_into(pairs, out),
            None => {
                for (o, [wi, wo]) in out.iter_mut().zip(pairs) {
                    *o = self.specular(*wi, *wo);
                }
            }
        }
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

fn build(variant: Option<&str>, choices: &[(&str, &str)]) -> Result<Box<dyn Brdf>> {
    let spec = g_spec();
    let mut masking = Masking::SmithCorrelated;
    for (name, value) in choices {
        if *name == spec.name {
            let v = parse_choice("beckmann", &spec, value)?;
            masking = Masking::from_name(v).unwrap_or(Masking::SmithCorrelated);
        }
    }
    Ok(Box::new(Model::new(Beckmann::new(
        0.3,
        masking,
        variant == Some("lecture"),
    ))))
}

/// Registry entry.
pub static ENTRY: ModelEntry = ModelEntry {
    name: "beckmann",
    summary: "Beckmann microfacet lobe, Smith G (height-correlated by default), F = 1",
    variants: &["lecture"],
    choices: || vec![g_spec()],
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
}
