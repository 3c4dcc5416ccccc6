//! Phong: a cosine-power lobe around the mirror direction.
//!
//! Default (modified, normalized; Lewis 1994, Lafortune & Willems 1994):
//!
//! `f_r = kd/π + ks (n+2)/(2π) max(0, r·wo)^n`, with `r = mirror(wi) = (−wi.x, −wi.y, wi.z)`.
//!
//! Variant `lecture` (the lighting-equation form `ks (R·V)^n`, divided by `cos θi` so that
//! `f_r cos θi` is what the lecture's shader adds): `f_r = kd/π + ks max(0, r·wo)^n / cos θi`.
//!
//! | parameter | range | default | scale | meaning |
//! |---|---|---|---|---|
//! | `kd` | [0, 1] RGB | 0 | linear | diffuse albedo |
//! | `ks` | [0, 10] RGB | 1 | linear | specular albedo (at normal incidence, default form) |
//! | `n` | [1, 5e5] | 20 | log | Phong exponent (sharpness; 5e5 matches α = 0.001, see `N_MAX`) |
//!
//! Claims:
//! - default: reciprocal (`r(wi)·wo = wi·r(wo)`, symmetric) and energy-conserving: the
//!   albedo is `ks` at normal incidence, where the whole lobe lies above the horizon, and
//!   smaller elsewhere, where part of the lobe is clipped by the horizon and weighted by a
//!   smaller `cos θi` (measured in the tests: max ρ = 1 at θo = 0).
//! - `lecture`: neither; the `1/cos θi` breaks the symmetry (tested) and the unnormalized
//!   lobe has albedo `2π/(n+1)`-ish, far from 1.
//!
//! Sampling: the cosine-power lobe around `mirror(wo)`, `cos α = u^(1/(n+1))`, pdf
//! `(n+1)/(2π) cos^n α` (Lafortune & Willems 1994), `None` when the draw falls below the
//! horizon (the pdf is not renormalized, so it integrates to < 1 over the hemisphere).
//!
//! Guard: `lecture`'s `1/cos θi` diverges at grazing `wi`; a cos θ below 1e-150 (`geometry::MIN_COS`, down to the subnormal 5e-324 and 0) is taken as 1e-150
//! (so `ks = 10` times it stays finite). Unchanged above it.
//!
//! References: B. T. Phong, "Illumination for computer generated pictures", CACM 1975;
//! R. R. Lewis, "Making shaders more physically plausible", CGF 1994; E. Lafortune,
//! Y. Willems, "Using the modified Phong reflectance model for physically based rendering",
//! KU Leuven CW197, 1994.

use super::params::{ChoiceSpec, ParamSpec, Scale};
use super::registry::ModelEntry;
use super::{Brdf, Claims, Lobe, Model, ModelInfo};
use crate::error::Result;
use crate::geometry::{guard_cos, mirror, orthonormal_basis};
use crate::simd::{self, LaneLobe, Real, Terms, V3};
use crate::Rgb;
use glam::{DVec2, DVec3};
use std::f64::consts::PI;

/// The largest exponent: a mirror lobe as sharp as the microfacet models' sharpest (α = 0.001,
/// Blinn-Phong's `n = 2/α² − 2 ≈ 2e6` in θh); near its peak a lobe around the mirror direction
/// falls with the angle `2θh`, so the same width takes a quarter of the exponent.
pub const N_MAX: f64 = 5e5;

/// Which Phong form.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub enum PhongVariant {
    /// `(n+2)/(2π) max(0, r·wo)^n`.
    Modified,
    /// `max(0, r·wo)^n / cos θi`.
    Lecture,
}

/// The Phong lobe.
#[derive(Clone, Copy, Debug)]
pub struct Phong {
    pub variant: PhongVariant,
    /// The exponent `n`.
    pub n: f64,
}

impl Phong {
    /// A lobe with the default exponent 20.
    #[must_use]
    pub fn new(variant: PhongVariant) -> Self {
        Phong { variant, n: 20.0 }
    }
}

