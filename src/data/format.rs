//! Format detection and the one entry point that reads any supported file as a
//! [`SampleSet`] ([`read_samples`]) or summarises it ([`info`]).
//!
//! Detection looks at the content first (magic bytes), then the extension:
//!
//! | format | recognised by |
//! |---|---|
//! | `merl` | 12-byte header of three int32 (90, 90, 180), or `.binary` |
//! | `rgl` | magic `tensor_file\0`, or `.bsdf` |
//! | `json` (samples) | a JSON object with `"format": "brdfkit-samples"` |
//! | `nbrdf` | any other JSON object (`.json`): material name → MLP weights |
//! | `csv` | first line `# brdfkit samples v1`, or `.csv` |
//! | `cornell` | `.brdf` |
//! | `nk` | `.yml` / `.yaml` |
//!
//! An RGL `.bsdf` file is read as samples on a grid: the file's own θi nodes (below 90°) ×
//! [`RGL_THETA_O`] θo × [`RGL_PHI_O`] Δφ bin centres. An n,k file is a refractive index, not a
//! reflectance measurement: `info` describes it, `read_samples` refuses it.

use super::echo;
use super::merl::{MerlTable, HEADER_BYTES};
use super::nbrdf::NbrdfFile;
use super::samples_file::{self, Units, CSV_MAGIC, JSON_FORMAT};
use super::{cornell, nk, rgl};
use super::{FileInfo, Provenance, SampleSet, DEFAULT_MAX_SAMPLES};
use crate::error::{Error, Result};
use crate::spectral::Illuminant;
use std::io::Read;
use std::path::Path;

/// A file format brdfkit knows about.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub enum Format {
    Merl,
    Nbrdf,
    Csv,
    Json,
    Cornell,
    Rgl,
    Nk,
}

/// θo samples per θi node when an RGL file is read as samples.
pub const RGL_THETA_O: usize = 45;
/// Δφ samples per (θi, θo) when an RGL file is read as samples.
pub const RGL_PHI_O: usize = 90;

impl Format {
    /// Every format name, as `--to` accepts it.
    pub const NAMES: [&'static str; 7] = ["merl", "nbrdf", "csv", "json", "cornell", "rgl", "nk"];

    /// The format's name.
    #[must_use]
    pub fn name(self) -> &'static str {
        match self {
            Format::Merl => "merl",
            Format::Nbrdf => "nbrdf",
            Format::Csv => "csv",
            Format::Json => "json",
            Format::Cornell => "cornell",
            Format::Rgl => "rgl",
            Format::Nk => "nk",
        }
    }

    /// Parses a format name (`binary` is accepted for `merl`).
    pub fn parse(name: &str) -> Result<Self> {
        let f = match name.to_ascii_lowercase().as_str() {
            "merl" | "binary" => Format::Merl,
            "nbrdf" => Format::Nbrdf,
            "csv" => Format::Csv,
            "json" => Format::Json,
            "cornell" => Format::Cornell,
            "rgl" | "bsdf" => Format::Rgl,
            "nk" | "yml" | "yaml" => Format::Nk,
            _ => {
                return Err(Error::argument(
                    "format",
                    format!(
                        "unknown format '{}'; expected one of: {}",
                        echo(name),
                        Self::NAMES.join(", ")
                    ),
                ))
            }
        };
        Ok(f)
    }

    /// The format an output path's extension asks for (`.binary`, `.csv`, `.json`).
    pub fn from_extension(path: &Path) -> Result<Self> {
        let ext = path
            .extension()
            .map(|e| e.to_string_lossy().to_ascii_lowercase())
            .unwrap_or_default();
        match ext.as_str() {
            "binary" => Ok(Format::Merl),
            "csv" => Ok(Format::Csv),
            "json" => Ok(Format::Json),
            "brdf" => Ok(Format::Cornell),
            "bsdf" => Ok(Format::Rgl),
            "yml" | "yaml" => Ok(Format::Nk),
            _ => Err(Error::argument(
                "output",
                format!(
                    "{}: cannot tell the format from the extension '{}'; use .binary, .csv or .json (or name the format)",
                    path.display(),
                    echo(&ext)
                ),
            )),
        }
    }
}

/// How to read a file.
#[derive(Clone, Debug, PartialEq)]
pub struct ReadOptions {
    /// Skip detection and read as this format.
    pub format: Option<Format>,
    /// The material of an NBRDF weights file.
    pub material: Option<String>,
    /// The illuminant of the spectral → sRGB conversion of Cornell files (D65 by default;
    /// pbrt-v2 used E).
    pub illuminant: Illuminant,
    /// The most samples a file may give ([`DEFAULT_MAX_SAMPLES`] by default); a file with
    /// more, or an RGL grid that would make more, is refused before they are allocated.
    pub max_samples: u64,
}

impl Default for ReadOptions {
    fn default() -> Self {
        ReadOptions {
            format: None,
            material: None,
            illuminant: Illuminant::default(),
            max_samples: DEFAULT_MAX_SAMPLES,
        }
    }
}

