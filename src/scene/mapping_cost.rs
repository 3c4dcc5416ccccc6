//! What each environment mapping costs in accuracy and time (the lecture's comparison of
//! cube, dual-paraboloid and sphere maps, measured).
//!
//! Each mapping is baked from an exact function of direction at the same texel budget (cube
//! `6 n²`, dual paraboloid `2 m²`, sphere map `s²`, with `m = n√3`, `s = n√6`), then looked up
//! (bilinear) in `samples` uniformly distributed directions and compared with the exact
//! function there. Two references: the procedural sky (detail only at the sun and the
//! horizon, so the error says where each mapping puts its texels), and [`pattern`], a
//! product of sines with the same detail in every direction (so the error is the
//! mapping's resolution where it is worst). Reported: mean and max absolute error (luminance-free: max over RGB),
//! the ratio of the largest to the smallest texel solid angle (the sampling non-uniformity
//! that causes the error) and nanoseconds per lookup.

use super::env::{MappedEnv, Mapping, Sky};
use crate::geometry::SplitMix64;
use glam::DVec3;
use serde::Serialize;
use std::f64::consts::PI;
use std::time::Instant;

/// One row of the table.
#[derive(Clone, Debug, Serialize)]
pub struct MappingRow {
    pub mapping: String,
    pub face_side: usize,
    pub texels: usize,
    pub mean_error: f64,
    pub max_error: f64,
    /// Error relative to the mean radiance of the test directions.
    pub mean_relative_error: f64,
    /// Largest / smallest texel solid angle over texels in use.
    pub solid_angle_ratio: f64,
    pub ns_per_lookup: f64,
}

fn uniform_direction(rng: &mut SplitMix64) -> DVec3 {
    let u = rng.next_2d();
    let z = 1.0 - 2.0 * u.x;
    let r = (1.0 - z * z).max(0.0).sqrt();
    let phi = 2.0 * PI * u.y;
    DVec3::new(r * phi.cos(), r * phi.sin(), z)
}

/// Solid angle of texel `(x, y)` of face `f` from its four corners (two spherical triangles,
/// Van Oosterom & Strackee).
fn texel_solid_angle(m: Mapping, face: usize, x: usize, y: usize, w: usize, h: usize) -> f64 {
    let c = |i: usize, j: usize| m.to_direction(face, i as f64 / w as f64, j as f64 / h as f64);
    let tri = |a: DVec3, b: DVec3, c: DVec3| {
        let num = a.dot(b.cross(c)).abs();
        let den = 1.0 + a.dot(b) + b.dot(c) + c.dot(a);
        2.0 * num.atan2(den)
    };
    let (a, b, cc, d) = (c(x, y), c(x + 1, y), c(x + 1, y + 1), c(x, y + 1));
    tri(a, b, cc) + tri(a, cc, d)
}

/// `0.5 + 0.5 sin(8x) sin(8y) sin(8z)` in every channel: equal detail in every direction.
#[must_use]
pub fn pattern(d: DVec3) -> crate::Rgb {
    crate::Rgb::splat(0.5 + 0.5 * (8.0 * d.x).sin() * (8.0 * d.y).sin() * (8.0 * d.z).sin())
}

/// The table against the sky for a cube face side `n` and `samples` test directions.
#[must_use]
pub fn compare(sky: &Sky, n: usize, samples: usize) -> Vec<MappingRow> {
    compare_with(&|d| sky.radiance(d), n, samples)
}

