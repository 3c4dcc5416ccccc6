//! CSV and JSON sample files: the formats for users' own gonioreflectometer data.
//!
//! Both hold direction pairs in spherical angles with the unit declared in the file, and
//! `f_r` per RGB channel in 1/sr (no cosine), optionally with a per-sample weight.
//! Conventions (docs/data-formats.md §0): `(θi, φi)` is the direction **toward the light**, `(θo, φo)`
//! toward the viewer, both outward from the surface; θ from the normal `+z`, φ from the
//! tangent `+x` toward `+y`; `v(θ, φ) = (sin θ cos φ, sin θ sin φ, cos θ)`.
//!
//! # CSV (`.csv`)
//!
//! ```text
//! # brdfkit samples v1 units=deg
//! theta_i,phi_i,theta_o,phi_o,r,g,b,weight
//! 30,0,30,180,0.318,0.2,0.1,1
//! ```
//!
//! * Line 1 must be exactly `# brdfkit samples v1 units=deg` or `units=rad`.
//! * The header row is `theta_i,phi_i,theta_o,phi_o,r,g,b` with an optional 8th column
//!   `weight`; any other column name is rejected with its name.
//! * Further lines starting with `#` are comments (`# note: text` lines are kept as notes);
//!   blank lines are skipped.
//! * Every data row has exactly as many comma-separated numbers as the header.
//!
//! # JSON (`.json`)
//!
//! ```json
//! {"format": "brdfkit-samples", "version": 1, "units": "deg",
//!  "notes": ["optional free text"],
//!  "samples": [{"theta_i": 30, "phi_i": 0, "theta_o": 30, "phi_o": 180,
//!               "value": [0.318, 0.2, 0.1], "weight": 1}]}
//! ```
//!
//! `notes` and `weight` are optional; any other field is rejected with its name. Either all
//! samples have a weight or none has.
//!
//! # Checks (both formats)
//!
//! θ must lie in `[0°, 180°]` (θ > 90° is accepted and counted as below the horizon), φ must
//! be finite; values must be finite and at most [`MAX_SAMPLE_VALUE`] (10¹⁰⁰ 1/sr) in
//! magnitude; weights finite and `≥ 0`. A negative value is kept as written: an out-of-gamut
//! colour converted to linear sRGB (Cornell's blue paints) has slightly negative channels,
//! and the files hold them so that a conversion loses nothing (the fitter fits them as they
//! are; a MERL table cannot hold them, see [`super::convert`]). A file with no samples is rejected, and so is one with more
//! than `max_samples` ([`DEFAULT_MAX_SAMPLES`] unless raised): CSV rows are counted as they
//! are read, JSON samples once parsed (their number is bounded by the file's length). Errors
//! name the file and the line (CSV) or the line/column or the JSON path such as
//! `samples[3].value[1]` (JSON); text echoed from the file is shortened by [`excerpt`](crate::error::excerpt).

use super::atomic::write_atomic;
use super::echo;
use super::{
    is_storable, storable_problem, Provenance, SampleSet, DEFAULT_MAX_SAMPLES, MAX_SAMPLE_VALUE,
};
use crate::error::{Error, Result};
use crate::geometry::{spherical_angles, spherical_direction};
use crate::Rgb;
use serde::{Deserialize, Serialize};
use std::io::Write;
use std::path::Path;

/// The angle unit a file declares.
#[derive(Clone, Copy, Debug, PartialEq, Eq, Default)]
pub enum Units {
    #[default]
    Degrees,
    Radians,
}

impl Units {
    /// The name written in files (`deg`, `rad`).
    #[must_use]
    pub fn name(self) -> &'static str {
        match self {
            Units::Degrees => "deg",
            Units::Radians => "rad",
        }
    }

    fn parse(s: &str) -> Option<Self> {
        match s {
            "deg" => Some(Units::Degrees),
            "rad" => Some(Units::Radians),
            _ => None,
        }
    }

    #[inline]
    fn unit_to_rad(self, x: f64) -> f64 {
        match self {
            Units::Degrees => x.to_radians(),
            Units::Radians => x,
        }
    }

    #[inline]
    fn rad_to_unit(self, x: f64) -> f64 {
        match self {
            Units::Degrees => x.to_degrees(),
            Units::Radians => x,
        }
    }
}

