//! The environment: radiance arriving from infinitely far away, as a function of direction.
//! The lecture's three environment mappings, each with its exact direction → texel map and
//! its inverse (so a map can be baked from any function of direction, and its distortion
//! measured against that function), a lat-long map for the prefiltered IBL levels, and the
//! procedural default sky.
//!
//! Image coordinates `(s, t) ∈ [0, 1]²`, `t` down (row 0 at `t = 0`); texel `i` of `N` has its
//! centre at `(i + 0.5)/N`. World axes: `+y` up.
//!
//! | mapping | direction `d` → `(face, s, t)` | inverse |
//! |---|---|---|
//! | cube (OpenGL) | major axis picks the face; `s = (sc/|ma| + 1)/2`, `t = (tc/|ma| + 1)/2` with the GL table (+X: sc = −z, tc = −y; −X: z, −y; +Y: x, z; −Y: x, −z; +Z: x, −y; −Z: −x, −y) | `d ∝` the face's axis plus `sc`, `tc` |
//! | dual paraboloid (Heidrich & Seidel 1998) | front (`z ≥ 0`): `(x, y)/(1 + z)`, back: `(x, y)/(1 − z)`; `s = (p + 1)/2`, `t = (1 − q)/2` | `d = (2p, 2q, ±(1 − p² − q²))/(1 + p² + q²)` |
//! | sphere map (OpenGL `GL_SPHERE_MAP`, ball seen from `+z`) | `m = 2√(x² + y² + (z + 1)²)`, `s = x/m + 1/2`, `t = 1/2 − y/m` | `n = (2s − 1, 1 − 2t, √(1 − r²))`, `d = 2 n_z n − (0, 0, 1)` |
//! | lat-long (internal) | `s = 1/2 + atan2(x, −z)/2π`, `t = acos(y)/π` | `d = (sin θ sin φ, cos θ, −sin θ cos φ)` |
//!
//! Filtering is bilinear inside one image (cube faces clamp at their edges: no filtering
//! across a seam, which `mapping_cost` measures along with everything else). Texels of the
//! dual-paraboloid and sphere-map images outside the unit disk hold the rim's value, so
//! bilinear taps near the rim stay on the map.

use super::texture::{Texture, Wrap};
use crate::Rgb;
use glam::DVec3;
use std::f64::consts::PI;

/// A way to store directions in images.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub enum Mapping {
    Cube,
    DualParaboloid,
    SphereMap,
    LatLong,
}

impl Mapping {
    /// The scene name.
    #[must_use]
    pub fn name(self) -> &'static str {
        match self {
            Mapping::Cube => "cube",
            Mapping::DualParaboloid => "dual_paraboloid",
            Mapping::SphereMap => "sphere_map",
            Mapping::LatLong => "lat_long",
        }
    }

    /// Images the mapping uses.
    #[must_use]
    pub fn faces(self) -> usize {
        match self {
            Mapping::Cube => 6,
            Mapping::DualParaboloid => 2,
            Mapping::SphereMap | Mapping::LatLong => 1,
        }
    }

    /// Exact direction → `(face, s, t)` of a unit direction.
    #[inline]
    #[must_use]
    pub fn to_texel(self, d: DVec3) -> (usize, f64, f64) {
        match self {
            Mapping::Cube => {
                let a = d.abs();
                let (face, sc, tc, ma) = if a.x >= a.y && a.x >= a.z {
                    if d.x > 0.0 {
                        (0, -d.z, -d.y, a.x)
                    } else {
                        (1, d.z, -d.y, a.x)
                    }
                } else if a.y >= a.z {
                    if d.y > 0.0 {
                        (2, d.x, d.z, a.y)
                    } else {
                        (3, d.x, -d.z, a.y)
                    }
                } else if d.z > 0.0 {
                    (4, d.x, -d.y, a.z)
                } else {
                    (5, -d.x, -d.y, a.z)
                };
                (face, 0.5 * (sc / ma + 1.0), 0.5 * (tc / ma + 1.0))
            }
            Mapping::DualParaboloid => {
                let (face, k) = if d.z >= 0.0 {
                    (0, 1.0 / (1.0 + d.z))
                } else {
                    (1, 1.0 / (1.0 - d.z))
                };
                (face, 0.5 * (d.x * k + 1.0), 0.5 * (1.0 - d.y * k))
            }
            Mapping::SphereMap => {
                let m = 2.0 * (d.x * d.x + d.y * d.y + (d.z + 1.0) * (d.z + 1.0)).sqrt();
                if m < 1e-300 {
                    // d = −z: every rim point; pick the rightmost.
                    return (0, 1.0, 0.5);
                }
                (0, d.x / m + 0.5, 0.5 - d.y / m)
            }
            Mapping::LatLong => (
                0,
                0.5 + d.x.atan2(-d.z) / (2.0 * PI),
                d.y.clamp(-1.0, 1.0).acos() / PI,
            ),
        }
    }

    /// Exact `(face, s, t)` → unit direction (points outside a disk map are pulled to its rim).
    #[must_use]
    pub fn to_direction(self, face: usize, s: f64, t: f64) -> DVec3 {
        match self {
            Mapping::Cube => {
                let (sc, tc) = (2.0 * s - 1.0, 2.0 * t - 1.0);
                let d = match face {
                    0 => DVec3::new(1.0, -tc, -sc),
                    1 => DVec3::new(-1.0, -tc, sc),
                    2 => DVec3::new(sc, 1.0, tc),
                    3 => DVec3::new(sc, -1.0, -tc),
                    4 => DVec3::new(sc, -tc, 1.0),
                    _ => DVec3::new(-sc, -tc, -1.0),
                };
                d.normalize()
            }
            Mapping::DualParaboloid => {
                let (mut p, mut q) = (2.0 * s - 1.0, 1.0 - 2.0 * t);
                let r2 = p * p + q * q;
                if r2 > 1.0 {
                    let r = r2.sqrt();
                    p /= r;
                    q /= r;
                }
                let r2 = (p * p + q * q).min(1.0);
                let z = (1.0 - r2) / (1.0 + r2);
                let d = DVec3::new(
                    2.0 * p / (1.0 + r2),
                    2.0 * q / (1.0 + r2),
                    if face == 0 { z } else { -z },
                );
                d.normalize()
            }
            Mapping::SphereMap => {
                let (mut nx, mut ny) = (2.0 * s - 1.0, 1.0 - 2.0 * t);
                let r2 = nx * nx + ny * ny;
                if r2 > 1.0 {
                    let r = r2.sqrt();
                    nx /= r;
                    ny /= r;
                }
                let nz = (1.0 - nx * nx - ny * ny).max(0.0).sqrt();
                DVec3::new(2.0 * nz * nx, 2.0 * nz * ny, 2.0 * nz * nz - 1.0).normalize()
            }
            Mapping::LatLong => {
                let phi = (s - 0.5) * 2.0 * PI;
                let theta = t * PI;
                let (st, ct) = theta.sin_cos();
                DVec3::new(st * phi.sin(), ct, -st * phi.cos())
            }
        }
    }

    /// `(width, height)` of each face for a side `n` (lat-long: `2n × n`).
    #[must_use]
    pub fn face_size(self, n: usize) -> (usize, usize) {
        match self {
            Mapping::LatLong => (2 * n, n),
            _ => (n, n),
        }
    }
}

