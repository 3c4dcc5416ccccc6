//! The CPU renderer: primary rays per pixel, rayon over 16 × 16 tiles, f32 linear radiance.
//!
//! - **Forward**: objects in scene order; every fragment that passes the depth test is
//!   shaded at once (a later, nearer object shades the pixel again: overdraw costs lights ×
//!   fragments, as in a rasterizer drawing in submission order).
//! - **Deferred**: the same geometry pass writes the fragment's [`Surface`] into a G-buffer
//!   of f32 planes (depth, position, normal, tangent, view, uv, base colour, object), then a
//!   lighting pass shades each covered pixel once. The G-buffer is allocated per 16 × 16
//!   tile (as a tile-based GPU keeps it on chip), so memory stays at about 19 KB per worker
//!   whatever the image size.
//!
//! Both shade the same f32 [`Surface`] record with the same [`Renderer::shade`], so they give
//! the same image (bit for bit; tests hold it to 1e-5). Only what the [`Plan`] enables runs:
//! no environment lookups without an environment effect, no tangent frame without a map or
//! an anisotropic model, no G-buffer in forward mode.

use super::env::Environment;
use super::ibl::Ibl;
use super::material::{named_param, split_sum_inputs, SplitSumInputs};
use super::output::Image;
use super::plan::{FresnelMode, IblNdf, ObjectPlan, Plan};
use super::schema::{EnvSpec, Pipeline};
use super::shape::{Hit, Shape, EPSILON};
use super::texture::{ColourSpace, Texture, Wrap};
use super::Scene;
use crate::error::Result;
use crate::fresnel;
use crate::geometry::{orthonormal_basis, reflect, refract};
use crate::{Brdf, Rgb};
use glam::{DVec2, DVec3};
use rayon::prelude::*;
use std::sync::atomic::{AtomicU64, Ordering};

/// Tile side in pixels.
pub const TILE: usize = 16;

/// What the shading stage reads: one G-buffer texel (f32, as a GPU stores it).
#[derive(Clone, Copy, Debug, Default, PartialEq)]
pub struct Surface {
    pub p: [f32; 3],
    /// Shading normal after normal/bump mapping, facing the viewer's side.
    pub n: [f32; 3],
    /// Tangent (orthogonal to `n`): the BRDF's `x` axis.
    pub t: [f32; 3],
    /// Toward the viewer.
    pub wo: [f32; 3],
    pub uv: [f32; 2],
    /// Base-colour texture value (1 without one).
    pub base: [f32; 3],
    pub object: u32,
}

fn f3(v: DVec3) -> [f32; 3] {
    [v.x as f32, v.y as f32, v.z as f32]
}
fn d3(v: [f32; 3]) -> DVec3 {
    DVec3::new(f64::from(v[0]), f64::from(v[1]), f64::from(v[2]))
}

/// Per-object data the shading needs, decoded once.
struct ObjectAssets {
    brdf: Box<dyn Brdf>,
    kd: Rgb,
    ks: Rgb,
    anisotropic: bool,
    base_color: Option<Texture>,
    normal_map: Option<Texture>,
    height_map: Option<Texture>,
    split_sum: Option<(IblNdf, SplitSumInputs)>,
}

/// A scene with everything its plan needs decoded and baked.
pub struct Renderer {
    pub scene: Scene,
    objects: Vec<ObjectAssets>,
    env: Option<Environment>,
    ibl: Option<Ibl>,
}

/// Counters of one render.
#[derive(Clone, Copy, Debug, Default, PartialEq, serde::Serialize)]
pub struct RenderStats {
    /// Fragments that passed the depth test (each one shaded in forward mode).
    pub fragments: u64,
    /// Pixels covered by an object (each shaded once in deferred mode).
    pub covered: u64,
    pub seconds: f64,
}