/// The first line of a CSV sample file, without the unit.
pub const CSV_MAGIC: &str = "# brdfkit samples v1 units=";
/// The `format` value of a JSON sample file.
pub const JSON_FORMAT: &str = "brdfkit-samples";
const COLUMNS: [&str; 8] = [
    "theta_i", "phi_i", "theta_o", "phi_o", "r", "g", "b", "weight",
];

/// One sample in angles (the file's unit) before conversion; checks shared by both formats.
/// Returns the message of the first problem, naming the field by `field(k)`.
fn check_sample(
    units: Units,
    angles: [f64; 4],
    value: [f64; 3],
    weight: Option<f64>,
    field: &dyn Fn(&str) -> String,
) -> std::result::Result<(), String> {
    let max_theta = units.rad_to_unit(std::f64::consts::PI);
    for (k, name) in ["theta_i", "phi_i", "theta_o", "phi_o"].iter().enumerate() {
        let a = angles[k];
        if !a.is_finite() {
            return Err(format!("{} = {a} is not finite", field(name)));
        }
        if k % 2 == 0 && !(0.0..=max_theta * (1.0 + 1e-12)).contains(&a) {
            return Err(format!(
                "{} = {a} is outside [0, {}] {}",
                field(name),
                if units == Units::Degrees { "180" } else { "π" },
                units.name()
            ));
        }
    }
    for (c, v) in value.iter().enumerate() {
        if let Some(problem) = storable_problem(*v) {
            return Err(format!("{} = {problem}", field(["r", "g", "b"][c])));
        }
    }
    if let Some(w) = weight {
        if !w.is_finite() || w < 0.0 {
            return Err(format!(
                "{} = {w}: weights must be finite and ≥ 0",
                field("weight")
            ));
        }
    }
    Ok(())
}

fn directions(units: Units, a: [f64; 4]) -> [glam::DVec3; 2] {
    [
        spherical_direction(units.unit_to_rad(a[0]), units.unit_to_rad(a[1])),
        spherical_direction(units.unit_to_rad(a[2]), units.unit_to_rad(a[3])),
    ]
}

fn angles_of(units: Units, pair: &[glam::DVec3; 2]) -> [f64; 4] {
    let (ti, pi) = spherical_angles(pair[0]);
    let (to, po) = spherical_angles(pair[1]);
    [
        units.rad_to_unit(ti),
        units.rad_to_unit(pi),
        units.rad_to_unit(to),
        units.rad_to_unit(po),
    ]
}

/// Reads a CSV sample file (at most [`DEFAULT_MAX_SAMPLES`] samples).
pub fn read_csv(path: &Path) -> Result<SampleSet> {
    read_csv_limited(path, DEFAULT_MAX_SAMPLES)
}

/// Reads a CSV sample file of at most `max_samples` samples.
pub fn read_csv_limited(path: &Path, max_samples: u64) -> Result<SampleSet> {
    let text = super::read_text(path)?;
    parse_csv_limited(path, &text, max_samples)
}

/// Parses the text of a CSV sample file; `path` names it in errors.
pub fn parse_csv(path: &Path, text: &str) -> Result<SampleSet> {
    parse_csv_limited(path, text, DEFAULT_MAX_SAMPLES)
}

