//! `brdfkit eval`: f_r per RGB channel (1/sr, no cosine) of a model, a fit file or a measured
//! source, at one direction pair (`--wi THETA,PHI --wo THETA,PHI`) or at many (`--dirs FILE`).
//!
//! | source | how |
//! |---|---|
//! | `MODEL [--variant V] [-p key=value]...` | the registry (`brdfkit list`) |
//! | `--fit FIT.json [-p ...]` | the model and values of a fit file; `-p` overrides them |
//! | `--data FILE` | a measured source: RGL `.bsdf` (its own interpolant), MERL `.binary` (nearest bin, or `--interpolate`), Cornell `.brdf` (its scattered-data interpolant, D65), NBRDF weights (`--material NAME`) |
//!
//! **DIRS file** (`--dirs FILE`, `-` for stdin): one direction pair per line as six
//! comma-separated numbers `wi.x,wi.y,wi.z,wo.x,wo.y,wo.z`, unit vectors (length within
//! [`pairs::UNIT_TOLERANCE`] of 1) in the local frame (normal +z, tangent x); blank lines and lines
//! starting with `#` are skipped. Directions below the horizon are allowed (f_r = 0). The
//! batch goes through the model's rayon `eval_batch`; with `--f32`, through `eval_batch_f32`
//! (directions rounded to f32, the f32 vector path where the model has one, `BRDFKIT_SIMD`
//! respected). With `--json` the output is one object with `values: [[r, g, b], ...]` in
//! input order and `precision` (`f64` or `f32`); without, one `r g b` line per pair.

use super::{emit, variant_name, Status, Usage};
use brdfkit::data::format::detect;
use brdfkit::data::pairs::{self, read_pairs};
use brdfkit::data::{open_measured, Lookup, MeasuredOptions};
use brdfkit::geometry::spherical_direction;
use brdfkit::model::params::{unpack, ParamKind};
use brdfkit::simd::{PairsSoa, RgbSoa};
use brdfkit::spectral::Illuminant;
use brdfkit::{registry, Brdf, Rgb};
use clap::Args;
use glam::DVec3;
use serde_json::{json, Map, Value};
use std::path::{Path, PathBuf};

const DIRS_HELP: &str = "DIRS file: one pair per line, six comma-separated numbers \
wi.x,wi.y,wi.z,wo.x,wo.y,wo.z (unit vectors, |len - 1| <= 1e-6; normal +z, tangent x); \
blank lines and lines starting with # are skipped; '-' reads stdin. Output: with --json one \
object whose \"values\" holds [r, g, b] per pair in input order; without, one 'r g b' line \
per pair. Measured sources (--data): RGL .bsdf, MERL .binary, Cornell .brdf, NBRDF weights \
(--material).";

#[derive(Debug, Args)]
#[command(after_help = DIRS_HELP)]
pub struct EvalArgs {
    /// The model (see `brdfkit list`); not with --data, optional with --fit.
    #[arg(required_unless_present_any = ["fit", "data"], conflicts_with = "data")]
    pub model: Option<String>,
    /// Evaluate the model of a fit file (`brdfkit fit ... -o FIT.json`); -p overrides its values.
    #[arg(long, value_name = "FIT.json", conflicts_with = "data")]
    pub fit: Option<PathBuf>,
    /// Evaluate a measured source: RGL .bsdf, MERL .binary, Cornell .brdf or NBRDF weights.
    #[arg(long, value_name = "FILE", conflicts_with_all = ["variant", "params"])]
    pub data: Option<PathBuf>,
    /// The material of an NBRDF weights file (with --data).
    #[arg(long, requires = "data")]
    pub material: Option<String>,
    /// MERL tables: trilinear interpolation between bin centres instead of the nearest bin.
    #[arg(long, requires = "data")]
    pub interpolate: bool,
    /// A named variant (default: the model's default form).
    #[arg(long)]
    pub variant: Option<String>,
    /// A parameter, key=value (repeatable); RGB values take one number or three, comma-separated.
    #[arg(short = 'p', long = "param", value_name = "KEY=VALUE")]
    pub params: Vec<String>,
    /// Light direction θ,φ (radians unless --deg).
    #[arg(long, value_name = "THETA,PHI", value_parser = parse_angles, allow_hyphen_values = true,
          required_unless_present = "dirs", conflicts_with = "dirs")]
    pub wi: Option<(f64, f64)>,
    /// View direction θ,φ (radians unless --deg).
    #[arg(long, value_name = "THETA,PHI", value_parser = parse_angles, allow_hyphen_values = true,
          required_unless_present = "dirs", conflicts_with = "dirs")]
    pub wo: Option<(f64, f64)>,
    /// Many direction pairs from a file (see below; '-' for stdin), evaluated in one batch.
    #[arg(long, value_name = "DIRS")]
    pub dirs: Option<String>,
    /// With --dirs: evaluate in single precision (`eval_batch_f32`: directions rounded to
    /// f32, f32 lanes on the vector path); the values printed are the f32 results.
    #[arg(long = "f32")]
    pub single: bool,
    /// Read the angles in degrees.
    #[arg(long, conflicts_with = "dirs")]
    pub deg: bool,
    /// Print a JSON object.
    #[arg(long)]
    pub json: bool,
}

