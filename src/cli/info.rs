//! `brdfkit info FILE [--json]`: what a measured-data file holds.
//!
//! Prints the format, the number of samples (or table entries, or NBRDF materials), the
//! channels, the angular coverage, the value range and the counts of invalid and
//! below-horizon samples. `--json` prints the same as one JSON object (keys `file`,
//! `format`, `samples`, `channels`, `theta_i_deg`, `theta_o_deg`, `delta_phi_deg`,
//! `value_range`, `invalid`, `below_horizon`, `notes`, and `materials` for NBRDF files).

use brdfkit::data::format::{detect, info, info_json, Format};
use brdfkit::data::nbrdf::NbrdfFile;
use brdfkit::data::FileInfo;
use std::path::PathBuf;

/// Arguments of `brdfkit info`.
#[derive(clap::Args, Debug, Clone)]
pub struct InfoArgs {
    /// The file to describe (.binary, .csv, .json, NBRDF weights .json).
    pub file: PathBuf,
    /// Print one JSON object instead of text.
    #[arg(long)]
    pub json: bool,
}

/// The report `run` prints.
pub fn report(args: &InfoArgs) -> anyhow::Result<String> {
    if args.json {
        return Ok(serde_json::to_string_pretty(&info_json(&args.file)?)?);
    }
    let fi = info(&args.file)?;
    let materials = if detect(&args.file)? == Format::Nbrdf {
        let f = NbrdfFile::read(&args.file)?;
        Some(f.names().iter().map(|s| s.to_string()).collect::<Vec<_>>())
    } else {
        None
    };
    Ok(text(&fi, materials.as_deref()))
}

fn text(fi: &FileInfo, materials: Option<&[String]>) -> String {
    let range = |r: Option<[f64; 2]>| {
        r.map_or_else(|| "-".to_string(), |[a, b]| format!("{a:.3}° … {b:.3}°"))
    };
    let mut out = String::new();
    let mut line = |k: &str, v: String| out.push_str(&format!("{k:<14}{v}\n"));
    line("file", fi.file.display().to_string());
    line("format", fi.format.clone());
    line(
        if materials.is_some() {
            "materials"
        } else {
            "samples"
        },
        fi.samples.to_string(),
    );
    line("channels", fi.channels.join(", "));
    if materials.is_none() {
        line("theta_i", range(fi.theta_i_deg));
        line("theta_o", range(fi.theta_o_deg));
        line("phi_o - phi_i", range(fi.delta_phi_deg));
        let vr = fi.value_range.map_or_else(
            || "-".to_string(),
            |r| {
                ["r", "g", "b"]
                    .iter()
                    .zip(r)
                    .map(|(c, [a, b])| format!("{c} {a:.6e} … {b:.6e}"))
                    .collect::<Vec<_>>()
                    .join("; ")
            },
        );
        line("f_r (1/sr)", vr);
        line("invalid", fi.invalid.to_string());
        line("below horizon", fi.below_horizon.to_string());
    }
    for n in &fi.notes {
        if materials.is_some() && n.starts_with("materials:") {
            continue;
        }
        line("note", n.clone());
    }
    if let Some(m) = materials {
        for name in m {
            line("material", name.clone());
        }
    }
    out
}

/// Runs `brdfkit info`.
pub fn run(args: &InfoArgs) -> anyhow::Result<()> {
    print!("{}", report(args)?);
    Ok(())
}
