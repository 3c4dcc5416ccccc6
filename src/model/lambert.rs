//! Lambert: the ideal diffuse reflector.
//!
//! `f_r = kd / π`
//!
//! | parameter | range | default | meaning |
//! |---|---|---|---|
//! | `kd` | [0, 1] RGB | 1 | diffuse albedo: `ρ(wo) = kd` for every `wo` |
//!
//! Reciprocal and energy-conserving by construction (ρ = kd ≤ 1). Sampling: cosine-weighted,
//! for which `f_r cos θi / pdf = kd` exactly.

use super::params::{ChoiceSpec, ParamSpec};
use super::registry::ModelEntry;
use super::{Brdf, Claims, Lobe, Model, ModelInfo};
use crate::error::Result;
use crate::simd::{LaneLobe, Real, Terms, V3};
use crate::Rgb;
use glam::DVec3;
use std::f64::consts::FRAC_1_PI;

/// The Lambertian term alone: [`Lobe::diffuse`]'s default `kd/π`, no specular lobe.
#[derive(Clone, Copy, Debug, Default)]
pub struct Lambert;

impl Lobe for Lambert {
    crate::lane_lobe_methods!();

    fn info(&self) -> ModelInfo {
        ModelInfo {
            name: "lambert",
            variant: None,
            isotropic: true,
            claims: Claims::BOTH,
        }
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

    fn set_shape(&mut self, _values: &[Rgb]) {}

    #[inline]
    fn specular(&self, _wi: DVec3, _wo: DVec3) -> Rgb {
        Rgb::ZERO
    }
}

impl LaneLobe for Lambert {
    #[inline(always)]
    fn terms<R: Real>(&self, _wi: V3<R>, _wo: V3<R>) -> Terms<R> {
        Terms {
            diffuse: R::splat(FRAC_1_PI),
            specular: R::splat(0.0),
        }
    }
}

fn build(_variant: Option<&str>, _choices: &[(&str, &str)]) -> Result<Box<dyn Brdf>> {
    Ok(Box::new(Model::new(Lambert)))
}

/// Registry entry.
pub static ENTRY: ModelEntry = ModelEntry {
    name: "lambert",
    summary: "ideal diffuse reflector, kd/π",
    variants: &[],
    choices: Vec::<ChoiceSpec>::new,
    build,
};

#[cfg(test)]
mod tests {
    use super::*;
    use crate::geometry::spherical_direction;
    use std::f64::consts::PI;

    #[test]
    fn value_is_kd_over_pi_and_zero_below_horizon() {
        let mut m = Model::new(Lambert);
        m.kd = Rgb::new(0.2, 0.5, 0.8);
        let wi = spherical_direction(0.3, 0.0);
        let wo = spherical_direction(1.2, 2.0);
        assert_eq!(m.eval(wi, wo), Rgb::new(0.2, 0.5, 0.8) / PI);
        assert_eq!(m.eval(-wi, wo), Rgb::ZERO);
        assert_eq!(m.params(), vec![0.2, 0.5, 0.8]);
    }
}