/// The table against any function of direction.
#[must_use]
pub fn compare_with(
    f: &(dyn Fn(DVec3) -> crate::Rgb + Sync),
    n: usize,
    samples: usize,
) -> Vec<MappingRow> {
    let sides = [
        (Mapping::Cube, n),
        (
            Mapping::DualParaboloid,
            ((n as f64) * 3f64.sqrt()).round() as usize,
        ),
        (
            Mapping::SphereMap,
            ((n as f64) * 6f64.sqrt()).round() as usize,
        ),
    ];
    let mut rng = SplitMix64::new(2024);
    let dirs: Vec<DVec3> = (0..samples).map(|_| uniform_direction(&mut rng)).collect();
    let exact: Vec<crate::Rgb> = dirs.iter().map(|&d| f(d)).collect();
    let mean_radiance = exact.iter().map(|c| c.max_element()).sum::<f64>() / samples as f64;
    sides
        .iter()
        .map(|&(m, side)| {
            let env = MappedEnv::bake(m, side, f);
            let t0 = Instant::now();
            let mut acc = 0.0;
            let looked: Vec<crate::Rgb> = dirs.iter().map(|&d| env.lookup(d)).collect();
            for c in &looked {
                acc += c.x;
            }
            let ns = t0.elapsed().as_secs_f64() * 1e9 / samples as f64;
            std::hint::black_box(acc);
            let errs: Vec<f64> = looked
                .iter()
                .zip(&exact)
                .map(|(a, b)| (*a - *b).abs().max_element())
                .collect();
            let mean = errs.iter().sum::<f64>() / samples as f64;
            let max = errs.iter().copied().fold(0.0, f64::max);
            let (w, h) = m.face_size(side);
            let (mut lo, mut hi) = (f64::INFINITY, 0.0f64);
            for face in 0..m.faces() {
                for y in 0..h {
                    for x in 0..w {
                        // Disk maps: only texels inside the disk hold directions.
                        let (px, py) = (
                            2.0 * (x as f64 + 0.5) / w as f64 - 1.0,
                            2.0 * (y as f64 + 0.5) / h as f64 - 1.0,
                        );
                        if m != Mapping::Cube && px * px + py * py > 1.0 {
                            continue;
                        }
                        let a = texel_solid_angle(m, face, x, y, w, h);
                        if a > 0.0 {
                            lo = lo.min(a);
                            hi = hi.max(a);
                        }
                    }
                }
            }
            MappingRow {
                mapping: m.name().into(),
                face_side: side,
                texels: m.faces() * w * h,
                mean_error: mean,
                max_error: max,
                mean_relative_error: mean / mean_radiance,
                solid_angle_ratio: hi / lo,
                ns_per_lookup: ns,
            }
        })
        .collect()
}

/// The table as Markdown.
#[must_use]
pub fn markdown(rows: &[MappingRow]) -> String {
    let mut s = String::from("| mapping | face side | texels | mean error | max error | mean / mean radiance | texel solid angle max/min | ns per lookup |\n|---|---|---|---|---|---|---|---|\n");
    for r in rows {
        s += &format!(
            "| {} | {} | {} | {:.2e} | {:.2e} | {:.2e} | {:.1} | {:.0} |\n",
            r.mapping,
            r.face_side,
            r.texels,
            r.mean_error,
            r.max_error,
            r.mean_relative_error,
            r.solid_angle_ratio,
            r.ns_per_lookup
        );
    }
    s
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn errors_shrink_with_resolution_and_sphere_map_is_least_uniform() {
        let sky = Sky::default();
        let coarse = compare(&sky, 16, 4000);
        let fine = compare(&sky, 64, 4000);
        for (c, f) in coarse.iter().zip(&fine) {
            assert!(
                f.mean_error < c.mean_error,
                "{}: {} → {}",
                c.mapping,
                c.mean_error,
                f.mean_error
            );
        }
        let ratio = |m: &str| {
            fine.iter()
                .find(|r| r.mapping == m)
                .unwrap()
                .solid_angle_ratio
        };
        // Cube: corner vs centre texels differ by 3√3 ≈ 5.2; a paraboloid by 4; a sphere map
        // diverges at its rim.
        assert!((ratio("cube") - 5.196).abs() < 0.3, "{}", ratio("cube"));
        assert!(ratio("sphere_map") > ratio("cube"));
    }
}
