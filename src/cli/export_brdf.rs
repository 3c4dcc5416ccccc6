//! `brdfkit export-brdf MODEL|FIT.json [--variant V] [-p key=value]... [--refit] [--json]
//! [-o FILE.brdf]`: a model (its defaults, or -p values as the defaults) or a fit (its fitted
//! values as the defaults) as a Disney BRDF Explorer `.brdf` file. `--refit` fits a fit's
//! data to the model's default variant and choices when the shader lacks the fit's.

use super::{emit, Usage};
use anyhow::Result;
use brdfkit::export::brdf::{brdf_file_for_fit, brdf_file_for_model};
use brdfkit::fit::{FitReport, RefitTarget};
use brdfkit::registry;
use clap::Args;
use std::path::{Path, PathBuf};

#[derive(Args, Debug)]
pub struct ExportBrdfArgs {
    /// A model name (`brdfkit list`) or a fit file (`brdfkit fit ... -o FIT.json`).
    #[arg(value_name = "MODEL|FIT.json")]
    pub source: String,
    /// A named variant of the model (the shaders implement the default variant only).
    #[arg(long)]
    pub variant: Option<String>,
    /// A parameter, key=value (repeatable), written as its default; overrides a fitted value.
    #[arg(short = 'p', long = "param", value_name = "KEY=VALUE")]
    pub params: Vec<String>,
    /// When the fit's variant or choices have no shader, fit its data (still at the path the
    /// fit file records) to the model's default variant and choices, export that and report
    /// the loss the change costs.
    #[arg(long)]
    pub refit: bool,
    /// Print a JSON report on stdout (the refit's losses, and the file as text).
    #[arg(long)]
    pub json: bool,
    /// Write to this file (atomically) instead of stdout.
    #[arg(short = 'o', long, value_name = "FILE.brdf")]
    pub output: Option<PathBuf>,
}

/// A source is a model when it is a registered name; otherwise a fit file when it names an
/// existing file or ends in `.json`; anything else is reported as an unknown model.
fn is_fit_file(source: &str) -> bool {
    let p = Path::new(source);
    registry::entry(source).is_err() && (p.is_file() || p.extension().is_some_and(|e| e == "json"))
}

pub fn run(args: &ExportBrdfArgs) -> Result<()> {
    let kv = registry::parse_kv(&args.params)?;
    let mut refitted = None;
    let text = if is_fit_file(&args.source) {
        if let Some(out) = &args.output {
            brdfkit::data::atomic::refuse_same_file(Path::new(&args.source), out)?;
        }
        let fit = FitReport::load(Path::new(&args.source))?;
        if let Some(v) = &args.variant {
            return Err(Usage(format!(
                "--variant {}: a fit file has its own variant ('{}'); --variant applies to a model name",
                brdfkit::error::excerpt(v),
                brdfkit::error::excerpt(&fit.variant)
            ))
            .into());
        }
        let (fit, r) = super::export::refit_if_asked(
            fit,
            Path::new(&args.source),
            RefitTarget::BrdfExplorer,
            args.refit,
        )?;
        refitted = r;
        brdf_file_for_fit(&fit, &kv)?
    } else {
        if args.refit {
            return Err(Usage(
                "--refit applies to a fit file (its data are fitted again); a model name has no data".into(),
            )
            .into());
        }
        brdf_file_for_model(&args.source, args.variant.as_deref(), &kv)?
    };
    match &args.output {
        Some(p) => brdfkit::data::atomic::write_bytes_atomic(p, text.as_bytes())?,
        None if !args.json => emit(&text)?,
        None => {}
    }
    super::export::report(refitted.as_ref(), &text, args.json)
}