/// The procedural default sky: ground below the horizon, a horizon-to-zenith gradient above
/// it, and a soft sun disc; `L(d)` is exact, so it is also the reference of `mapping_cost`.
///
/// | parameter | meaning |
/// |---|---|
/// | `zenith`, `horizon`, `ground` | RGB radiances; the sky is `horizon + (zenith − horizon)·√y` |
/// | `sun_direction`, `sun_intensity` | the sun adds `I exp(−(γ/γ0)²)`, γ the angle to the sun |
/// | `sun_size_deg` | γ0 |
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct Sky {
    pub zenith: Rgb,
    pub horizon: Rgb,
    pub ground: Rgb,
    pub sun: DVec3,
    pub sun_intensity: f64,
    pub sun_size: f64,
}

impl Default for Sky {
    fn default() -> Self {
        Sky {
            zenith: Rgb::new(0.25, 0.45, 0.9),
            horizon: Rgb::new(0.9, 0.85, 0.75),
            ground: Rgb::new(0.25, 0.22, 0.2),
            sun: DVec3::new(0.4, 0.6, 0.7).normalize(),
            sun_intensity: 20.0,
            sun_size: 5f64.to_radians(),
        }
    }
}

impl Sky {
    /// Radiance from direction `d` (unit).
    #[inline]
    #[must_use]
    pub fn radiance(&self, d: DVec3) -> Rgb {
        let y = d.y;
        let sky = self.horizon + (self.zenith - self.horizon) * y.max(0.0).sqrt();
        // Ground and sky meet over a band of 0.02 in y, so the horizon is not a hard edge.
        let w = ((y + 0.02) / 0.02).clamp(0.0, 1.0);
        let base = self.ground * (1.0 - w) + sky * w;
        let gamma = d.dot(self.sun).clamp(-1.0, 1.0).acos();
        let g = gamma / self.sun_size;
        base + Rgb::splat(self.sun_intensity * (-g * g).exp())
    }
}

/// An environment the renderer looks up.
#[derive(Clone, Debug, PartialEq)]
pub enum Environment {
    Sky { sky: Sky, intensity: f64 },
    Mapped(MappedEnv),
}

/// Images in one mapping.
#[derive(Clone, Debug, PartialEq)]
pub struct MappedEnv {
    pub mapping: Mapping,
    /// `mapping.faces()` images (cube order +X, −X, +Y, −Y, +Z, −Z; dual paraboloid front, back).
    pub faces: Vec<Texture>,
    pub intensity: f64,
}

impl MappedEnv {
    /// Bilinear lookup of the stored images in direction `d` (unit).
    #[inline]
    #[must_use]
    pub fn lookup(&self, d: DVec3) -> Rgb {
        let (face, s, t) = self.mapping.to_texel(d);
        let img = &self.faces[face];
        let wrap = if self.mapping == Mapping::LatLong {
            Wrap::RepeatX
        } else {
            Wrap::Clamp
        };
        self.intensity
            * img.sample_texels(
                s * img.width as f64 - 0.5,
                t * img.height as f64 - 0.5,
                wrap,
            )
    }

