//! Measured and synthetic reflectance samples: the [`SampleSet`] every consumer (fitter,
//! plots, checks) reads, and one module per file format.

pub mod atomic;
pub mod convert;
pub mod cornell;
pub mod format;
pub mod measured;
pub mod merl;
pub mod nbrdf;
pub mod nk;
pub mod pairs;
pub mod rgl;
pub mod samples_file;
pub mod synth;

pub use measured::{open_measured, Lookup, MeasuredOptions};

use crate::error::{excerpt, Error, Result};
use crate::Rgb;
use glam::DVec3;
use serde::Serialize;
use std::path::{Path, PathBuf};

/// The largest `|f_r|` (1/sr) a reader accepts, and the cap of what a measured source
/// evaluates to.
///
/// A physical `f_r` is far below it: a mirror measured through a 10⁻⁵ rad aperture at 89.9°
/// reads about 10¹³ 1/sr. Values above it are finite but useless: a squared residual of
/// 10¹⁵⁵ overflows f64 (≈ 1.8·10³⁰⁸), while at 10¹⁰⁰ the sum of the squares of 10⁸ samples
/// (10²⁰⁸) is still far from it, so every loss the fitter forms stays finite.
pub const MAX_SAMPLE_VALUE: f64 = 1e100;

/// How many samples a reader or the synthesizer makes unless told otherwise
/// (`max_samples`): 10 million samples take about 720 MB as a [`SampleSet`] (48 bytes of
/// directions and 24 of RGB each), nine times a full MERL table's 1.1 million.
pub const DEFAULT_MAX_SAMPLES: u64 = 10_000_000;

/// True when every channel is a usable `f_r`: finite, `≥ 0` and at most
/// [`MAX_SAMPLE_VALUE`].
#[inline]
#[must_use]
pub fn is_usable(v: Rgb) -> bool {
    v.is_finite() && v.min_element() >= 0.0 && v.max_element() <= MAX_SAMPLE_VALUE
}

/// True when every channel is a value the sample files can hold: finite and at most
/// [`MAX_SAMPLE_VALUE`] in magnitude. Negative channels are allowed: a spectral → linear-sRGB
/// conversion of an out-of-gamut colour gives them, and they are kept as computed
/// (docs/data-formats.md §7).
#[inline]
#[must_use]
pub fn is_storable(v: Rgb) -> bool {
    v.is_finite() && v.abs().max_element() <= MAX_SAMPLE_VALUE
}

/// The message of a sample-file value that [`is_storable`] refuses (not finite, or above
/// [`MAX_SAMPLE_VALUE`] in magnitude), or `None` when it can be stored.
#[must_use]
pub fn storable_problem(v: f64) -> Option<String> {
    if !v.is_finite() {
        Some(format!("{v}: values must be finite (f_r in 1/sr)"))
    } else if v.abs() > MAX_SAMPLE_VALUE {
        Some(format!(
            "{v:e} is above {MAX_SAMPLE_VALUE:e} 1/sr in magnitude, the largest f_r brdfkit accepts (no physical surface comes near it; its square would overflow a fit)"
        ))
    } else {
        None
    }
}

/// The message of a value that is not a usable `f_r` (not finite, negative, or above
/// [`MAX_SAMPLE_VALUE`]), or `None` when it is one.
#[must_use]
pub fn value_problem(v: f64) -> Option<String> {
    if !v.is_finite() || v < 0.0 {
        Some(format!("{v}: values must be finite and ≥ 0 (f_r in 1/sr)"))
    } else if v > MAX_SAMPLE_VALUE {
        Some(format!(
            "{v:e} is above {MAX_SAMPLE_VALUE:e} 1/sr, the largest f_r brdfkit accepts (no physical surface comes near it; its square would overflow a fit)"
        ))
    } else {
        None
    }
}

