//! Cornell Program of Computer Graphics irregular spectral `.brdf` files (as distributed with
//! pbrt-v2 in `scenes/brdfs/`), and [`CornellBrdf`], a measurement used as a BRDF.
//!
//! **Format** (docs/data-formats.md §3, pbrt-v2 `src/materials/measured.cpp` and `src/core/floatfile.cpp`):
//! free-form ASCII numbers separated by white space; `#` starts a comment to the end of the
//! line. The numbers are `numWls`, then `numWls` wavelengths (nm), then records of
//! `4 + numWls` numbers: `θi φi θs φs` in radians and the spectral BRDF (1/sr, no cosine)
//! at each wavelength. `wi = v(θi, φi)` (toward the light) and `wo = v(θs, φs)` (toward the
//! viewer) are outward vectors in the same local frame, as pbrt-v2 builds them; this is the
//! crate's convention (docs/data-formats.md §0), and the data agree: the peak of every θi is at `φs = π`,
//! `θs ≈ θi`, the mirror direction.
//!
//! **Colour:** each record's spectrum → XYZ → linear sRGB by [`crate::spectral`] at the file's
//! own wavelengths (the 31-sample sum of docs/data-formats.md §3, white `Y = 1`), under D65 by default or E
//! (pbrt-v2 used E, with its own 1 nm resampling). The spectra are kept in
//! [`SampleSet::spectral`]. Saturated blues give slightly negative linear-sRGB red (out of
//! gamut); the values are kept as computed and counted in the provenance notes.
//!
//! **As a BRDF** ([`CornellBrdf`]): pbrt-v2's `IrregIsotropicBRDF`. Each sample maps to
//! `p = (sin θi sin θo, Δφ/π, cos θi cos θo)` with `Δφ = |φi − φo|` folded into `[0, π]`; `p` is
//! symmetric in `wi ↔ wo` (reciprocity) and in `Δφ ↔ −Δφ` (isotropy, mirror symmetry). A query
//! averages the samples within `|p − q|² < r²` (found by a scan in z over samples sorted by z) with weights `exp(−100 |p − q|²)`, where `r²`
//! starts at 0.001 and doubles until more than 2 samples are found or `r² > 1.5`. The result is
//! clamped at 0 per channel. The average smooths: at the sparse θi = 80° row a sample can
//! differ from the interpolant there by ~70 %, and krylon's 38 sr⁻¹ peak reads 12.6. Sampling:
//! cosine-weighted. Claims: none (measured data are not
//! exactly reciprocal or energy-conserving, and the interpolant is not guaranteed either).
//!
//! References: pbrt-v2 (Pharr & Humphreys, 2nd ed., §8.6.2); Cornell PCG reflectance data.

use super::echo;
use super::{
    value_problem, FileInfo, Provenance, SampleSet, Spectral, DEFAULT_MAX_SAMPLES, MAX_SAMPLE_VALUE,
};
use crate::error::{Error, Result};
use crate::geometry::spherical_direction;
use crate::model::params::ParamSpec;
use crate::model::{eval_batch_with, Brdf, BrdfSample, Claims, ModelInfo};
use crate::spectral::{Illuminant, XyzWeights};
use crate::Rgb;
use glam::{DVec2, DVec3};
use std::f64::consts::{FRAC_PI_2, PI, TAU};
use std::fmt::Write as _;
use std::path::Path;
use std::sync::Arc;

/// One number of the file and the 1-based line it is on.
#[derive(Clone, Copy)]
struct Token {
    value: f64,
    line: usize,
}

/// The numbers of the text one at a time, skipping `#` comments; an unknown or non-finite
/// token is an error naming its line (and echoing the token shortened by [`excerpt`](crate::error::excerpt)).
/// Nothing is collected, so reading allocates only what the records hold. Numbers are
/// separated by ASCII white space (as pbrt-v2's `isspace`); the end of a token is found with
/// one byte search per separator, so a line of hundreds of megabytes is split quickly.
struct Tokens<'a> {
    lines: std::iter::Enumerate<std::str::Lines<'a>>,
    rest: &'a str,
    line: usize,
    path: &'a Path,
}

