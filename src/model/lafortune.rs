//! Lafortune: one generalized cosine lobe (Lafortune et al. 1997).
//!
//! `f_r = kd/π + ks N(n) max(0, cxy (wi.x wo.x + wi.y wo.y) + cz wi.z wo.z)^n`,
//! `N(n) = (n+2)/(2π)`.
//!
//! The lobe is `max(0, wi·(C wo))^n` with `C = diag(cxy, cxy, cz)`: a Phong lobe around the
//! direction `u = C wo / |C wo|`, scaled by `|C wo|^n`. `cxy = −1, cz = 1` is the modified
//! Phong model (u = mirror(wo)); `cxy > 0` gives retro-reflection, `|cxy| > cz` off-specular
//! peaks toward grazing. The paper lets `cxy`, `cz` absorb the normalization; here the
//! direction and the scale are separated (as in Ngan et al. 2005's single-lobe fits): `N` is
//! fixed and `ks` carries the albedo.
//!
//! | parameter | range | default | scale | meaning |
//! |---|---|---|---|---|
//! | `kd` | [0, 1] RGB | 0 | linear | diffuse albedo |
//! | `ks` | [0, 10] RGB | 1 | linear | lobe scale |
//! | `cxy` | [−1, 1] | −1 | linear | tangential weight (−1: specular, > 0: retro) |
//! | `cz` | [0, 1] | 1 | linear | normal weight |
//! | `n` | [1, 5e5] | 20 | log | lobe exponent (5e5: see `N_MAX`) |
//!
//! Claims: reciprocal by construction (`wi·C wo = wo·C wi`). Energy-conserving over the
//! whole range: with `m = |C wo| ≤ 1` (since `|cxy|, cz ≤ 1`), ρ(wo) = m^n N ∫ max(0, wi·u)^n
//! cos θi dωi ≤ m^n N · 2π/(n+2) = m^n ≤ 1, because the integral of two symmetric,
//! decreasing cosine powers over the hemisphere is largest when their axes coincide
//! (u = +z gives 2π/(n+2)). The tests measure ρ ≤ 1 + 1e-3 on a grid of (cxy, cz, n, θo);
//! ρ = 1 only for |C wo| = 1 with u = +z (e.g. the Phong setting at normal incidence).
//!
//! Sampling: the cosine-power lobe around `u` (pdf `(n+1)/(2π) max(0, wi·u)^n`, draws below
//! the horizon are `None`); where `C wo = 0` (e.g. `cxy = cz = 0`) the lobe vanishes and
//! cosine sampling is used instead, with its own pdf.
//!
//! References: E. P. F. Lafortune, S.-C. Foo, K. E. Torrance, D. P. Greenberg, "Non-linear
//! approximation of reflectance functions", SIGGRAPH 1997; Ngan, Durand, Matusik,
//! "Experimental analysis of BRDF models", EGSR 2005.

use super::params::{ChoiceSpec, ParamSpec, Scale};
use super::phong::{cosine_power_pdf, sample_cosine_power, N_MAX};
use super::registry::ModelEntry;
use super::{Brdf, Claims, Lobe, Model, ModelInfo};
use crate::error::Result;
use crate::geometry::{cosine_hemisphere, cosine_hemisphere_pdf};
use crate::simd::{LaneLobe, Real, Terms, V3};
use crate::Rgb;
use glam::{DVec2, DVec3};
use std::f64::consts::PI;

/// Below this `|C wo|` the lobe is treated as absent (its value is `|C wo|^n ≤ 1e-12`).
const MIN_LOBE_AXIS: f64 = 1e-12;

/// The generalized cosine lobe.
#[derive(Clone, Copy, Debug)]
pub struct Lafortune {
    pub cxy: f64,
    pub cz: f64,
    pub n: f64,
}

impl Default for Lafortune {
    fn default() -> Self {
        Lafortune {
            cxy: -1.0,
            cz: 1.0,
            n: 20.0,
        }
    }
}

impl Lafortune {
    /// `C wo`, the unnormalized lobe axis.
    #[inline]
    fn axis(&self, wo: DVec3) -> DVec3 {
        DVec3::new(self.cxy * wo.x, self.cxy * wo.y, self.cz * wo.z)
    }
}

impl Lobe for Lafortune {
    crate::lane_lobe_methods!();

    fn info(&self) -> ModelInfo {
        ModelInfo {
            name: "lafortune",
            variant: None,
            isotropic: true,
            claims: Claims::BOTH,
        }
    }

    fn shape_specs(&self) -> Vec<ParamSpec> {
        vec![
            ParamSpec::scalar(
                "cxy",
                -1.0,
                1.0,
                -1.0,
                Scale::Linear,
                "tangential lobe weight (-1 specular, > 0 retro-reflective)",
            ),
            ParamSpec::scalar("cz", 0.0, 1.0, 1.0, Scale::Linear, "normal lobe weight"),
            ParamSpec::scalar("n", 1.0, N_MAX, 20.0, Scale::Log, "lobe exponent"),
        ]
    }

    fn shape_values(&self) -> Vec<Rgb> {
        vec![
            Rgb::splat(self.cxy),
            Rgb::splat(self.cz),
            Rgb::splat(self.n),
        ]
    }

    fn set_shape(&mut self, values: &[Rgb]) {
        self.cxy = values[0].x;
        self.cz = values[1].x;
        self.n = values[2].x;
    }

    #[inline]
    fn specular(&self, wi: DVec3, wo: DVec3) -> Rgb {
        let dot = self.cxy * (wi.x * wo.x + wi.y * wo.y) + self.cz * wi.z * wo.z;
        Rgb::splat((self.n + 2.0) / (2.0 * PI) * dot.max(0.0).powf(self.n))
    }

