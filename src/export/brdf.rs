//! A model as a Disney BRDF Explorer `.brdf` file (github.com/wdas/brdf): the GLSL of every
//! registered model's default variant, with a parameter block generated from the Rust specs.
//!
//! ```text
//! analytic
//! # comments
//! ::begin parameters
//! float NAME MIN MAX DEFAULT        scalar ParamSpec (range and default from the spec)
//! # range NAME MIN MAX              the range of the next color (BRDF Explorer has none)
//! color NAME R G B                  RGB ParamSpec (kd, ks), per-channel defaults
//! ::end parameters
//! ::begin shader
//! vec3 BRDF(vec3 L, vec3 V, vec3 N, vec3 X, vec3 Y)   f_r, no cosine; L = wi, V = wo
//! ::end shader
//! ```
//!
//! BRDF Explorer declares each parameter as a uniform (`float` → `uniform float`, `color` →
//! `uniform vec3`) in front of the shader section; its templates are GLSL 4.10.
//!
//! | piece | where |
//! |---|---|
//! | GLSL of a model | `src/export/glsl/MODEL.glsl`, after `prelude.glsl` and the shared pieces it needs (`beckmann_ndf`, `beckmann_smith`, `vcavity`, `pow1m`: `(1 - d)^n` from `d` for the large exponents) |
//! | parameter names, ranges, defaults | the model's `param_specs()` and `params()` (a fit's values become the defaults) |
//! | discrete choices (`d`, `g`, `fresnel`) | the shaders implement the default choice only; others are refused by name |
//! | variants | the default variant only; others are refused by name |
//!
//! The shaders compute the Rust model's function in float32: the same clamps, guards and
//! normalizations, with float32-safe forms where f64 code relies on its range (the Beckmann
//! Smith term through a scaled erfc, the Heidrich-Seidel normalization through a Γ ratio,
//! not a difference of lgamma values). `brdfs/*.brdf` are this module's output for the
//! defaults; `tests/brdf_files.rs` keeps them equal to it and compiles every shader.

use crate::error::{excerpt, Error, Result};
use crate::fit::FitReport;
use crate::model::params::ParamKind;
use crate::model::Brdf;
use crate::registry;

const PRELUDE: &str = include_str!("glsl/prelude.glsl");
const BECKMANN_NDF: &str = include_str!("glsl/beckmann_ndf.glsl");
const BECKMANN_SMITH: &str = include_str!("glsl/beckmann_smith.glsl");
const VCAVITY: &str = include_str!("glsl/vcavity.glsl");
const POW_1M: &str = include_str!("glsl/pow1m.glsl");

/// The GLSL of one model: shared pieces (in order) and its own file, which defines `BRDF`.
struct Shader {
    model: &'static str,
    pieces: &'static [&'static str],
    body: &'static str,
}

/// One shader per registered model (default variant, default choices).
static SHADERS: &[Shader] = &[
    Shader {
        model: "lambert",
        pieces: &[],
        body: include_str!("glsl/lambert.glsl"),
    },
    Shader {
        model: "oren-nayar",
        pieces: &[],
        body: include_str!("glsl/oren-nayar.glsl"),
    },
    Shader {
        model: "phong",
        pieces: &[POW_1M],
        body: include_str!("glsl/phong.glsl"),
    },
    Shader {
        model: "blinn-phong",
        pieces: &[POW_1M],
        body: include_str!("glsl/blinn-phong.glsl"),
    },
    Shader {
        model: "gaussian",
        pieces: &[VCAVITY],
        body: include_str!("glsl/gaussian.glsl"),
    },
    Shader {
        model: "beckmann",
        pieces: &[BECKMANN_NDF, BECKMANN_SMITH],
        body: include_str!("glsl/beckmann.glsl"),
    },
    Shader {
        model: "ggx",
        pieces: &[],
        body: include_str!("glsl/ggx.glsl"),
    },
    Shader {
        model: "ward",
        pieces: &[],
        body: include_str!("glsl/ward.glsl"),
    },
    Shader {
        model: "heidrich-seidel",
        pieces: &[POW_1M],
        body: include_str!("glsl/heidrich-seidel.glsl"),
    },
    Shader {
        model: "cook-torrance",
        pieces: &[BECKMANN_NDF, VCAVITY],
        body: include_str!("glsl/cook-torrance.glsl"),
    },
    Shader {
        model: "lafortune",
        pieces: &[POW_1M],
        body: include_str!("glsl/lafortune.glsl"),
    },
    Shader {
        model: "ashikhmin-shirley",
        pieces: &[POW_1M],
        body: include_str!("glsl/ashikhmin-shirley.glsl"),
    },
    Shader {
        model: "gltf",
        pieces: &[],
        body: include_str!("glsl/gltf.glsl"),
    },
];