/// The ASCII white space that separates numbers (besides the line breaks).
const SEPARATORS: [char; 5] = [' ', '\t', '\r', '\x0b', '\x0c'];

/// The next token of `rest` and what follows it.
fn split_token(rest: &str) -> Option<(&str, &str)> {
    let s = rest.trim_start_matches(SEPARATORS);
    if s.is_empty() {
        return None;
    }
    // Numbers are short: look at the first bytes; only a token longer than any number
    // (invalid anyway) is measured by the byte searches, each over the rest of the line.
    let window = &s.as_bytes()[..s.len().min(256)];
    let end = match window
        .iter()
        .position(|b| matches!(b, b' ' | b'\t' | b'\r' | 0x0b | 0x0c))
    {
        Some(k) => k,
        None if window.len() < s.len() => SEPARATORS
            .iter()
            .filter_map(|&c| s.find(c))
            .min()
            .unwrap_or(s.len()),
        None => s.len(),
    };
    Some((&s[..end], &s[end..]))
}

impl<'a> Tokens<'a> {
    fn new(text: &'a str, path: &'a Path) -> Self {
        Tokens {
            lines: text.lines().enumerate(),
            rest: "",
            line: 0,
            path,
        }
    }

    fn next(&mut self) -> Result<Option<Token>> {
        loop {
            if let Some((tok, rest)) = split_token(self.rest) {
                self.rest = rest;
                let value = tok
                    .parse::<f64>()
                    .ok()
                    .filter(|v| v.is_finite())
                    .ok_or_else(|| Error::Format {
                        path: self.path.to_path_buf(),
                        location: format!("line {}", self.line),
                        message: format!("'{}' is not a finite number", echo(tok)),
                    })?;
                return Ok(Some(Token {
                    value,
                    line: self.line,
                }));
            }
            let Some((i, raw)) = self.lines.next() else {
                return Ok(None);
            };
            self.line = i + 1;
            self.rest = raw.split('#').next().unwrap_or("");
        }
    }
}

/// The parsed file before colour conversion.
struct Parsed {
    wavelengths_nm: Vec<f64>,
    /// `(θi, φi, θs, φs)` per record.
    angles: Vec<[f64; 4]>,
    spectra: Vec<Vec<f64>>,
}

