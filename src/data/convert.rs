//! Converting measured data between formats without losing samples silently
//! (docs/data-formats.md §7).
//!
//! [`convert`] reads any file [`read_samples`] reads (or a MERL table, or an NBRDF material)
//! and writes it as a MERL table or as CSV/JSON samples, and returns a [`ConversionReport`]
//! that says what happened to every sample: written as it was, with negative channels set to
//! 0 ([`Gamut::Clamp`]), merged with others into one MERL bin, or left behind, with how many
//! and why ([`DropReason`]).
//!
//! * **CSV/JSON** hold every finite value, negative ones included: by default
//!   ([`Gamut::Keep`]) the values are written as computed, so a Cornell file's out-of-gamut
//!   linear-sRGB channels survive the conversion exactly.
//! * **MERL** marks a bin without a measurement by a negative value, so a sample with a
//!   negative channel cannot be stored as it is: [`Gamut::Clamp`] sets such channels to 0
//!   first; with [`Gamut::Keep`] those samples are left behind. Samples below the horizon
//!   have no bin and are left behind too. Samples that fall into the same bin are averaged.
//!
//! A conversion that would leave samples behind is refused ([`crate::Error::Lossy`], naming
//! the counts, the reasons and the options that allow it) unless
//! [`ConvertOptions::allow_drop`] is set; the report of an allowed one still lists them.

use super::format::{read_samples, Format, ReadOptions};
use super::merl::{bin_of_directions, MerlTable};
use super::nbrdf::NbrdfFile;
use super::samples_file::{write_csv, write_json, Units};
use super::{is_storable, SampleSet, MAX_SAMPLE_VALUE};
use crate::error::{Error, Remedy, Result};
use crate::Rgb;
use serde::Serialize;
use std::path::Path;

/// What to do with a negative channel (an out-of-gamut colour in linear sRGB).
#[derive(Clone, Copy, Debug, Default, PartialEq, Eq, Serialize)]
#[serde(rename_all = "lowercase")]
pub enum Gamut {
    /// Keep the value as computed; where the target cannot hold it (MERL), the sample is
    /// left behind (refused unless [`ConvertOptions::allow_drop`]).
    #[default]
    Keep,
    /// Set negative channels to 0 (what bbm and pbrt-v2 do when they read a MERL table).
    Clamp,
}

impl Gamut {
    /// The names [`Gamut::parse`] accepts.
    pub const NAMES: [&'static str; 2] = ["keep", "clamp"];

    /// Parses `keep` or `clamp`.
    pub fn parse(name: &str) -> Result<Gamut> {
        match name {
            "keep" => Ok(Gamut::Keep),
            "clamp" => Ok(Gamut::Clamp),
            other => Err(Error::argument(
                "gamut",
                format!(
                    "'{}': expected keep (values as computed) or clamp (negative channels set to 0)",
                    crate::error::excerpt(other)
                ),
            )),
        }
    }

    /// The name (`keep`, `clamp`).
    #[must_use]
    pub fn name(self) -> &'static str {
        match self {
            Gamut::Keep => "keep",
            Gamut::Clamp => "clamp",
        }
    }
}

/// Why a sample was not written.
#[derive(Clone, Copy, Debug, PartialEq, Eq, Serialize)]
#[serde(rename_all = "kebab-case")]
pub enum DropReason {
    /// A negative channel, which the target marks as "no measurement" (MERL).
    NegativeChannel,
    /// `wi.z ≤ 0` or `wo.z ≤ 0`: the target has no bin for it (MERL).
    BelowHorizon,
    /// Not finite, or above [`MAX_SAMPLE_VALUE`] in magnitude: no format holds it.
    NotStorable,
}

impl DropReason {
    /// One line saying why, for messages.
    #[must_use]
    pub fn describe(self, to: Format) -> String {
        match self {
            DropReason::NegativeChannel => format!(
                "have a negative channel (out of the sRGB gamut), which {} cannot hold (negative marks an unmeasured bin)",
                target_name(to)
            ),
            DropReason::BelowHorizon => format!(
                "lie below the horizon (wi.z <= 0 or wo.z <= 0), where {} has no bin",
                target_name(to)
            ),
            DropReason::NotStorable => format!(
                "are NaN, infinite or above {MAX_SAMPLE_VALUE:e} 1/sr in magnitude, which no sample format holds"
            ),
        }
    }
}

/// The target as messages name it (`a MERL table`, `a csv file`).
fn target_name(to: Format) -> String {
    match to {
        Format::Merl => "a MERL table".into(),
        other => format!("a {} file", other.name()),
    }
}

/// How many samples were left behind for one reason.
#[derive(Clone, Debug, PartialEq, Eq, Serialize)]
pub struct DropCount {
    pub reason: DropReason,
    pub count: usize,
}

