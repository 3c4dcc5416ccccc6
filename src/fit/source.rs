//! The record of a fit's data in the fit file ([`FitSource`]): the file, how it was read and
//! how it was fitted, so that the same samples can be fitted again from the fit file alone
//! ([`super::refit`]).

use super::{FitOptions, Loss, Solver};
use crate::data::format::{read_samples, Format, ReadOptions};
use crate::data::SampleSet;
use crate::error::{Error, Result};
use serde::{Deserialize, Serialize};
use std::path::{Path, PathBuf};

/// Where a fit's samples came from and the settings they were fitted with (the fit file's
/// `source` field).
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
pub struct FitSource {
    /// The data file, absolute when it could be resolved when the fit was made.
    pub path: PathBuf,
    /// The format it was read as (`cornell`, `rgl`, `merl`, `nbrdf`, `csv`, `json`).
    pub format: String,
    /// The material of an NBRDF weights file.
    #[serde(default)]
    pub material: Option<String>,
    /// The illuminant of a Cornell file's spectral → sRGB conversion (`D65`, `E`).
    pub illuminant: String,
    /// The reader's sample cap.
    pub max_samples: u64,
    /// The loss (with the cosine cutoff).
    pub loss: Loss,
    pub channel_weights: [f64; 3],
    #[serde(default)]
    pub subsample: Option<usize>,
    pub drop_invalid: bool,
    pub starts: usize,
    pub solver: String,
    pub max_iters: u64,
    pub seed: u64,
    #[serde(default)]
    pub fixed: Vec<String>,
}

impl FitSource {
    /// The record of a fit of `path` read as `format` with `read` and fitted with `opts`.
    #[must_use]
    pub fn new(path: &Path, format: Format, read: &ReadOptions, opts: &FitOptions) -> Self {
        FitSource {
            path: std::fs::canonicalize(path).unwrap_or_else(|_| path.to_path_buf()),
            format: format.name().to_string(),
            material: read.material.clone(),
            illuminant: read.illuminant.name().to_string(),
            max_samples: read.max_samples,
            loss: opts.loss,
            channel_weights: opts.channel_weights.to_array(),
            subsample: opts.subsample,
            drop_invalid: opts.drop_invalid,
            starts: opts.starts,
            solver: opts.solver.name().to_string(),
            max_iters: opts.max_iters,
            seed: opts.seed,
            fixed: opts.fixed.clone(),
        }
    }

    /// How to read the data again; a bad recorded value is an error naming `fit_file` and
    /// the field.
    pub fn read_options(&self, fit_file: &Path) -> Result<ReadOptions> {
        let bad = |field: &str, e: String| Error::format(fit_file, format!("source.{field}"), e);
        Ok(ReadOptions {
            format: Some(Format::parse(&self.format).map_err(|e| bad("format", e.to_string()))?),
            material: self.material.clone(),
            illuminant: self
                .illuminant
                .parse()
                .map_err(|e| bad("illuminant", format!("{e}")))?,
            max_samples: self.max_samples,
        })
    }

    /// The settings of the fit, to fit again the same way (`fixed` names parameters of the
    /// recorded model; a refit to another model leaves them out).
    pub fn fit_options(&self, fit_file: &Path) -> Result<FitOptions> {
        let bad = |field: &str, e: String| Error::format(fit_file, format!("source.{field}"), e);
        let opts = FitOptions {
            loss: self.loss,
            solver: Solver::parse(&self.solver).map_err(|e| bad("solver", e.to_string()))?,
            starts: self.starts,
            subsample: self.subsample,
            channel_weights: crate::Rgb::from_array(self.channel_weights),
            drop_invalid: self.drop_invalid,
            max_iters: self.max_iters,
            seed: self.seed,
            fixed: self.fixed.clone(),
            ..FitOptions::default()
        };
        opts.validate().map_err(|e| bad("options", e.to_string()))?;
        Ok(opts)
    }

    /// Reads the fit's samples again. The data must still be at the recorded path: if not,
    /// the error names the fit file, the path and what refitting needs.
    pub fn read_samples(&self, fit_file: &Path) -> Result<SampleSet> {
        if !self.path.is_file() {
            return Err(Error::format(
                fit_file,
                "source.path",
                format!(
                    "the data this fit was made from, {}, is no longer there; refitting needs it (fit the data again, or put it back at that path)",
                    self.path.display()
                ),
            ));
        }
        read_samples(&self.path, &self.read_options(fit_file)?)
    }
}