/// Loads the environment of a scene (textures decoded: PNG as sRGB, EXR linear).
pub fn load_environment(scene: &Scene) -> Result<Option<Environment>> {
    use super::env::{MappedEnv, Mapping, Sky};
    let Some(spec) = &scene.spec.environment else {
        return Ok(None);
    };
    let file = &scene.file;
    let load = |i: usize, path: &str| {
        Texture::load(&scene.env_files[i], ColourSpace::Srgb)
            .map_err(|e| super::schema::at(file, path, e.to_string()))
    };
    let v = DVec3::from_array;
    Ok(Some(match spec {
        EnvSpec::Sky {
            zenith,
            horizon,
            ground,
            sun_direction,
            sun_intensity,
            sun_size_deg,
            intensity,
        } => Environment::Sky {
            sky: Sky {
                zenith: v(*zenith),
                horizon: v(*horizon),
                ground: v(*ground),
                sun: v(*sun_direction).try_normalize().ok_or_else(|| {
                    super::schema::at(file, "environment.sun_direction", "is zero")
                })?,
                sun_intensity: *sun_intensity,
                sun_size: sun_size_deg.to_radians().max(1e-6),
            },
            intensity: *intensity,
        },
        EnvSpec::Cube { intensity, .. } => {
            let names = ["px", "nx", "py", "ny", "pz", "nz"];
            let faces = (0..6)
                .map(|i| load(i, &format!("environment.{}", names[i])))
                .collect::<Result<Vec<_>>>()?;
            let n = faces[0].width;
            for (i, f) in faces.iter().enumerate() {
                if f.width != n || f.height != n {
                    return Err(super::schema::at(
                        file,
                        &format!("environment.{}", names[i]),
                        format!(
                            "is {}×{}, expected square faces of one size ({n}×{n})",
                            f.width, f.height
                        ),
                    ));
                }
            }
            Environment::Mapped(MappedEnv {
                mapping: Mapping::Cube,
                faces,
                intensity: *intensity,
            })
        }
        EnvSpec::DualParaboloid { intensity, .. } => Environment::Mapped(MappedEnv {
            mapping: Mapping::DualParaboloid,
            faces: vec![load(0, "environment.front")?, load(1, "environment.back")?],
            intensity: *intensity,
        }),
        EnvSpec::SphereMap { intensity, .. } => Environment::Mapped(MappedEnv {
            mapping: Mapping::SphereMap,
            faces: vec![load(0, "environment.image")?],
            intensity: *intensity,
        }),
    }))
}

impl Renderer {
    /// Decodes the textures and bakes the tables the plan lists, and nothing else.
    pub fn new(scene: Scene) -> Result<Renderer> {
        let plan = &scene.plan;
        let file = scene.file.clone();
        let mut objects = Vec::with_capacity(scene.objects.len());
        for (i, (o, op)) in scene.objects.iter().zip(&plan.objects).enumerate() {
            let m = &o.material;
            let tex = |p: &Option<std::path::PathBuf>,
                       on: bool,
                       field: &str,
                       space|
             -> Result<Option<Texture>> {
                match (p, on) {
                    (Some(p), true) => Texture::load(p, space).map(Some).map_err(|e| {
                        super::schema::at(
                            &file,
                            &format!("objects[{i}].material.{field}"),
                            e.to_string(),
                        )
                    }),
                    _ => Ok(None),
                }
            };
            let split_sum = op
                .ibl
                .and_then(|ndf| split_sum_inputs(m.brdf.as_ref()).map(|s| (ndf, s)));
            objects.push(ObjectAssets {
                brdf: m.brdf.clone(),
                kd: named_param(m.brdf.as_ref(), "kd").unwrap_or(Rgb::ZERO),
                ks: named_param(m.brdf.as_ref(), "ks").unwrap_or(Rgb::ZERO),
                anisotropic: !m.brdf.info().isotropic,
                base_color: tex(
                    &m.base_color,
                    op.base_color,
                    "base_color",
                    ColourSpace::Srgb,
                )?,
                normal_map: tex(
                    &m.normal_map,
                    op.normal_map,
                    "normal_map",
                    ColourSpace::Linear,
                )?,
                height_map: tex(
                    &m.height_map,
                    op.bump.is_some(),
                    "height_map",
                    ColourSpace::Linear,
                )?,
                split_sum,
            });
        }
        let any_env = plan.objects.iter().any(ObjectPlan::needs_environment);
        // The environment is decoded when an effect or the background looks it up.
        let env = load_environment(&scene)?;
        let ibl = match (&env, ibl_settings(plan)) {
            (Some(env), Some((samples, size))) if any_env => {
                let mut ndfs = Vec::new();
                for o in &plan.objects {
                    if let Some(n) = o.ibl {
                        if !ndfs.contains(&n) {
                            ndfs.push(n);
                        }
                    }
                }
                Some(Ibl::bake(env, &ndfs, size, samples)?)
            }
            _ => None,
        };
        Ok(Renderer {
            scene,
            objects,
            env,
            ibl,
        })
    }