/// [`parse_csv`] of at most `max_samples` samples (a further row is a limit error).
pub fn parse_csv_limited(path: &Path, text: &str, max_samples: u64) -> Result<SampleSet> {
    let err = |line: usize, message: String| Error::Format {
        path: path.to_path_buf(),
        location: format!("line {line}"),
        message,
    };
    let mut lines = text
        .lines()
        .enumerate()
        .map(|(i, l)| (i + 1, l.trim_end_matches('\r')));
    let (_, first) = lines.next().ok_or_else(|| {
        err(
            1,
            "empty file; expected '# brdfkit samples v1 units=deg'".into(),
        )
    })?;
    let units = first
        .trim()
        .strip_prefix(CSV_MAGIC)
        .and_then(|u| Units::parse(u.trim()))
        .ok_or_else(|| {
            err(
                1,
                format!(
                    "expected '# brdfkit samples v1 units=deg' (or units=rad), found '{}'",
                    echo(first)
                ),
            )
        })?;
    let mut set = SampleSet::new(Provenance {
        file: Some(path.to_path_buf()),
        format: "csv".into(),
        ..Provenance::default()
    });
    let mut width = 0;
    let mut header_seen = false;
    for (n, line) in lines {
        let t = line.trim();
        if t.is_empty() {
            continue;
        }
        if let Some(c) = t.strip_prefix('#') {
            if let Some(note) = c.trim().strip_prefix("note:") {
                set.provenance.notes.push(note.trim().to_string());
            }
            continue;
        }
        let cells: Vec<&str> = t.split(',').map(str::trim).collect();
        if !header_seen {
            for (k, name) in cells.iter().enumerate() {
                if k >= COLUMNS.len() || *name != COLUMNS[k] {
                    return Err(err(
                        n,
                        format!(
                            "unknown or misplaced column '{}' (column {}); the header is theta_i,phi_i,theta_o,phi_o,r,g,b[,weight]",
                            echo(name),
                            k + 1
                        ),
                    ));
                }
            }
            if cells.len() < 7 {
                return Err(err(
                    n,
                    format!(
                        "header has {} columns; expected theta_i,phi_i,theta_o,phi_o,r,g,b[,weight]",
                        cells.len()
                    ),
                ));
            }
            width = cells.len();
            if width == 8 {
                set.weights = Some(Vec::new());
            }
            header_seen = true;
            continue;
        }
        if cells.len() != width {
            return Err(err(
                n,
                format!(
                    "expected {width} comma-separated numbers, found {}",
                    cells.len()
                ),
            ));
        }
        let mut v = [0.0; 8];
        for (k, cell) in cells.iter().enumerate() {
            v[k] = cell.parse::<f64>().map_err(|_| {
                err(
                    n,
                    format!("{} = '{}' is not a number", COLUMNS[k], echo(cell)),
                )
            })?;
        }
        let angles = [v[0], v[1], v[2], v[3]];
        let value = [v[4], v[5], v[6]];
        let weight = (width == 8).then_some(v[7]);
        check_sample(units, angles, value, weight, &|f: &str| f.to_string())
            .map_err(|m| err(n, m))?;
        Error::check_limit(
            &format!("{}: line {n}: samples", path.display()),
            set.len() as u64 + 1,
            max_samples,
            "max_samples",
        )?;
        set.pairs.push(directions(units, angles));
        set.values.push(Rgb::from_array(value));
        if let (Some(ws), Some(w)) = (&mut set.weights, weight) {
            ws.push(w);
        }
    }
    if !header_seen {
        return Err(err(
            1,
            "no header row theta_i,phi_i,theta_o,phi_o,r,g,b[,weight]".into(),
        ));
    }
    if set.is_empty() {
        return Err(err(1, "no samples".into()));
    }
    Ok(set)
}

/// Writes a CSV sample file atomically, angles in `units`, with full f64 precision.
pub fn write_csv(path: &Path, set: &SampleSet, units: Units) -> Result<()> {
    check_writable(path, set)?;
    write_atomic(path, |w: &mut dyn Write| {
        writeln!(w, "{CSV_MAGIC}{}", units.name())?;
        for note in &set.provenance.notes {
            writeln!(w, "# note: {}", note.replace('\n', " "))?;
        }
        let weighted = set.weights.is_some();
        writeln!(
            w,
            "theta_i,phi_i,theta_o,phi_o,r,g,b{}",
            if weighted { ",weight" } else { "" }
        )?;
        for (i, (pair, v)) in set.pairs.iter().zip(&set.values).enumerate() {
            let a = angles_of(units, pair);
            write!(
                w,
                "{},{},{},{},{},{},{}",
                a[0], a[1], a[2], a[3], v.x, v.y, v.z
            )?;
            if weighted {
                write!(w, ",{}", set.weight(i))?;
            }
            writeln!(w)?;
        }
        Ok(())
    })
}

#[derive(Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
struct JsonFile {
    format: String,
    version: u32,
    units: String,
    #[serde(default, skip_serializing_if = "Vec::is_empty")]
    notes: Vec<String>,
    samples: Vec<JsonSample>,
}

#[derive(Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
struct JsonSample {
    theta_i: f64,
    phi_i: f64,
    theta_o: f64,
    phi_o: f64,
    value: [f64; 3],
    #[serde(default, skip_serializing_if = "Option::is_none")]
    weight: Option<f64>,
}

/// Reads a JSON sample file (at most [`DEFAULT_MAX_SAMPLES`] samples).
pub fn read_json(path: &Path) -> Result<SampleSet> {
    read_json_limited(path, DEFAULT_MAX_SAMPLES)
}