/// The models that have a BRDF Explorer shader, in registry order of [`SHADERS`].
#[must_use]
pub fn shader_models() -> Vec<&'static str> {
    SHADERS.iter().map(|s| s.model).collect()
}

/// The complete shader section of a model (prelude, pieces, `BRDF`), without the
/// `::begin shader` / `::end shader` lines. It refers to the parameters as uniforms.
pub fn shader_glsl(model: &str) -> Result<String> {
    let shader = SHADERS.iter().find(|s| s.model == model).ok_or_else(|| {
        Error::argument(
            "model",
            format!(
                "{}: no BRDF Explorer shader for this model; shaders: {}",
                excerpt(model),
                shader_models().join(", ")
            ),
        )
    })?;
    let mut out = String::from(PRELUDE);
    for piece in shader.pieces {
        out.push('\n');
        out.push_str(piece);
    }
    out.push('\n');
    out.push_str(shader.body);
    Ok(out)
}

/// Text for a comment line in ASCII (some GLSL compilers reject other bytes even in
/// comments, and BRDF Explorer's reader is byte-based): the registry's summaries use Greek
/// letters and a few symbols.
fn ascii(text: &str) -> String {
    let mut out = String::with_capacity(text.len());
    for c in text.chars() {
        let r = match c {
            'π' => "pi",
            'θ' => "theta",
            'φ' => "phi",
            'α' => "alpha",
            'σ' => "sigma",
            'ρ' => "rho",
            'Λ' => "Lambda",
            '·' => "*",
            '−' | '–' | '—' => "-",
            '²' => "^2",
            '³' => "^3",
            '⁴' => "^4",
            'ü' => "u",
            'é' => "e",
            c if c.is_ascii() => {
                out.push(c);
                continue;
            }
            _ => "?",
        };
        out.push_str(r);
    }
    out
}

/// A number as the parameter block writes it: Rust's shortest round-trip form, which C++'s
/// `operator>>` (BRDF Explorer's reader) parses.
fn num(x: f64) -> String {
    format!("{x}")
}

/// Refuses a model instance the shaders do not implement (a non-default variant or choice),
/// naming it; otherwise the comment lines that say which choices the shader fixes.
fn explorer_form(model: &dyn Brdf) -> Result<Vec<String>> {
    let info = model.info();
    let name = info.name;
    if let Some(v) = info.variant {
        return Err(Error::argument(
            "variant",
            format!("{name} {v}: the BRDF Explorer shaders implement the default variant only"),
        ));
    }
    let entry = registry::entry(name)?;
    let choice_specs = (entry.choices)();
    let mut fixed = Vec::new();
    for (choice, value) in model.choices() {
        let spec = choice_specs
            .iter()
            .find(|c| c.name == choice)
            .ok_or_else(|| {
                Error::argument(
                    "model",
                    format!("{name}: choice '{choice}' is not in the registry"),
                )
            })?;
        if value != spec.default {
            return Err(Error::InvalidParam {
                model: name.to_string(),
                name: choice.to_string(),
                message: format!(
                    "{choice}={value} is not implemented by the BRDF Explorer shader, which has {choice}={} only",
                    spec.default
                ),
            });
        }
        fixed.push(format!(
            "# {choice} = {value}: fixed in this shader (the registry also offers {})",
            spec.options
                .iter()
                .filter(|o| **o != value)
                .copied()
                .collect::<Vec<_>>()
                .join(", ")
        ));
    }
    Ok(fixed)
}