/// Settings of [`convert`].
#[derive(Clone, Debug, PartialEq)]
pub struct ConvertOptions {
    /// The format to write.
    pub to: Format,
    /// How to read the input (format, NBRDF material, Cornell illuminant, sample cap).
    pub read: ReadOptions,
    /// Angle unit of CSV/JSON output.
    pub units: Units,
    /// Negative channels: kept as computed (default) or clamped to 0.
    pub gamut: Gamut,
    /// Write even when samples are left behind (they are still counted in the report).
    pub allow_drop: bool,
}

impl ConvertOptions {
    /// Options writing `to`, everything else at its default.
    #[must_use]
    pub fn new(to: Format) -> Self {
        ConvertOptions {
            to,
            read: ReadOptions::default(),
            units: Units::Degrees,
            gamut: Gamut::Keep,
            allow_drop: false,
        }
    }
}

/// What a conversion did with the samples it read.
#[derive(Clone, Debug, Default, PartialEq, Serialize)]
pub struct ConversionReport {
    /// The input format's name.
    pub from: String,
    /// The output format's name.
    pub to: String,
    /// Samples read (for a MERL or NBRDF source written as MERL: bins, see `bins_valid`).
    pub samples_read: usize,
    /// Samples written (for a MERL target from samples: those binned).
    pub samples_written: usize,
    /// Written samples that have a negative channel, kept as computed.
    pub negative_kept: usize,
    /// Written samples whose negative channels were set to 0 ([`Gamut::Clamp`]).
    pub clamped: usize,
    /// Samples left behind, by reason (only reasons with a count).
    pub dropped: Vec<DropCount>,
    /// MERL target: binned samples that share their bin with others (averaged into it).
    pub merged: usize,
    /// MERL target: bins holding a value.
    pub bins_valid: Option<usize>,
    /// MERL target: bins marked unmeasured.
    pub bins_invalid: Option<usize>,
}

impl ConversionReport {
    /// Every sample left behind.
    #[must_use]
    pub fn dropped_total(&self) -> usize {
        self.dropped.iter().map(|d| d.count).sum()
    }

    /// One line for a person: what was written and everything that was not as read.
    #[must_use]
    pub fn summary(&self) -> String {
        let mut out = if self.to == "merl" {
            format!(
                "MERL table, {} of {} samples binned into {} valid bins ({} invalid bins)",
                self.samples_written,
                self.samples_read,
                self.bins_valid.unwrap_or(0),
                self.bins_invalid.unwrap_or(0)
            )
        } else {
            format!("{} of {} samples", self.samples_written, self.samples_read)
        };
        if self.negative_kept > 0 {
            out.push_str(&format!(
                "; {} with a negative channel kept as computed",
                self.negative_kept
            ));
        }
        if self.clamped > 0 {
            out.push_str(&format!(
                "; {} with negative channels clamped to 0",
                self.clamped
            ));
        }
        if self.merged > 0 {
            out.push_str(&format!(
                "; {} averaged with others in the same bin",
                self.merged
            ));
        }
        let to = Format::parse(&self.to).unwrap_or(Format::Csv);
        for d in &self.dropped {
            out.push_str(&format!(
                "; {} left behind: they {}",
                d.count,
                d.reason.describe(to)
            ));
        }
        out
    }
}

/// What [`prepare`] makes of a sample set for one target: the samples to write and the
/// report so far.
#[derive(Clone, Debug)]
pub struct Prepared {
    pub set: SampleSet,
    pub report: ConversionReport,
}

