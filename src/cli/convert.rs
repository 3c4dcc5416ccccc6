//! `brdfkit convert IN OUT [--to FORMAT] [--material NAME] [--units deg|rad]`.
//!
//! Converts between measured-data formats. The output format comes from `--to` or OUT's
//! extension (`.binary`, `.csv`, `.json`):
//!
//! * to MERL `.binary`: from a MERL file (rewritten), from an NBRDF material (the network at
//!   every bin centre), or from samples (binned: each bin holds the mean of its samples,
//!   bins without samples are marked −1);
//! * to CSV / JSON samples: from anything `read_samples` reads (MERL: valid bin centres;
//!   NBRDF: the material at the MERL bin centres), negative values kept as computed.
//!
//! The work is [`brdfkit::data::convert::convert`]: `--gamut clamp` sets negative channels to
//! 0, and a conversion that would leave samples behind (negative channels or below-horizon
//! samples a MERL table cannot hold) is refused, saying how many and why, unless
//! `--allow-drop`. Every write is atomic: a failed or refused conversion leaves no file.

use brdfkit::data::convert::{convert, ConvertOptions, Gamut};
use brdfkit::data::format::{detect, Format, ReadOptions};
use brdfkit::data::samples_file::Units;
use std::path::PathBuf;

/// Arguments of `brdfkit convert`.
#[derive(clap::Args, Debug, Clone)]
pub struct ConvertArgs {
    /// The file to read.
    pub input: PathBuf,
    /// The file to write.
    pub output: PathBuf,
    /// The output format (merl, csv, json); default: from OUT's extension.
    #[arg(long)]
    pub to: Option<String>,
    /// The material of an NBRDF weights file (e.g. gold-metallic-paint).
    #[arg(long)]
    pub material: Option<String>,
    /// The most samples the data file may give (refused from its header or as rows are
    /// counted, before they are allocated).
    #[arg(long, value_name = "N", default_value_t = brdfkit::data::DEFAULT_MAX_SAMPLES)]
    pub max_samples: u64,
    /// Angle unit of CSV/JSON output.
    #[arg(long, default_value = "deg", value_parser = ["deg", "rad"])]
    pub units: String,
    /// Illuminant of the spectral → sRGB conversion of Cornell files: D65 (default) or E
    /// (pbrt-v2's choice).
    #[arg(long, default_value = "D65")]
    pub illuminant: String,
    /// Negative (out-of-gamut) channels: keep (as computed; a MERL table cannot hold them,
    /// so those samples would be left behind) or clamp (set to 0).
    #[arg(long, default_value = "keep", value_name = "keep|clamp")]
    pub gamut: String,
    /// Write even when samples are left behind (the message still counts them).
    #[arg(long)]
    pub allow_drop: bool,
    /// Print the conversion report as JSON on stdout.
    #[arg(long)]
    pub json: bool,
}

/// Runs `brdfkit convert`: the library's [`convert`], then its report on one line.
pub fn run(args: &ConvertArgs) -> anyhow::Result<()> {
    // First: an output that is the input is refused whatever its extension says.
    brdfkit::data::atomic::refuse_same_file(&args.input, &args.output)?;
    let to = match &args.to {
        Some(name) => Format::parse(name)?,
        None => Format::from_extension(&args.output)?,
    };
    let from = detect(&args.input)?;
    let opts = ConvertOptions {
        to,
        read: options(args, from)?,
        units: if args.units == "rad" {
            Units::Radians
        } else {
            Units::Degrees
        },
        gamut: Gamut::parse(&args.gamut)?,
        allow_drop: args.allow_drop,
    };
    let report = convert(&args.input, &args.output, &opts).map_err(material_flag)?;
    if args.json {
        println!("{}", serde_json::to_string_pretty(&report)?);
    }
    eprintln!("wrote {} ({})", args.output.display(), report.summary());
    Ok(())
}

fn options(args: &ConvertArgs, from: Format) -> anyhow::Result<ReadOptions> {
    Ok(ReadOptions {
        format: Some(from),
        material: args.material.clone(),
        illuminant: args
            .illuminant
            .parse()
            .map_err(|e| anyhow::anyhow!("--illuminant {}: {e}", args.illuminant))?,
        max_samples: args.max_samples,
    })
}

/// The library's error on its `material` argument, shown with this command's flag.
fn material_flag(e: brdfkit::Error) -> anyhow::Error {
    match e {
        brdfkit::Error::InvalidArgument { param, message } if param == "material" => {
            anyhow::anyhow!("--material NAME: {message}")
        }
        e => e.into(),
    }
}