/// The one helper of the shaders that needs desktop GLSL (`double`, GLSL 4.00), exactly as
/// `pow1m.glsl` writes it.
const UNIT_DEFECT_DOUBLE: &str = "float bk_unit_defect(vec3 w)
{
    double x = double(w.x);
    double y = double(w.y);
    double z = double(w.z);
    return float(double(1.0) - (x * x + y * y + z * z));
}";

/// Its GLSL ES 3.00 form (no `double`): each square as an exact float32 pair (Dekker's
/// product, Veltkamp split by 4097), subtracted from 1 with error-free sums (Knuth's
/// TwoSum) and the rounding errors added back at the end. It matches the double form to a
/// few 1e-15 where the compiler keeps float32 arithmetic as written; WebGL does not promise
/// that (a compiler may fuse or reorder), and then it is `1 - dot(w, w)` to a few float32
/// roundings, a relative error of `n * 1.2e-7` in `(1 - d)^n`.
const UNIT_DEFECT_ES: &str = "void bk_square_exact(float a, out float hi, out float lo)
{
    float c = 4097.0 * a;
    float ah = c - (c - a);
    float al = a - ah;
    hi = a * a;
    lo = ((ah * ah - hi) + 2.0 * ah * al) + al * al;
}

// s = a + b rounded, e its rounding error (exactly a + b = s + e).
void bk_two_sum(float a, float b, out float s, out float e)
{
    s = a + b;
    float bb = s - a;
    e = (a - (s - bb)) + (b - bb);
}

float bk_unit_defect(vec3 w)
{
    float hx, lx, hy, ly, hz, lz, s, e1, e2, e3;
    bk_square_exact(w.x, hx, lx);
    bk_square_exact(w.y, hy, ly);
    bk_square_exact(w.z, hz, lz);
    bk_two_sum(1.0, -hz, s, e1);
    bk_two_sum(s, -hx, s, e2);
    bk_two_sum(s, -hy, s, e3);
    return s + (((e1 + e2) + e3) - ((lx + ly) + lz));
}";

/// A model's shader for WebGL2 (GLSL ES 3.00), with its uniforms: what `brdfkit view`
/// compiles into the lit sphere and the 3D lobe.
#[derive(Clone, Debug, PartialEq)]
pub struct EsShader {
    /// The model's name (the default variant).
    pub model: &'static str,
    /// `uniform` declarations of the parameters (`float` or `vec3`, named as in the specs),
    /// then [`shader_glsl`] with [`UNIT_DEFECT_DOUBLE`] replaced by its ES 3.00 form. No
    /// `#version` line: the page puts it and its own `main` around this.
    pub source: String,
    /// The parameters as uniforms: name and GLSL type, in spec order.
    pub uniforms: Vec<(&'static str, &'static str)>,
}

/// The GLSL ES 3.00 form of a model instance's shader: the same `BRDF` body as its `.brdf`
/// file (one text, `shader_glsl`), the parameters as uniforms. Refuses what [`brdf_file`]
/// refuses (a model without a shader, a non-default variant or choice).
pub fn shader_glsl_es(model: &dyn Brdf) -> Result<EsShader> {
    explorer_form(model)?;
    let name = registry::entry(model.info().name)?.name;
    let glsl = shader_glsl(name)?;
    let body = if glsl.contains("double") {
        if !glsl.contains(UNIT_DEFECT_DOUBLE) {
            return Err(Error::argument(
                "model",
                format!("{name}: its shader uses double outside bk_unit_defect; no ES 3.00 form"),
            ));
        }
        glsl.replace(UNIT_DEFECT_DOUBLE, UNIT_DEFECT_ES)
    } else {
        glsl
    };
    let uniforms: Vec<(&'static str, &'static str)> = model
        .param_specs()
        .iter()
        .map(|s| {
            (
                s.name,
                match s.kind {
                    ParamKind::Scalar => "float",
                    ParamKind::Rgb => "vec3",
                },
            )
        })
        .collect();
    let mut source = String::new();
    for (n, t) in &uniforms {
        source.push_str(&format!("uniform {t} {n};\n"));
    }
    source.push('\n');
    source.push_str(&body);
    Ok(EsShader {
        model: name,
        source,
        uniforms,
    })
}