    /// The plan being rendered.
    #[must_use]
    pub fn plan(&self) -> &Plan {
        &self.scene.plan
    }

    /// The loaded environment, if any.
    #[must_use]
    pub fn environment(&self) -> Option<&Environment> {
        self.env.as_ref()
    }

    /// The baked IBL tables, if any.
    #[must_use]
    pub fn ibl(&self) -> Option<&Ibl> {
        self.ibl.as_ref()
    }

    /// The surface record of a hit on object `k` seen along `d`.
    #[inline]
    #[must_use]
    pub fn surface(&self, k: usize, hit: &Hit, d: DVec3) -> Surface {
        let plan = &self.scene.plan.objects[k];
        let a = &self.objects[k];
        let wo = -d;
        // Two-sided: a quad seen from behind shows its back with the normal flipped.
        let mut n = if hit.ng.dot(wo) < 0.0 { -hit.n } else { hit.n };
        let mut base = [1.0f32; 3];
        if let Some(tex) = &a.base_color {
            base = f3(tex.sample(hit.uv.x, hit.uv.y, Wrap::Repeat));
        }
        let t = if plan.needs_tangent_frame() || a.anisotropic {
            // Tangent frame from the UV derivatives; B follows ∂p/∂v (handedness kept).
            let (t0, b0) = tangent_frame(n, hit.dpdu, hit.dpdv);
            if let Some(tex) = &a.normal_map {
                let c = tex.sample(hit.uv.x, hit.uv.y, Wrap::Repeat);
                let m = (2.0 * c - Rgb::ONE).try_normalize().unwrap_or(DVec3::Z);
                n = (t0 * m.x + b0 * m.y + n * m.z).normalize();
            }
            if let (Some(tex), Some(s)) = (&a.height_map, plan.bump) {
                let m = bump_normal(tex, hit.uv, s);
                n = (t0 * m.x + b0 * m.y + n * m.z).normalize();
            }
            (t0 - n * n.dot(t0))
                .try_normalize()
                .unwrap_or_else(|| orthonormal_basis(n).0)
        } else {
            orthonormal_basis(n).0
        };
        Surface {
            p: f3(hit.p),
            n: f3(n),
            t: f3(t),
            wo: f3(wo),
            uv: [hit.uv.x as f32, hit.uv.y as f32],
            base,
            object: k as u32,
        }
    }