/// Draws a direction from the cosine-power density `(n+1)/(2π) cos^n α` around the unit
/// `axis` (α = angle to the axis). Shared by Phong and Lafortune.
#[inline]
#[must_use]
pub fn sample_cosine_power(axis: DVec3, n: f64, u: DVec2) -> DVec3 {
    let cos_alpha = u.x.powf(1.0 / (n + 1.0));
    let sin_alpha = (1.0 - cos_alpha * cos_alpha).max(0.0).sqrt();
    let (sp, cp) = (2.0 * PI * u.y).sin_cos();
    let (t, b) = orthonormal_basis(axis);
    (t * (sin_alpha * cp) + b * (sin_alpha * sp) + axis * cos_alpha).normalize()
}

/// The density of [`sample_cosine_power`] per solid angle at `cos α`.
#[inline]
#[must_use]
pub fn cosine_power_pdf(cos_alpha: f64, n: f64) -> f64 {
    (n + 1.0) / (2.0 * PI) * cos_alpha.max(0.0).powf(n)
}

impl Lobe for Phong {
    crate::lane_lobe_methods!();

    fn info(&self) -> ModelInfo {
        let (variant, claims) = match self.variant {
            PhongVariant::Modified => (None, Claims::BOTH),
            PhongVariant::Lecture => (Some("lecture"), Claims::NONE),
        };
        ModelInfo {
            name: "phong",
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
            "Phong exponent: lobe sharpness around the mirror direction",
        )]
    }

    fn shape_values(&self) -> Vec<Rgb> {
        vec![Rgb::splat(self.n)]
    }

    fn set_shape(&mut self, values: &[Rgb]) {
        self.n = values[0].x;
    }

    #[inline]
    fn specular(&self, wi: DVec3, wo: DVec3) -> Rgb {
        // max(0, ·) before powf: a negative base would give NaN.
        let lobe = mirror(wi).dot(wo).max(0.0).powf(self.n);
        let f = match self.variant {
            PhongVariant::Modified => (self.n + 2.0) / (2.0 * PI) * lobe,
            // cos θi guarded (geometry::MIN_COS): the lecture's 1/cos θi really diverges, and
            // a smaller floor (f64::MIN_POSITIVE) overflows once ks = 10 multiplies it.
            PhongVariant::Lecture => lobe / guard_cos(wi.z),
        };
        Rgb::splat(f)
    }

    #[inline]
    fn sample_specular(&self, wo: DVec3, u: DVec2) -> Option<DVec3> {
        let wi = sample_cosine_power(mirror(wo), self.n, u);
        (wi.z > 0.0).then_some(wi)
    }

    #[inline]
    fn pdf_specular(&self, wi: DVec3, wo: DVec3) -> f64 {
        if wi.z <= 0.0 {
            return 0.0;
        }
        cosine_power_pdf(wi.dot(mirror(wo)), self.n)
    }
}

impl LaneLobe for Phong {
    #[inline(always)]
    fn terms<R: Real>(&self, wi: V3<R>, wo: V3<R>) -> Terms<R> {
        let m = V3 {
            x: -wi.x,
            y: -wi.y,
            z: wi.z,
        };
        let lobe = m.dot(wo).max(R::splat(0.0)).pow(R::splat(self.n));
        let specular = match self.variant {
            PhongVariant::Modified => R::splat((self.n + 2.0) / (2.0 * PI)) * lobe,
            PhongVariant::Lecture => lobe / simd::guard_cos(wi.z),
        };
        Terms {
            diffuse: R::splat(std::f64::consts::FRAC_1_PI),
            specular,
        }
    }
}

fn build(variant: Option<&str>, _choices: &[(&str, &str)]) -> Result<Box<dyn Brdf>> {
    let v = match variant {
        Some("lecture") => PhongVariant::Lecture,
        _ => PhongVariant::Modified,
    };
    Ok(Box::new(Model::new(Phong::new(v))))
}