/// The `.brdf` file of a model instance: its current parameter values become the defaults,
/// the ranges are its specs'. `origin` is one comment line saying where the values came
/// from. Refuses a non-default variant or choice, naming it.
pub fn brdf_file(model: &dyn Brdf, origin: &str) -> Result<String> {
    let name = model.info().name;
    let entry = registry::entry(name)?;
    let fixed = explorer_form(model)?;
    let glsl = shader_glsl(name)?;

    let mut out = String::from("analytic\n\n");
    out.push_str(&format!(
        "# brdfkit {name} (default variant): {}\n",
        ascii(entry.summary)
    ));
    out.push_str(&format!("# {}\n", ascii(origin)));
    out.push_str(
        "# Written by `brdfkit export-brdf`: the parameter block is the model's ParamSpecs\n\
         # (`brdfkit list`), the shader src/export/glsl/. Regenerate rather than edit.\n",
    );
    for line in &fixed {
        out.push_str(line);
        out.push('\n');
    }
    out.push_str("\n::begin parameters\n");
    let values = model.params();
    let mut o = 0;
    for spec in model.param_specs() {
        match spec.kind {
            ParamKind::Scalar => {
                out.push_str(&format!(
                    "float {} {} {} {}\n",
                    spec.name,
                    num(spec.min),
                    num(spec.max),
                    num(values[o])
                ));
            }
            ParamKind::Rgb => {
                out.push_str(&format!(
                    "# range {} {} {}\ncolor {} {} {} {}\n",
                    spec.name,
                    num(spec.min),
                    num(spec.max),
                    spec.name,
                    num(values[o]),
                    num(values[o + 1]),
                    num(values[o + 2])
                ));
            }
        }
        o += spec.width();
    }
    out.push_str("::end parameters\n\n::begin shader\n\n");
    out.push_str(&glsl);
    out.push_str("\n::end shader\n");
    Ok(out)
}

/// The `.brdf` file of a registered model from its name, variant and `key=value`
/// overrides (which become the defaults).
pub fn brdf_file_for_model(
    name: &str,
    variant: Option<&str>,
    kv: &[(String, String)],
) -> Result<String> {
    let model = registry::build(name, variant, kv)?;
    let origin = if kv.is_empty() {
        "defaults: the registry's".to_string()
    } else {
        let set: Vec<String> = kv.iter().map(|(k, v)| format!("{k}={v}")).collect();
        format!("defaults: the registry's, with {}", set.join(" "))
    };
    brdf_file(model.as_ref(), &origin)
}

/// The `.brdf` file of a fit: the fitted values as the defaults (RGB per channel), the
/// ranges the specs'. `kv` overrides fitted values.
pub fn brdf_file_for_fit(fit: &FitReport, kv: &[(String, String)]) -> Result<String> {
    let mut all = fit.key_values()?;
    all.extend(kv.iter().cloned());
    let model = registry::build(&fit.model, fit.variant_opt(), &all)?;
    let origin = format!(
        "defaults: fitted to {} ({} loss, RMSE {:.6e} 1/sr, {} samples)",
        fit.data.as_deref().unwrap_or("in-memory samples"),
        fit.loss_name,
        fit.rmse,
        fit.samples
    );
    brdf_file(model.as_ref(), &origin)
}

/// True when a BRDF Explorer shader implements the fit as it is: the model has a shader, and
/// the fit is of its default variant with every choice at its default. Otherwise
/// [`crate::fit::refit`] fits the same data to that form (`export-brdf --refit`).
#[must_use]
pub fn has_explorer_form(fit: &FitReport) -> bool {
    let Ok(entry) = registry::entry(&fit.model) else {
        return false;
    };
    shader_models().contains(&entry.name)
        && fit.variant == "default"
        && (entry.choices)().iter().all(|c| {
            fit.choices
                .get(c.name)
                .is_none_or(|v| v.as_str() == c.default)
        })
}