fn parse(text: &str, path: &Path, max_samples: u64) -> Result<Parsed> {
    let mut toks = Tokens::new(text, path);
    let err = |line: usize, message: String| Error::Format {
        path: path.to_path_buf(),
        location: format!("line {line}"),
        message,
    };
    let first = toks
        .next()?
        .ok_or_else(|| err(1, "empty file: expected the number of wavelengths".into()))?;
    let n_wl = first.value;
    if n_wl.fract() != 0.0 || !(1.0..=10_000.0).contains(&n_wl) {
        return Err(err(
            first.line,
            format!("number of wavelengths {n_wl} is not an integer in 1..=10000"),
        ));
    }
    let n_wl = n_wl as usize;
    let mut wl_toks: Vec<Token> = Vec::with_capacity(n_wl);
    let mut last_line = first.line;
    while wl_toks.len() < n_wl {
        let Some(t) = toks.next()? else {
            return Err(err(
                last_line,
                format!(
                    "truncated: {} wavelengths announced, {} numbers follow",
                    n_wl,
                    wl_toks.len()
                ),
            ));
        };
        last_line = t.line;
        wl_toks.push(t);
    }
    for (j, t) in wl_toks.iter().enumerate() {
        if t.value <= 0.0 || (j > 0 && t.value <= wl_toks[j - 1].value) {
            return Err(err(
                t.line,
                format!("wavelength {} nm is not positive and increasing", t.value),
            ));
        }
    }
    let rec_len = 4 + n_wl;
    let mut angles = Vec::new();
    let mut spectra = Vec::new();
    let mut rec: Vec<Token> = Vec::with_capacity(rec_len);
    loop {
        rec.clear();
        while rec.len() < rec_len {
            match toks.next()? {
                Some(t) => rec.push(t),
                None => break,
            }
        }
        if rec.is_empty() {
            break;
        }
        let r = angles.len();
        if rec.len() < rec_len {
            return Err(err(
                rec[rec.len() - 1].line,
                format!(
                    "truncated: {} numbers after the header is not a multiple of the record length {rec_len} (last record has {})",
                    r * rec_len + rec.len(),
                    rec.len()
                ),
            ));
        }
        Error::check_limit(
            &format!("{}: line {}: records", path.display(), rec[0].line),
            r as u64 + 1,
            max_samples,
            "max_samples",
        )?;
        let a = [rec[0].value, rec[1].value, rec[2].value, rec[3].value];
        for (t, theta) in [(&rec[0], a[0]), (&rec[2], a[2])] {
            // Reflection only: θ ∈ [0, π/2] (a few ulps of slack for text rounding).
            if !(-1e-9..=FRAC_PI_2 + 1e-6).contains(&theta) {
                return Err(err(
                    t.line,
                    format!("record {}: θ = {theta} rad is outside [0, π/2]", r + 1),
                ));
            }
        }
        for (t, phi) in [(&rec[1], a[1]), (&rec[3], a[3])] {
            if phi.abs() > TAU + 1e-6 {
                return Err(err(
                    t.line,
                    format!("record {}: φ = {phi} rad is outside [−2π, 2π]", r + 1),
                ));
            }
        }
        let values: Vec<f64> = rec[4..].iter().map(|t| t.value).collect();
        if let Some(j) = values.iter().position(|&v| v < 0.0) {
            return Err(err(
                rec[4 + j].line,
                format!(
                    "record {}: negative BRDF value {} at {} nm",
                    r + 1,
                    values[j],
                    wl_toks[j].value
                ),
            ));
        }
        if let Some(j) = values.iter().position(|&v| v > MAX_SAMPLE_VALUE) {
            return Err(err(
                rec[4 + j].line,
                format!(
                    "record {}: BRDF value {} at {} nm",
                    r + 1,
                    value_problem(values[j]).unwrap_or_default(),
                    wl_toks[j].value
                ),
            ));
        }
        angles.push(a);
        spectra.push(values);
    }
    if angles.is_empty() {
        return Err(err(last_line, "no records after the wavelengths".into()));
    }
    Ok(Parsed {
        wavelengths_nm: wl_toks.iter().map(|t| t.value).collect(),
        angles,
        spectra,
    })
}

/// The provenance colour string for an illuminant.
fn colour_note(wavelengths_nm: &[f64], illuminant: Illuminant) -> String {
    format!(
        "spectral ({} bands {}–{} nm) → XYZ (CIE 1931 2°, sum at the bands, white Y = 1) → linear sRGB (no adaptation), illuminant {}",
        wavelengths_nm.len(),
        wavelengths_nm[0],
        wavelengths_nm[wavelengths_nm.len() - 1],
        illuminant
    )
}

/// Reads a Cornell `.brdf` file into a sample set: the spectra in `spectral`, linear sRGB in
/// `values` under `illuminant` (at most [`DEFAULT_MAX_SAMPLES`] records).
pub fn read(path: &Path, illuminant: Illuminant) -> Result<SampleSet> {
    read_limited(path, illuminant, DEFAULT_MAX_SAMPLES)
}

/// [`read`] of at most `max_samples` records (one more is a limit error, before it is kept).
pub fn read_limited(path: &Path, illuminant: Illuminant, max_samples: u64) -> Result<SampleSet> {
    let text = super::read_text(path)?;
    from_text_limited(&text, path, illuminant, max_samples)
}

/// [`read`] from text already in memory; `path` names it in errors and provenance.
pub fn from_text(text: &str, path: &Path, illuminant: Illuminant) -> Result<SampleSet> {
    from_text_limited(text, path, illuminant, DEFAULT_MAX_SAMPLES)
}

