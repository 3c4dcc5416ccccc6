//! The checks catch the registry's own faulty forms: the lecture Phong is
//! measurably not reciprocal, the approx Blinn-Phong and the original Ward gain energy, and the
//! same models made to claim conservation fail the check. (src/check/tests.rs does the same
//! with hand-written broken models: NaN, a wrong pdf, a lying sampler.)

use brdfkit::check::{check_model, check_variant, CheckSettings};
use brdfkit::model::params::ParamSpec;
use brdfkit::{registry, Brdf, BrdfSample, Claims, ModelInfo, Result, Rgb};
use glam::{DVec2, DVec3};

fn settings() -> CheckSettings {
    CheckSettings::with_samples(20_000)
}

#[test]
fn lecture_phong_is_caught_as_not_reciprocal() {
    let r = check_variant("phong", Some("lecture"), &settings()).unwrap();
    assert!(
        r.reciprocity_max_rel_error > 0.1,
        "{}",
        r.reciprocity_max_rel_error
    );
    assert!(!r.claims.contains(&"reciprocal"));
    assert!(r.pass, "a claim not made is reported, not failed");
}

#[test]
fn approx_blinn_phong_and_original_ward_are_caught_gaining_energy() {
    let bp = check_variant("blinn-phong", Some("approx"), &settings()).unwrap();
    assert!(
        bp.max_albedo > 1.01,
        "blinn-phong approx: {}",
        bp.max_albedo
    );
    // Ward 1992 eq. 5a gains energy at grazing through 1/sqrt(cos θi cos θo): `brdfkit check`
    // measures 2.357 ± 0.003 at αx = 0.001, αy = 1, θo = 89.9° (quadrature: 2.35437,
    // scripts/ward_original_reference.py); 1.4836 at α = 0.5, θo = 89.9°.
    let ward = check_variant("ward", Some("original"), &settings()).unwrap();
    assert!(ward.max_albedo > 2.0, "ward original: {}", ward.max_albedo);
    // The default forms of both conserve energy.
    for name in ["blinn-phong", "ward"] {
        let r = check_variant(name, None, &settings()).unwrap();
        assert!(r.max_albedo <= 1.001 && r.pass, "{name}: {}", r.max_albedo);
    }
}

/// A registry model that claims more than it is.
struct Overclaiming(Box<dyn Brdf>);

impl Brdf for Overclaiming {
    fn info(&self) -> ModelInfo {
        ModelInfo {
            claims: Claims::BOTH,
            ..self.0.info()
        }
    }
    fn eval(&self, wi: DVec3, wo: DVec3) -> Rgb {
        self.0.eval(wi, wo)
    }
    fn param_specs(&self) -> Vec<ParamSpec> {
        self.0.param_specs()
    }
    fn params(&self) -> Vec<f64> {
        self.0.params()
    }
    fn set_params(&mut self, values: &[f64]) -> Result<()> {
        self.0.set_params(values)
    }
    fn sample(&self, wo: DVec3, uc: f64, u: DVec2) -> Option<BrdfSample> {
        self.0.sample(wo, uc, u)
    }
    fn pdf(&self, wi: DVec3, wo: DVec3) -> f64 {
        self.0.pdf(wi, wo)
    }
    fn eval_batch(&self, pairs: &[[DVec3; 2]], out: &mut [Rgb]) {
        self.0.eval_batch(pairs, out)
    }
    fn simd_path(&self) -> bool {
        self.0.simd_path()
    }
    fn clone_box(&self) -> Box<dyn Brdf> {
        Box::new(Overclaiming(self.0.clone_box()))
    }
}

#[test]
fn a_variant_that_wrongly_claims_conservation_or_reciprocity_fails() {
    for (name, variant) in [
        ("blinn-phong", Some("approx")),
        ("ward", Some("original")),
        ("phong", Some("lecture")),
        ("oren-nayar", Some("full")),
    ] {
        let model = Overclaiming(registry::build_default(name, variant).unwrap());
        let r = check_model(&model, &settings()).unwrap();
        assert!(!r.pass, "{name} {variant:?} claiming both passed: {r:?}");
    }
}