/// One parameter line of a `.brdf` file as BRDF Explorer reads it.
#[derive(Clone, Debug, PartialEq)]
pub enum ExplorerParam {
    /// `float NAME MIN MAX DEFAULT`.
    Float {
        name: String,
        min: f64,
        max: f64,
        default: f64,
    },
    /// `color NAME R G B`, with the range of a preceding `# range NAME MIN MAX` comment.
    Color {
        name: String,
        range: Option<(f64, f64)>,
        default: [f64; 3],
    },
    /// `bool NAME 0|1`.
    Bool { name: String, default: bool },
}

impl ExplorerParam {
    /// The parameter's name.
    #[must_use]
    pub fn name(&self) -> &str {
        match self {
            ExplorerParam::Float { name, .. }
            | ExplorerParam::Color { name, .. }
            | ExplorerParam::Bool { name, .. } => name,
        }
    }
}

/// What a `.brdf` file holds: its parameters and the shader section's text.
#[derive(Clone, Debug, PartialEq)]
pub struct ExplorerFile {
    pub params: Vec<ExplorerParam>,
    pub shader: String,
}

/// Reads a `.brdf` file the way BRDF Explorer does (`BRDFBase::loadBRDF`): the first line
/// `analytic`, `#` comments and blank lines skipped, `::begin`/`::end` sections that do not
/// nest, parameter lines `float`, `color`, `bool`. `what` names the file in errors.
pub fn parse_brdf_file(what: &str, text: &str) -> Result<ExplorerFile> {
    let err = |line: usize, message: String| Error::format(what, format!("line {line}"), message);
    let mut lines = text.lines().enumerate().map(|(i, l)| (i + 1, l));
    match lines.next() {
        Some((_, first)) if first.split_whitespace().next() == Some("analytic") => {}
        _ => return Err(err(1, "expected 'analytic' as the first line".to_string())),
    }
    let mut params = Vec::new();
    let mut shader = String::new();
    let mut section: Option<String> = None;
    let mut pending_range: Option<(String, f64, f64)> = None;
    let number = |line: usize, field: &str, t: Option<&str>| -> Result<f64> {
        t.and_then(|s| s.parse::<f64>().ok())
            .ok_or_else(|| err(line, format!("expected a number for {field}")))
    };
    for (ln, line) in lines {
        let trimmed = line.trim();
        // Blank lines and `#` lines are skipped everywhere, in the shader too (so a GLSL
        // `#define` would be lost: the shaders have none).
        if trimmed.is_empty() {
            continue;
        }
        if let Some(comment) = trimmed.strip_prefix('#') {
            if section.as_deref() == Some("parameters") {
                let t: Vec<&str> = comment.split_whitespace().collect();
                if t.first() == Some(&"range") && t.len() == 4 {
                    pending_range = Some((
                        t[1].to_string(),
                        number(ln, "range min", Some(t[2]))?,
                        number(ln, "range max", Some(t[3]))?,
                    ));
                }
            }
            continue;
        }
        let mut tokens = trimmed.split_whitespace();
        let first = tokens.next().unwrap_or_default();
        match first {
            "::begin" => {
                if let Some(open) = &section {
                    return Err(err(
                        ln,
                        format!("'::begin' inside section '{}'", excerpt(open)),
                    ));
                }
                section = tokens.next().map(str::to_string);
            }
            "::end" => {
                let name = tokens.next().map(str::to_string);
                if name != section {
                    return Err(err(
                        ln,
                        format!(
                            "'::end {}' does not close the open section",
                            excerpt(&name.unwrap_or_default())
                        ),
                    ));
                }
                section = None;
            }
            _ => match section.as_deref() {
                Some("parameters") => {
                    let name = tokens
                        .next()
                        .ok_or_else(|| err(ln, format!("'{}' without a name", excerpt(first))))?
                        .to_string();
                    let p = match first {
                        "float" => ExplorerParam::Float {
                            min: number(ln, "min", tokens.next())?,
                            max: number(ln, "max", tokens.next())?,
                            default: number(ln, "default", tokens.next())?,
                            name,
                        },
                        "color" => {
                            let default = [
                                number(ln, "red", tokens.next())?,
                                number(ln, "green", tokens.next())?,
                                number(ln, "blue", tokens.next())?,
                            ];
                            let range = pending_range
                                .take()
                                .filter(|(n, _, _)| *n == name)
                                .map(|(_, lo, hi)| (lo, hi));
                            ExplorerParam::Color {
                                name,
                                range,
                                default,
                            }
                        }
                        "bool" => ExplorerParam::Bool {
                            default: number(ln, "default", tokens.next())? != 0.0,
                            name,
                        },
                        other => {
                            return Err(err(
                                ln,
                                format!(
                                    "unknown parameter type '{}'; expected float, color or bool",
                                    excerpt(other)
                                ),
                            ))
                        }
                    };
                    if tokens.next().is_some() {
                        return Err(err(ln, "trailing text after the parameter".to_string()));
                    }
                    params.push(p);
                }
                Some("shader") => {
                    shader.push_str(line);
                    shader.push('\n');
                }
                _ => {}
            },
        }
    }
    if let Some(open) = section {
        return Err(err(
            text.lines().count(),
            format!("section '{}' is not closed", excerpt(&open)),
        ));
    }
    Ok(ExplorerFile { params, shader })
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn every_registered_model_has_a_shader_and_no_other() {
        assert_eq!(shader_models(), registry::names());
    }

    #[test]
    fn round_trip_of_a_model_with_color_and_float() {
        let kv = registry::parse_kv(&["kd=0.1,0.2,0.3".into(), "m=0.05".into()]).unwrap();
        let text = brdf_file_for_model("cook-torrance", None, &kv).unwrap();
        assert!(text.starts_with("analytic\n"));
        let file = parse_brdf_file("ct", &text).unwrap();
        assert_eq!(
            file.params[0],
            ExplorerParam::Color {
                name: "kd".into(),
                range: Some((0.0, 1.0)),
                default: [0.1, 0.2, 0.3]
            }
        );
        assert_eq!(
            file.params[2],
            ExplorerParam::Float {
                name: "m".into(),
                min: 1e-3,
                max: 1.0,
                default: 0.05
            }
        );
        assert!(file
            .shader
            .contains("vec3 BRDF(vec3 L, vec3 V, vec3 N, vec3 X, vec3 Y)"));
        assert!(text.contains("# fresnel = schlick: fixed in this shader"));
    }

    #[test]
    fn refuses_variants_and_choices_the_shader_does_not_implement() {
        let err = brdf_file_for_model("ggx", Some("isotropic"), &[])
            .unwrap_err()
            .to_string();
        assert!(
            err.starts_with("variant: ggx isotropic: ") && err.contains("default variant"),
            "{err}"
        );
        let kv = registry::parse_kv(&["fresnel=conductor".into()]).unwrap();
        let err = brdf_file_for_model("cook-torrance", None, &kv)
            .unwrap_err()
            .to_string();
        assert!(
            err.contains("fresnel=conductor is not implemented")
                && err.contains("fresnel=schlick only"),
            "{err}"
        );
        let kv = registry::parse_kv(&["g=vcavity".into()]).unwrap();
        let err = brdf_file_for_model("beckmann", None, &kv)
            .unwrap_err()
            .to_string();
        assert!(err.contains("g=vcavity"), "{err}");
    }

    #[test]
    fn parser_rejects_what_brdf_explorer_rejects() {
        let ok = "analytic\n::begin parameters\nfloat m 0 1 0.5\n::end parameters\n";
        assert!(parse_brdf_file("x", ok).is_ok());
        for (bad, want) in [
            ("measured\n", "line 1: expected 'analytic'"),
            (
                "analytic\n::begin parameters\nfloat m 0 1\n::end parameters\n",
                "line 3: expected a number for default",
            ),
            (
                "analytic\n::begin parameters\nint m 0 1 0\n::end parameters\n",
                "unknown parameter type 'int'",
            ),
            (
                "analytic\n::begin parameters\nfloat m 0 1 0.5\n",
                "section 'parameters' is not closed",
            ),
            (
                "analytic\n::begin parameters\n::begin shader\n",
                "line 3: '::begin' inside section",
            ),
            (
                "analytic\n::begin shader\n::end parameters\n",
                "does not close",
            ),
        ] {
            let e = parse_brdf_file("x", bad).unwrap_err().to_string();
            assert!(e.contains(want), "{bad:?}: {e}");
        }
    }
}
