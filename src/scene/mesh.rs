//! Triangle meshes from Wavefront OBJ files, with a bounding-volume hierarchy for the
//! primary and refracted rays.
//!
//! The reader takes `v x y z`, `vt u v`, `vn x y z` and `f` with `i`, `i/t`, `i//n` or
//! `i/t/n` corners (1-based, negative = relative to the end), fan-triangulating polygons;
//! `o`, `g`, `s`, `usemtl`, `mtllib` and comments are ignored. A face without `vn` uses its
//! geometric normal, one without `vt` gets uv 0 (no tangent frame). Errors name the line.
//! A hand-written reader (about 100 lines) rather than `tobj`: it gives the crate's one-line
//! errors with the line number and needs no dependency for a format this small.
//!
//! BVH: median split on the longest axis of the centroid bounds, leaves of ≤ 4 triangles;
//! traversal with a stack, nearer child first. Triangles: Möller–Trumbore.

use super::shape::Hit;
use crate::error::{Error, Result};
use glam::{DVec2, DVec3};
use std::path::Path;

/// One triangle with its corner attributes.
#[derive(Clone, Copy, Debug)]
pub struct Triangle {
    pub p: [DVec3; 3],
    pub n: [DVec3; 3],
    pub uv: [DVec2; 3],
}

#[derive(Clone, Copy, Debug)]
struct Node {
    lo: DVec3,
    hi: DVec3,
    /// Leaf: first triangle and count; inner: index of the right child (left = next node).
    start: u32,
    count: u32,
}

/// A triangle mesh with its BVH.
#[derive(Clone, Debug)]
pub struct Mesh {
    pub triangles: Vec<Triangle>,
    nodes: Vec<Node>,
}

fn parse_floats<const N: usize>(path: &Path, line: usize, words: &[&str]) -> Result<[f64; N]> {
    let bad = |m: String| Error::Format {
        path: path.to_path_buf(),
        location: format!("line {line}"),
        message: m,
    };
    if words.len() < N {
        return Err(bad(format!("expected {N} numbers, got {}", words.len())));
    }
    let mut out = [0.0; N];
    for (o, w) in out.iter_mut().zip(words) {
        *o = w
            .parse::<f64>()
            .ok()
            .filter(|x| x.is_finite())
            .ok_or_else(|| bad(format!("'{w}' is not a finite number")))?;
    }
    Ok(out)
}

impl Mesh {
    /// Reads an OBJ file, placed by `scale` then `translate`.
    pub fn read_obj(path: &Path, scale: f64, translate: DVec3) -> Result<Mesh> {
        let text = std::fs::read_to_string(path).map_err(|e| Error::io(path, e))?;
        Self::parse_obj(path, &text, scale, translate)
    }

    /// [`Mesh::read_obj`] on text.
    pub fn parse_obj(path: &Path, text: &str, scale: f64, translate: DVec3) -> Result<Mesh> {
        let (mut v, mut vt, mut vn) = (Vec::new(), Vec::new(), Vec::new());
        let mut tris = Vec::new();
        for (k, raw) in text.lines().enumerate() {
            let line = k + 1;
            let bad = |m: String| Error::Format {
                path: path.to_path_buf(),
                location: format!("line {line}"),
                message: m,
            };
            let words: Vec<&str> = raw
                .split('#')
                .next()
                .unwrap_or("")
                .split_whitespace()
                .collect();
            let Some((&head, rest)) = words.split_first() else {
                continue;
            };
            match head {
                "v" => v.push(
                    DVec3::from_array(parse_floats::<3>(path, line, rest)?) * scale + translate,
                ),
                "vt" => {
                    let [u, w] = parse_floats::<2>(path, line, rest)?;
                    vt.push(DVec2::new(u, w));
                }
                "vn" => {
                    let n = DVec3::from_array(parse_floats::<3>(path, line, rest)?);
                    vn.push(n.try_normalize().ok_or_else(|| bad("zero normal".into()))?);
                }
                "f" => {
                    if rest.len() < 3 {
                        return Err(bad(format!(
                            "a face needs at least 3 corners, got {}",
                            rest.len()
                        )));
                    }
                    let index = |s: &str, len: usize, what: &str| -> Result<Option<usize>> {
                        if s.is_empty() {
                            return Ok(None);
                        }
                        let i: i64 = s
                            .parse()
                            .map_err(|_| bad(format!("'{s}' is not a {what} index")))?;
                        let j = if i > 0 { i - 1 } else { len as i64 + i };
                        if i == 0 || j < 0 || j >= len as i64 {
                            return Err(bad(format!(
                                "{what} index {i} is out of range (the file has {len} so far)"
                            )));
                        }
                        Ok(Some(j as usize))
                    };
                    let mut corners = Vec::with_capacity(rest.len());
                    for c in rest {
                        let mut parts = c.split('/');
                        let pi = index(parts.next().unwrap_or(""), v.len(), "vertex")?
                            .ok_or_else(|| bad(format!("corner '{c}' has no vertex index")))?;
                        let ti = index(parts.next().unwrap_or(""), vt.len(), "texture")?;
                        let ni = index(parts.next().unwrap_or(""), vn.len(), "normal")?;
                        corners.push((pi, ti, ni));
                    }
                    for j in 1..corners.len() - 1 {
                        let c = [corners[0], corners[j], corners[j + 1]];
                        let p = c.map(|(pi, _, _)| v[pi]);
                        let Some(ng) = (p[1] - p[0]).cross(p[2] - p[0]).try_normalize() else {
                            continue;
                        };
                        tris.push(Triangle {
                            p,
                            n: c.map(|(_, _, ni)| ni.map_or(ng, |i| vn[i])),
                            uv: c.map(|(_, ti, _)| ti.map_or(DVec2::ZERO, |i| vt[i])),
                        });
                    }
                }
                _ => {}
            }
        }
        if tris.is_empty() {
            return Err(Error::Format {
                path: path.to_path_buf(),
                location: "file".into(),
                message: "no faces (expected 'f' lines)".into(),
            });
        }
        Ok(Mesh::new(tris))
    }