    /// Outgoing radiance of a surface record: direct light, then the environment effects.
    #[must_use]
    pub fn shade(&self, s: &Surface) -> Rgb {
        let k = s.object as usize;
        let plan = &self.scene.plan.objects[k];
        let a = &self.objects[k];
        let (p, n, t, wo) = (d3(s.p), d3(s.n), d3(s.t), d3(s.wo));
        let b = n.cross(t);
        let local = |w: DVec3| DVec3::new(w.dot(t), w.dot(b), w.dot(n));
        let wo_l = local(wo);
        let base = d3(s.base);
        let mut l = Rgb::ZERO;
        for light in &self.scene.lights {
            let (wi, e) = light.incident(p);
            let cos_i = wi.dot(n);
            if cos_i <= 0.0 {
                continue;
            }
            let wi_l = local(wi);
            let f = if plan.base_color {
                match a.brdf.linear_basis(wi_l, wo_l) {
                    Some((fd, fs)) => a.kd * base * fd + a.ks * fs,
                    None => a.brdf.eval(wi_l, wo_l),
                }
            } else {
                a.brdf.eval(wi_l, wo_l)
            };
            l += f * e * cos_i;
        }
        if !plan.needs_environment() {
            return l;
        }
        let Some(env) = &self.env else { return l };
        let cos_o = n.dot(wo).clamp(0.0, 1.0);
        let mut c_r = Rgb::ZERO;
        let mut c_t = Rgb::ZERO;
        if let Some(strength) = plan.reflect {
            c_r = env.lookup(reflect(-wo, n)) * Rgb::from_array(strength);
        }
        if let Some((ior, strength)) = plan.refract {
            let shape = &self.scene.objects[k].shape;
            c_t = refracted(env, shape, plan.closed, p, n, -wo, ior) * Rgb::from_array(strength);
        }
        match plan.fresnel {
            Some(mix) => {
                let f = match mix.mode {
                    FresnelMode::Exact => fresnel::dielectric(cos_o, mix.ior),
                    FresnelMode::Schlick { exponent } => {
                        fresnel::schlick(fresnel::f0_from_ior(mix.ior), cos_o, exponent)
                    }
                };
                l += c_r * f + c_t * (1.0 - f);
            }
            None => l += c_r + c_t,
        }
        if let (Some(ibl), Some((ndf, ss))) = (&self.ibl, &a.split_sum) {
            let r = reflect(-wo, n);
            let (sa, sb) = ibl.dfg(*ndf, cos_o, ss.roughness);
            let spec = ibl.prefiltered(r, ss.roughness) * ss.ks * (ss.f0 * sa + Rgb::splat(sb));
            let kd = if plan.base_color { ss.kd * base } else { ss.kd };
            let diff = kd * ibl.irradiance(n) * std::f64::consts::FRAC_1_PI;
            l += spec + diff;
        }
        l
    }

    /// Radiance of a pixel no object covers.
    #[inline]
    fn background(&self, d: DVec3) -> Rgb {
        match &self.env {
            Some(env) => env.lookup(d),
            None => self.scene.background,
        }
    }

    /// Renders the whole image with the scene's pipeline.
    #[must_use]
    pub fn render(&self, progress: &(dyn Fn(u64) + Sync)) -> (Image, RenderStats) {
        self.render_with(self.scene.plan.pipeline, progress)
    }

    /// Renders with a given pipeline (the scene's plan otherwise).
    #[must_use]
    pub fn render_with(
        &self,
        pipeline: Pipeline,
        progress: &(dyn Fn(u64) + Sync),
    ) -> (Image, RenderStats) {
        let start = std::time::Instant::now();
        let cam = &self.scene.camera;
        let (w, h) = (cam.width, cam.height);
        let (tx, ty) = (w.div_ceil(TILE), h.div_ceil(TILE));
        let fragments = AtomicU64::new(0);
        let covered = AtomicU64::new(0);
        let tiles: Vec<(usize, Vec<f32>)> = (0..tx * ty)
            .into_par_iter()
            .map(|ti| {
                let (x0, y0) = ((ti % tx) * TILE, (ti / tx) * TILE);
                let (tw, th) = (TILE.min(w - x0), TILE.min(h - y0));
                let out = self.render_tile(pipeline, x0, y0, tw, th, &fragments, &covered);
                progress(1);
                (ti, out)
            })
            .collect();
        let mut rgb = vec![0f32; 3 * w * h];
        for (ti, out) in tiles {
            let (x0, y0) = ((ti % tx) * TILE, (ti / tx) * TILE);
            let tw = TILE.min(w - x0);
            for (j, row) in out.chunks_exact(3 * tw).enumerate() {
                let o = 3 * ((y0 + j) * w + x0);
                rgb[o..o + 3 * tw].copy_from_slice(row);
            }
        }
        let stats = RenderStats {
            fragments: fragments.into_inner(),
            covered: covered.into_inner(),
            seconds: start.elapsed().as_secs_f64(),
        };
        (
            Image {
                width: w,
                height: h,
                rgb,
            },
            stats,
        )
    }

