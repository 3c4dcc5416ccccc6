//! The checks must fail on broken models: each deliberately broken model below is caught by
//! the check meant for it, and correct models pass.

use super::*;
use crate::geometry::{cosine_hemisphere, mirror, orthonormal_basis, spherical_direction};
use crate::model::params::ParamSpec;
use crate::model::{BrdfSample, Claims, Lobe, Model, ModelInfo};
use crate::Rgb;
use glam::{DVec2, DVec3};
use std::f64::consts::{FRAC_1_PI, PI};

/// Lighter than the CLI default so the tests stay quick at opt-level 1, still with the
/// full default albedo resolution.
fn settings() -> CheckSettings {
    CheckSettings {
        samples: 200_000,
        energy_samples: 4096,
        random_pairs: 500,
        grid_points: 4,
        ..CheckSettings::default()
    }
}

fn info(name: &'static str, claims: Claims) -> ModelInfo {
    ModelInfo {
        name,
        variant: None,
        isotropic: true,
        claims,
    }
}

/// Modified, normalized Phong `(n+2)/(2π) max(0, r·wo)^n` sampled exactly around the mirror
/// direction: a correct model that every check must pass.
#[derive(Clone)]
struct GoodPhong {
    n: f64,
}

impl Lobe for GoodPhong {
    fn info(&self) -> ModelInfo {
        info("good-phong", Claims::BOTH)
    }
    fn shape_specs(&self) -> Vec<ParamSpec> {
        vec![ParamSpec::scalar(
            "n",
            1.0,
            1e4,
            20.0,
            Scale::Log,
            "exponent",
        )]
    }
    fn shape_values(&self) -> Vec<Rgb> {
        vec![Rgb::splat(self.n)]
    }
    fn set_shape(&mut self, v: &[Rgb]) {
        self.n = v[0].x;
    }
    fn specular(&self, wi: DVec3, wo: DVec3) -> Rgb {
        let c = mirror(wi).dot(wo).max(0.0);
        Rgb::splat((self.n + 2.0) / (2.0 * PI) * c.powf(self.n))
    }
    fn sample_specular(&self, wo: DVec3, u: DVec2) -> Option<DVec3> {
        let r = mirror(wo);
        let cos_a = u.x.powf(1.0 / (self.n + 1.0));
        let sin_a = (1.0 - cos_a * cos_a).max(0.0).sqrt();
        let phi = 2.0 * PI * u.y;
        let (t, b) = orthonormal_basis(r);
        let wi = (t * phi.cos() + b * phi.sin()) * sin_a + r * cos_a;
        (wi.z > 0.0).then_some(wi)
    }
    fn pdf_specular(&self, wi: DVec3, wo: DVec3) -> f64 {
        let c = mirror(wo).dot(wi).max(0.0);
        (self.n + 1.0) / (2.0 * PI) * c.powf(self.n)
    }
}

/// The lecture's lighting-equation Phong `max(0, r·wo)^n / cos θi`, claiming what it is not.
#[derive(Clone)]
struct LecturePhong;

impl Lobe for LecturePhong {
    fn info(&self) -> ModelInfo {
        info("lecture-phong", Claims::BOTH)
    }
    fn shape_specs(&self) -> Vec<ParamSpec> {
        Vec::new()
    }
    fn shape_values(&self) -> Vec<Rgb> {
        Vec::new()
    }
    fn set_shape(&mut self, _: &[Rgb]) {}
    fn specular(&self, wi: DVec3, wo: DVec3) -> Rgb {
        Rgb::splat(mirror(wi).dot(wo).max(0.0).powi(20) / wi.z)
    }
}

/// A diffuse term `1.2 kd / π`: gains energy.
#[derive(Clone)]
struct Hot {
    claims: Claims,
}

impl Lobe for Hot {
    fn info(&self) -> ModelInfo {
        info("hot", self.claims)
    }
    fn has_ks(&self) -> bool {
        false
    }
    fn shape_specs(&self) -> Vec<ParamSpec> {
        Vec::new()
    }
    fn shape_values(&self) -> Vec<Rgb> {
        Vec::new()
    }
    fn set_shape(&mut self, _: &[Rgb]) {}
    fn diffuse(&self, kd: Rgb, _: DVec3, _: DVec3) -> Rgb {
        kd * (1.2 * FRAC_1_PI)
    }
    fn specular(&self, _: DVec3, _: DVec3) -> Rgb {
        Rgb::ZERO
    }
}