/// Registry entry.
pub static ENTRY: ModelEntry = ModelEntry {
    name: "phong",
    summary: "modified normalized Phong, ks (n+2)/(2π) (r·wo)^n (lecture: /cos θi)",
    variants: &["lecture"],
    choices: Vec::<ChoiceSpec>::new,
    build,
};

/// Helpers shared by the tests of the classic models: reference values, albedo by
/// importance sampling through the model's own sampler, a χ² test of a lobe sampler and
/// the hard-case sweep.
#[cfg(test)]
pub(crate) mod testkit {
    use crate::geometry::{sobol_2d, spherical_direction, SplitMix64};
    use crate::model::{Brdf, Lobe};
    use glam::DVec3;
    use std::f64::consts::PI;

    /// A direction from (θ, φ) in degrees.
    pub fn dir(theta_deg: f64, phi_deg: f64) -> DVec3 {
        spherical_direction(theta_deg.to_radians(), phi_deg.to_radians())
    }

    /// docs/models.md's P1, P2, P3 as ((θi, φi), (θo, φo)) in degrees.
    pub const P: [((f64, f64), (f64, f64)); 3] = [
        ((30.0, 0.0), (30.0, 180.0)),
        ((60.0, 0.0), (20.0, 150.0)),
        ((75.0, 0.0), (70.0, 200.0)),
    ];

    /// Asserts `|got − want| ≤ tol |want|`, printing both sides.
    pub fn assert_rel(got: f64, want: f64, tol: f64, what: &str) {
        let rel = ((got - want) / want).abs();
        assert!(
            rel <= tol,
            "{what}: got {got:.9e}, want {want:.9e}, rel err {rel:.2e} > {tol:.0e}"
        );
    }

    /// Checks a model against reference values at P1..P3 (all channels).
    pub fn check_p123(m: &dyn Brdf, want: [f64; 3], what: &str) {
        for (((ti, pi), (to, po)), w) in P.iter().zip(want) {
            let f = m.eval(dir(*ti, *pi), dir(*to, *po));
            for c in f.to_array() {
                assert_rel(c, w, 1e-5, &format!("{what} at ({ti},{pi})->({to},{po})"));
            }
        }
    }

    /// Directional albedo ρ(wo) (first channel) by importance sampling through `m.sample`,
    /// `n` scrambled Sobol points. A draw that returns `None` contributes 0.
    pub fn albedo(m: &dyn Brdf, wo: DVec3, n: u32) -> f64 {
        let mut rng = SplitMix64::new(0x5EED_0001);
        let scramble = [rng.next_u64() as u32, rng.next_u64() as u32];
        let mut sum = 0.0;
        for i in 0..n {
            let u = sobol_2d(i, scramble);
            if let Some(s) = m.sample(wo, rng.next_f64(), u) {
                sum += m.eval(s.wi, wo).x * s.wi.z / s.pdf;
            }
        }
        sum / f64::from(n)
    }

    /// The largest albedo over a θo grid to 89.9° (and the given φo), with where it occurs.
    pub fn max_albedo(m: &dyn Brdf, phis_deg: &[f64], n: u32) -> (f64, f64, f64) {
        let thetas = [0.0, 20.0, 40.0, 60.0, 75.0, 85.0, 89.0, 89.9];
        let mut best = (f64::NEG_INFINITY, 0.0, 0.0);
        for &p in phis_deg {
            for &t in &thetas {
                let a = albedo(m, dir(t, p), n);
                if a > best.0 {
                    best = (a, t, p);
                }
            }
        }
        best
    }

