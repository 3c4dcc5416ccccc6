//! The plan: what a scene asks the renderer to do, and nothing more. Built once from the
//! scene file and its materials; the renderer reads only the plan, so an effect that is not
//! listed (or is listed with `"enabled": false`) costs nothing: its textures are not decoded,
//! its LUTs are not baked, and its branch in the per-pixel code is never taken.
//!
//! Per pixel the work has four stages, and every effect belongs to one:
//!
//! | stage | effects |
//! |---|---|
//! | geometry | primary rays; `outline_hull` (a second pass over the offset shape, back faces) |
//! | surface (uv → shading normal) | `parallax_offset` / `_steep` / `_relief` / `_pom` / `_cone_step` (uv through the height map; silhouettes discard), then `normal_map`, `bump` at that uv (tangent frame from UV derivatives); `outline_nv` |
//! | direct (lights × BRDF) | every light, base colour × kd, parallax self-shadowing; `gooch` or `toon` replace the BRDF |
//! | environment | `reflect`, `refract` (Snell, TIR), `fresnel` mix, `ibl` (split sum) |
//! | after shading (per pixel) | `hatching` |
//! | image (after all pixels) | `ink_paint`, `outline_edges` (whole-image depth/normal buffers, only when on) |
//!
//! A new effect is a variant of [`Effect`] (parsed from `schema::EffectObject`), a field of
//! [`ObjectPlan`], its inputs in [`Plan::textures`] / [`Plan::luts`], and one guarded branch
//! in `render::shade` or `render::surface`.

use super::material::{split_sum_inputs, Material};
use super::npr_fx::{
    self, EdgesFx, GoochFx, HatchFx, HullFx, InkPaintFx, NprFx, OutlineNvFx, ToonFx,
};
use super::parallax_fx::{self, ParallaxFx};
use super::schema::{at, EffectObject, EnvSpec, GeometrySpec, Pipeline, SceneFile};
use crate::error::Result;
use crate::fresnel::{ior_preset, ior_preset_names};
use crate::microfacet::Ndf;
use serde::Serialize;
use serde_json::Value;
use std::path::{Path, PathBuf};

/// How the Fresnel factor of the mix is computed.
#[derive(Clone, Copy, Debug, PartialEq, Serialize)]
#[serde(tag = "mode", rename_all = "snake_case")]
pub enum FresnelMode {
    /// Unpolarized dielectric Fresnel (`fresnel::dielectric`), TIR → 1.
    Exact,
    /// `F0 + (1 − F0)(1 − cos θ)^p`, `F0 = ((1 − η)/(1 + η))²`.
    Schlick { exponent: f64 },
}

/// A resolved effect with its parameters.
#[derive(Clone, Debug, PartialEq, Serialize)]
#[serde(tag = "type", rename_all = "snake_case")]
pub enum Effect {
    Reflect {
        strength: [f64; 3],
    },
    Refract {
        ior: f64,
        strength: [f64; 3],
    },
    Fresnel {
        #[serde(flatten)]
        mode: FresnelMode,
        ior: f64,
    },
    NormalMap,
    Bump {
        strength: f64,
    },
    Ibl {
        samples: u32,
        lut_size: usize,
    },
    /// Any of the five parallax methods (`method`).
    Parallax(ParallaxFx),
    Gooch(GoochFx),
    Toon(ToonFx),
    OutlineNv(OutlineNvFx),
    OutlineHull(HullFx),
    OutlineEdges(EdgesFx),
    Hatching(HatchFx),
    InkPaint(InkPaintFx),
}

impl Effect {
    /// The scene name.
    #[must_use]
    pub fn name(&self) -> &'static str {
        match self {
            Effect::Reflect { .. } => "reflect",
            Effect::Refract { .. } => "refract",
            Effect::Fresnel { .. } => "fresnel",
            Effect::NormalMap => "normal_map",
            Effect::Bump { .. } => "bump",
            Effect::Ibl { .. } => "ibl",
            Effect::Parallax(p) => p.name(),
            Effect::Gooch(_) => "gooch",
            Effect::Toon(_) => "toon",
            Effect::OutlineNv(_) => "outline_nv",
            Effect::OutlineHull(_) => "outline_hull",
            Effect::OutlineEdges(_) => "outline_edges",
            Effect::Hatching(_) => "hatching",
            Effect::InkPaint(_) => "ink_paint",
        }
    }
}

/// One enabled effect and the objects it applies to.
#[derive(Clone, Debug, PartialEq, Serialize)]
pub struct PlannedEffect {
    /// Its index in the scene's `effects`.
    pub index: usize,
    #[serde(flatten)]
    pub effect: Effect,
    pub objects: Vec<usize>,
}