/// A JSON reading error of `path` as a one-line [`Error::Format`]: the location is the line
/// and column and, where known, the field path (`samples[3].value`); everything echoed from
/// the file (keys, field names, the path) is shortened by [`excerpt`].
fn json_error(
    path: &Path,
    inner: &serde_json::Error,
    segments: Option<&serde_path_to_error::Path>,
    what: &str,
) -> Error {
    let mut location = format!("line {} column {}", inner.line(), inner.column());
    // The field path, its keys shortened to a few words (the message may echo a key in
    // full excerpt already) and at most its last four segments.
    let key = |k: &str| {
        let n = k.chars().count();
        if n <= 24 && !k.chars().any(char::is_control) {
            k.to_string()
        } else {
            let head: String = k.chars().take(12).collect();
            format!("{}… ({n} characters)", echo(&head))
        }
    };
    let segments: Vec<String> = segments
        .into_iter()
        .flat_map(|p| p.iter())
        .map(|seg| match seg {
            serde_path_to_error::Segment::Seq { index } => format!("[{index}]"),
            serde_path_to_error::Segment::Map { key: k } => format!(".{}", key(k)),
            serde_path_to_error::Segment::Enum { variant } => format!(".{}", key(variant)),
            serde_path_to_error::Segment::Unknown => ".?".to_string(),
        })
        .collect();
    if !segments.is_empty() {
        let skip = segments.len().saturating_sub(4);
        let mut field = if skip > 0 {
            "…".to_string()
        } else {
            String::new()
        };
        field.push_str(&segments[skip..].concat());
        location.push_str(&format!(" ({})", field.trim_start_matches('.')));
    }
    let full = inner.to_string();
    let suffix = format!(" at line {} column {}", inner.line(), inner.column());
    let message = full.strip_suffix(&suffix).unwrap_or(&full);
    Error::format(
        path,
        location,
        format!("{what}: {}", excerpt_quoted(message)),
    )
}

/// Input text as a message echoes it: [`excerpt`], but of at most 12 characters when the text
/// holds control characters (each is shown escaped, up to ten characters wide, so 80 of them
/// would make a line of several hundred bytes).
#[must_use]
pub fn echo(text: &str) -> String {
    if !text.chars().any(char::is_control) {
        return excerpt(text);
    }
    let total = text.chars().count();
    let head: String = text.chars().take(12).collect();
    let mut out = excerpt(&head);
    if total > 12 {
        out.push_str(&format!("… ({total} characters)"));
    }
    out
}

/// Reads a text file: an I/O error is [`Error::Io`], bytes that are not UTF-8 are an
/// [`Error::Format`] at the first bad byte (a data file, not an I/O failure).
pub fn read_text(path: &Path) -> Result<String> {
    let bytes = std::fs::read(path).map_err(|e| Error::io(path, e))?;
    String::from_utf8(bytes).map_err(|e| {
        Error::format(
            path,
            format!("byte {}", e.utf8_error().valid_up_to()),
            "not UTF-8 text",
        )
    })
}

/// Parses JSON text of `path` as `T`, errors as [`json_error`] makes them; `what` starts
/// their message ("not an NBRDF weights file").
pub(crate) fn parse_json_text<T: serde::de::DeserializeOwned>(
    path: &Path,
    text: &str,
    what: &str,
) -> Result<T> {
    // The plain parse is the fast path; only a failed one is parsed again with the field
    // path tracked (several times slower), to say where it failed.
    match serde_json::from_str::<T>(text) {
        Ok(v) => Ok(v),
        Err(plain) => {
            let mut de = serde_json::Deserializer::from_str(text);
            Err(match serde_path_to_error::deserialize::<_, T>(&mut de) {
                Err(e) => json_error(path, e.inner(), Some(e.path()), what),
                // The value parsed: what failed is from_str's check of the text after it.
                Ok(_) => json_error(path, &plain, None, what),
            })
        }
    }
}

/// `text` with every `` `quoted` `` span (serde's echo of a key or a value) shortened by
/// [`excerpt`], and the whole kept to a few lines' worth.
fn excerpt_quoted(text: &str) -> String {
    let mut out = String::new();
    let mut parts = text.split('`');
    if let Some(first) = parts.next() {
        out.push_str(&echo(first));
    }
    for (k, part) in parts.enumerate() {
        out.push('`');
        out.push_str(&echo(part));
        if k > 16 {
            out.push_str("`…");
            break;
        }
    }
    out
}