/// A constant lobe `1/π` whose sampler draws cosine-weighted directions but whose pdf claims
/// `(p+1)/(2π) cos^p θ` with p = 1.15: close, but not the sampler's density.
#[derive(Clone)]
struct WrongPdf;

impl Lobe for WrongPdf {
    fn info(&self) -> ModelInfo {
        info("wrong-pdf", Claims::BOTH)
    }
    fn shape_specs(&self) -> Vec<ParamSpec> {
        Vec::new()
    }
    fn shape_values(&self) -> Vec<Rgb> {
        Vec::new()
    }
    fn set_shape(&mut self, _: &[Rgb]) {}
    fn specular(&self, _: DVec3, _: DVec3) -> Rgb {
        Rgb::splat(0.9 * FRAC_1_PI)
    }
    fn sample_specular(&self, _: DVec3, u: DVec2) -> Option<DVec3> {
        Some(cosine_hemisphere(u))
    }
    fn pdf_specular(&self, wi: DVec3, _: DVec3) -> f64 {
        let p = 1.15;
        (p + 1.0) / (2.0 * PI) * wi.z.max(0.0).powf(p)
    }
}

/// A lobe that reads `cos φh = hx / |h_xy|` without the pole guard: NaN when `h = n`
/// exactly, finite everywhere else (random pairs never find it; the hard cases must).
#[derive(Clone)]
struct NanAtPole;

impl Lobe for NanAtPole {
    fn info(&self) -> ModelInfo {
        info("nan-at-pole", Claims::BOTH)
    }
    fn shape_specs(&self) -> Vec<ParamSpec> {
        Vec::new()
    }
    fn shape_values(&self) -> Vec<Rgb> {
        Vec::new()
    }
    fn set_shape(&mut self, _: &[Rgb]) {}
    fn specular(&self, wi: DVec3, wo: DVec3) -> Rgb {
        let h = wi + wo;
        let cos_phi_h = h.x / (h.x * h.x + h.y * h.y).sqrt();
        Rgb::splat(0.5 * FRAC_1_PI * (1.0 + 0.1 * cos_phi_h * cos_phi_h))
    }
}

/// A Lambertian BRDF implemented directly whose `sample` reports twice its `pdf`.
#[derive(Clone)]
struct LyingSample;

impl Brdf for LyingSample {
    fn info(&self) -> ModelInfo {
        info("lying-sample", Claims::BOTH)
    }
    fn eval(&self, wi: DVec3, wo: DVec3) -> Rgb {
        if wi.z <= 0.0 || wo.z <= 0.0 {
            Rgb::ZERO
        } else {
            Rgb::splat(FRAC_1_PI)
        }
    }
    fn param_specs(&self) -> Vec<ParamSpec> {
        Vec::new()
    }
    fn params(&self) -> Vec<f64> {
        Vec::new()
    }
    fn set_params(&mut self, _: &[f64]) -> crate::Result<()> {
        Ok(())
    }
    fn sample(&self, wo: DVec3, _: f64, u: DVec2) -> Option<BrdfSample> {
        let wi = cosine_hemisphere(u);
        (wi.z > 0.0 && wo.z > 0.0).then(|| BrdfSample {
            wi,
            pdf: 2.0 * self.pdf(wi, wo),
        })
    }
    fn pdf(&self, wi: DVec3, wo: DVec3) -> f64 {
        if wi.z <= 0.0 || wo.z <= 0.0 {
            0.0
        } else {
            wi.z * FRAC_1_PI
        }
    }
    fn eval_batch(&self, pairs: &[[DVec3; 2]], out: &mut [Rgb]) {
        crate::model::eval_batch_with(pairs, out, |wi, wo| self.eval(wi, wo));
    }
    fn clone_box(&self) -> Box<dyn Brdf> {
        Box::new(self.clone())
    }
}

fn report_of(m: &dyn Brdf) -> CheckReport {
    check_model(m, &settings()).unwrap()
}