    /// Integrates `pdf_specular(·, wo)` over the hemisphere (midpoint rule in (cos θ, φ)
    /// cells) and runs a χ² test of `sample_specular` against it; `None` draws form their
    /// own cell, with expectation `1 − ∫ pdf`. Returns the pdf integral.
    pub fn check_sampling<L: Lobe>(lobe: &L, wo: DVec3, samples: u32, what: &str) -> f64 {
        const NT: usize = 20;
        const NP: usize = 40;
        // 5-point Gauss-Legendre in each cell and each axis: the pdf integral must be
        // accurate to ~1e-5, since the `None` cell's expectation is `1 − ∫ pdf`.
        const GL_X: [f64; 5] = [
            -0.906_179_845_938_664,
            -0.538_469_310_105_683,
            0.0,
            0.538_469_310_105_683,
            0.906_179_845_938_664,
        ];
        const GL_W: [f64; 5] = [
            0.236_926_885_056_189,
            0.478_628_670_499_366,
            0.568_888_888_888_889,
            0.478_628_670_499_366,
            0.236_926_885_056_189,
        ];
        let mut expected = vec![0.0; NT * NP + 1];
        for it in 0..NT {
            for ip in 0..NP {
                let mut acc = 0.0;
                for (xa, wa) in GL_X.iter().zip(GL_W) {
                    for (xb, wb) in GL_X.iter().zip(GL_W) {
                        let z = (it as f64 + 0.5 + 0.5 * xa) / NT as f64;
                        let p = 2.0 * PI * (ip as f64 + 0.5 + 0.5 * xb) / NP as f64;
                        let r = (1.0 - z * z).max(0.0).sqrt();
                        let wi = DVec3::new(r * p.cos(), r * p.sin(), z);
                        acc += wa * wb * lobe.pdf_specular(wi, wo);
                    }
                }
                let cell = (1.0 / NT as f64) * (2.0 * PI / NP as f64);
                expected[it * NP + ip] = acc / 4.0 * cell;
            }
        }
        let integral: f64 = expected[..NT * NP].iter().sum();
        assert!(
            integral > 0.0 && integral <= 1.0 + 2e-3,
            "{what}: ∫ pdf = {integral}"
        );
        expected[NT * NP] = (1.0 - integral).max(0.0);

        let mut counts = vec![0.0; NT * NP + 1];
        let mut rng = SplitMix64::new(0xC41_5EED);
        for _ in 0..samples {
            match lobe.sample_specular(wo, rng.next_2d()) {
                Some(wi) if wi.z > 0.0 => {
                    assert!(
                        (wi.length() - 1.0).abs() < 1e-9,
                        "{what}: |wi| = {}",
                        wi.length()
                    );
                    let it = ((wi.z * NT as f64) as usize).min(NT - 1);
                    let mut p = wi.y.atan2(wi.x);
                    if p < 0.0 {
                        p += 2.0 * PI;
                    }
                    let ip = ((p / (2.0 * PI) * NP as f64) as usize).min(NP - 1);
                    counts[it * NP + ip] += 1.0;
                }
                _ => counts[NT * NP] += 1.0,
            }
        }
        // Pool cells with expected count < 5 (Mitsuba's chi2.py does the same).
        let n = f64::from(samples);
        let (mut chi2, mut dof) = (0.0, 0usize);
        let (mut pool_e, mut pool_o) = (0.0, 0.0);
        for (e, o) in expected.iter().zip(&counts) {
            let e = e * n;
            if e < 5.0 {
                pool_e += e;
                pool_o += o;
            } else {
                chi2 += (o - e) * (o - e) / e;
                dof += 1;
            }
        }
        if pool_e >= 5.0 {
            chi2 += (pool_o - pool_e) * (pool_o - pool_e) / pool_e;
            dof += 1;
        } else {
            assert!(
                pool_o <= 10.0 + 10.0 * pool_e,
                "{what}: {pool_o} draws where ~{pool_e} expected"
            );
        }
        let k = (dof - 1) as f64;
        // Wilson-Hilferty: (χ²/k)^(1/3) is close to normal; z > 4 is p < 3e-5.
        let z = ((chi2 / k).cbrt() - (1.0 - 2.0 / (9.0 * k))) / (2.0 / (9.0 * k)).sqrt();
        assert!(z < 4.0, "{what}: χ² = {chi2:.1} with {k} dof (z = {z:.2})");
        integral
    }