/// Applies the gamut and drop rules of `to` to `set` (see the module docs), without
/// writing: the samples that would be written and what happened to the others. Refuses
/// ([`Error::Lossy`]) when samples would be left behind and `allow_drop` is false.
pub fn prepare(set: &SampleSet, to: Format, gamut: Gamut, allow_drop: bool) -> Result<Prepared> {
    set.validate()?;
    let merl = to == Format::Merl;
    let mut out = SampleSet::new(set.provenance.clone());
    if set.weights.is_some() {
        out.weights = Some(Vec::new());
    }
    let mut spectral = set.spectral.as_ref().map(|s| super::Spectral {
        wavelengths_nm: s.wavelengths_nm.clone(),
        values: Vec::new(),
    });
    let mut report = ConversionReport {
        from: set.provenance.format.clone(),
        to: to.name().to_string(),
        samples_read: set.len(),
        ..ConversionReport::default()
    };
    let (mut negative, mut horizon, mut unstorable) = (0, 0, 0);
    let mut most_negative = 0.0f64;
    for (i, (&[wi, wo], &v)) in set.pairs.iter().zip(&set.values).enumerate() {
        if !is_storable(v) {
            unstorable += 1;
            continue;
        }
        if merl && (wi.z <= 0.0 || wo.z <= 0.0) {
            horizon += 1;
            continue;
        }
        let mut value = v;
        if v.min_element() < 0.0 {
            most_negative = most_negative.min(v.min_element());
            match gamut {
                Gamut::Clamp => {
                    value = v.max(Rgb::ZERO);
                    report.clamped += 1;
                }
                Gamut::Keep if merl => {
                    negative += 1;
                    continue;
                }
                Gamut::Keep => report.negative_kept += 1,
            }
        }
        out.pairs.push([wi, wo]);
        out.values.push(value);
        if let Some(w) = &mut out.weights {
            w.push(set.weight(i));
        }
        if let (Some(s), Some(src)) = (&mut spectral, &set.spectral) {
            s.values.push(src.values[i].clone());
        }
    }
    out.spectral = spectral;
    report.samples_written = out.len();
    for (reason, count) in [
        (DropReason::NegativeChannel, negative),
        (DropReason::BelowHorizon, horizon),
        (DropReason::NotStorable, unstorable),
    ] {
        if count > 0 {
            report.dropped.push(DropCount { reason, count });
        }
    }
    if report.clamped > 0 {
        out.provenance.notes.push(format!(
            "{} samples had negative channels (down to {most_negative:.3e}) set to 0 (gamut clamp)",
            report.clamped
        ));
    }
    let dropped = report.dropped_total();
    if dropped > 0 && !allow_drop {
        let what = set
            .provenance
            .file
            .as_ref()
            .map_or_else(|| "sample set".to_string(), |p| p.display().to_string());
        let reasons: Vec<String> = report
            .dropped
            .iter()
            .map(|d| format!("{} {}", d.count, d.reason.describe(to)))
            .collect();
        let mut message = format!(
            "converting to {} would leave {dropped} of {} samples behind: {}",
            to.name(),
            set.len(),
            reasons.join("; ")
        );
        if negative > 0 {
            message.push_str(&format!(
                " (the most negative channel is {most_negative:.3e})"
            ));
        }
        let mut remedies = Vec::new();
        if negative > 0 {
            remedies.push(Remedy {
                param: "gamut".into(),
                value: Some("clamp".into()),
                effect: "sets negative channels to 0".into(),
            });
        }
        remedies.push(Remedy {
            param: "allow_drop".into(),
            value: None,
            effect: "writes without them".into(),
        });
        return Err(Error::Lossy {
            what,
            message,
            remedies,
        });
    }
    if out.is_empty() {
        return Err(Error::data(
            format!("samples for {}", to.name()),
            "no sample is left to write",
        ));
    }
    Ok(Prepared { set: out, report })
}

/// Converts `input` to `output` in `opts.to` (see the module docs) and reports what it did
/// with every sample. The output is written atomically, and only when the conversion is
/// allowed: a refused one writes nothing.
pub fn convert(input: &Path, output: &Path, opts: &ConvertOptions) -> Result<ConversionReport> {
    super::atomic::refuse_same_file(input, output)?;
    let from = match opts.read.format {
        Some(f) => f,
        None => super::format::detect(input)?,
    };
    let read = ReadOptions {
        format: Some(from),
        ..opts.read.clone()
    };
    match opts.to {
        Format::Merl if matches!(from, Format::Merl | Format::Nbrdf) => {
            // A table (or a network evaluated at every bin) is rewritten bin for bin.
            let table = if from == Format::Merl {
                MerlTable::read(input)?
            } else {
                let file = NbrdfFile::read(input)?;
                file.require(read.material.as_deref())?.to_merl_table()
            };
            table.write(output)?;
            let invalid = table.invalid_count();
            let valid = super::merl::N - invalid;
            Ok(ConversionReport {
                from: from.name().into(),
                to: "merl".into(),
                samples_read: valid,
                samples_written: valid,
                bins_valid: Some(valid),
                bins_invalid: Some(invalid),
                ..ConversionReport::default()
            })
        }
        Format::Merl | Format::Csv | Format::Json => {
            let set = read_samples(input, &read)?;
            let mut report = write_set(&set, output, opts)?;
            report.from = from.name().into();
            Ok(report)
        }
        other => Err(Error::argument(
            "to",
            format!(
                "{}: cannot convert to {}; convert writes merl, csv or json",
                output.display(),
                other.name()
            ),
        )),
    }
}