#[test]
fn lambert_from_the_registry_passes_with_exact_albedo() {
    let r = check_variant("lambert", None, &settings()).unwrap();
    assert!(r.pass, "{r:#?}");
    assert_eq!(r.variant, "default");
    assert_eq!(r.claims, vec!["reciprocal", "energy_conserving"]);
    // f cos / pdf = kd exactly for cosine sampling.
    assert!((r.max_albedo - 1.0).abs() < 1e-12, "{}", r.max_albedo);
    assert_eq!(r.reciprocity_max_rel_error, 0.0);
    assert!(r.ndf_normalization_error.is_none());
    assert!(r.chi2_p_value.unwrap() >= CHI2_ALPHA);
}

#[test]
fn correct_phong_passes_every_check() {
    let m = Model::new(GoodPhong { n: 20.0 });
    let r = report_of(&m);
    assert!(r.pass, "{r:#?}");
    // Albedo = 1 at normal incidence exactly; the estimate must resolve it.
    assert!((r.max_albedo - 1.0).abs() < 1e-3, "{r:#?}");
    assert!(r.albedo_std_error < 1e-3, "{r:#?}");
    // The lobe alone reaches 1 at normal incidence; the Lambertian term is exactly 1.
    assert!(
        (r.max_albedo_specular.unwrap() - 1.0).abs() < 1e-3,
        "{r:#?}"
    );
    assert_eq!(r.max_albedo_diffuse, Some(1.0));
    assert!(r.reciprocity_max_rel_error <= RECIPROCITY_TOL, "{r:#?}");
    assert_eq!(r.chi2_tests, 7, "{r:#?}");
}

#[test]
fn non_reciprocal_lecture_phong_is_caught() {
    let r = report_of(&Model::new(LecturePhong));
    assert!(r.reciprocity_max_rel_error > 0.1, "{r:#?}");
    assert!(!r.pass);
    assert!(
        r.failures.iter().any(|f| f.contains("reciprocity")),
        "{:?}",
        r.failures
    );
}

#[test]
fn energy_gain_fails_only_when_conservation_is_claimed() {
    let liar = report_of(&Model::new(Hot {
        claims: Claims::BOTH,
    }));
    assert!((liar.max_albedo - 1.2).abs() < 1e-9, "{liar:#?}");
    assert!(!liar.pass);
    assert!(
        liar.failures.iter().any(|f| f.contains("energy")),
        "{:?}",
        liar.failures
    );
    assert_eq!(liar.argmax.albedo, "kd");
    assert_eq!(liar.max_albedo_specular, None);
    // The same model claiming only reciprocity is reported, not failed.
    let honest = report_of(&Model::new(Hot {
        claims: Claims::RECIPROCAL,
    }));
    assert!((honest.max_albedo - 1.2).abs() < 1e-9);
    assert!(honest.pass, "{honest:#?}");
}

#[test]
fn sampler_that_disagrees_with_its_pdf_fails_chi2() {
    let r = report_of(&Model::new(WrongPdf));
    assert!(r.chi2_p_value.unwrap() < 1e-6, "{r:#?}");
    assert!(!r.pass);
    assert!(
        r.failures.iter().any(|f| f.contains("χ²")),
        "{:?}",
        r.failures
    );
    // Its own sample() and pdf() agree (Model computes one from the other): only χ² sees it.
    assert_eq!(r.pdf_mismatch_count, 0);
}

#[test]
fn sample_pdf_that_differs_from_pdf_is_counted() {
    let r = report_of(&LyingSample);
    assert!(r.pdf_mismatch_count > 0, "{r:#?}");
    assert!(!r.pass);
}

#[test]
fn nan_at_h_equals_n_is_found_by_the_hard_cases() {
    let r = report_of(&Model::new(NanAtPole));
    assert!(r.nonfinite_count > 0, "{r:#?}");
    assert!(!r.pass);
    assert!(
        r.failures.iter().any(|f| f.contains("non-finite")),
        "{:?}",
        r.failures
    );
}

#[test]
fn parameter_grids_cover_the_range_and_its_corners() {
    let m = Model::new(GoodPhong { n: 20.0 });
    let full = shape_points(&m, Grid::Full, 5).unwrap();
    let ns: Vec<f64> = full.iter().map(|p| p[0].x).collect();
    // Default first, then 1, 10, 100, 1000, 1e4 (log-spaced), deduplicated.
    assert_eq!(ns[0], 20.0);
    for want in [1.0, 10.0, 100.0, 1000.0, 1e4] {
        assert!(ns.iter().any(|n| (n / want - 1.0).abs() < 1e-12), "{ns:?}");
    }
    assert_eq!(ns.len(), 6, "{ns:?}");
    let moderate = shape_points(&m, Grid::Moderate, 5).unwrap();
    let ns: Vec<f64> = moderate.iter().map(|p| p[0].x).collect();
    assert!((ns[1] - 20f64.sqrt()).abs() < 1e-12 && (ns[2] - (20e4f64).sqrt()).abs() < 1e-9);
}