/// Parses `THETA,PHI`: two finite numbers separated by a comma.
fn parse_angles(text: &str) -> Result<(f64, f64), String> {
    let bad = || {
        format!("expected THETA,PHI (two numbers, e.g. 0.5,1.2 or with --deg 30,180), got '{text}'")
    };
    let (a, b) = text.split_once(',').ok_or_else(bad)?;
    let theta: f64 = a.trim().parse().map_err(|_| bad())?;
    let phi: f64 = b.trim().parse().map_err(|_| bad())?;
    if theta.is_finite() && phi.is_finite() {
        Ok((theta, phi))
    } else {
        Err(bad())
    }
}

/// The direction of `(θ, φ)`, checking `θ ∈ [0, π]` (below the horizon is allowed: f_r = 0).
fn direction(flag: &str, (theta, phi): (f64, f64), deg: bool) -> anyhow::Result<DVec3> {
    let (t, p) = if deg {
        (theta.to_radians(), phi.to_radians())
    } else {
        (theta, phi)
    };
    if !(0.0..=std::f64::consts::PI).contains(&t) {
        let range = if deg {
            "[0, 180] degrees"
        } else {
            "[0, π] radians (or pass --deg)"
        };
        return Err(Usage(format!("{flag}: θ = {theta} is outside {range}")).into());
    }
    Ok(spherical_direction(t, p))
}

/// Rows of `N` comma-separated numbers for `probe` (the library's
/// [`brdfkit::data::pairs::parse_rows`]; `name` names the text in errors).
pub fn parse_rows<const N: usize>(
    name: &str,
    text: &str,
    fields: [&str; N],
) -> Result<Vec<(usize, [f64; N])>, Usage> {
    pairs::parse_rows(Path::new(name), text, fields).map_err(|e| Usage(e.to_string()))
}

/// A measured source as a [`Brdf`] ([`open_measured`], which refuses the flags that apply to
/// another format).
fn open_data(
    path: &Path,
    material: Option<&str>,
    interpolate: bool,
) -> anyhow::Result<Box<dyn Brdf>> {
    let format = detect(path)?;
    let opts = MeasuredOptions {
        format: Some(format),
        material: material.map(str::to_string),
        lookup: if interpolate {
            Lookup::Interpolated
        } else {
            Lookup::Nearest
        },
        illuminant: Illuminant::D65,
    };
    open_measured(path, &opts).map_err(|e| match e {
        brdfkit::Error::InvalidArgument { param, message } if param == "material" => {
            Usage(format!("--material NAME: {message}")).into()
        }
        e => e.into(),
    })
}

/// The model a command line names (registry, fit file or measured source).
fn build(args: &EvalArgs) -> anyhow::Result<Box<dyn Brdf>> {
    if let Some(path) = &args.data {
        return open_data(path, args.material.as_deref(), args.interpolate);
    }
    let user_kv = registry::parse_kv(&args.params)?;
    let model = match &args.fit {
        Some(path) => {
            let fit = brdfkit::fit::FitReport::load(path)?;
            if let Some(m) = &args.model {
                if *m != fit.model {
                    return Err(Usage(format!(
                        "{}: the fit file is for model '{}', not '{m}'",
                        path.display(),
                        fit.model
                    ))
                    .into());
                }
            }
            if let Some(v) = &args.variant {
                if *v != fit.variant {
                    return Err(Usage(format!(
                        "{}: the fit file is for variant '{}', not '{v}'",
                        path.display(),
                        fit.variant
                    ))
                    .into());
                }
            }
            let mut kv = fit.key_values()?;
            kv.extend(user_kv);
            registry::build(&fit.model, fit.variant_opt(), &kv)?
        }
        None => {
            let name = args.model.as_deref().unwrap_or_default();
            registry::build(name, args.variant.as_deref(), &user_kv)?
        }
    };
    Ok(model)
}