/// Reads a JSON sample file of at most `max_samples` samples.
pub fn read_json_limited(path: &Path, max_samples: u64) -> Result<SampleSet> {
    let text = super::read_text(path)?;
    parse_json_limited(path, &text, max_samples)
}

/// Parses the text of a JSON sample file; `path` names it in errors.
pub fn parse_json(path: &Path, text: &str) -> Result<SampleSet> {
    parse_json_limited(path, text, DEFAULT_MAX_SAMPLES)
}

/// [`parse_json`] of at most `max_samples` samples.
pub fn parse_json_limited(path: &Path, text: &str, max_samples: u64) -> Result<SampleSet> {
    let err = |location: String, message: String| Error::Format {
        path: path.to_path_buf(),
        location,
        message,
    };
    if text.trim().is_empty() {
        return Err(err("line 1".into(), "empty file".into()));
    }
    let file: JsonFile = super::parse_json_text(path, text, "not a brdfkit samples file")?;
    if file.format != JSON_FORMAT {
        return Err(err(
            "format".into(),
            format!("is '{}', expected '{JSON_FORMAT}'", echo(&file.format)),
        ));
    }
    if file.version != 1 {
        return Err(err(
            "version".into(),
            format!("is {}, this reader knows version 1", file.version),
        ));
    }
    let units = Units::parse(&file.units).ok_or_else(|| {
        err(
            "units".into(),
            format!("is '{}', expected 'deg' or 'rad'", echo(&file.units)),
        )
    })?;
    if file.samples.is_empty() {
        return Err(err("samples".into(), "no samples".into()));
    }
    Error::check_limit(
        &format!("{}: samples", path.display()),
        file.samples.len() as u64,
        max_samples,
        "max_samples",
    )?;
    let weighted = file.samples[0].weight.is_some();
    let mut set = SampleSet::new(Provenance {
        file: Some(path.to_path_buf()),
        format: "json".into(),
        colour: None,
        notes: file.notes,
        isotropic: false,
    });
    if weighted {
        set.weights = Some(Vec::with_capacity(file.samples.len()));
    }
    for (i, s) in file.samples.iter().enumerate() {
        if s.weight.is_some() != weighted {
            return Err(err(
                format!("samples[{i}].weight"),
                "either every sample has a weight or none has".into(),
            ));
        }
        let angles = [s.theta_i, s.phi_i, s.theta_o, s.phi_o];
        let field = |f: &str| match f {
            "r" => format!("samples[{i}].value[0]"),
            "g" => format!("samples[{i}].value[1]"),
            "b" => format!("samples[{i}].value[2]"),
            other => format!("samples[{i}].{other}"),
        };
        check_sample(units, angles, s.value, s.weight, &field)
            .map_err(|m| err(format!("samples[{i}]"), m))?;
        set.pairs.push(directions(units, angles));
        set.values.push(Rgb::from_array(s.value));
        if let (Some(ws), Some(w)) = (&mut set.weights, s.weight) {
            ws.push(w);
        }
    }
    Ok(set)
}

/// Writes a JSON sample file atomically, angles in `units`.
pub fn write_json(path: &Path, set: &SampleSet, units: Units) -> Result<()> {
    check_writable(path, set)?;
    let file = JsonFile {
        format: JSON_FORMAT.into(),
        version: 1,
        units: units.name().into(),
        notes: set.provenance.notes.clone(),
        samples: set
            .pairs
            .iter()
            .zip(&set.values)
            .enumerate()
            .map(|(i, (pair, v))| {
                let a = angles_of(units, pair);
                JsonSample {
                    theta_i: a[0],
                    phi_i: a[1],
                    theta_o: a[2],
                    phi_o: a[3],
                    value: v.to_array(),
                    weight: set.weights.as_ref().map(|_| set.weight(i)),
                }
            })
            .collect(),
    };
    write_atomic(path, |w: &mut dyn Write| {
        serde_json::to_writer(&mut *w, &file).map_err(std::io::Error::other)?;
        writeln!(w)
    })
}