/// The Fresnel mix of one object.
#[derive(Clone, Copy, Debug, PartialEq, Serialize)]
pub struct FresnelMix {
    #[serde(flatten)]
    pub mode: FresnelMode,
    pub ior: f64,
}

/// What the renderer does for one object (`None`/`false`: the code path is skipped).
#[derive(Clone, Debug, Default, PartialEq, Serialize)]
pub struct ObjectPlan {
    pub reflect: Option<[f64; 3]>,
    /// `(ior, strength)`.
    pub refract: Option<(f64, [f64; 3])>,
    pub fresnel: Option<FresnelMix>,
    pub normal_map: bool,
    pub bump: Option<f64>,
    /// The DFG table's distribution when `ibl` is on.
    pub ibl: Option<IblNdf>,
    /// The material's base-colour texture scales kd.
    pub base_color: bool,
    /// The refracted ray is traced through the object to its far side (closed shapes).
    pub closed: bool,
    /// A parallax method through the height map (surface stage).
    #[serde(skip_serializing_if = "Option::is_none")]
    pub parallax: Option<ParallaxFx>,
    #[serde(skip_serializing_if = "Option::is_none")]
    pub gooch: Option<GoochFx>,
    #[serde(skip_serializing_if = "Option::is_none")]
    pub toon: Option<ToonFx>,
    #[serde(skip_serializing_if = "Option::is_none")]
    pub outline_nv: Option<OutlineNvFx>,
    #[serde(skip_serializing_if = "Option::is_none")]
    pub outline_hull: Option<HullFx>,
    #[serde(skip_serializing_if = "Option::is_none")]
    pub hatching: Option<HatchFx>,
    /// A target of the image stage's `outline_edges` / `ink_paint`.
    #[serde(skip_serializing_if = "std::ops::Not::not")]
    pub edges: bool,
    #[serde(skip_serializing_if = "std::ops::Not::not")]
    pub ink_paint: bool,
}

impl ObjectPlan {
    /// A tangent frame is built only when a map perturbs the normal.
    #[must_use]
    pub fn needs_tangent_frame(&self) -> bool {
        self.normal_map || self.bump.is_some() || self.parallax.is_some()
    }

    /// Whether the height map is decoded (bump or parallax).
    #[must_use]
    pub fn needs_height_map(&self) -> bool {
        self.bump.is_some() || self.parallax.is_some()
    }

    /// Whether shading this object looks the environment up.
    #[must_use]
    pub fn needs_environment(&self) -> bool {
        self.reflect.is_some() || self.refract.is_some() || self.ibl.is_some()
    }
}

/// The distribution of a DFG table.
#[derive(Clone, Copy, Debug, PartialEq, Eq, Serialize)]
#[serde(rename_all = "snake_case")]
pub enum IblNdf {
    Ggx,
    Beckmann,
}

impl IblNdf {
    #[must_use]
    pub fn ndf(self) -> Ndf {
        match self {
            IblNdf::Ggx => Ndf::Ggx,
            IblNdf::Beckmann => Ndf::Beckmann,
        }
    }
    #[must_use]
    pub fn name(self) -> &'static str {
        match self {
            IblNdf::Ggx => "ggx",
            IblNdf::Beckmann => "beckmann",
        }
    }
}

/// A texture the plan decodes.
#[derive(Clone, Debug, PartialEq, Serialize)]
pub struct TextureUse {
    pub path: PathBuf,
    /// `base_color` (sRGB), `normal_map`, `height_map` (linear), `environment` (PNG sRGB, EXR linear).
    pub kind: String,
    pub used_by: String,
}

/// A table the plan bakes before rendering (and `bake --scene` writes).
#[derive(Clone, Debug, PartialEq, Serialize)]
#[serde(tag = "kind", rename_all = "snake_case")]
pub enum LutUse {
    /// Split-sum DFG table (`lut::dfg`), `size²` texels, `samples` per texel.
    Dfg {
        ndf: IblNdf,
        size: usize,
        samples: u32,
    },
    /// The environment prefiltered by GGX importance sampling at `levels` roughnesses
    /// (lat-long, `width × width/2` at level 0, halving), plus the cosine-convolved
    /// irradiance map.
    PrefilteredEnvironment {
        levels: usize,
        width: usize,
        samples: u32,
    },
    /// The cone-step map of `objects[object]`'s height map (`lut::cone`, depth and cone
    /// ratio per texel, the height map's size).
    ConeMap { object: usize },
    /// The toon ramps of `effects[effect]` (`lut::toon`, `width × 1`).
    ToonRamps {
        effect: usize,
        tones: u32,
        specular: bool,
        width: usize,
    },
}