/// The model's parameters and choices as JSON maps (empty for measured sources).
fn describe(model: &dyn Brdf) -> anyhow::Result<(Map<String, Value>, Map<String, Value>)> {
    let specs = model.param_specs();
    let named = unpack(model.info().name, &specs, &model.params())?;
    let mut params = Map::new();
    for (spec, v) in specs.iter().zip(&named) {
        let jv = match spec.kind {
            ParamKind::Scalar => json!(v.x),
            ParamKind::Rgb => json!([v.x, v.y, v.z]),
        };
        params.insert(spec.name.to_string(), jv);
    }
    let choices: Map<String, Value> = model
        .choices()
        .into_iter()
        .map(|(k, v)| (k.to_string(), Value::String(v)))
        .collect();
    Ok((params, choices))
}

pub fn run(args: &EvalArgs) -> anyhow::Result<Status> {
    let model = build(args)?;
    let info = model.info();
    let (params, choices) = describe(model.as_ref())?;
    let source = args.data.as_ref().map(|p| p.display().to_string());

    if let Some(dirs) = &args.dirs {
        let pairs = read_pairs(dirs)?;
        let values = if args.single {
            brdfkit::simd::level_from_env()?;
            let soa = PairsSoa::<f32>::from_pairs(&pairs);
            let mut out = RgbSoa::<f32>::zeros(pairs.len());
            model.eval_batch_f32(&soa, &mut out);
            out.to_rgb()
        } else {
            let mut values = vec![Rgb::ZERO; pairs.len()];
            model.eval_batch(&pairs, &mut values);
            values
        };
        let text = if args.json {
            let rows: Vec<[f64; 3]> = values.iter().map(|v| v.to_array()).collect();
            let obj = json!({
                "model": info.name,
                "variant": variant_name(info.variant),
                "source": source,
                "params": params,
                "choices": choices,
                "count": pairs.len(),
                "precision": if args.single { "f32" } else { "f64" },
                "values": rows,
            });
            serde_json::to_string(&obj)? + "\n"
        } else {
            let mut s = String::with_capacity(pairs.len() * 48);
            for v in &values {
                s.push_str(&format!("{:.9e} {:.9e} {:.9e}\n", v.x, v.y, v.z));
            }
            s
        };
        emit(&text)?;
        return Ok(Status::Success);
    }

    if args.single {
        return Err(
            Usage("--f32 needs --dirs (a batch; one pair is evaluated in f64)".into()).into(),
        );
    }
    // clap guarantees --wi and --wo without --dirs.
    let (Some(wi), Some(wo)) = (args.wi, args.wo) else {
        return Err(Usage("--wi and --wo (or --dirs FILE) are required".into()).into());
    };
    let wi = direction("--wi", wi, args.deg)?;
    let wo = direction("--wo", wo, args.deg)?;
    let value = model.eval(wi, wo);

    if args.json {
        let mut obj = json!({
            "model": info.name,
            "variant": variant_name(info.variant),
            "params": params,
            "choices": choices,
            "wi": wi.to_array(),
            "wo": wo.to_array(),
            "value": value.to_array(),
        });
        if let Some(s) = source {
            obj["source"] = json!(s);
        }
        emit(&(serde_json::to_string_pretty(&obj)? + "\n"))?;
    } else {
        let mut p: Vec<String> = params.iter().map(|(k, v)| format!("{k}={v}")).collect();
        p.extend(
            choices
                .iter()
                .map(|(k, v)| format!("{k}={}", v.as_str().unwrap_or(""))),
        );
        let what = source.unwrap_or_else(|| p.join(" "));
        emit(&format!(
            "{} ({}) {}\nf_r = {:.6e} {:.6e} {:.6e} 1/sr\n",
            info.name,
            variant_name(info.variant),
            what,
            value.x,
            value.y,
            value.z
        ))?;
    }
    Ok(Status::Success)
}
