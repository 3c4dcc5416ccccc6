//! The shapes a scene places: sphere, quad (parallelogram) and triangle mesh, each with
//! UVs and the UV derivatives `∂p/∂u`, `∂p/∂v` the tangent frame is built from.
//!
//! | shape | parametrization | `∂p/∂u`, `∂p/∂v` |
//! |---|---|---|
//! | sphere | `p = c + r (sin θ sin φ, cos θ, sin θ cos φ)`, `u = 1/2 + φ/2π`, `v = 1 − θ/π` | `2π r sin θ (cos φ, 0, −sin φ)`, `π r (−cos θ sin φ, sin θ, −cos θ cos φ)` |
//! | quad | `p = c + s a + t b`, `uv = ((s+1)/2, (t+1)/2)·scale` | `2a/scale`, `2b/scale` |
//! | mesh | barycentric interpolation of vertex normals and uvs | from each triangle's uv deltas |
//!
//! Intersections return the nearest `t > t_min`; a ray starting inside a closed shape finds
//! its far side (what refraction needs).

use super::mesh::Mesh;
use glam::{DVec2, DVec3};
use std::f64::consts::PI;
use std::sync::Arc;

/// What a ray hit.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct Hit {
    pub t: f64,
    pub p: DVec3,
    /// Geometric normal, outward (not flipped toward the ray).
    pub ng: DVec3,
    /// Shading normal (interpolated for meshes), outward.
    pub n: DVec3,
    pub uv: DVec2,
    pub dpdu: DVec3,
    pub dpdv: DVec3,
}

/// A shape.
#[derive(Clone, Debug)]
pub enum Shape {
    Sphere {
        center: DVec3,
        radius: f64,
    },
    Quad {
        center: DVec3,
        a: DVec3,
        b: DVec3,
        normal: DVec3,
        uv_scale: f64,
    },
    Mesh(Arc<Mesh>),
}

/// Rays start this far (relative to the scene scale of 1) past their origin surface.
pub const EPSILON: f64 = 1e-7;

impl Shape {
    /// The nearest hit with `t > t_min`.
    #[inline]
    #[must_use]
    pub fn intersect(&self, o: DVec3, d: DVec3, t_min: f64) -> Option<Hit> {
        match self {
            Shape::Sphere { center, radius } => sphere(*center, *radius, o, d, t_min),
            Shape::Quad {
                center,
                a,
                b,
                normal,
                uv_scale,
            } => quad(*center, *a, *b, *normal, *uv_scale, o, d, t_min),
            Shape::Mesh(m) => m.intersect(o, d, t_min),
        }
    }
}

#[inline]
fn sphere(c: DVec3, r: f64, o: DVec3, d: DVec3, t_min: f64) -> Option<Hit> {
    // |o + t d − c|² = r² with |d| = 1: t = −b ± √(b² − (|oc|² − r²)).
    let oc = o - c;
    let b = oc.dot(d);
    let cc = oc.length_squared() - r * r;
    let disc = b * b - cc;
    if disc < 0.0 {
        return None;
    }
    let sq = disc.sqrt();
    // The nearer root by the stable form (no cancellation when b ≫ r).
    let q = if b > 0.0 { -b - sq } else { -b + sq };
    let (t0, t1) = if b > 0.0 { (q, cc / q) } else { (cc / q, q) };
    let (t0, t1) = if t0 <= t1 { (t0, t1) } else { (t1, t0) };
    let t = if t0 > t_min {
        t0
    } else if t1 > t_min {
        t1
    } else {
        return None;
    };
    let p = o + t * d;
    let n = ((p - c) / r).normalize();
    let theta = n.y.clamp(-1.0, 1.0).acos();
    let phi = n.x.atan2(n.z);
    let (sin_t, cos_t) = theta.sin_cos();
    let (sin_p, cos_p) = phi.sin_cos();
    Some(Hit {
        t,
        p,
        ng: n,
        n,
        uv: DVec2::new(0.5 + phi / (2.0 * PI), 1.0 - theta / PI),
        dpdu: 2.0 * PI * r * sin_t * DVec3::new(cos_p, 0.0, -sin_p),
        dpdv: PI * r * DVec3::new(-cos_t * sin_p, sin_t, -cos_t * cos_p),
    })
}

#[allow(clippy::too_many_arguments)]
#[inline]
fn quad(
    c: DVec3,
    a: DVec3,
    b: DVec3,
    n: DVec3,
    scale: f64,
    o: DVec3,
    d: DVec3,
    t_min: f64,
) -> Option<Hit> {
    let denom = d.dot(n);
    if denom.abs() < 1e-14 {
        return None;
    }
    let t = (c - o).dot(n) / denom;
    if t <= t_min {
        return None;
    }
    let p = o + t * d;
    let q = p - c;
    // Coordinates in the (a, b) basis, exact for a parallelogram (a, b need not be orthogonal).
    let (aa, ab, bb) = (a.dot(a), a.dot(b), b.dot(b));
    let (qa, qb) = (q.dot(a), q.dot(b));
    let det = aa * bb - ab * ab;
    let s = (qa * bb - qb * ab) / det;
    let tt = (qb * aa - qa * ab) / det;
    if s.abs() > 1.0 || tt.abs() > 1.0 {
        return None;
    }
    Some(Hit {
        t,
        p,
        ng: n,
        n,
        uv: DVec2::new((s + 1.0) * 0.5 * scale, (tt + 1.0) * 0.5 * scale),
        dpdu: 2.0 * a / scale,
        dpdv: 2.0 * b / scale,
    })
}

/// A quad from its centre and half-extent axes, or `None` when they are parallel.
#[must_use]
pub fn new_quad(center: DVec3, a: DVec3, b: DVec3, uv_scale: f64) -> Option<Shape> {
    let normal = a.cross(b).try_normalize()?;
    Some(Shape::Quad {
        center,
        a,
        b,
        normal,
        uv_scale,
    })
}