    #[inline]
    fn sample_specular(&self, wo: DVec3, u: DVec2) -> Option<DVec3> {
        let c = self.axis(wo);
        let m = c.length();
        let wi = if m > MIN_LOBE_AXIS {
            sample_cosine_power(c / m, self.n, u)
        } else {
            cosine_hemisphere(u)
        };
        (wi.z > 0.0).then_some(wi)
    }

    #[inline]
    fn pdf_specular(&self, wi: DVec3, wo: DVec3) -> f64 {
        if wi.z <= 0.0 {
            return 0.0;
        }
        let c = self.axis(wo);
        let m = c.length();
        if m > MIN_LOBE_AXIS {
            cosine_power_pdf(wi.dot(c) / m, self.n)
        } else {
            cosine_hemisphere_pdf(wi)
        }
    }
}

impl LaneLobe for Lafortune {
    #[inline(always)]
    fn terms<R: Real>(&self, wi: V3<R>, wo: V3<R>) -> Terms<R> {
        let dot =
            R::splat(self.cxy) * (wi.x * wo.x + wi.y * wo.y) + R::splat(self.cz) * wi.z * wo.z;
        let specular =
            R::splat((self.n + 2.0) / (2.0 * PI)) * dot.max(R::splat(0.0)).pow(R::splat(self.n));
        Terms {
            diffuse: R::splat(std::f64::consts::FRAC_1_PI),
            specular,
        }
    }
}

fn build(_variant: Option<&str>, _choices: &[(&str, &str)]) -> Result<Box<dyn Brdf>> {
    Ok(Box::new(Model::new(Lafortune::default())))
}

/// Registry entry.
pub static ENTRY: ModelEntry = ModelEntry {
    name: "lafortune",
    summary: "one generalized cosine lobe (cxy, cz, n), normalized by (n+2)/(2π)",
    variants: &[],
    choices: Vec::<ChoiceSpec>::new,
    build,
};

#[cfg(test)]
mod tests {
    use super::super::phong::testkit::*;
    use super::super::phong::{Phong, PhongVariant};
    use super::*;

    fn model(cxy: f64, cz: f64, n: f64) -> Model<Lafortune> {
        Model::new(Lafortune { cxy, cz, n })
    }

    #[test]
    fn reference_values() {
        // cxy = −1, cz = 1 is the modified Phong: docs/models.md's phong n=20 values.
        check_p123(
            &model(-1.0, 1.0, 20.0),
            [3.50141, 0.00585192, 1.04770],
            "lafortune as phong",
        );
        let mut phong = Model::new(Phong::new(PhongVariant::Modified));
        phong.lobe.n = 7.0;
        let (wi, wo) = (dir(50.0, 10.0), dir(45.0, 200.0));
        assert_rel(
            model(-1.0, 1.0, 7.0).eval(wi, wo).x,
            phong.eval(wi, wo).x,
            1e-12,
            "= phong",
        );
        // Independent value, Python stdlib: (n+2)/(2π) max(0, cxy(xi xo + yi yo) + cz zi zo)^n
        // for a retro lobe cxy = 0.6, cz = 0.8, n = 5, wi = (50°,10°), wo = (45°,30°).
        let f = model(0.6, 0.8, 5.0).eval(wi, dir(45.0, 30.0)).x;
        assert_rel(f, LAF_RETRO, 1e-9, "retro lobe");
    }

    const LAF_RETRO: f64 = 0.149_319_085_311;

    #[test]
    fn albedo_claims() {
        let mut worst = (0.0, [0.0; 3]);
        for (cxy, cz) in [
            (-1.0, 1.0),
            (-1.0, 0.3),
            (-0.5, 1.0),
            (0.0, 1.0),
            (1.0, 1.0),
            (1.0, 0.0),
            (-1.0, 0.0),
            (0.7, 0.2),
        ] {
            for n in [1.0, 20.0, 1000.0] {
                let m = model(cxy, cz, n);
                let (a, t, _) = max_albedo(&m, &[0.0], 1 << 14);
                assert!(
                    a <= 1.0 + 1e-3,
                    "lafortune cxy={cxy} cz={cz} n={n}: ρ = {a} at θo={t}"
                );
                if a > worst.0 {
                    worst = (a, [cxy, cz, n]);
                }
            }
        }
        eprintln!(
            "lafortune max ρ = {:.5} at (cxy, cz, n) = {:?}",
            worst.0, worst.1
        );
        // The bound is reached: the Phong setting at normal incidence.
        assert_rel(
            albedo(&model(-1.0, 1.0, 20.0), dir(0.0, 0.0), 1 << 16),
            1.0,
            2e-3,
            "ρ(0)",
        );
    }

    #[test]
    fn sampler_matches_pdf() {
        for (cxy, cz, n, t) in [
            (-1.0, 1.0, 20.0, 30.0),
            (0.8, 0.5, 10.0, 60.0),
            (-1.0, 0.2, 5.0, 20.0),
            (0.0, 0.0, 20.0, 40.0),
        ] {
            let lobe = Lafortune { cxy, cz, n };
            check_sampling(
                &lobe,
                dir(t, 200.0),
                200_000,
                &format!("lafortune ({cxy},{cz},{n}) θo={t}"),
            );
        }
    }

    #[test]
    fn hard_cases() {
        for (cxy, cz) in [(-1.0, 1.0), (1.0, 0.0), (0.0, 0.0), (0.3, 1.0)] {
            for n in [1.0, 1e4, N_MAX] {
                assert_hard_cases(&model(cxy, cz, n), &format!("lafortune ({cxy},{cz},{n})"));
            }
        }
        assert_continuous(&model(-0.8, 0.9, 20.0), "lafortune");
        assert_reciprocity_matches_claim(&model(0.4, 0.9, 5.0), "lafortune");
    }
}