/// [`from_text`] of at most `max_samples` records.
pub fn from_text_limited(
    text: &str,
    path: &Path,
    illuminant: Illuminant,
    max_samples: u64,
) -> Result<SampleSet> {
    let parsed = parse(text, path, max_samples)?;
    let weights =
        XyzWeights::new(&parsed.wavelengths_nm, illuminant).map_err(|e| Error::Format {
            path: path.to_path_buf(),
            location: "wavelengths".into(),
            message: e.to_string(),
        })?;
    let mut set = SampleSet::new(Provenance {
        file: Some(path.to_path_buf()),
        format: "cornell".into(),
        colour: Some(colour_note(&parsed.wavelengths_nm, illuminant)),
        notes: Vec::new(),
        isotropic: true,
    });
    set.pairs.reserve(parsed.angles.len());
    set.values.reserve(parsed.angles.len());
    let mut out_of_gamut = 0;
    for (r, (a, s)) in parsed.angles.iter().zip(&parsed.spectra).enumerate() {
        let wi = spherical_direction(a[0], a[1]);
        let wo = spherical_direction(a[2], a[3]);
        let rgb = weights.linear_srgb(s);
        if !rgb.is_finite() || rgb.abs().max_element() > MAX_SAMPLE_VALUE {
            return Err(Error::format(
                path,
                format!("record {}", r + 1),
                format!(
                    "linear sRGB {rgb} is beyond ±{MAX_SAMPLE_VALUE:e} 1/sr, the largest f_r brdfkit accepts"
                ),
            ));
        }
        if rgb.min_element() < 0.0 {
            out_of_gamut += 1;
        }
        set.push(wi, wo, rgb);
    }
    if out_of_gamut > 0 {
        set.provenance.notes.push(format!(
            "{out_of_gamut} samples have a negative linear-sRGB channel (outside the sRGB gamut), kept as computed"
        ));
    }
    set.spectral = Some(Spectral {
        wavelengths_nm: parsed.wavelengths_nm,
        values: parsed.spectra,
    });
    Ok(set)
}

/// `brdfkit info` for a Cornell file (under D65): coverage, the bands as channels, and the
/// spectral value range.
pub fn info(path: &Path) -> Result<FileInfo> {
    let set = read(path, Illuminant::D65)?;
    let mut fi = FileInfo::from_samples(path.to_path_buf(), &set);
    // The reader rejects non-finite and negative spectra, so a negative linear-sRGB channel is
    // a gamut matter, not an invalid sample: recount and cover every sample.
    fi.invalid = 0;
    let mut range = [[f64::INFINITY, f64::NEG_INFINITY]; 3];
    for v in &set.values {
        for (c, r) in range.iter_mut().enumerate() {
            r[0] = r[0].min(v[c]);
            r[1] = r[1].max(v[c]);
        }
    }
    fi.value_range = (!set.is_empty()).then_some(range);
    if let Some(s) = &set.spectral {
        fi.channels = s.wavelengths_nm.iter().map(|l| format!("{l}nm")).collect();
        let (lo, hi) = s
            .values
            .iter()
            .flatten()
            .fold((f64::INFINITY, f64::NEG_INFINITY), |(a, b), &v| {
                (a.min(v), b.max(v))
            });
        let mut note = String::new();
        let _ = write!(note, "spectral f_r range {lo:.6}–{hi:.6} 1/sr");
        fi.notes.push(note);
    }
    if let Some(c) = &set.provenance.colour {
        fi.notes.push(format!("value_range is linear sRGB: {c}"));
    }
    Ok(fi)
}

/// Writes a sample set with spectra in the Cornell format (angles in radians, 6 decimals as the
/// originals, values with enough digits to read back to 1e-9 relative).
pub fn write(path: &Path, set: &SampleSet) -> Result<()> {
    let s = set.spectral.as_ref().ok_or_else(|| {
        Error::data(
            format!("samples for {}", path.display()),
            "the Cornell format needs spectral values; this sample set has none",
        )
    })?;
    let mut out = String::new();
    let _ = writeln!(
        out,
        "# written by brdfkit\n\n# num wls\n{}\n\n# wls",
        s.wavelengths_nm.len()
    );
    let wls: Vec<String> = s.wavelengths_nm.iter().map(|l| format!("{l}")).collect();
    let _ = writeln!(
        out,
        "{}\n\n# theta i, phi i, theta s, phi_s, spectral sample values",
        wls.join(" ")
    );
    for ([wi, wo], values) in set.pairs.iter().zip(&s.values) {
        let (ti, pi) = crate::geometry::spherical_angles(*wi);
        let (to, po) = crate::geometry::spherical_angles(*wo);
        let _ = write!(out, "{ti:.9} {pi:.9} {to:.9} {po:.9}");
        for v in values {
            let _ = write!(out, " {v:.10e}");
        }
        out.push('\n');
    }
    super::atomic::write_bytes_atomic(path, out.as_bytes())
}