    /// Builds the BVH over triangles.
    #[must_use]
    pub fn new(mut triangles: Vec<Triangle>) -> Mesh {
        let mut nodes = Vec::with_capacity(2 * triangles.len() / 4 + 1);
        let n = triangles.len();
        build(&mut triangles, 0, n, &mut nodes);
        Mesh { triangles, nodes }
    }

    /// The nearest hit with `t > t_min`.
    #[must_use]
    pub fn intersect(&self, o: DVec3, d: DVec3, t_min: f64) -> Option<Hit> {
        let inv = d.recip();
        let mut best: Option<(f64, usize, f64, f64)> = None;
        let mut t_max = f64::INFINITY;
        let mut stack = [0u32; 64];
        let mut top = 1;
        while top > 0 {
            top -= 1;
            let i = stack[top] as usize;
            let node = &self.nodes[i];
            if !slab(node.lo, node.hi, o, inv, t_min, t_max) {
                continue;
            }
            if node.count > 0 {
                for k in node.start as usize..(node.start + node.count) as usize {
                    if let Some((t, b1, b2)) = triangle(&self.triangles[k], o, d) {
                        if t > t_min && t < t_max {
                            t_max = t;
                            best = Some((t, k, b1, b2));
                        }
                    }
                }
            } else if top + 2 <= stack.len() {
                stack[top] = node.start;
                stack[top + 1] = (i + 1) as u32;
                top += 2;
            }
        }
        let (t, k, b1, b2) = best?;
        let tri = &self.triangles[k];
        let b0 = 1.0 - b1 - b2;
        let e1 = tri.p[1] - tri.p[0];
        let e2 = tri.p[2] - tri.p[0];
        let ng = e1.cross(e2).normalize();
        let n = (b0 * tri.n[0] + b1 * tri.n[1] + b2 * tri.n[2])
            .try_normalize()
            .unwrap_or(ng);
        // ∂p/∂u, ∂p/∂v from the uv deltas: [e1 e2] = [∂p/∂u ∂p/∂v] [Δuv1 Δuv2].
        let (d1, d2) = (tri.uv[1] - tri.uv[0], tri.uv[2] - tri.uv[0]);
        let det = d1.x * d2.y - d1.y * d2.x;
        let (dpdu, dpdv) = if det.abs() > 1e-20 {
            ((d2.y * e1 - d1.y * e2) / det, (d1.x * e2 - d2.x * e1) / det)
        } else {
            (DVec3::ZERO, DVec3::ZERO)
        };
        Some(Hit {
            t,
            p: o + t * d,
            ng,
            n,
            uv: b0 * tri.uv[0] + b1 * tri.uv[1] + b2 * tri.uv[2],
            dpdu,
            dpdv,
        })
    }
}

