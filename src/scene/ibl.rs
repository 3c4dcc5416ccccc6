//! Split-sum image-based lighting (Karis 2013) for microfacet materials:
//!
//! ```text
//! L_spec ≈ P(R, r) · ks (F0 · A(μ, r) + B(μ, r))        P: prefiltered radiance, (A, B): DFG table
//! L_diff ≈ kd · base · E(n) / π                           E: irradiance (cosine-convolved environment)
//! ```
//!
//! with `μ = n·v`, `R` the mirror direction, perceptual roughness `r = √α`.
//!
//! **Prefiltering is by importance sampling** (not a box mip chain): level `k` holds, at
//! roughness `r_k = k/(K − 1)`, `P(R) = Σ L(l_j) (n·l_j) / Σ (n·l_j)` with `n = v = R` (Karis's
//! assumption) and `h_j` drawn from the GGX distribution `α = r_k²` on Hammersley points.
//! Each sample reads a box-filtered mip level of a lat-long copy of the environment chosen by
//! the sample's solid angle, `lod = ½ log2(Ω_s/Ω_p) + 1`, `Ω_s = 1/(N pdf)`, `Ω_p` the mean
//! texel solid angle of level 0 (Colbert & Křivánek 2007, "filtered importance sampling";
//! the +1 is their bias of one level against aliasing), which removes most of the noise a small sun leaves
//! at a few hundred samples. The irradiance map is the same with cosine-distributed samples.
//! GGX lobes prefilter every material; a Beckmann material reads its own DFG table. The
//! table's height-correlated Smith G stands in for the material's own G (Cook-Torrance's
//! V-cavity, a separable Smith), and its Schlick split for the material's Fresnel (F0 taken
//! at normal incidence from the exact dielectric or conductor term).
//!
//! | table | size | samples |
//! |---|---|---|
//! | DFG (`lut::dfg`) | `lut_size²` (64), per distribution used | 256 per texel |
//! | prefiltered levels | lat-long `128 × 64` at `r = 0`, halving to at least `16 × 8`; 6 levels | `samples` (128) |
//! | irradiance | lat-long `32 × 16` | `4 · samples` |

use super::env::{Environment, MappedEnv, Mapping};
use super::plan::{IblNdf, PREFILTER_LEVELS, PREFILTER_WIDTH};
use super::texture::{Texture, Wrap};
use crate::error::Result;
use crate::geometry::{hammersley, orthonormal_basis};
use crate::lut::dfg::{bake_dfg_lut, DfgSettings};
use crate::lut::{no_progress, Lut};
use crate::microfacet::{Masking, Microfacet, Ndf};
use crate::Rgb;
use glam::{DVec2, DVec3};
use rayon::prelude::*;
use std::f64::consts::PI;

/// A lat-long image with its box-filtered mip chain.
#[derive(Clone, Debug)]
pub struct MipChain {
    pub levels: Vec<Texture>,
}

impl MipChain {
    /// The environment on a `2n × n` lat-long grid and its 2×2 box reductions.
    #[must_use]
    pub fn new(env: &Environment, n: usize) -> MipChain {
        let base = MappedEnv::bake(Mapping::LatLong, n, |d| env.lookup(d));
        let mut levels = base.faces;
        while levels.last().is_some_and(|t| t.height > 1) {
            let src = levels.last().expect("non-empty");
            let (w, h) = (src.width / 2, src.height / 2);
            let mut data = Vec::with_capacity(3 * w * h);
            for y in 0..h {
                for x in 0..w {
                    let c = (src.texel(2 * x, 2 * y)
                        + src.texel(2 * x + 1, 2 * y)
                        + src.texel(2 * x, 2 * y + 1)
                        + src.texel(2 * x + 1, 2 * y + 1))
                        * 0.25;
                    data.extend([c.x as f32, c.y as f32, c.z as f32]);
                }
            }
            levels.push(Texture {
                width: w,
                height: h,
                data,
            });
        }
        MipChain { levels }
    }

    /// Trilinear lookup at a fractional level.
    #[must_use]
    pub fn lookup(&self, d: DVec3, lod: f64) -> Rgb {
        let top = (self.levels.len() - 1) as f64;
        let lod = lod.clamp(0.0, top);
        let l0 = lod.floor() as usize;
        let l1 = (l0 + 1).min(self.levels.len() - 1);
        let f = lod - l0 as f64;
        let (_, s, t) = Mapping::LatLong.to_texel(d);
        let at = |l: usize| {
            let img = &self.levels[l];
            img.sample_texels(
                s * img.width as f64 - 0.5,
                t * img.height as f64 - 0.5,
                Wrap::RepeatX,
            )
        };
        if f == 0.0 {
            at(l0)
        } else {
            at(l0) * (1.0 - f) + at(l1) * f
        }
    }

    /// Solid angle of one texel of level 0 (mean over the sphere).
    fn texel_solid_angle(&self) -> f64 {
        let t = &self.levels[0];
        4.0 * PI / (t.width * t.height) as f64
    }
}

/// The tables of the split sum.
#[derive(Clone, Debug)]
pub struct Ibl {
    /// Prefiltered radiance at roughness `k/(K − 1)`, lat-long.
    pub prefiltered: Vec<MappedEnv>,
    pub irradiance: MappedEnv,
    /// `(ndf, table)`: A in channel 0, B in channel 1.
    pub dfg: Vec<(IblNdf, Lut)>,
}

/// The centred Hammersley set (no bias toward the lobe centre; see `lut::dfg`).
fn points(n: u32) -> Vec<DVec2> {
    let half = 0.5 / f64::from(n);
    (0..n)
        .map(|k| hammersley(k, n) + DVec2::splat(half))
        .collect()
}