/// Where a sample set came from and how its colours were made.
#[derive(Clone, Debug, Default, PartialEq, Serialize)]
pub struct Provenance {
    /// The file it was read from, if any.
    pub file: Option<PathBuf>,
    /// The format name (`merl`, `cornell`, `rgl`, `nbrdf`, `csv`, `json`, `synthetic`).
    pub format: String,
    /// How RGB was obtained (e.g. "spectral → XYZ (CIE 1931 2°) → linear sRGB, illuminant D65").
    pub colour: Option<String>,
    /// Anything else a user should know (material name, generator and parameters, ...).
    pub notes: Vec<String>,
    /// True when the format itself says the measurement is of an isotropic surface: MERL
    /// tables (and NBRDF fits of them, indexed by θh, θd, φd only), Cornell files (their
    /// materials are isotropic, measured at φi = 0) and RGL files with one φi node. False
    /// means unknown (CSV/JSON samples, synthetic data). The fitter then uses a model's
    /// isotropic variant ([`crate::fit::build_for_data`]).
    pub isotropic: bool,
}

/// Per-sample spectral values (e.g. Cornell's 31 bands), parallel to [`SampleSet::values`].
#[derive(Clone, Debug, PartialEq, Serialize)]
pub struct Spectral {
    /// Band centres in nanometres.
    pub wavelengths_nm: Vec<f64>,
    /// `values[i][band]`: f_r in 1/sr for sample `i`.
    pub values: Vec<Vec<f64>>,
}

/// Direction pairs in the local frame with measured `f_r` (RGB, 1/sr, no cosine).
#[derive(Clone, Debug, Default, PartialEq)]
pub struct SampleSet {
    /// `[wi, wo]` per sample: unit vectors, `wi` toward the light, `wo` toward the viewer.
    pub pairs: Vec<[DVec3; 2]>,
    /// `f_r` per sample and channel.
    pub values: Vec<Rgb>,
    /// Optional per-sample weights (≥ 0), parallel to `pairs`.
    pub weights: Option<Vec<f64>>,
    /// Optional spectral values, parallel to `pairs`.
    pub spectral: Option<Spectral>,
    pub provenance: Provenance,
}

impl SampleSet {
    /// An empty set with a provenance.
    #[must_use]
    pub fn new(provenance: Provenance) -> Self {
        SampleSet {
            provenance,
            ..SampleSet::default()
        }
    }

    /// The number of samples.
    #[must_use]
    pub fn len(&self) -> usize {
        self.pairs.len()
    }

    /// True when there are no samples.
    #[must_use]
    pub fn is_empty(&self) -> bool {
        self.pairs.is_empty()
    }

    /// Appends one sample (weight 1 if the set has weights).
    pub fn push(&mut self, wi: DVec3, wo: DVec3, value: Rgb) {
        self.pairs.push([wi, wo]);
        self.values.push(value);
        if let Some(w) = &mut self.weights {
            w.push(1.0);
        }
    }

    /// The weight of sample `i` (1 when the set has none).
    #[must_use]
    pub fn weight(&self, i: usize) -> f64 {
        self.weights.as_ref().map_or(1.0, |w| w[i])
    }

    /// Checks the parallel arrays agree in length, and counts samples whose value is not
    /// usable ([`is_usable`]: not finite, negative or above [`MAX_SAMPLE_VALUE`]; the fitter
    /// rejects them unless told to drop them).
    pub fn validate(&self) -> Result<usize> {
        let n = self.pairs.len();
        let what = self
            .provenance
            .file
            .as_ref()
            .map_or_else(|| "sample set".to_string(), |p| p.display().to_string());
        let bad_len = |field: &str, got: usize| {
            Error::data(
                what.clone(),
                format!("{field} has {got} entries for {n} samples"),
            )
        };
        if self.values.len() != n {
            return Err(bad_len("values", self.values.len()));
        }
        if let Some(w) = &self.weights {
            if w.len() != n {
                return Err(bad_len("weights", w.len()));
            }
        }
        if let Some(s) = &self.spectral {
            if s.values.len() != n {
                return Err(bad_len("spectral values", s.values.len()));
            }
        }
        Ok(self.values.iter().filter(|v| !is_usable(**v)).count())
    }
}