#[test]
fn pearson_pools_small_cells_and_flags_samples_where_pdf_is_zero() {
    // The two small cells pool into one (4 observed, 4 expected), which then absorbs the
    // smallest large cell: two terms, both exact.
    let (chi2, dof, p) = pearson(&[100.0, 100.0, 3.0, 1.0], &[100.0, 100.0, 2.0, 2.0]);
    assert_eq!(dof, 1);
    assert_eq!(chi2, 0.0);
    assert_eq!(p, 1.0);
    // Pooled cells that expect 5 or more stand on their own.
    let (chi2, dof, _) = pearson(&[100.0, 100.0, 3.0, 3.0], &[100.0, 100.0, 3.0, 3.0]);
    assert_eq!((chi2, dof), (0.0, 2));
    // Samples where nothing is expected: p = 0.
    let (_, _, p) = pearson(&[100.0, 5.0], &[105.0, 0.0]);
    assert_eq!(p, 0.0);
    // A clear excess is significant.
    let (_, _, p) = pearson(&[150.0, 50.0], &[100.0, 100.0]);
    assert!(p < 1e-6, "{p}");
}

#[test]
fn reciprocity_error_is_relative_and_ignores_subnormal_noise() {
    use reciprocity::pair_rel_error;
    assert_eq!(pair_rel_error(Rgb::splat(2.0), Rgb::splat(2.0)), 0.0);
    let e = pair_rel_error(Rgb::new(1.0, 2.0, 3.0), Rgb::new(1.0, 2.0, 3.3));
    assert!((e - 0.3 / 3.3).abs() < 1e-15, "{e}");
    assert!(pair_rel_error(Rgb::splat(1e-300), Rgb::splat(2e-300)) < 1e-9);
    assert!(pair_rel_error(Rgb::splat(1e-200), Rgb::splat(2e-200)) > 0.4);
    assert_eq!(pair_rel_error(Rgb::splat(f64::NAN), Rgb::ONE), 0.0);
}

#[test]
fn sidak_correction() {
    assert_eq!(chi2::sidak(0.2, 1), 0.2);
    assert!((chi2::sidak(0.01, 10) - (1.0 - 0.99f64.powi(10))).abs() < 1e-15);
    assert!((chi2::sidak(1e-12, 9) - 9e-12).abs() < 1e-20);
}

use chi2::pearson;

/// Reference microfacet pieces written out here, so the quadrature is tested before the
/// crate's own `microfacet` module exists and independently of it.
fn ggx_d(ax: f64, ay: f64) -> impl Fn(DVec3) -> f64 {
    move |h: DVec3| {
        if h.z <= 0.0 {
            return 0.0;
        }
        let e = (h.x / ax).powi(2) + (h.y / ay).powi(2) + h.z * h.z;
        1.0 / (PI * ax * ay * e * e)
    }
}

fn ggx_g1(ax: f64, ay: f64) -> impl Fn(DVec3, DVec3) -> f64 {
    move |w: DVec3, h: DVec3| {
        if w.dot(h) <= 0.0 {
            return 0.0;
        }
        let t2 = ((w.x * ax).powi(2) + (w.y * ay).powi(2)) / (w.z * w.z);
        2.0 / (1.0 + (1.0 + t2).sqrt())
    }
}

fn beckmann_d(m: f64) -> impl Fn(DVec3) -> f64 {
    move |h: DVec3| {
        if h.z <= 0.0 {
            return 0.0;
        }
        let c2 = h.z * h.z;
        let t2 = (h.x * h.x + h.y * h.y) / c2;
        (-t2 / (m * m)).exp() / (PI * m * m * c2 * c2)
    }
}

fn vcavity_g1(w: DVec3, h: DVec3) -> f64 {
    let wh = w.dot(h);
    if wh <= 0.0 {
        0.0
    } else {
        (2.0 * h.z * w.z / wh).min(1.0)
    }
}