/// GGX written the textbook way, `kd/π + ks D G / (4 cos θi cos θo)`, without the guard on
/// the cosines: finite for every cosine down to 1e-150, but `4 cos θi cos θo` underflows to
/// 0 below that (5e-324 is the smallest positive double), and `G/0` is ∞ or NaN.
#[derive(Clone)]
struct UnguardedGgx {
    inner: Box<dyn Brdf>,
    kd: Rgb,
    ks: Rgb,
}

impl UnguardedGgx {
    fn new() -> Self {
        let mut m = UnguardedGgx {
            inner: registry::build_default("ggx", None).unwrap(),
            kd: Rgb::ZERO,
            ks: Rgb::ONE,
        };
        m.set_params(&m.inner.params()).unwrap();
        m
    }
}

impl Brdf for UnguardedGgx {
    fn info(&self) -> ModelInfo {
        self.inner.info()
    }
    fn eval(&self, wi: DVec3, wo: DVec3) -> Rgb {
        if wi.z <= 0.0 || wo.z <= 0.0 {
            return Rgb::ZERO;
        }
        let Some(h) = (wi + wo).try_normalize() else {
            return Rgb::ZERO;
        };
        let mf = self.inner.microfacet().unwrap();
        let spec = mf.d(h) * mf.g(wi, wo, h) / (4.0 * wi.z * wo.z);
        self.kd * std::f64::consts::FRAC_1_PI + self.ks * spec
    }
    fn param_specs(&self) -> Vec<ParamSpec> {
        self.inner.param_specs()
    }
    fn params(&self) -> Vec<f64> {
        self.inner.params()
    }
    fn set_params(&mut self, values: &[f64]) -> Result<()> {
        self.inner.set_params(values)?;
        // [kd (3)] [ks (3)] [alpha_x] [alpha_y].
        self.kd = Rgb::new(values[0], values[1], values[2]);
        self.ks = Rgb::new(values[3], values[4], values[5]);
        Ok(())
    }
    fn sample(&self, wo: DVec3, uc: f64, u: DVec2) -> Option<BrdfSample> {
        self.inner.sample(wo, uc, u)
    }
    fn pdf(&self, wi: DVec3, wo: DVec3) -> f64 {
        self.inner.pdf(wi, wo)
    }
    fn microfacet(&self) -> Option<brdfkit::microfacet::Microfacet> {
        self.inner.microfacet()
    }
    fn eval_batch(&self, pairs: &[[DVec3; 2]], out: &mut [Rgb]) {
        brdfkit::model::eval_batch_with(pairs, out, |wi, wo| self.eval(wi, wo));
    }
    fn clone_box(&self) -> Box<dyn Brdf> {
        Box::new(self.clone())
    }
}

#[test]
fn a_ggx_without_the_cosine_guard_fails_the_hard_cases() {
    let broken = UnguardedGgx::new();
    // Where the cosines are ordinary it is the registry's GGX (to rounding).
    let wi = DVec3::new(0.6, 0.0, 0.8);
    let wo = DVec3::new(-0.3, 0.4, (1.0f64 - 0.25).sqrt());
    let (a, b) = (broken.eval(wi, wo).x, broken.inner.eval(wi, wo).x);
    assert!((a - b).abs() <= 1e-12 * b, "{a} vs {b}");
    // Both grazing at 1e-12 it stays finite: only the subnormal hard cases expose it.
    let g = |c: f64, x: f64| DVec3::new(x * (1.0 - c * c).sqrt(), 0.0, c);
    assert!(broken.eval(g(1e-12, 1.0), g(1e-12, 1.0)).is_finite());
    assert!(!broken.eval(g(5e-324, 1.0), g(5e-324, 1.0)).is_finite());

    let r = check_model(&broken, &settings()).unwrap();
    assert!(!r.pass, "{r:#?}");
    assert!(r.nonfinite_count > 0, "{r:#?}");
    assert!(
        r.failures.iter().any(|f| f.contains("non-finite")),
        "{:?}",
        r.failures
    );
    // The registry's GGX, with every choice, passes the same scan.
    let good = check_variant("ggx", None, &settings()).unwrap();
    assert_eq!(
        (
            good.nonfinite_count,
            good.negative_count,
            good.batch_mismatch_count
        ),
        (0, 0, 0),
        "{:?}",
        good.failures
    );
}