    /// Number of tiles (the progress total).
    #[must_use]
    pub fn tiles(&self) -> u64 {
        let cam = &self.scene.camera;
        (cam.width.div_ceil(TILE) * cam.height.div_ceil(TILE)) as u64
    }

    #[allow(clippy::too_many_arguments)]
    fn render_tile(
        &self,
        pipeline: Pipeline,
        x0: usize,
        y0: usize,
        tw: usize,
        th: usize,
        fragments: &AtomicU64,
        covered: &AtomicU64,
    ) -> Vec<f32> {
        let cam = &self.scene.camera;
        let n = tw * th;
        let rays: Vec<(DVec3, DVec3)> = (0..n).map(|i| cam.ray(x0 + i % tw, y0 + i / tw)).collect();
        let mut depth = vec![f64::INFINITY; n];
        let mut colour = vec![Rgb::ZERO; n];
        let mut frags = 0u64;
        match pipeline {
            Pipeline::Forward => {
                for (k, obj) in self.scene.objects.iter().enumerate() {
                    for (i, &(o, d)) in rays.iter().enumerate() {
                        if let Some(hit) = obj.shape.intersect(o, d, 0.0) {
                            if hit.t < depth[i] {
                                depth[i] = hit.t;
                                colour[i] = self.shade(&self.surface(k, &hit, d));
                                frags += 1;
                            }
                        }
                    }
                }
            }
            Pipeline::Deferred => {
                let mut g = GBuffer::new(n);
                for (k, obj) in self.scene.objects.iter().enumerate() {
                    for (i, &(o, d)) in rays.iter().enumerate() {
                        if let Some(hit) = obj.shape.intersect(o, d, 0.0) {
                            if hit.t < depth[i] {
                                depth[i] = hit.t;
                                g.write(i, hit.t as f32, &self.surface(k, &hit, d));
                                frags += 1;
                            }
                        }
                    }
                }
                for (i, c) in colour.iter_mut().enumerate() {
                    if let Some(s) = g.read(i) {
                        *c = self.shade(&s);
                    }
                }
            }
        }
        let mut cov = 0u64;
        let mut out = Vec::with_capacity(3 * n);
        for i in 0..n {
            let c = if depth[i].is_finite() {
                cov += 1;
                colour[i]
            } else {
                self.background(rays[i].1)
            };
            out.extend([c.x as f32, c.y as f32, c.z as f32]);
        }
        fragments.fetch_add(frags, Ordering::Relaxed);
        covered.fetch_add(cov, Ordering::Relaxed);
        out
    }
}

fn ibl_settings(plan: &Plan) -> Option<(u32, usize)> {
    plan.effects.iter().find_map(|e| match e.effect {
        super::plan::Effect::Ibl { samples, lut_size } => Some((samples, lut_size)),
        _ => None,
    })
}

/// `(T, B)` from the UV derivatives at unit normal `n`: `T = ∂p/∂u ⟂ n`, `B = n × T`, flipped
/// to follow `∂p/∂v` (mirrored UVs). Degenerate derivatives (poles, no UVs) fall back to an
/// arbitrary frame.
#[inline]
#[must_use]
pub fn tangent_frame(n: DVec3, dpdu: DVec3, dpdv: DVec3) -> (DVec3, DVec3) {
    let t = (dpdu - n * n.dot(dpdu)).try_normalize();
    match t {
        Some(t) => {
            let b = n.cross(t);
            (t, if b.dot(dpdv) < 0.0 { -b } else { b })
        }
        None => orthonormal_basis(n),
    }
}