/// pbrt-v2's `BRDFRemap`: the point a direction pair occupies in the interpolation space.
#[inline]
fn remap(wi: DVec3, wo: DVec3) -> DVec3 {
    let (sin_i, sin_o) = (
        crate::geometry::sin_theta(wi),
        crate::geometry::sin_theta(wo),
    );
    let mut dphi = (crate::geometry::phi(wi) - crate::geometry::phi(wo)).abs();
    if dphi > PI {
        dphi = TAU - dphi;
    }
    DVec3::new(sin_i * sin_o, dphi / PI, wi.z * wo.z)
}

/// The samples of a measurement in pbrt-v2's interpolation space.
#[derive(Debug)]
struct Points {
    p: Vec<DVec3>,
    v: Vec<Rgb>,
}

/// A Cornell measurement used as a BRDF (see the module docs).
#[derive(Clone, Debug)]
pub struct CornellBrdf {
    points: Arc<Points>,
}

impl CornellBrdf {
    /// Reads a file and builds the interpolant.
    pub fn open(path: &Path, illuminant: Illuminant) -> Result<Self> {
        Self::from_samples(&read(path, illuminant)?)
    }

    /// Builds the interpolant from any sample set (samples below the horizon or with a
    /// non-finite value are skipped; at least one must remain). A value beyond
    /// ±[`MAX_SAMPLE_VALUE`] is refused: the interpolant's weighted sums must stay finite.
    pub fn from_samples(set: &SampleSet) -> Result<Self> {
        if let Some(i) = set
            .values
            .iter()
            .position(|v| v.is_finite() && v.abs().max_element() > MAX_SAMPLE_VALUE)
        {
            return Err(Error::data(
                format!("samples[{i}].value"),
                format!(
                    "{} is beyond ±{MAX_SAMPLE_VALUE:e} 1/sr, the largest f_r brdfkit accepts",
                    set.values[i]
                ),
            ));
        }
        let mut pv: Vec<(DVec3, Rgb)> = set
            .pairs
            .iter()
            .zip(&set.values)
            .filter(|([wi, wo], v)| wi.z > 0.0 && wo.z > 0.0 && v.is_finite())
            .map(|([wi, wo], v)| (remap(*wi, *wo), *v))
            .collect();
        // Sorted by z = cos θi cos θo, so a query scans only the slab |p.z − q.z| < radius.
        pv.sort_by(|a, b| a.0.z.total_cmp(&b.0.z));
        let (p, v): (Vec<DVec3>, Vec<Rgb>) = pv.into_iter().unzip();
        if p.is_empty() {
            return Err(Error::data(
                "samples",
                "no usable samples above the horizon for the Cornell interpolant",
            ));
        }
        Ok(CornellBrdf {
            points: Arc::new(Points { p, v }),
        })
    }

    /// The number of samples in the interpolant.
    #[must_use]
    pub fn len(&self) -> usize {
        self.points.p.len()
    }

    /// True when there are no samples (never, after construction).
    #[must_use]
    pub fn is_empty(&self) -> bool {
        self.points.p.is_empty()
    }