/// Writes samples already in memory as `opts.to` (a MERL table, binned, or CSV/JSON
/// samples) under the same gamut and drop rules as [`convert`] (`opts.read` is unused):
/// what `convert` does after reading, and what a caller with its own samples calls.
pub fn write_set(
    set: &SampleSet,
    output: &Path,
    opts: &ConvertOptions,
) -> Result<ConversionReport> {
    match opts.to {
        Format::Merl => {
            let mut p = prepare(set, Format::Merl, opts.gamut, opts.allow_drop)?;
            let table = MerlTable::from_samples(&p.set);
            let mut per_bin = std::collections::HashMap::new();
            for [wi, wo] in &p.set.pairs {
                if let Some(b) = bin_of_directions(*wi, *wo) {
                    *per_bin.entry(b).or_insert(0usize) += 1;
                }
            }
            p.report.merged = per_bin.values().filter(|&&n| n > 1).sum();
            table.write(output)?;
            let invalid = table.invalid_count();
            p.report.bins_invalid = Some(invalid);
            p.report.bins_valid = Some(super::merl::N - invalid);
            Ok(p.report)
        }
        Format::Csv | Format::Json => {
            let p = prepare(set, opts.to, opts.gamut, opts.allow_drop)?;
            if opts.to == Format::Csv {
                write_csv(output, &p.set, opts.units)?;
            } else {
                write_json(output, &p.set, opts.units)?;
            }
            Ok(p.report)
        }
        other => Err(Error::argument(
            "to",
            format!(
                "{}: cannot write samples as {}; samples are written as merl, csv or json",
                output.display(),
                other.name()
            ),
        )),
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::data::Provenance;
    use crate::geometry::spherical_direction;

    fn set() -> SampleSet {
        let mut s = SampleSet::new(Provenance {
            format: "cornell".into(),
            ..Provenance::default()
        });
        let wi = spherical_direction(0.5, 0.0);
        s.push(wi, spherical_direction(0.5, 3.0), Rgb::new(0.1, 0.2, 0.3));
        s.push(wi, spherical_direction(0.6, 3.0), Rgb::new(-0.01, 0.2, 0.3));
        s.push(wi, spherical_direction(0.7, 3.0), Rgb::new(0.1, -1e-6, 0.3));
        s
    }

    #[test]
    fn csv_keeps_negatives_and_clamp_counts_them() {
        let p = prepare(&set(), Format::Csv, Gamut::Keep, false).unwrap();
        assert_eq!(p.set.values, set().values);
        assert_eq!((p.report.negative_kept, p.report.clamped), (2, 0));
        assert!(p.report.dropped.is_empty());
        let c = prepare(&set(), Format::Csv, Gamut::Clamp, false).unwrap();
        assert_eq!(c.report.clamped, 2);
        assert_eq!(c.set.values[1], Rgb::new(0.0, 0.2, 0.3));
        assert!(
            c.set.provenance.notes[0].contains("-1.000e-2"),
            "{:?}",
            c.set.provenance.notes
        );
    }

    #[test]
    fn merl_refuses_to_drop_negatives_unless_allowed() {
        let e = prepare(&set(), Format::Merl, Gamut::Keep, false).unwrap_err();
        assert_eq!(e.kind(), crate::error::ErrorKind::Data);
        let m = e.to_string();
        assert!(
            m.contains("leave 2 of 3 samples behind")
                && m.contains("negative channel")
                && m.contains("gamut = clamp")
                && m.contains("allow_drop"),
            "{m}"
        );
        let p = prepare(&set(), Format::Merl, Gamut::Keep, true).unwrap();
        assert_eq!(p.set.len(), 1);
        assert_eq!(
            p.report.dropped,
            vec![DropCount {
                reason: DropReason::NegativeChannel,
                count: 2
            }]
        );
        let c = prepare(&set(), Format::Merl, Gamut::Clamp, false).unwrap();
        assert_eq!((c.set.len(), c.report.clamped), (3, 2));
    }

    #[test]
    fn below_horizon_and_unstorable_samples_are_counted() {
        let mut s = set();
        s.push(
            spherical_direction(2.0, 0.0),
            spherical_direction(0.5, 0.0),
            Rgb::ONE,
        );
        s.push(
            spherical_direction(0.5, 0.0),
            spherical_direction(0.5, 0.0),
            Rgb::new(f64::NAN, 0.0, 0.0),
        );
        let e = prepare(&s, Format::Merl, Gamut::Clamp, false)
            .unwrap_err()
            .to_string();
        assert!(
            e.contains("leave 2 of 5") && e.contains("below the horizon"),
            "{e}"
        );
        assert!(!e.contains("gamut"), "nothing to clamp is offered: {e}");
        let csv = prepare(&s, Format::Csv, Gamut::Keep, true).unwrap();
        assert_eq!(csv.set.len(), 4, "CSV holds below-horizon samples");
        assert_eq!(csv.report.dropped_total(), 1);
        assert_eq!(
            Gamut::parse("clip").unwrap_err().kind(),
            crate::error::ErrorKind::Argument
        );
    }
}