/// Everything the renderer will do.
#[derive(Clone, Debug, PartialEq, Serialize)]
pub struct Plan {
    pub width: usize,
    pub height: usize,
    pub pipeline: Pipeline,
    /// In order: `geometry+shading` (forward) or `geometry → g-buffer`, `lighting` (deferred).
    pub passes: Vec<String>,
    pub effects: Vec<PlannedEffect>,
    /// Effects listed with `"enabled": false` (by index), which cost nothing.
    pub disabled: Vec<usize>,
    pub objects: Vec<ObjectPlan>,
    pub lights: usize,
    /// `sky`, `cube`, `dual_paraboloid`, `sphere_map` or none.
    pub environment: Option<String>,
    pub textures: Vec<TextureUse>,
    pub luts: Vec<LutUse>,
    /// The per-pixel work, in order, for `--explain`.
    pub per_pixel: Vec<String>,
    /// The image stage's edge outline (whole-image depth and normal buffers).
    #[serde(skip_serializing_if = "Option::is_none")]
    pub outline_edges: Option<EdgesFx>,
    /// The image stage's ink and paint.
    #[serde(skip_serializing_if = "Option::is_none")]
    pub ink_paint: Option<InkPaintFx>,
}

impl Plan {
    /// Whether the image stage runs (and whole-image depth/normal/object buffers exist).
    #[must_use]
    pub fn needs_image_stage(&self) -> bool {
        self.outline_edges.is_some() || self.ink_paint.is_some()
    }
}

/// Prefiltered levels: roughness 0, 0.2, ..., 1.
pub const PREFILTER_LEVELS: usize = 6;
/// Width of prefiltered level 0 (lat-long, 2:1).
pub const PREFILTER_WIDTH: usize = 128;

fn rgb_or_scalar(file: &Path, path: &str, v: Option<&Value>) -> Result<[f64; 3]> {
    let bad = |v: &Value| {
        at(
            file,
            path,
            format!("got {v}, expected a number or [r, g, b] ≥ 0"),
        )
    };
    let rgb = match v {
        None => [1.0; 3],
        Some(Value::Number(n)) => [n.as_f64().unwrap_or(f64::NAN); 3],
        Some(Value::Array(a)) if a.len() == 3 => {
            let mut out = [0.0; 3];
            for (o, x) in out.iter_mut().zip(a) {
                *o = x.as_f64().ok_or_else(|| bad(x))?;
            }
            out
        }
        Some(other) => return Err(bad(other)),
    };
    if rgb.iter().any(|x| !x.is_finite() || *x < 0.0) {
        return Err(bad(v.unwrap_or(&Value::Null)));
    }
    Ok(rgb)
}

/// An IOR written as a preset name (`glass`) or a positive number.
fn ior(file: &Path, path: &str, v: &Value) -> Result<f64> {
    let presets = ior_preset_names().join(", ");
    match v {
        Value::String(s) => ior_preset(s).ok_or_else(|| {
            at(
                file,
                path,
                format!("unknown IOR preset '{s}'; presets: {presets}"),
            )
        }),
        Value::Number(n) => match n.as_f64() {
            Some(x) if x.is_finite() && x > 0.0 => Ok(x),
            _ => Err(at(file, path, format!("got {n}, expected an IOR > 0"))),
        },
        other => Err(at(
            file,
            path,
            format!("got {other}, expected a preset name ({presets}) or a number"),
        )),
    }
}