    #[inline]
    fn eval_inline(&self, wi: DVec3, wo: DVec3) -> Rgb {
        if wi.z <= 0.0 || wo.z <= 0.0 {
            return Rgb::ZERO;
        }
        let q = remap(wi, wo);
        let pts = &self.points;
        let start = pts.p.partition_point(|p| p.z < q.z);
        // The third-smallest squared distance decides the radius: pbrt doubles r² from 0.001
        // until more than 2 samples lie strictly inside it (or r² passes 1.5). Scan outward
        // in z from the query; a side stops once its Δz² alone reaches the third-best d².
        let mut best = [f64::INFINITY; 3];
        let up = pts.p[start..].iter();
        let down = pts.p[..start].iter().rev();
        let mut keep = |p: &DVec3| {
            let dz = p.z - q.z;
            if dz * dz >= best[2] {
                return false;
            }
            let d2 = p.distance_squared(q);
            if d2 < best[2] {
                if d2 < best[1] {
                    best[2] = best[1];
                    if d2 < best[0] {
                        best[1] = best[0];
                        best[0] = d2;
                    } else {
                        best[1] = d2;
                    }
                } else {
                    best[2] = d2;
                }
            }
            true
        };
        for p in up {
            if !keep(p) {
                break;
            }
        }
        for p in down {
            if !keep(p) {
                break;
            }
        }
        let mut r2 = 0.001;
        while best[2] >= r2 && r2 <= 1.5 {
            r2 *= 2.0;
        }
        // Every sample with d² < r² lies in the slab |z − q.z| < r.
        let r = r2.sqrt() * (1.0 + 1e-12); // slack for the rounding of the square root
        let lo = pts.p.partition_point(|p| p.z <= q.z - r);
        let hi = pts.p.partition_point(|p| p.z < q.z + r);
        let mut sum = Rgb::ZERO;
        let mut wsum = 0.0;
        for (p, v) in pts.p[lo..hi].iter().zip(&pts.v[lo..hi]) {
            let d2 = p.distance_squared(q);
            if d2 < r2 {
                let w = (-100.0 * d2).exp();
                sum += w * *v;
                wsum += w;
            }
        }
        if wsum > 0.0 {
            (sum / wsum).max(Rgb::ZERO)
        } else {
            Rgb::ZERO
        }
    }
}

impl Brdf for CornellBrdf {
    fn info(&self) -> ModelInfo {
        ModelInfo {
            name: "cornell",
            variant: None,
            isotropic: true,
            claims: Claims::NONE,
        }
    }

    #[inline]
    fn eval(&self, wi: DVec3, wo: DVec3) -> Rgb {
        self.eval_inline(wi, wo)
    }

    fn param_specs(&self) -> Vec<ParamSpec> {
        Vec::new()
    }

    fn params(&self) -> Vec<f64> {
        Vec::new()
    }

    fn set_params(&mut self, values: &[f64]) -> Result<()> {
        crate::model::set_no_params("cornell", values)
    }

    fn sample(&self, wo: DVec3, _uc: f64, u: DVec2) -> Option<BrdfSample> {
        crate::model::cosine_sample(wo, u)
    }

    fn pdf(&self, wi: DVec3, wo: DVec3) -> f64 {
        crate::model::cosine_pdf(wi, wo)
    }

    fn eval_batch(&self, pairs: &[[DVec3; 2]], out: &mut [Rgb]) {
        eval_batch_with(pairs, out, |wi, wo| self.eval_inline(wi, wo));
    }