    /// Bakes `f(d)` into a mapping at side `n`: each texel holds `f` at its centre's direction.
    pub fn bake(mapping: Mapping, n: usize, f: impl Fn(DVec3) -> Rgb + Sync) -> MappedEnv {
        use rayon::prelude::*;
        let (w, h) = mapping.face_size(n);
        let faces = (0..mapping.faces())
            .map(|face| {
                let data: Vec<f32> = (0..h)
                    .into_par_iter()
                    .flat_map_iter(|y| {
                        let f = &f;
                        (0..w).flat_map(move |x| {
                            let d = mapping.to_direction(
                                face,
                                (x as f64 + 0.5) / w as f64,
                                (y as f64 + 0.5) / h as f64,
                            );
                            let c = f(d);
                            [c.x as f32, c.y as f32, c.z as f32]
                        })
                    })
                    .collect();
                Texture {
                    width: w,
                    height: h,
                    data,
                }
            })
            .collect();
        MappedEnv {
            mapping,
            faces,
            intensity: 1.0,
        }
    }
}

impl Environment {
    /// Radiance arriving from direction `d` (unit).
    #[inline]
    #[must_use]
    pub fn lookup(&self, d: DVec3) -> Rgb {
        match self {
            Environment::Sky { sky, intensity } => *intensity * sky.radiance(d),
            Environment::Mapped(m) => m.lookup(d),
        }
    }

    /// The mapping name (`sky` for the procedural one).
    #[must_use]
    pub fn name(&self) -> &'static str {
        match self {
            Environment::Sky { .. } => "sky",
            Environment::Mapped(m) => m.mapping.name(),
        }
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::geometry::SplitMix64;

    const ALL: [Mapping; 4] = [
        Mapping::Cube,
        Mapping::DualParaboloid,
        Mapping::SphereMap,
        Mapping::LatLong,
    ];

    #[test]
    fn direction_to_texel_and_back_is_exact() {
        let mut rng = SplitMix64::new(7);
        for m in ALL {
            for _ in 0..20_000 {
                let u = rng.next_2d();
                let z = 1.0 - 2.0 * u.x;
                let r = (1.0 - z * z).sqrt();
                let d = DVec3::new(r * (2.0 * PI * u.y).cos(), r * (2.0 * PI * u.y).sin(), z);
                // The sphere map is singular at −z: 1 − z = 1e-6 still round-trips to 1e-5.
                if m == Mapping::SphereMap && d.z < -1.0 + 1e-6 {
                    continue;
                }
                let (f, s, t) = m.to_texel(d);
                assert!(
                    (0.0..=1.0).contains(&s) && (0.0..=1.0).contains(&t),
                    "{m:?} {d} → {s} {t}"
                );
                let back = m.to_direction(f, s, t);
                let tol = if m == Mapping::SphereMap { 1e-5 } else { 1e-12 };
                assert!(
                    (back - d).length() < tol,
                    "{m:?}: {d} → ({f}, {s}, {t}) → {back}"
                );
            }
        }
    }

    #[test]
    fn known_texels() {
        // Cube +Z face centre, sphere-map centre = +z, rim = −z; paraboloid front centre = +z.
        assert_eq!(Mapping::Cube.to_texel(DVec3::Z), (4, 0.5, 0.5));
        assert_eq!(Mapping::Cube.to_texel(-DVec3::Y), (3, 0.5, 0.5));
        assert_eq!(Mapping::SphereMap.to_texel(DVec3::Z), (0, 0.5, 0.5));
        assert!((Mapping::SphereMap.to_direction(0, 1.0, 0.5) + DVec3::Z).length() < 1e-12);
        assert_eq!(Mapping::DualParaboloid.to_texel(DVec3::Z), (0, 0.5, 0.5));
        // +x sits on the rim of the front paraboloid, on the right.
        assert_eq!(Mapping::DualParaboloid.to_texel(DVec3::X), (0, 1.0, 0.5));
        // Up (+y) is at the top of a sphere map (t = 0 side).
        assert!(
            Mapping::SphereMap
                .to_texel(DVec3::new(0.0, 1.0, 1.0).normalize())
                .2
                < 0.5
        );
    }

    #[test]
    fn baked_maps_return_the_function_at_texel_centres() {
        let sky = Sky::default();
        for m in [
            Mapping::Cube,
            Mapping::DualParaboloid,
            Mapping::SphereMap,
            Mapping::LatLong,
        ] {
            let env = MappedEnv::bake(m, 16, |d| sky.radiance(d));
            let (w, h) = m.face_size(16);
            let d = m.to_direction(0, 3.5 / w as f64, 5.5 / h as f64);
            let got = env.lookup(d);
            let want = sky.radiance(d);
            assert!(
                (got - want).abs().max_element() < 1e-5,
                "{m:?}: {got} vs {want}"
            );
        }
    }
}