    /// Evaluates the hard cases of docs/models.md and asserts finite, non-negative values.
    pub fn assert_hard_cases(m: &dyn Brdf, what: &str) {
        let mut dirs = vec![DVec3::Z, DVec3::new(0.0, 0.0, 1.0 + 1e-16)];
        for &c in &[0.0_f64, 1e-300, 1e-12, 1e-6, 0.3, 0.9] {
            let s = (1.0 - c * c).sqrt();
            for &(x, y) in &[(1.0, 0.0), (0.0, 1.0), (-1.0, 0.0), (0.0, -1.0), (0.6, 0.8)] {
                dirs.push(DVec3::new(s * x, s * y, c));
            }
        }
        dirs.push(DVec3::new(1.0, 0.0, -1e-12).normalize());
        let mut rng = SplitMix64::new(99);
        for _ in 0..40 {
            dirs.push(rng.next_hemisphere());
        }
        for &a in &dirs {
            let mirror = DVec3::new(-a.x, -a.y, a.z);
            let opposite = DVec3::new(-a.x, -a.y, a.z.abs().max(1e-9)).normalize();
            for b in dirs.iter().copied().chain([a, mirror, opposite]) {
                for (wi, wo) in [(a, b), (b, a)] {
                    let f = m.eval(wi, wo);
                    assert!(
                        f.is_finite() && f.min_element() >= 0.0,
                        "{what}: f({wi}, {wo}) = {f}"
                    );
                    let p = m.pdf(wi, wo);
                    assert!(p.is_finite() && p >= 0.0, "{what}: pdf({wi}, {wo}) = {p}");
                }
            }
        }
    }

    /// Asserts `f(wi, wo) = f(wo, wi)` to 1e-12 relative on random pairs, or (for a variant
    /// that does not claim it) that some pair breaks it by more than 1 %.
    pub fn assert_reciprocity_matches_claim(m: &dyn Brdf, what: &str) {
        let mut rng = SplitMix64::new(21);
        let mut worst: f64 = 0.0;
        for _ in 0..2000 {
            let (wi, wo) = (rng.next_hemisphere(), rng.next_hemisphere());
            let (a, b) = (m.eval(wi, wo), m.eval(wo, wi));
            for (x, y) in a.to_array().into_iter().zip(b.to_array()) {
                if x.max(y) > 1e-300 {
                    worst = worst.max((x - y).abs() / x.max(y));
                }
            }
        }
        if m.info().claims.reciprocal {
            assert!(worst <= 1e-12, "{what}: reciprocity error {worst:.2e}");
        } else {
            assert!(
                worst > 1e-2,
                "{what}: claims no reciprocity but the error is {worst:.2e}"
            );
        }
    }

    /// Asserts that `f` changes little when `wi` moves by 1e-7 rad around (θ, φ) pairs that
    /// are special for a half-vector or mirror model (h = n, retro, axes).
    pub fn assert_continuous(m: &dyn Brdf, what: &str) {
        let pairs = [
            (dir(40.0, 0.0), dir(40.0, 180.0)), // h = n
            (dir(40.0, 90.0), dir(40.0, 270.0)),
            (dir(35.0, 30.0), dir(35.0, 30.0)), // retro
            (dir(0.0, 0.0), dir(0.0, 0.0)),     // both at the pole
            (dir(60.0, 0.0), dir(10.0, 0.0)),
            (dir(60.0, 90.0), dir(10.0, 90.0)),
            (dir(50.0, 0.0), dir(50.0, 90.0)),
        ];
        for (wi, wo) in pairs {
            let f0 = m.eval(wi, wo).x;
            for d in [DVec3::X, DVec3::Y, DVec3::Z] {
                let wi2 = (wi + 1e-7 * d).normalize();
                let f1 = m.eval(wi2, wo).x;
                let scale = f0.abs().max(1e-3);
                assert!(
                    (f1 - f0).abs() <= 1e-4 * scale,
                    "{what}: f jumps from {f0} to {f1} near ({wi}, {wo})"
                );
            }
        }
    }
}