/// The tangent-space normal of a height map at `uv`: central differences one texel apart,
/// `n = normalize(−s ∂h/∂x, −s ∂h/∂y, 1)` in texels with `y` up (what `brdfkit bake
/// normal-map --method central` stores).
#[inline]
#[must_use]
pub fn bump_normal(h: &Texture, uv: DVec2, strength: f64) -> DVec3 {
    let x = uv.x * h.width as f64 - 0.5;
    let y = (1.0 - uv.y) * h.height as f64 - 0.5;
    let at = |dx: f64, dy: f64| h.sample_texels(x + dx, y + dy, Wrap::Repeat).x;
    let hx = 0.5 * (at(1.0, 0.0) - at(-1.0, 0.0));
    // Rows grow downward: "up" is −1 row.
    let hy = 0.5 * (at(0.0, -1.0) - at(0.0, 1.0));
    DVec3::new(-strength * hx, -strength * hy, 1.0).normalize()
}

/// Radiance seen through a refracting surface: Snell's law at `p` (`eta = 1/ior` entering),
/// TIR reflects; through a closed shape the ray is traced to its far side and refracted out
/// (internal reflections, at most 8), then the environment is looked up.
#[must_use]
pub fn refracted(
    env: &Environment,
    shape: &Shape,
    closed: bool,
    p: DVec3,
    n: DVec3,
    d: DVec3,
    ior: f64,
) -> Rgb {
    env.lookup(refracted_direction(shape, closed, p, n, d, ior))
}

/// The direction [`refracted`] looks the environment up in.
#[must_use]
pub fn refracted_direction(
    shape: &Shape,
    closed: bool,
    p: DVec3,
    n: DVec3,
    d: DVec3,
    ior: f64,
) -> DVec3 {
    let Some(mut dir) = refract(d, n, 1.0 / ior) else {
        return reflect(d, n);
    };
    if !closed {
        return dir;
    }
    let mut pos = p;
    for _ in 0..8 {
        let Some(hit) = shape.intersect(pos + dir * EPSILON, dir, 0.0) else {
            return dir;
        };
        let ne = hit.n;
        match refract(dir, -ne, ior) {
            Some(out) => return out,
            None => {
                dir = reflect(dir, -ne);
                pos = hit.p;
            }
        }
    }
    dir
}

/// The deferred pipeline's G-buffer: one f32 plane per attribute (struct of arrays).
struct GBuffer {
    depth: Vec<f32>,
    p: Vec<f32>,
    n: Vec<f32>,
    t: Vec<f32>,
    wo: Vec<f32>,
    uv: Vec<f32>,
    base: Vec<f32>,
    object: Vec<u32>,
}

impl GBuffer {
    fn new(n: usize) -> Self {
        GBuffer {
            depth: vec![f32::INFINITY; n],
            p: vec![0.0; 3 * n],
            n: vec![0.0; 3 * n],
            t: vec![0.0; 3 * n],
            wo: vec![0.0; 3 * n],
            uv: vec![0.0; 2 * n],
            base: vec![0.0; 3 * n],
            object: vec![0; n],
        }
    }

    fn write(&mut self, i: usize, depth: f32, s: &Surface) {
        self.depth[i] = depth;
        self.p[3 * i..3 * i + 3].copy_from_slice(&s.p);
        self.n[3 * i..3 * i + 3].copy_from_slice(&s.n);
        self.t[3 * i..3 * i + 3].copy_from_slice(&s.t);
        self.wo[3 * i..3 * i + 3].copy_from_slice(&s.wo);
        self.uv[2 * i..2 * i + 2].copy_from_slice(&s.uv);
        self.base[3 * i..3 * i + 3].copy_from_slice(&s.base);
        self.object[i] = s.object;
    }

    fn read(&self, i: usize) -> Option<Surface> {
        if !self.depth[i].is_finite() {
            return None;
        }
        let v3 = |v: &[f32]| [v[3 * i], v[3 * i + 1], v[3 * i + 2]];
        Some(Surface {
            p: v3(&self.p),
            n: v3(&self.n),
            t: v3(&self.t),
            wo: v3(&self.wo),
            uv: [self.uv[2 * i], self.uv[2 * i + 1]],
            base: v3(&self.base),
            object: self.object[i],
        })
    }
}