#[test]
fn ndf_quadrature_resolves_tiny_and_anisotropic_roughness() {
    for (ax, ay) in [
        (1e-3, 1e-3),
        (0.3, 0.3),
        (1.0, 1.0),
        (1.0, 1e-3),
        (0.5, 0.1),
    ] {
        let i = furnace::ndf_integral(ax, ay, ggx_d(ax, ay));
        eprintln!("GGX NDF ({ax}, {ay}): error {:.2e}", (i - 1.0).abs());
        assert!((i - 1.0).abs() < 1e-9, "GGX ({ax}, {ay}): {i}");
    }
    for m in [1e-3, 0.3, 1.0] {
        let i = furnace::ndf_integral(m, m, beckmann_d(m));
        assert!((i - 1.0).abs() < 1e-9, "Beckmann {m}: {i}");
    }
    // The lecture's 1/(4 m² cos⁴) constant is not normalized: π/4 of the mass is missing.
    let i = furnace::ndf_integral(0.3, 0.3, |h| beckmann_d(0.3)(h) * PI / 4.0);
    assert!((i - PI / 4.0).abs() < 1e-9);
}

#[test]
fn furnace_quadrature_holds_for_smith_and_v_cavity() {
    let (mut worst, mut worst_v) = (0.0f64, 0.0f64);
    for (ax, ay) in [(1e-3, 1e-3), (0.3, 0.3), (1.0, 1.0), (1.0, 1e-3)] {
        for &t in &furnace::FURNACE_THETA_O_DEG {
            for p in [0.0, 45.0, 90.0] {
                let wo = spherical_direction(f64::to_radians(t), f64::to_radians(p));
                let i = furnace::furnace_integral(ax, ay, wo, ggx_d(ax, ay), ggx_g1(ax, ay));
                worst = worst.max((i / wo.z - 1.0).abs());
                assert!(
                    (i / wo.z - 1.0).abs() < 1e-4,
                    "GGX ({ax},{ay}) θo {t} φo {p}: {}",
                    i / wo.z
                );
                let v = furnace::furnace_integral(ax, ay, wo, ggx_d(ax, ay), vcavity_g1);
                worst_v = worst_v.max((v / wo.z - 1.0).abs());
                assert!(
                    (v / wo.z - 1.0).abs() < 1e-4,
                    "V-cavity ({ax},{ay}) θo {t}: {}",
                    v / wo.z
                );
            }
        }
    }
    eprintln!(
        "furnace quadrature: worst relative error {worst:.2e} (Smith), {worst_v:.2e} (V-cavity)"
    );
    // G1 = 1 (no masking) overshoots at grazing: the furnace must see it.
    let wo = spherical_direction(80f64.to_radians(), 0.0);
    let i = furnace::furnace_integral(0.5, 0.5, wo, ggx_d(0.5, 0.5), |w, h| {
        f64::from(w.dot(h) > 0.0)
    });
    assert!(i / wo.z - 1.0 > 0.05, "{}", i / wo.z);
}

/// Costs like an anisotropic two-parameter model (the φo grid, a 2-D parameter grid), for
/// timing: GoodPhong with a second, inert shape parameter, declared anisotropic.
#[derive(Clone)]
struct TwoParamCost {
    phong: GoodPhong,
    m: f64,
}

impl Lobe for TwoParamCost {
    fn info(&self) -> ModelInfo {
        ModelInfo {
            isotropic: false,
            ..info("two-param-cost", Claims::BOTH)
        }
    }
    fn shape_specs(&self) -> Vec<ParamSpec> {
        let mut v = self.phong.shape_specs();
        v.push(ParamSpec::scalar("m", 1e-3, 1.0, 0.3, Scale::Log, "inert"));
        v
    }
    fn shape_values(&self) -> Vec<Rgb> {
        vec![Rgb::splat(self.phong.n), Rgb::splat(self.m)]
    }
    fn set_shape(&mut self, v: &[Rgb]) {
        self.phong.n = v[0].x;
        self.m = v[1].x;
    }
    fn specular(&self, wi: DVec3, wo: DVec3) -> Rgb {
        self.phong.specular(wi, wo)
    }
    fn sample_specular(&self, wo: DVec3, u: DVec2) -> Option<DVec3> {
        self.phong.sample_specular(wo, u)
    }
    fn pdf_specular(&self, wi: DVec3, wo: DVec3) -> f64 {
        self.phong.pdf_specular(wi, wo)
    }
}