impl Plan {
    /// Builds the plan of a parsed scene; `materials[i]` is `objects[i].material`.
    pub fn new(
        file: &Path,
        scene: &SceneFile,
        materials: &[Material],
        env_files: &[PathBuf],
        size: [usize; 2],
    ) -> Result<Plan> {
        let n = scene.objects.len();
        let mut objects: Vec<ObjectPlan> = scene
            .objects
            .iter()
            .zip(materials)
            .map(|(o, m)| ObjectPlan {
                base_color: m.base_color.is_some(),
                closed: !matches!(o.geometry, GeometrySpec::Quad { .. }),
                ..ObjectPlan::default()
            })
            .collect();
        let mut effects = Vec::new();
        let mut disabled = Vec::new();
        // Which effect set each (effect name, object) first, to name both in a duplicate.
        let mut owner: Vec<(&'static str, usize, usize)> = Vec::new();
        let env_name = scene.environment.as_ref().map(|e| {
            match e {
                EnvSpec::Sky { .. } => "sky",
                EnvSpec::Cube { .. } => "cube",
                EnvSpec::DualParaboloid { .. } => "dual_paraboloid",
                EnvSpec::SphereMap { .. } => "sphere_map",
            }
            .to_string()
        });
        let mut pending_fresnel = Vec::new();
        for (k, spec) in scene.effects.iter().enumerate() {
            let e = &spec.0;
            let epath = format!("effects[{k}]");
            let common = e.common();
            if common.enabled == Some(false) {
                disabled.push(k);
                continue;
            }
            let explicit = common.objects.is_some();
            // Without "objects", an effect that needs a material input applies to the objects
            // that have it (and must find at least one); a listed object must have it.
            let implicit = |has: &dyn Fn(&Material) -> bool| -> Vec<usize> {
                (0..n).filter(|&i| has(&materials[i])).collect()
            };
            let mut targets: Vec<usize> = match &common.objects {
                None => match e {
                    EffectObject::NormalMap { .. } => implicit(&|m| m.normal_map.is_some()),
                    EffectObject::Bump { .. }
                    | EffectObject::ParallaxOffset { .. }
                    | EffectObject::ParallaxSteep { .. }
                    | EffectObject::ParallaxRelief { .. }
                    | EffectObject::ParallaxPom { .. }
                    | EffectObject::ParallaxConeStep { .. } => {
                        implicit(&|m| m.height_map.is_some())
                    }
                    EffectObject::Ibl { .. } => {
                        implicit(&|m| split_sum_inputs(m.brdf.as_ref()).is_some())
                    }
                    _ => (0..n).collect(),
                },
                Some(list) => {
                    for &i in list {
                        if i >= n {
                            return Err(at(file, &format!("{epath}.objects"), format!("object {i} does not exist; the scene has {n} objects (0 to {})", n.saturating_sub(1))));
                        }
                    }
                    list.clone()
                }
            };
            if targets.is_empty() && !explicit {
                // Nothing has the input: target every object so the check below names one.
                targets = (0..n).collect();
            }
            for &i in &targets {
                if let Some(&(_, first, _)) = owner
                    .iter()
                    .find(|(name, _, o)| *name == e.name() && *o == i)
                {
                    return Err(at(
                        file,
                        &epath,
                        format!(
                            "{} is already enabled for objects[{i}] by effects[{first}]",
                            e.name()
                        ),
                    ));
                }
                owner.push((e.name(), k, i));
            }
            let needs_env = |what: &str| -> Result<()> {
                if env_name.is_none() {
                    return Err(at(file, &epath, format!("{what} looks up the environment, but the scene has none; add \"environment\": {{\"type\": \"sky\"}} (the procedural default) or a map")));
                }
                Ok(())
            };
            if let Some(fx) = parallax_fx::resolve(file, &epath, e)? {
                for &i in &targets {
                    if materials[i].height_map.is_none() {
                        return Err(at(file, &epath, format!("{} needs a height map, but objects[{i}].material has no \"height_map\"", fx.name())));
                    }
                    if let Some(other) = &objects[i].parallax {
                        return Err(at(
                            file,
                            &epath,
                            format!(
                                "objects[{i}] already has {}; one parallax method per object",
                                other.name()
                            ),
                        ));
                    }
                    if fx.silhouette
                        && matches!(scene.objects[i].geometry, GeometrySpec::Obj { .. })
                    {
                        return Err(at(file, &format!("{epath}.silhouette"), format!("objects[{i}] is a mesh, whose curvature is unknown here; silhouettes work on spheres (curvature 1/r) and quads (the uv range)")));
                    }
                    objects[i].parallax = Some(fx);
                }
                effects.push(PlannedEffect {
                    index: k,
                    effect: Effect::Parallax(fx),
                    objects: targets,
                });
                continue;
            }
            if let Some(fx) = npr_fx::resolve(file, &epath, e, scene.lights.len())? {
                let lighting = |o: &ObjectPlan| o.gooch.is_some() || o.toon.is_some();
                for &i in &targets {
                    let o = &mut objects[i];
                    match &fx {
                        NprFx::Gooch(g) => {
                            if lighting(o) {
                                return Err(at(file, &epath, format!("objects[{i}] already has toon shading; gooch and toon both replace its direct lighting")));
                            }
                            o.gooch = Some(*g);
                        }
                        NprFx::Toon(t) => {
                            if lighting(o) {
                                return Err(at(file, &epath, format!("objects[{i}] already has gooch shading; gooch and toon both replace its direct lighting")));
                            }
                            o.toon = Some(*t);
                        }
                        NprFx::OutlineNv(f) => o.outline_nv = Some(*f),
                        NprFx::OutlineHull(f) => {
                            if matches!(scene.objects[i].geometry, GeometrySpec::Quad { .. }) {
                                return Err(at(file, &epath, format!("objects[{i}] is a quad, which has no back faces to offset; the inverted hull needs a sphere or a mesh")));
                            }
                            o.outline_hull = Some(*f);
                        }
                        NprFx::OutlineEdges(_) => o.edges = true,
                        NprFx::Hatching(f) => o.hatching = Some(*f),
                        NprFx::InkPaint(_) => o.ink_paint = true,
                    }
                }
                let effect = match fx {
                    NprFx::Gooch(f) => Effect::Gooch(f),
                    NprFx::Toon(f) => Effect::Toon(f),
                    NprFx::OutlineNv(f) => Effect::OutlineNv(f),
                    NprFx::OutlineHull(f) => Effect::OutlineHull(f),
                    NprFx::OutlineEdges(f) => {
                        if let Some(first) = effects
                            .iter()
                            .find(|p| matches!(p.effect, Effect::OutlineEdges(_)))
                        {
                            return Err(at(
                                file,
                                &epath,
                                format!(
                                    "the image has one edge pass, already set by effects[{}]",
                                    first.index
                                ),
                            ));
                        }
                        Effect::OutlineEdges(f)
                    }
                    NprFx::Hatching(f) => Effect::Hatching(f),
                    NprFx::InkPaint(f) => {
                        if let Some(first) = effects
                            .iter()
                            .find(|p| matches!(p.effect, Effect::InkPaint(_)))
                        {
                            return Err(at(file, &epath, format!("the image has one ink-and-paint pass, already set by effects[{}]", first.index)));
                        }
                        Effect::InkPaint(f)
                    }
                };
                effects.push(PlannedEffect {
                    index: k,
                    effect,
                    objects: targets,
                });
                continue;
            }
            let effect = match e {
                EffectObject::Reflect { strength, .. } => {
                    needs_env("reflect")?;
                    let s = rgb_or_scalar(file, &format!("{epath}.strength"), strength.as_ref())?;
                    for &i in &targets {
                        objects[i].reflect = Some(s);
                    }
                    Effect::Reflect { strength: s }
                }
                EffectObject::Refract {
                    ior: v, strength, ..
                } => {
                    needs_env("refract")?;
                    let v = v.as_ref().ok_or_else(|| {
                        at(
                            file,
                            &epath,
                            format!(
                                "refract needs an \"ior\": a preset ({}) or a number",
                                ior_preset_names().join(", ")
                            ),
                        )
                    })?;
                    let eta = ior(file, &format!("{epath}.ior"), v)?;
                    let s = rgb_or_scalar(file, &format!("{epath}.strength"), strength.as_ref())?;
                    for &i in &targets {
                        objects[i].refract = Some((eta, s));
                    }
                    Effect::Refract {
                        ior: eta,
                        strength: s,
                    }
                }
                EffectObject::Fresnel {
                    mode,
                    exponent,
                    ior: v,
                    ..
                } => {
                    let mode = match (mode.as_deref(), exponent) {
                        (None | Some("exact"), None) => FresnelMode::Exact,
                        (Some("exact"), Some(_)) => {
                            return Err(at(
                                file,
                                &format!("{epath}.exponent"),
                                "only mode \"schlick\" takes an exponent",
                            ))
                        }
                        (Some("schlick"), p) => {
                            let p = p.unwrap_or(5.0);
                            if !(p.is_finite() && p > 0.0) {
                                return Err(at(
                                    file,
                                    &format!("{epath}.exponent"),
                                    format!("got {p}, expected a number > 0 (Schlick: 5)"),
                                ));
                            }
                            FresnelMode::Schlick { exponent: p }
                        }
                        (None, Some(_)) => {
                            return Err(at(
                                file,
                                &format!("{epath}.exponent"),
                                "an exponent needs \"mode\": \"schlick\"",
                            ))
                        }
                        (Some(m), _) => {
                            return Err(at(
                                file,
                                &format!("{epath}.mode"),
                                format!("unknown mode '{m}'; modes: exact, schlick"),
                            ))
                        }
                    };
                    let eta = v
                        .as_ref()
                        .map(|v| ior(file, &format!("{epath}.ior"), v))
                        .transpose()?;
                    pending_fresnel.push((k, mode, eta, targets.clone()));
                    // The IOR may come from a refract listed later; resolved below.
                    effects.push(PlannedEffect {
                        index: k,
                        effect: Effect::Fresnel {
                            mode,
                            ior: eta.unwrap_or(f64::NAN),
                        },
                        objects: targets,
                    });
                    continue;
                }
                EffectObject::NormalMap { .. } => {
                    for &i in &targets {
                        if materials[i].normal_map.is_none() {
                            return Err(at(file, &epath, format!("normal_map needs a map, but objects[{i}].material has no \"normal_map\"")));
                        }
                        objects[i].normal_map = true;
                    }
                    Effect::NormalMap
                }
                EffectObject::Bump { strength, .. } => {
                    let s = strength.unwrap_or(1.0);
                    if !s.is_finite() {
                        return Err(at(
                            file,
                            &format!("{epath}.strength"),
                            format!("got {s}, expected a finite number"),
                        ));
                    }
                    for &i in &targets {
                        if materials[i].height_map.is_none() {
                            return Err(at(file, &epath, format!("bump needs a height map, but objects[{i}].material has no \"height_map\"")));
                        }
                        objects[i].bump = Some(s);
                    }
                    Effect::Bump { strength: s }
                }
                EffectObject::Ibl {
                    samples, lut_size, ..
                } => {
                    needs_env("ibl")?;
                    let samples = samples.unwrap_or(128);
                    let lut_size = lut_size.unwrap_or(64);
                    if samples == 0 || samples > 1 << 16 {
                        return Err(at(
                            file,
                            &format!("{epath}.samples"),
                            format!("got {samples}, expected 1 to 65536"),
                        ));
                    }
                    if lut_size == 0 || lut_size > 1024 {
                        return Err(at(
                            file,
                            &format!("{epath}.lut_size"),
                            format!("got {lut_size}, expected 1 to 1024"),
                        ));
                    }
                    for &i in &targets {
                        let m = &materials[i];
                        let inputs = split_sum_inputs(m.brdf.as_ref()).ok_or_else(|| {
                            at(file, &epath, format!("ibl needs a microfacet material, but objects[{i}].material ({}) has no microfacet distribution", m.source))
                        })?;
                        objects[i].ibl = Some(match inputs.microfacet.ndf {
                            Ndf::Ggx => IblNdf::Ggx,
                            Ndf::Beckmann => IblNdf::Beckmann,
                            other => return Err(at(file, &epath, format!("objects[{i}].material uses the {} distribution; the DFG table is baked for ggx and beckmann", other.name()))),
                        });
                    }
                    Effect::Ibl { samples, lut_size }
                }
                // Resolved above by parallax_fx / npr_fx.
                EffectObject::ParallaxOffset { .. }
                | EffectObject::ParallaxSteep { .. }
                | EffectObject::ParallaxRelief { .. }
                | EffectObject::ParallaxPom { .. }
                | EffectObject::ParallaxConeStep { .. }
                | EffectObject::Gooch { .. }
                | EffectObject::Toon { .. }
                | EffectObject::OutlineNv { .. }
                | EffectObject::OutlineHull { .. }
                | EffectObject::OutlineEdges { .. }
                | EffectObject::Hatching { .. }
                | EffectObject::InkPaint { .. } => continue,
            };
            effects.push(PlannedEffect {
                index: k,
                effect,
                objects: targets,
            });
        }
        for (k, mode, eta, targets) in pending_fresnel {
            let epath = format!("effects[{k}]");
            let mut shared = eta;
            for &i in &targets {
                let o = &mut objects[i];
                if o.reflect.is_none() && o.refract.is_none() {
                    return Err(at(
                        file,
                        &epath,
                        format!("fresnel mixes reflect and refract, but objects[{i}] has neither"),
                    ));
                }
                let ior = match (eta, o.refract) {
                    (Some(x), _) => x,
                    (None, Some((x, _))) => x,
                    (None, None) => return Err(at(file, &epath, format!("fresnel needs an \"ior\" (or a refract on objects[{i}] to take it from)"))),
                };
                shared.get_or_insert(ior);
                o.fresnel = Some(FresnelMix { mode, ior });
            }
            if let Some(pe) = effects.iter_mut().find(|p| p.index == k) {
                pe.effect = Effect::Fresnel {
                    mode,
                    ior: shared.unwrap_or(f64::NAN),
                };
            }
        }
        Ok(Self::describe(
            scene, materials, env_files, size, objects, effects, disabled, env_name,
        ))
    }

    #[allow(clippy::too_many_arguments)]
    fn describe(
        scene: &SceneFile,
        materials: &[Material],
        env_files: &[PathBuf],
        size: [usize; 2],
        objects: Vec<ObjectPlan>,
        effects: Vec<PlannedEffect>,
        disabled: Vec<usize>,
        environment: Option<String>,
    ) -> Plan {
        let mut textures = Vec::new();
        for (i, (o, m)) in objects.iter().zip(materials).enumerate() {
            let mut add = |p: &Option<PathBuf>, kind: &str, on: bool| {
                if let (Some(p), true) = (p, on) {
                    textures.push(TextureUse {
                        path: p.clone(),
                        kind: kind.into(),
                        used_by: format!("objects[{i}]"),
                    });
                }
            };
            add(&m.base_color, "base_color", o.base_color);
            add(&m.normal_map, "normal_map", o.normal_map);
            add(&m.height_map, "height_map", o.needs_height_map());
        }
        let any_env = objects.iter().any(ObjectPlan::needs_environment);
        {
            for f in env_files {
                textures.push(TextureUse {
                    path: f.clone(),
                    kind: "environment".into(),
                    used_by: if any_env {
                        "background, effects".into()
                    } else {
                        "background".into()
                    },
                });
            }
        }
        let mut luts = Vec::new();
        let ibl = effects.iter().find_map(|e| match e.effect {
            Effect::Ibl { samples, lut_size } => Some((samples, lut_size)),
            _ => None,
        });
        if let Some((samples, size)) = ibl {
            for ndf in [IblNdf::Ggx, IblNdf::Beckmann] {
                if objects.iter().any(|o| o.ibl == Some(ndf)) {
                    luts.push(LutUse::Dfg {
                        ndf,
                        size,
                        samples: 256,
                    });
                }
            }
            luts.push(LutUse::PrefilteredEnvironment {
                levels: PREFILTER_LEVELS,
                width: PREFILTER_WIDTH,
                samples,
            });
        }
        for (i, o) in objects.iter().enumerate() {
            if matches!(o.parallax, Some(p) if p.method == "cone_step") {
                luts.push(LutUse::ConeMap { object: i });
            }
        }
        for e in &effects {
            if let Effect::Toon(t) = &e.effect {
                luts.push(LutUse::ToonRamps {
                    effect: e.index,
                    tones: t.tones,
                    specular: t.specular_threshold.is_some(),
                    width: t.width,
                });
            }
        }
        let outline_edges = effects.iter().find_map(|e| match &e.effect {
            Effect::OutlineEdges(f) => Some(*f),
            _ => None,
        });
        let ink_paint = effects.iter().find_map(|e| match &e.effect {
            Effect::InkPaint(f) => Some(f.clone()),
            _ => None,
        });
        let mut passes = vec![match scene.pipeline {
            Pipeline::Forward => "geometry + shading: objects in order, each fragment that passes the depth test is shaded (overdraw shades again)".to_string(),
            Pipeline::Deferred => "geometry: objects in order, depth test, surface attributes into the G-buffer (f32 planes: depth, position, normal, tangent, view, uv, base colour, object)".to_string(),
        }];
        let list = |f: &dyn Fn(&ObjectPlan) -> bool| -> String {
            objects
                .iter()
                .enumerate()
                .filter(|(_, o)| f(o))
                .map(|(i, _)| i.to_string())
                .collect::<Vec<_>>()
                .join(", ")
        };
        if objects.iter().any(|o| o.outline_hull.is_some()) {
            passes.push(format!("inverted hull: each hull (the shape offset along its normal) ray-cast again, its nearest back face that passes the depth test drawn in the outline colour (objects {})", list(&|o| o.outline_hull.is_some())));
        }
        if scene.pipeline == Pipeline::Deferred {
            passes.push("lighting: each covered pixel shaded once from the G-buffer".into());
        }
        if let Some(p) = &ink_paint {
            passes.push(format!("image: ink and paint: nearest of {} palette colours, then {} edges of depth and normals bled by {} px (objects {})", p.palette.len(), p.edges.operator, p.bleed_radius, list(&|o| o.ink_paint)));
        }
        if let Some(p) = &outline_edges {
            passes.push(format!(
                "image: {} edges of depth (> {}) and normals (> {}) drawn as outlines (objects {})",
                p.operator,
                p.depth_threshold,
                p.normal_threshold,
                list(&|o| o.edges)
            ));
        }
        let mut per_pixel =
            vec!["primary ray: nearest hit per object (sphere, quad, mesh BVH)".to_string()];
        let any = |f: &dyn Fn(&ObjectPlan) -> bool| -> Vec<String> {
            objects
                .iter()
                .enumerate()
                .filter(|(_, o)| f(o))
                .map(|(i, _)| i.to_string())
                .collect()
        };
        let mut steps: Vec<(String, Vec<String>)> = vec![(
            "tangent frame from UV derivatives".into(),
            any(&|o| o.needs_tangent_frame()),
        )];
        let mut methods: Vec<(String, Vec<String>)> = Vec::new();
        for (i, o) in objects.iter().enumerate() {
            if let Some(p) = &o.parallax {
                let d = p.describe();
                match methods.iter_mut().find(|(l, _)| *l == d) {
                    Some((_, v)) => v.push(i.to_string()),
                    None => methods.push((d, vec![i.to_string()])),
                }
            }
        }
        steps.extend(methods);
        steps.extend::<Vec<(String, Vec<String>)>>(vec![
            ("base colour texture × kd".into(), any(&|o| o.base_color)),
            (
                "N·V outline test (interpolated normal)".into(),
                any(&|o| o.outline_nv.is_some()),
            ),
            (
                "silhouette: discard where the parallax ray leaves the surface".into(),
                any(&|o| matches!(o.parallax, Some(p) if p.silhouette)),
            ),
            ("normal map lookup".into(), any(&|o| o.normal_map)),
            (
                "bump: height-map differences".into(),
                any(&|o| o.bump.is_some()),
            ),
        ]);
        if !scene.lights.is_empty() {
            steps.push((
                format!(
                    "direct light: {} light(s) × f_r · cos θi",
                    scene.lights.len()
                ),
                any(&|o| o.gooch.is_none() && o.toon.is_none()),
            ));
            steps.push((
                "Gooch warm/cool by N·L toward lights[0]".into(),
                any(&|o| o.gooch.is_some()),
            ));
            steps.push((
                format!("toon: {} light(s) × baked ramps", scene.lights.len()),
                any(&|o| o.toon.is_some()),
            ));
            steps.push((
                "parallax self-shadowing: a march toward each light".into(),
                any(&|o| matches!(o.parallax, Some(p) if p.shadow.is_some())),
            ));
        }
        steps.extend([
            (
                "environment lookup of the reflected ray".to_string(),
                any(&|o| o.reflect.is_some()),
            ),
            (
                "refraction (Snell, TIR), traced through closed shapes, environment lookup".into(),
                any(&|o| o.refract.is_some()),
            ),
            ("Fresnel mix".into(), any(&|o| o.fresnel.is_some())),
            (
                "IBL: irradiance + prefiltered radiance × DFG (split sum)".into(),
                any(&|o| o.ibl.is_some()),
            ),
            (
                "crosshatching by tone bands".into(),
                any(&|o| o.hatching.is_some()),
            ),
        ]);
        for (label, on) in steps {
            if !on.is_empty() {
                per_pixel.push(format!("{label} (objects {})", on.join(", ")));
            }
        }
        per_pixel.push(match &environment {
            Some(e) => format!("background: environment ({e}) lookup of the view ray"),
            None => "background: constant colour (no environment)".into(),
        });
        Plan {
            width: size[0],
            height: size[1],
            pipeline: scene.pipeline,
            passes,
            effects,
            disabled,
            objects,
            lights: scene.lights.len(),
            environment,
            textures,
            luts,
            per_pixel,
            outline_edges,
            ink_paint,
        }
    }

    /// The plan as text (`brdfkit render --explain`).
    #[must_use]
    pub fn explain(&self) -> String {
        use std::fmt::Write;
        let mut s = String::new();
        let _ = writeln!(
            s,
            "image: {}×{}, pipeline {}",
            self.width,
            self.height,
            self.pipeline.name()
        );
        let _ = writeln!(s, "passes:");
        for p in &self.passes {
            let _ = writeln!(s, "  {p}");
        }
        let _ = writeln!(
            s,
            "effects:{}",
            if self.effects.is_empty() { " none" } else { "" }
        );
        for e in &self.effects {
            let params = serde_json::to_value(&e.effect)
                .ok()
                .and_then(|v| v.as_object().cloned())
                .map(|m| {
                    m.into_iter()
                        .filter(|(k, _)| k != "type")
                        .map(|(k, v)| format!("{k}={v}"))
                        .collect::<Vec<_>>()
                        .join(" ")
                })
                .unwrap_or_default();
            let objs: Vec<String> = e.objects.iter().map(ToString::to_string).collect();
            let sep = if params.is_empty() { "" } else { " " };
            let _ = writeln!(
                s,
                "  effects[{}] {}{sep}{params} (objects {})",
                e.index,
                e.effect.name(),
                objs.join(", ")
            );
        }
        for k in &self.disabled {
            let _ = writeln!(s, "  effects[{k}] disabled: costs nothing");
        }
        let _ = writeln!(s, "lights: {}", self.lights);
        let _ = writeln!(
            s,
            "environment: {}",
            self.environment.as_deref().unwrap_or("none")
        );
        let _ = writeln!(
            s,
            "textures:{}",
            if self.textures.is_empty() {
                " none"
            } else {
                ""
            }
        );
        for t in &self.textures {
            let _ = writeln!(s, "  {} {} ({})", t.kind, t.path.display(), t.used_by);
        }
        let _ = writeln!(
            s,
            "luts:{}",
            if self.luts.is_empty() { " none" } else { "" }
        );
        for l in &self.luts {
            let _ = match l {
                LutUse::Dfg { ndf, size, samples } => writeln!(s, "  dfg {} {size}×{size}, {samples} samples/texel", ndf.name()),
                LutUse::PrefilteredEnvironment { levels, width, samples } => writeln!(s, "  prefiltered environment: {levels} roughness levels, lat-long {width}×{} at level 0, {samples} GGX samples/texel; irradiance map", width / 2),
                LutUse::ConeMap { object } => writeln!(s, "  cone-step map of objects[{object}].material.height_map (depth, cone ratio; its size)"),
                LutUse::ToonRamps { effect, tones, specular, width } => writeln!(s, "  toon ramps of effects[{effect}]: diffuse {tones} tones{} ({width}×1)", if *specular { " + specular" } else { "" }),
            };
        }
        let _ = writeln!(s, "per pixel:");
        for p in &self.per_pixel {
            let _ = writeln!(s, "  {p}");
        }
        s
    }
}