impl Ibl {
    /// Bakes everything for `env`: the DFG tables of `ndfs`, the prefiltered levels, the
    /// irradiance map.
    pub fn bake(env: &Environment, ndfs: &[IblNdf], lut_size: usize, samples: u32) -> Result<Ibl> {
        let chain = MipChain::new(env, PREFILTER_WIDTH);
        let omega_p = chain.texel_solid_angle();
        let pts = points(samples);
        let mut prefiltered = Vec::with_capacity(PREFILTER_LEVELS);
        for k in 0..PREFILTER_LEVELS {
            let r = k as f64 / (PREFILTER_LEVELS - 1) as f64;
            let n = ((PREFILTER_WIDTH / 2) >> k).max(8);
            if k == 0 {
                prefiltered.push(MappedEnv::bake(Mapping::LatLong, n, |d| {
                    chain.lookup(d, 0.0)
                }));
                continue;
            }
            let mf = Microfacet::isotropic(Ndf::Ggx, r * r, Masking::SmithCorrelated);
            prefiltered.push(MappedEnv::bake(Mapping::LatLong, n, |rdir| {
                let (t, b) = orthonormal_basis(rdir);
                let (mut sum, mut wsum) = (Rgb::ZERO, 0.0);
                for &u in &pts {
                    // n = v = z: the visible normals of z are D(h) cos θh.
                    let h = mf.sample_wm(DVec3::Z, u);
                    let l = 2.0 * h.z * h - DVec3::Z;
                    if l.z <= 0.0 {
                        continue;
                    }
                    // pdf(l) = D(h) cos θh / (4 v·h) with v·h = cos θh: D/4.
                    let pdf = mf.d(h) / 4.0;
                    let omega_s = 1.0 / (f64::from(samples) * pdf.max(1e-300));
                    let lod = 0.5 * (omega_s / omega_p).log2() + 1.0;
                    let world = t * l.x + b * l.y + rdir * l.z;
                    sum += chain.lookup(world, lod) * l.z;
                    wsum += l.z;
                }
                if wsum > 0.0 {
                    sum / wsum
                } else {
                    Rgb::ZERO
                }
            }));
        }
        let irr_pts = points(4 * samples);
        let irradiance = MappedEnv::bake(Mapping::LatLong, 16, |n| {
            let (t, b) = orthonormal_basis(n);
            let mut sum = Rgb::ZERO;
            for &u in &irr_pts {
                let l = crate::geometry::cosine_hemisphere(u);
                let pdf = l.z / PI;
                let omega_s = 1.0 / (irr_pts.len() as f64 * pdf.max(1e-300));
                let lod = 0.5 * (omega_s / omega_p).log2() + 1.0;
                sum += chain.lookup(t * l.x + b * l.y + n * l.z, lod);
            }
            // E = ∫ L cos dω = π · mean(L) under cosine sampling.
            sum * (PI / irr_pts.len() as f64)
        });
        let dfg = ndfs
            .par_iter()
            .map(|&ndf| {
                let s = DfgSettings {
                    ndf: ndf.ndf(),
                    width: lut_size,
                    height: lut_size,
                    samples: 256,
                    multiscatter: false,
                };
                bake_dfg_lut(&s, &no_progress).map(|lut| (ndf, lut))
            })
            .collect::<Result<Vec<_>>>()?;
        Ok(Ibl {
            prefiltered,
            irradiance,
            dfg,
        })
    }

    /// Prefiltered radiance around `r_dir` at perceptual roughness `r`, linear between levels.
    #[must_use]
    pub fn prefiltered(&self, r_dir: DVec3, roughness: f64) -> Rgb {
        let x = roughness.clamp(0.0, 1.0) * (PREFILTER_LEVELS - 1) as f64;
        let k = (x.floor() as usize).min(PREFILTER_LEVELS - 2);
        let f = x - k as f64;
        self.prefiltered[k].lookup(r_dir) * (1.0 - f) + self.prefiltered[k + 1].lookup(r_dir) * f
    }

    /// `(A, B)` of the DFG table for `ndf`.
    #[must_use]
    pub fn dfg(&self, ndf: IblNdf, mu: f64, roughness: f64) -> (f64, f64) {
        let lut = &self
            .dfg
            .iter()
            .find(|(n, _)| *n == ndf)
            .expect("the plan bakes every table it uses")
            .1;
        (
            lut.sample_bilinear(mu, roughness, 0),
            lut.sample_bilinear(mu, roughness, 1),
        )
    }

    /// Irradiance `E(n)`.
    #[must_use]
    pub fn irradiance(&self, n: DVec3) -> Rgb {
        self.irradiance.lookup(n)
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn constant_environment_gives_its_radiance_and_pi_irradiance() {
        // A white furnace: L = 1 everywhere → P = 1 at every roughness, E = π.
        let sky = super::super::env::Sky {
            zenith: Rgb::ONE,
            horizon: Rgb::ONE,
            ground: Rgb::ONE,
            sun_intensity: 0.0,
            ..Default::default()
        };
        let env = Environment::Sky {
            sky,
            intensity: 1.0,
        };
        let ibl = Ibl::bake(&env, &[IblNdf::Ggx], 16, 64).unwrap();
        for r in [0.0, 0.3, 0.77, 1.0] {
            let p = ibl.prefiltered(DVec3::new(0.3, 0.5, -0.2).normalize(), r);
            assert!((p - Rgb::ONE).abs().max_element() < 1e-5, "r {r}: {p}");
        }
        let e = ibl.irradiance(DVec3::Y);
        assert!((e - Rgb::splat(PI)).abs().max_element() < 1e-4, "{e}");
        let (a, b) = ibl.dfg(IblNdf::Ggx, 1.0, 0.0);
        assert!((a + b - 1.0).abs() < 0.02, "{a} {b}");
    }
}