/// `cargo test --release --lib check_timing -- --ignored --nocapture`: wall time of the
/// default settings on a one-parameter isotropic and a two-parameter anisotropic model.
#[test]
#[ignore = "timing, run in release"]
fn check_timing_with_default_settings() {
    let s = CheckSettings::default();
    let one = check_model(&Model::new(GoodPhong { n: 20.0 }), &s).unwrap();
    let two = check_model(
        &Model::new(TwoParamCost {
            phong: GoodPhong { n: 20.0 },
            m: 0.3,
        }),
        &s,
    )
    .unwrap();
    let furnace_start = std::time::Instant::now();
    let mut n = 0;
    for &t in &furnace::FURNACE_THETA_O_DEG {
        for p in [0.0, 45.0, 90.0] {
            let wo = spherical_direction(f64::to_radians(t), f64::to_radians(p));
            n += 1;
            let _ = furnace::furnace_integral(0.3, 0.1, wo, ggx_d(0.3, 0.1), ggx_g1(0.3, 0.1));
        }
    }
    eprintln!(
        "one-param iso: {:.2} s (pass {}), two-param aniso: {:.2} s (pass {}), {n} furnace integrals {:.3} s",
        one.seconds,
        one.pass,
        two.seconds,
        two.pass,
        furnace_start.elapsed().as_secs_f64()
    );
    assert!(one.pass && two.pass, "{one:#?} {two:#?}");
}

#[test]
#[ignore = "timing, run in release"]
fn check_timing_breakdown() {
    let s = CheckSettings::default();
    let m = Model::new(GoodPhong { n: 20.0 });
    let sep = separate_albedos(&m);
    let t = std::time::Instant::now();
    let full = points(&m, Grid::Full, &sep, &s).unwrap();
    let refs: Vec<&Point> = full.iter().collect();
    let e = energy::max_albedo(&refs, &s, Some(1.0 + ENERGY_TOL));
    let te = t.elapsed().as_secs_f64();
    let t = std::time::Instant::now();
    let moderate = points(&m, Grid::Moderate, &sep[..1], &s).unwrap();
    let c = chi2::test_points(&moderate, &s);
    let tc = t.elapsed().as_secs_f64();
    let t = std::time::Instant::now();
    let ext = points(
        &m,
        Grid::Extremes,
        &[Albedo::Specular, Albedo::Diffuse, Albedo::Both],
        &s,
    )
    .unwrap();
    let _ = finite::scan(&ext, &s);
    let tf = t.elapsed().as_secs_f64();
    let t = std::time::Instant::now();
    let _ = reciprocity::max_rel_error(&full, &s).0;
    let tr = t.elapsed().as_secs_f64();
    eprintln!(
        "energy {te:.2} s ({} points, max {:.5} ± {:.1e}), chi2 {tc:.2} s ({} tests, p {:?}), finite {tf:.2} s, reciprocity {tr:.2} s",
        full.len(), e.max_albedo, e.std_error, c.tests, c.corrected_p
    );
}

/// A Lambertian BRDF whose `eval_batch` is one ulp off `eval` where `wi` grazes below
/// cos θ = 1e-3 (a batch kernel that took another branch there).
#[derive(Clone)]
struct BatchOffAtGrazing;

impl Brdf for BatchOffAtGrazing {
    fn info(&self) -> ModelInfo {
        info("batch-off-at-grazing", Claims::BOTH)
    }
    fn eval(&self, wi: DVec3, wo: DVec3) -> Rgb {
        LyingSample.eval(wi, wo)
    }
    fn param_specs(&self) -> Vec<ParamSpec> {
        Vec::new()
    }
    fn params(&self) -> Vec<f64> {
        Vec::new()
    }
    fn set_params(&mut self, _: &[f64]) -> crate::Result<()> {
        Ok(())
    }
    fn sample(&self, wo: DVec3, _: f64, u: DVec2) -> Option<BrdfSample> {
        crate::model::cosine_sample(wo, u)
    }
    fn pdf(&self, wi: DVec3, wo: DVec3) -> f64 {
        crate::model::cosine_pdf(wi, wo)
    }
    fn eval_batch(&self, pairs: &[[DVec3; 2]], out: &mut [Rgb]) {
        crate::model::eval_batch_with(pairs, out, |wi, wo| {
            let f = self.eval(wi, wo);
            if wi.z > 0.0 && wi.z < 1e-3 && wo.z > 0.0 {
                Rgb::splat(f64::from_bits(f.x.to_bits() + 1))
            } else {
                f
            }
        });
    }
    fn clone_box(&self) -> Box<dyn Brdf> {
        Box::new(self.clone())
    }
}