#[cfg(test)]
mod tests {
    use super::testkit::*;
    use super::*;

    fn model(v: PhongVariant, n: f64) -> Model<Phong> {
        let mut m = Model::new(Phong::new(v));
        m.lobe.n = n;
        m
    }

    #[test]
    fn reference_values() {
        check_p123(
            &model(PhongVariant::Modified, 20.0),
            [3.50141, 0.00585192, 1.04770],
            "phong n=20",
        );
        // Independent value: Python stdlib, r = (-wi.x, -wi.y, wi.z), (n+2)/(2π) max(0,r·wo)^n
        // with wi = (50°,10°), wo = (45°,200°), n = 7: 1.315996982.
        let f = model(PhongVariant::Modified, 7.0)
            .eval(dir(50.0, 10.0), dir(45.0, 200.0))
            .x;
        assert_rel(f, 1.315_996_982_17, 1e-8, "phong n=7");
        // Lecture: same lobe without normalization, over cos θi (same Python, /cos 50°).
        let f = model(PhongVariant::Lecture, 7.0)
            .eval(dir(50.0, 10.0), dir(45.0, 200.0))
            .x;
        assert_rel(
            f,
            1.315_996_982_17 / (9.0 / (2.0 * PI)) / 50f64.to_radians().cos(),
            1e-8,
            "lecture",
        );
    }

    #[test]
    fn modified_conserves_energy_lecture_does_not_and_is_not_reciprocal() {
        for n in [1.0, 20.0, 1000.0] {
            let m = model(PhongVariant::Modified, n);
            let a0 = albedo(&m, dir(0.0, 0.0), 1 << 16);
            assert_rel(a0, 1.0, 2e-3, &format!("albedo at normal incidence, n={n}"));
            let (a, t, _) = max_albedo(&m, &[0.0], 1 << 15);
            eprintln!("phong n={n}: ρ(0) = {a0:.5}, max ρ = {a:.5} at θo = {t}");
            assert!(a <= 1.0 + 1e-3, "phong n={n}: albedo {a} at θo={t}");
        }
        let m = model(PhongVariant::Lecture, 20.0);
        let (wi, wo) = (dir(60.0, 0.0), dir(50.0, 180.0));
        let (a, b) = (m.eval(wi, wo).x, m.eval(wo, wi).x);
        assert!(
            (a - b).abs() > 0.1 * a,
            "lecture should be non-reciprocal: {a} vs {b}"
        );
        let m = model(PhongVariant::Lecture, 1.0);
        assert!(albedo(&m, dir(0.0, 0.0), 1 << 14) > 1.5);
    }

    #[test]
    fn sampler_matches_pdf() {
        for (n, t) in [(20.0, 0.0), (20.0, 50.0), (3.0, 70.0), (200.0, 80.0)] {
            let lobe = Phong {
                variant: PhongVariant::Modified,
                n,
            };
            let i = check_sampling(&lobe, dir(t, 30.0), 200_000, &format!("phong n={n} θo={t}"));
            assert!(i <= 1.0 + 2e-3);
        }
    }

    #[test]
    fn hard_cases() {
        for n in [1.0, 20.0, 1e5, N_MAX] {
            for v in [PhongVariant::Modified, PhongVariant::Lecture] {
                let m = model(v, n);
                assert_hard_cases(&m, &format!("phong {v:?} n={n}"));
            }
        }
        let m = model(PhongVariant::Modified, 20.0);
        assert_continuous(&m, "phong");
        assert_reciprocity_matches_claim(&m, "phong");
        assert_reciprocity_matches_claim(&model(PhongVariant::Lecture, 20.0), "phong lecture");
        // n = 1e5 at the exact mirror: the normalization, not an overflow.
        let m = model(PhongVariant::Modified, 1e5);
        let wi = dir(30.0, 0.0);
        assert_rel(
            m.eval(wi, mirror(wi)).x,
            (1e5 + 2.0) / (2.0 * PI),
            1e-12,
            "n=1e5 mirror",
        );
    }
}
