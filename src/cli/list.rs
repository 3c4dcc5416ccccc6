//! `brdfkit list [--json]`: every registered model with its variants and their claims, its
//! numeric parameters (range, default, scale) and its discrete choices.

use super::{emit, Status};
use brdfkit::model::params::{ParamKind, Scale};
use brdfkit::registry;
use clap::Args;
use std::fmt::Write;

#[derive(Debug, Args)]
pub struct ListArgs {
    /// Print a JSON array instead of the text listing.
    #[arg(long)]
    pub json: bool,
}

pub fn run(args: &ListArgs) -> anyhow::Result<Status> {
    let items = registry::catalog()?;
    if args.json {
        emit(&(serde_json::to_string_pretty(&items)? + "\n"))?;
        return Ok(Status::Success);
    }
    let mut s = String::new();
    for m in &items {
        writeln!(s, "{}  {}", m.model, m.summary)?;
        for v in &m.variants {
            let claims = if v.claims.is_empty() {
                "claims nothing".to_string()
            } else {
                v.claims.join(", ")
            };
            let iso = if v.isotropic { "" } else { ", anisotropic" };
            writeln!(s, "  variant {:<10} {claims}{iso}", v.name)?;
        }
        for p in &m.params {
            let kind = match p.kind {
                ParamKind::Scalar => "",
                ParamKind::Rgb => " rgb",
            };
            let scale = match p.scale {
                Scale::Linear => "linear",
                Scale::Log => "log",
            };
            writeln!(
                s,
                "  param   {:<10} [{}, {}] default {} {scale}{kind}  {}",
                p.name, p.min, p.max, p.default, p.doc
            )?;
        }
        for c in &m.choices {
            writeln!(
                s,
                "  choice  {:<10} {} (default {})  {}",
                c.name,
                c.options.join("|"),
                c.default,
                c.doc
            )?;
        }
    }
    emit(&s)?;
    Ok(Status::Success)
}