#[test]
fn eval_batch_that_differs_from_eval_is_counted() {
    let r = report_of(&BatchOffAtGrazing);
    assert!(r.batch_mismatch_count > 0, "{r:#?}");
    assert_eq!(r.nonfinite_count, 0);
    assert!(!r.pass);
    assert!(
        r.failures.iter().any(|f| f.contains("eval_batch")),
        "{:?}",
        r.failures
    );
}

/// A GGX model on the vector path whose `eval_batch` is a relative 1e-12 off `eval`
/// where `wi` grazes below cos θ = 1e-3: far inside any tolerance a fit would notice, far
/// outside the few ulps the vector path is allowed.
#[derive(Clone)]
struct LanesOffAtGrazing(Box<dyn Brdf>);

impl Brdf for LanesOffAtGrazing {
    fn info(&self) -> ModelInfo {
        self.0.info()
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
    fn set_params(&mut self, v: &[f64]) -> crate::Result<()> {
        self.0.set_params(v)
    }
    fn sample(&self, wo: DVec3, uc: f64, u: DVec2) -> Option<BrdfSample> {
        self.0.sample(wo, uc, u)
    }
    fn pdf(&self, wi: DVec3, wo: DVec3) -> f64 {
        self.0.pdf(wi, wo)
    }
    fn microfacet(&self) -> Option<crate::microfacet::Microfacet> {
        self.0.microfacet()
    }
    fn simd_path(&self) -> bool {
        self.0.simd_path()
    }
    fn eval_batch(&self, pairs: &[[DVec3; 2]], out: &mut [Rgb]) {
        self.0.eval_batch(pairs, out);
        for (f, [wi, wo]) in out.iter_mut().zip(pairs) {
            if wi.z > 0.0 && wi.z < 1e-3 && wo.z > 0.0 {
                *f *= 1.0 + 1e-12;
            }
        }
    }
    fn clone_box(&self) -> Box<dyn Brdf> {
        Box::new(self.clone())
    }
}

#[test]
fn a_vector_batch_off_by_more_than_its_ulps_is_counted() {
    let ggx = crate::registry::build_default("ggx", None).unwrap();
    assert!(ggx.simd_path());
    assert_eq!(report_of(ggx.as_ref()).batch_mismatch_count, 0);
    let r = report_of(&LanesOffAtGrazing(ggx));
    assert!(r.batch_mismatch_count > 0, "{r:#?}");
    assert!(!r.pass);
}

#[test]
fn a_fault_in_another_choice_is_found_by_the_hard_cases() {
    // The model as built passes; the same check with a broken form among its other
    // choices (NaN at h = n) fails on the finiteness scan.
    let good = Model::new(GoodPhong { n: 20.0 });
    let others: Vec<Box<dyn Brdf>> = vec![Box::new(Model::new(NanAtPole))];
    let r = super::check_model_with_choices(&good, &others, &settings()).unwrap();
    assert!(r.nonfinite_count > 0, "{r:#?}");
    assert!(!r.pass);
    let r = super::check_model_with_choices(&good, &[], &settings()).unwrap();
    assert_eq!(r.nonfinite_count, 0, "{r:#?}");
}

#[test]
fn every_other_choice_combination_is_built() {
    // cook-torrance: 3 d × 3 g × 5 fresnel = 45, less the default and the 10 the registry
    // refuses (d=gaussian has no Smith Λ: g=smith, smith-separable × 5 fresnel).
    let others = super::other_choice_models("cook-torrance", None).unwrap();
    assert_eq!(others.len(), 45 - 1 - 10);
    let ggx = super::other_choice_models("ggx", Some("isotropic")).unwrap();
    assert_eq!(ggx.len(), 2 * 4 - 1);
    for m in &ggx {
        assert_eq!(m.info().variant, Some("isotropic"));
        assert_ne!(
            m.choices(),
            vec![("g", "smith".to_string()), ("fresnel", "none".to_string())]
        );
    }
    assert!(super::other_choice_models("lambert", None)
        .unwrap()
        .is_empty());
}