    fn clone_box(&self) -> Box<dyn Brdf> {
        Box::new(self.clone())
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    const TINY: &str =
        "# comment\n2\n# wls\n500 600\n0.5 0 0.5 3.0 1.0 2.0\n0.5 0 0.5 0 0.25 0.5 # tail\n";

    #[test]
    fn reads_a_small_file() {
        let set = from_text(TINY, Path::new("t.brdf"), Illuminant::E).unwrap();
        assert_eq!(set.len(), 2);
        let s = set.spectral.as_ref().unwrap();
        assert_eq!(s.wavelengths_nm, vec![500.0, 600.0]);
        assert_eq!(s.values[1], vec![0.25, 0.5]);
        assert!((set.pairs[0][0] - spherical_direction(0.5, 0.0)).length() < 1e-15);
        assert!((set.pairs[0][1] - spherical_direction(0.5, 3.0)).length() < 1e-15);
        // Linear in the spectrum: record 2 is record 1 / 4.
        assert!((set.values[0] / 4.0 - set.values[1]).abs().max_element() < 1e-15);
        assert!(set
            .provenance
            .colour
            .as_ref()
            .unwrap()
            .contains("illuminant E"));
    }

    #[test]
    fn bad_input_is_one_line_with_a_location() {
        let p = Path::new("bad.brdf");
        let cases = [
            ("", "empty"),
            ("2\n500 600\n0.5 0 0.5 0 1.0\n", "line 3"),
            ("2\n500 600\n0.5 0 0.5 0 1.0 x\n", "'x'"),
            ("2\n500 600\n0.5 0 0.5 0 1.0 nan\n", "'nan'"),
            ("2\n500 600\n0.5 0 0.5 0 1.0 inf\n", "'inf'"),
            ("2\n500 600\n0.5 0 0.5 0 1.0\n-0.5\n", "line 4"),
            ("2.5\n500 600\n", "not an integer"),
            ("3\n500 600\n", "truncated"),
            ("2\n600 500\n0.5 0 0.5 0 1 1\n", "increasing"),
            ("2\n500 600\n2.0 0 0.5 0 1 1\n", "outside [0, π/2]"),
            ("2\n500 600\n", "no records"),
        ];
        for (text, want) in cases {
            let e = from_text(text, p, Illuminant::D65).unwrap_err().to_string();
            assert!(e.contains("bad.brdf") && e.contains(want), "{text:?}: {e}");
            assert!(!e.contains('\n'), "{e}");
        }
    }

    #[test]
    fn huge_values_long_tokens_and_too_many_records_are_refused() {
        let p = Path::new("h.brdf");
        let e = from_text("2\n500 600\n0.5 0 0.5 0 1.0 1e308\n", p, Illuminant::D65)
            .unwrap_err()
            .to_string();
        assert!(
            e.contains("line 3") && e.contains("1e308") && e.contains("600 nm"),
            "{e}"
        );
        let long = "\0".repeat(1_000_000);
        let e = from_text(&long, p, Illuminant::D65)
            .unwrap_err()
            .to_string();
        assert!(e.len() < 400 && e.contains("(1000000 characters)"), "{e}");
        let e = from_text_limited(TINY, p, Illuminant::D65, 1).unwrap_err();
        assert_eq!(e.kind(), crate::error::ErrorKind::Limit);
        assert!(e.to_string().contains("max_samples"), "{e}");
        assert_eq!(
            from_text_limited(TINY, p, Illuminant::D65, 2)
                .unwrap()
                .len(),
            2
        );
        let mut set = from_text(TINY, p, Illuminant::D65).unwrap();
        set.values[1] = Rgb::splat(1e300);
        let e = CornellBrdf::from_samples(&set).unwrap_err().to_string();
        assert!(e.starts_with("samples[1].value"), "{e}");
    }

    #[test]
    fn brdf_interpolates_reciprocally_and_exactly_at_isolated_samples() {
        let set = from_text(TINY, Path::new("t.brdf"), Illuminant::D65).unwrap();
        let b = CornellBrdf::from_samples(&set).unwrap();
        // Both samples share remap coordinates except Δφ (≈ 1 vs 0): far apart, so each query
        // right at a sample finds fewer than 3 and the radius grows to include both; the
        // weights exp(−100 d²) then make the nearer one dominate.
        let wi = spherical_direction(0.5, 0.0);
        let wo = spherical_direction(0.5, 3.0);
        let f = b.eval(wi, wo);
        assert!((f - set.values[0]).abs().max_element() < 1e-6 * set.values[0].max_element());
        assert_eq!(b.eval(wi, wo), b.eval(wo, wi));
        // Isotropy and the φ ↔ −φ fold.
        let rot = |w: DVec3, a: f64| {
            let (s, c) = a.sin_cos();
            DVec3::new(w.x * c - w.y * s, w.x * s + w.y * c, w.z)
        };
        let wo2 = spherical_direction(0.7, 2.0);
        let g = b.eval(wi, wo2);
        assert!(
            (b.eval(rot(wi, 1.1), rot(wo2, 1.1)) - g)
                .abs()
                .max_element()
                < 1e-12
        );
        assert!(
            (b.eval(wi, spherical_direction(0.7, -2.0)) - g)
                .abs()
                .max_element()
                < 1e-12
        );
        assert_eq!(b.eval(-wi, wo), Rgb::ZERO);
        let mut b2 = b.clone();
        assert!(b2.set_params(&[]).is_ok() && b2.set_params(&[1.0]).is_err());
        let s = b.sample(wo, 0.5, DVec2::new(0.3, 0.7)).unwrap();
        assert!((s.pdf - b.pdf(s.wi, wo)).abs() < 1e-15);
    }
}