/// Refuses to write what the readers would refuse to read (a value that is not finite or is
/// above [`MAX_SAMPLE_VALUE`] in magnitude; negative values are written as they are).
/// [`super::convert::convert`] says which samples those are and can leave them out.
fn check_writable(path: &Path, set: &SampleSet) -> Result<()> {
    set.validate()?;
    let what = || format!("samples for {}", path.display());
    if set.is_empty() {
        return Err(Error::data(what(), "no samples to write"));
    }
    let bad = set.values.iter().filter(|v| !is_storable(**v)).count();
    if bad > 0 {
        return Err(Error::data(
            what(),
            format!(
                "{bad} samples have NaN, infinite or too large (magnitude > {MAX_SAMPLE_VALUE:e} 1/sr) values; the sample files cannot hold them"
            ),
        ));
    }
    Ok(())
}

#[cfg(test)]
mod tests {
    use super::*;

    fn p() -> &'static Path {
        Path::new("s.csv")
    }

    /// An out-of-gamut value (a negative channel) is written and read back as it is, in both
    /// formats; a value the readers refuse is refused by the writers too.
    #[test]
    fn negative_channels_round_trip_exactly() {
        let dir = tempfile::tempdir().unwrap();
        let mut set = SampleSet::new(Provenance::default());
        let wi = spherical_direction(0.5, 0.0);
        let wo = spherical_direction(0.6, 3.0);
        set.push(wi, wo, Rgb::new(-4.092310e-2, -6.550542e-6, 641.2));
        for (name, write, read) in [
            (
                "s.csv",
                write_csv as fn(&Path, &SampleSet, Units) -> Result<()>,
                read_csv as fn(&Path) -> Result<SampleSet>,
            ),
            ("s.json", write_json, read_json),
        ] {
            let path = dir.path().join(name);
            write(&path, &set, Units::Radians).unwrap();
            let back = read(&path).unwrap();
            assert_eq!(back.values, set.values, "{name}");
        }
        let mut bad = set.clone();
        bad.values[0].y = f64::NAN;
        let e = write_csv(&dir.path().join("bad.csv"), &bad, Units::Degrees).unwrap_err();
        assert!(e.to_string().contains("1 samples have NaN"), "{e}");
        assert!(!dir.path().join("bad.csv").exists());
    }

    #[test]
    fn csv_parses_units_weights_and_notes() {
        let text = "# brdfkit samples v1 units=deg\n# note: my gonio\ntheta_i,phi_i,theta_o,phi_o,r,g,b,weight\n\n30,0,30,180,0.3,0.2,0.1,2\n";
        let s = parse_csv(p(), text).unwrap();
        assert_eq!(s.len(), 1);
        assert_eq!(s.weights, Some(vec![2.0]));
        assert_eq!(s.provenance.notes, vec!["my gonio".to_string()]);
        let wi = s.pairs[0][0];
        assert!((wi - spherical_direction(30f64.to_radians(), 0.0)).length() < 1e-15);
        let r = parse_csv(p(), "# brdfkit samples v1 units=rad\ntheta_i,phi_i,theta_o,phi_o,r,g,b\n0.5,0,0.5,3.14159,1,1,1\n").unwrap();
        assert!(r.weights.is_none());
        assert!((r.pairs[0][0].z - 0.5f64.cos()).abs() < 1e-15);
    }

    #[test]
    fn csv_errors_carry_the_line() {
        let head = "# brdfkit samples v1 units=deg\ntheta_i,phi_i,theta_o,phi_o,r,g,b\n";
        let cases = [
            ("", "line 1", "empty"),
            ("theta_i\n", "line 1", "expected '# brdfkit"),
            ("# brdfkit samples v1 units=grad\n", "line 1", "units=rad"),
            (
                "# brdfkit samples v1 units=deg\ntheta_i,phi_i,theta_o,phi_o,r,g,b,colour\n",
                "line 2",
                "'colour'",
            ),
            ("# brdfkit samples v1 units=deg\n", "line 1", "no header"),
            (head, "line 1", "no samples"),
        ];
        for (text, loc, msg) in cases {
            let e = parse_csv(p(), text).unwrap_err().to_string();
            assert!(
                e.contains("s.csv") && e.contains(loc) && e.contains(msg),
                "{text:?}: {e}"
            );
        }
        let rows = [
            ("10,0,10,180,NaN,0,0", "r = NaN"),
            ("10,0,10,180,inf,0,0", "r = inf"),
            ("10,0,10,180,0.1,-1e101,0", "g = -1e101"),
            ("10,0,10,180,0.1,0.2", "expected 7"),
            ("10,0,x,180,0.1,0.2,0", "theta_o = 'x'"),
            ("190,0,10,180,0.1,0.2,0", "theta_i = 190"),
        ];
        for (row, msg) in rows {
            let text = format!("{head}1,2,3,4,0.1,0.1,0.1\n{row}\n");
            let e = parse_csv(p(), &text).unwrap_err().to_string();
            assert!(e.contains("line 4") && e.contains(msg), "{row}: {e}");
        }
    }

    #[test]
    fn huge_values_long_keys_and_sample_limits() {
        let head = "# brdfkit samples v1 units=deg\ntheta_i,phi_i,theta_o,phi_o,r,g,b\n";
        let e = parse_csv(p(), &format!("{head}10,0,10,180,0.1,1e308,0.1\n"))
            .unwrap_err()
            .to_string();
        assert!(
            e.contains("line 3") && e.contains("g = 1e308") && e.contains("1e100"),
            "{e}"
        );
        let two = format!("{head}10,0,10,180,1,1,1\n20,0,20,180,1,1,1\n");
        let e = parse_csv_limited(p(), &two, 1).unwrap_err();
        assert_eq!(e.kind(), crate::error::ErrorKind::Limit);
        assert!(e.to_string().contains("line 4"), "{e}");
        assert_eq!(parse_csv_limited(p(), &two, 2).unwrap().len(), 2);
        let long = "c".repeat(10_000_000);
        let e = parse_csv(p(), &format!("# brdfkit samples v1 units=deg\n{long}\n"))
            .unwrap_err()
            .to_string();
        assert!(e.len() < 400 && e.contains("(10000000 characters)"), "{e}");

        let j = |s: &str| {
            format!(
                r#"{{"format": "brdfkit-samples", "version": 1, "units": "deg", "samples": [{s}]}}"#
            )
        };
        let ok =
            r#"{"theta_i": 10, "phi_i": 0, "theta_o": 20, "phi_o": 180, "value": [0.1, 0.2, 0.3]}"#;
        let e = parse_json(p(), &j(&ok.replace("0.2", "1e308")))
            .unwrap_err()
            .to_string();
        assert!(e.contains("samples[0].value[1] = 1e308"), "{e}");
        let e = parse_json_limited(p(), &j(&format!("{ok}, {ok}")), 1).unwrap_err();
        assert_eq!(e.kind(), crate::error::ErrorKind::Limit);
        let e = parse_json(
            p(),
            &j(&ok.replace("\"value\"", &format!("\"{long}\": 1, \"value\""))),
        )
        .unwrap_err()
        .to_string();
        assert!(
            e.len() < 400 && e.contains("unknown field") && e.contains("(10000000 characters)"),
            "{e}"
        );
        assert!(e.contains("samples[0]"), "the field path: {e}");
    }

    #[test]
    fn json_errors_name_field_or_line() {
        let j = |s: &str| {
            format!(
                r#"{{"format": "brdfkit-samples", "version": 1, "units": "deg", "samples": [{s}]}}"#
            )
        };
        let ok =
            r#"{"theta_i": 10, "phi_i": 0, "theta_o": 20, "phi_o": 180, "value": [0.1, 0.2, 0.3]}"#;
        let s = parse_json(p(), &j(ok)).unwrap();
        assert_eq!(s.len(), 1);
        let cases = [
            (j(""), "no samples"),
            (
                j(&ok.replace("0.2", "-1e101")),
                "samples[0].value[1] = -1e101",
            ),
            (
                j(&ok.replace("\"value\"", "\"colour\": 1, \"value\"")),
                "unknown field `colour`",
            ),
            (
                j(&format!("{ok}, {}", ok.replace('}', r#", "weight": 1}"#))),
                "samples[1].weight",
            ),
            (j(ok).replace("\"deg\"", "\"grad\""), "units"),
            (j(ok).replace("\"version\": 1", "\"version\": 2"), "version"),
            (
                j(ok).replace("brdfkit-samples", "other"),
                "expected 'brdfkit-samples'",
            ),
            ("".to_string(), "empty file"),
            ("{\"format\": ".to_string(), "line 1"),
        ];
        for (text, msg) in cases {
            let e = parse_json(p(), &text).unwrap_err().to_string();
            assert!(e.contains("s.csv") && e.contains(msg), "{text}: {e}");
        }
    }
}