/// What `brdfkit info` reports about a file; every reader can fill it from a [`SampleSet`]
/// with [`FileInfo::from_samples`], or directly when the file is not a list of samples.
#[derive(Clone, Debug, PartialEq, Serialize)]
pub struct FileInfo {
    pub file: PathBuf,
    /// Format name (`merl`, `cornell`, `rgl`, `nbrdf`, `csv`, `json`, `nk`).
    pub format: String,
    /// Number of samples (valid or not) or table entries.
    pub samples: usize,
    /// Channel names (`r`, `g`, `b`, or band centres like `400nm`).
    pub channels: Vec<String>,
    /// Angular coverage in degrees: `[min, max]` of θi, θo and of `φo − φi` wrapped to (−180, 180].
    pub theta_i_deg: Option<[f64; 2]>,
    pub theta_o_deg: Option<[f64; 2]>,
    pub delta_phi_deg: Option<[f64; 2]>,
    /// Per-channel `[min, max]` of the valid values (f_r in 1/sr).
    pub value_range: Option<[[f64; 2]; 3]>,
    /// Samples whose value is NaN, infinite or above [`MAX_SAMPLE_VALUE`] in magnitude (a
    /// finite negative channel is a value, counted in a note; MERL: bins marked unmeasured).
    pub invalid: usize,
    /// Samples with `wi.z <= 0` or `wo.z <= 0` (or table bins that mark them).
    pub below_horizon: usize,
    /// Anything else worth saying (materials in an NBRDF file, colour conversion, ...).
    pub notes: Vec<String>,
}

impl FileInfo {
    /// Summarizes a sample set: coverage, value range (negative channels included), invalid
    /// and below-horizon counts, and a note counting the samples with a negative channel.
    #[must_use]
    pub fn from_samples(file: PathBuf, set: &SampleSet) -> Self {
        let deg = f64::to_degrees;
        let mut th_i = [f64::INFINITY, f64::NEG_INFINITY];
        let mut th_o = th_i;
        let mut dphi = th_i;
        let mut range = [[f64::INFINITY, f64::NEG_INFINITY]; 3];
        let (mut invalid, mut below, mut negative) = (0, 0, 0);
        let widen = |r: &mut [f64; 2], v: f64| {
            r[0] = r[0].min(v);
            r[1] = r[1].max(v);
        };
        for ([wi, wo], v) in set.pairs.iter().zip(&set.values) {
            if wi.z <= 0.0 || wo.z <= 0.0 {
                below += 1;
            }
            if !is_storable(*v) {
                invalid += 1;
                continue;
            }
            if v.min_element() < 0.0 {
                negative += 1;
            }
            let (ti, pi) = crate::geometry::spherical_angles(*wi);
            let (to, po) = crate::geometry::spherical_angles(*wo);
            widen(&mut th_i, deg(ti));
            widen(&mut th_o, deg(to));
            let mut d = po - pi;
            while d <= -std::f64::consts::PI {
                d += std::f64::consts::TAU;
            }
            while d > std::f64::consts::PI {
                d -= std::f64::consts::TAU;
            }
            widen(&mut dphi, deg(d));
            for (c, r) in range.iter_mut().enumerate() {
                widen(r, v[c]);
            }
        }
        let any = th_i[0].is_finite();
        let mut notes = set.provenance.notes.clone();
        if negative > 0 && !notes.iter().any(|n| n.contains("negative")) {
            notes.push(format!("{negative} samples have a negative channel"));
        }
        FileInfo {
            file,
            format: set.provenance.format.clone(),
            samples: set.len(),
            channels: vec!["r".into(), "g".into(), "b".into()],
            theta_i_deg: any.then_some(th_i),
            theta_o_deg: any.then_some(th_o),
            delta_phi_deg: any.then_some(dphi),
            value_range: any.then_some(range),
            invalid,
            below_horizon: below,
            notes,
        }
    }
}