fn build(tris: &mut [Triangle], start: usize, end: usize, nodes: &mut Vec<Node>) -> usize {
    let (mut lo, mut hi) = (DVec3::splat(f64::INFINITY), DVec3::splat(f64::NEG_INFINITY));
    let (mut clo, mut chi) = (lo, hi);
    for t in &tris[start..end] {
        for p in t.p {
            lo = lo.min(p);
            hi = hi.max(p);
        }
        let c = (t.p[0] + t.p[1] + t.p[2]) / 3.0;
        clo = clo.min(c);
        chi = chi.max(c);
    }
    let me = nodes.len();
    nodes.push(Node {
        lo,
        hi,
        start: start as u32,
        count: (end - start) as u32,
    });
    if end - start <= 4 {
        return me;
    }
    let ext = chi - clo;
    let axis = if ext.x >= ext.y && ext.x >= ext.z {
        0
    } else if ext.y >= ext.z {
        1
    } else {
        2
    };
    let mid = (start + end) / 2;
    tris[start..end].select_nth_unstable_by(mid - start, |a, b| {
        let ca = (a.p[0] + a.p[1] + a.p[2])[axis];
        let cb = (b.p[0] + b.p[1] + b.p[2])[axis];
        ca.total_cmp(&cb)
    });
    build(tris, start, mid, nodes);
    let right = build(tris, mid, end, nodes);
    nodes[me].start = right as u32;
    nodes[me].count = 0;
    me
}

#[inline]
fn slab(lo: DVec3, hi: DVec3, o: DVec3, inv: DVec3, t_min: f64, t_max: f64) -> bool {
    let t0 = (lo - o) * inv;
    let t1 = (hi - o) * inv;
    let near = t0.min(t1).max_element().max(t_min);
    let far = t0.max(t1).min_element().min(t_max);
    near <= far
}

/// Möller–Trumbore: `(t, b1, b2)`.
#[inline]
fn triangle(tri: &Triangle, o: DVec3, d: DVec3) -> Option<(f64, f64, f64)> {
    let e1 = tri.p[1] - tri.p[0];
    let e2 = tri.p[2] - tri.p[0];
    let pv = d.cross(e2);
    let det = e1.dot(pv);
    if det.abs() < 1e-14 {
        return None;
    }
    let inv = 1.0 / det;
    let tv = o - tri.p[0];
    let b1 = tv.dot(pv) * inv;
    if !(0.0..=1.0).contains(&b1) {
        return None;
    }
    let qv = tv.cross(e1);
    let b2 = d.dot(qv) * inv;
    if b2 < 0.0 || b1 + b2 > 1.0 {
        return None;
    }
    Some((e2.dot(qv) * inv, b1, b2))
}

#[cfg(test)]
mod tests {
    use super::*;

    const QUAD: &str = "v -1 -1 0\nv 1 -1 0\nv 1 1 0\nv -1 1 0\nvt 0 0\nvt 1 0\nvt 1 1\nvt 0 1\nvn 0 0 1\nf 1/1/1 2/2/1 3/3/1 4/4/1\n";

    #[test]
    fn quad_hits_with_uv_and_derivatives() {
        let m = Mesh::parse_obj(Path::new("q.obj"), QUAD, 1.0, DVec3::ZERO).unwrap();
        assert_eq!(m.triangles.len(), 2);
        let h = m
            .intersect(DVec3::new(0.5, -0.5, 3.0), -DVec3::Z, 0.0)
            .unwrap();
        assert!((h.t - 3.0).abs() < 1e-12);
        assert!((h.uv - DVec2::new(0.75, 0.25)).length() < 1e-12, "{}", h.uv);
        assert!((h.dpdu - DVec3::new(2.0, 0.0, 0.0)).length() < 1e-12);
        assert!((h.dpdv - DVec3::new(0.0, 2.0, 0.0)).length() < 1e-12);
        assert!(m
            .intersect(DVec3::new(1.5, 0.0, 3.0), -DVec3::Z, 0.0)
            .is_none());
    }

    #[test]
    fn bvh_finds_the_nearest_of_many() {
        // 200 stacked quads: the nearest must win whatever the BVH order.
        let mut text = String::new();
        for k in 0..200 {
            let z = f64::from(k) * 0.01;
            text += &format!("v -1 -1 {z}\nv 1 -1 {z}\nv 1 1 {z}\nf -3 -2 -1\n");
        }
        let m = Mesh::parse_obj(Path::new("s.obj"), &text, 1.0, DVec3::ZERO).unwrap();
        let h = m
            .intersect(DVec3::new(0.5, -0.5, 10.0), -DVec3::Z, 0.0)
            .unwrap();
        assert!((h.p.z - 1.99).abs() < 1e-9, "{}", h.p);
    }

    #[test]
    fn bad_files_name_the_line() {
        for (text, want) in [
            ("v 0 0 0\nv 1 0 0\nf 1 2 3\n", "line 3"),
            ("v 0 0 x\n", "line 1"),
            ("v 0 0 0\nv 1 0 0\nv 0 1 0\nf 1 2\n", "line 4"),
            ("# nothing\n", "no faces"),
        ] {
            let e = Mesh::parse_obj(Path::new("bad.obj"), text, 1.0, DVec3::ZERO)
                .unwrap_err()
                .to_string();
            assert!(e.contains("bad.obj") && e.contains(want), "{e}");
        }
    }
}