/// Detects a file's format from its first bytes, then its extension.
pub fn detect(path: &Path) -> Result<Format> {
    let mut head = Vec::with_capacity(4096);
    std::fs::File::open(path)
        .and_then(|f| f.take(4096).read_to_end(&mut head))
        .map_err(|e| Error::io(path, e))?;
    if head.starts_with(b"tensor_file\0") {
        return Ok(Format::Rgl);
    }
    if head.len() >= HEADER_BYTES {
        let dims: Vec<i32> = head[..12]
            .chunks_exact(4)
            .map(|c| i32::from_le_bytes([c[0], c[1], c[2], c[3]]))
            .collect();
        if dims == [90, 90, 180] {
            return Ok(Format::Merl);
        }
    }
    let text = String::from_utf8_lossy(&head);
    let trimmed = text.trim_start();
    if trimmed.starts_with(CSV_MAGIC.trim_end_matches("units=").trim_end()) {
        return Ok(Format::Csv);
    }
    if trimmed.starts_with('{') {
        let compact: String = text.chars().filter(|c| !c.is_whitespace()).collect();
        if compact.contains(&format!("\"format\":\"{JSON_FORMAT}\"")) {
            return Ok(Format::Json);
        }
        // NBRDF files open with a material name and its `w1`; a samples file whose `format`
        // key comes late (beyond 4 KB) is still recognised by the JSON reader's own check.
        if compact.contains("\"w1\":") {
            return Ok(Format::Nbrdf);
        }
        return Ok(Format::Json);
    }
    Format::from_extension(path).map_err(|_| Error::Format {
        path: path.to_path_buf(),
        location: "byte 0".into(),
        message: "unrecognised format: not a MERL .binary (header 90, 90, 180), RGL tensor file, brdfkit CSV/JSON samples or NBRDF weights".into(),
    })
}

/// Reads any supported file as samples. MERL tables give their valid bin centres above the
/// horizon; an NBRDF file needs `material` and gives that network at the MERL bin centres.
pub fn read_samples(path: &Path, opts: &ReadOptions) -> Result<SampleSet> {
    let format = match opts.format {
        Some(f) => f,
        None => detect(path)?,
    };
    match format {
        Format::Merl => {
            let table = MerlTable::read(path)?;
            Ok(table.to_samples(Provenance {
                file: Some(path.to_path_buf()),
                format: "merl".into(),
                colour: None,
                isotropic: true,
                notes: vec!["MERL bin centres (valid bins above the horizon)".into()],
            }))
        }
        Format::Nbrdf => {
            let file = NbrdfFile::read(path)?;
            let m = file.require(opts.material.as_deref())?;
            file.to_samples(&m.name)
        }
        Format::Csv => samples_file::read_csv_limited(path, opts.max_samples),
        Format::Json => samples_file::read_json_limited(path, opts.max_samples),
        Format::Cornell => cornell::read_limited(path, opts.illuminant, opts.max_samples),
        Format::Rgl => {
            let brdf = rgl::RglBsdf::open(path)?;
            let n = brdf.sample_count(None, RGL_THETA_O, RGL_PHI_O);
            Error::check_limit(
                &format!("{}: samples of the RGL grid", path.display()),
                n,
                opts.max_samples,
                "max_samples",
            )?;
            Ok(brdf.to_samples(None, RGL_THETA_O, RGL_PHI_O))
        }
        Format::Nk => Err(Error::format(
            path,
            "format",
            "an n,k file is a refractive index, not reflectance samples; its summary (info) describes it",
        )),
    }
}

/// Summarises any supported file (what `brdfkit info` prints).
pub fn info(path: &Path) -> Result<FileInfo> {
    match detect(path)? {
        Format::Merl => Ok(MerlTable::read(path)?.info(path)),
        Format::Nbrdf => Ok(NbrdfFile::read(path)?.info()),
        f @ (Format::Csv | Format::Json) => {
            let set = read_samples(
                path,
                &ReadOptions {
                    format: Some(f),
                    ..ReadOptions::default()
                },
            )?;
            Ok(FileInfo::from_samples(path.to_path_buf(), &set))
        }
        Format::Cornell => cornell::info(path),
        Format::Rgl => rgl::info(path),
        Format::Nk => nk::info(path),
    }
}

/// [`info`] as the JSON object `brdfkit info --json` prints: the [`FileInfo`] fields, and
/// `materials` (the names) for an NBRDF weights file.
pub fn info_json(path: &Path) -> Result<serde_json::Value> {
    let fi = info(path)?;
    let mut v = serde_json::to_value(&fi)
        .map_err(|e| Error::encode(path.display().to_string(), "JSON", e))?;
    if detect(path)? == Format::Nbrdf {
        let names = NbrdfFile::read(path)?
            .names()
            .iter()
            .map(|s| s.to_string())
            .collect::<Vec<_>>();
        if let Some(obj) = v.as_object_mut() {
            obj.insert("materials".into(), serde_json::json!(names));
        }
    }
    Ok(v)
}

/// Writes samples in the format of `format` (CSV/JSON in degrees). MERL needs a table: use
/// [`MerlTable::write`].
pub fn write_samples(path: &Path, set: &SampleSet, format: Format) -> Result<()> {
    match format {
        Format::Csv => samples_file::write_csv(path, set, Units::Degrees),
        Format::Json => samples_file::write_json(path, set, Units::Degrees),
        Format::Cornell => cornell::write(path, set),
        f => Err(Error::argument(
            "format",
            format!(
                "{}: cannot write a sample set as {}; sample sets are written as csv or json (MERL tables come from a model or a table)",
                path.display(),
                f.name()
            ),
        )),
    }
}
