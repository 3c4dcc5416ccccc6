//! MERL BRDF `.binary` tables (Matusik et al. 2003): reading, writing, lookup and
//! conversion (docs/data-formats.md §1, §2).
//!
//! # Layout (little-endian)
//!
//! | bytes | content |
//! |---|---|
//! | 0–11 | three `i32`: `n_θh = 90`, `n_θd = 90`, `n_φd = 180` (exactly, in this order) |
//! | 12 … | `3·N` `f64`, `N = 1 458 000`, **planar**: all red, then all green, then all blue |
//!
//! The value of channel `c` at flat index `i` is at byte `12 + 8·(c·N + i)`, with
//! `i = iφd + 180·(iθd + 90·iθh)` (φd fastest). The file is 34 992 012 bytes. Stored values
//! are scaled to `f_r` in 1/sr by `R/1500`, `1.15·G/1500`, `1.66·B/1500` ([`SCALE`]).
//! **Negative values** mark bins without a valid measurement (below the horizon or
//! unmeasured); a bin is valid only when all three channels are `≥ 0`.
//!
//! # Bin mapping (from `(θh, θd, φd)`, φh ignored: the table is isotropic)
//!
//! * `iθh = 0` if `θh ≤ 0`, else `clamp(⌊sqrt(θh/(π/2))·90⌋, 0, 89)` (dense near the peak);
//! * `iθd = clamp(⌊θd/(π/2)·90⌋, 0, 89)`;
//! * φd is folded into `[0, π)` by reciprocity (`φd ≡ φd + π`): `φd < 0 → φd + π`, then
//!   `iφd = clamp(⌊φd/π·180⌋, 0, 179)`.
//!
//! **The φd = π rule:** `atan2` returns exactly `+π` (and no fold applies) only when `d.y = +0`
//! and `d.x < 0`; like wdas and pbrt-v2 we leave it unfolded and the clamp puts it in bin 179
//! (bbm would put it in bin 0). `(θh, θd, φd)` come from [`crate::geometry::to_half_diff`]
//! with `d` built from `wi` (the light), as every MERL reader does; building it from `wo`
//! moves φd by π, which lands in the same bin after the fold.
//!
//! # Bin centres (bin → directions)
//!
//! `θh = ((iθh+½)/90)²·π/2`, `θd = (iθd+½)/90·π/2`, `φd = (iφd+½)/180·π`, φh = 0; then
//! `wi = Ry(θh)·v(θd, φd)` and `wo = 2(wi·h)h − wi`. Bin centres re-index to their own bin
//! (lower edges may not, after round-off). A bin whose centre has `wi.z ≤ 0` or `wo.z ≤ 0`
//! is below the horizon.
//!
//! # Lookup
//!
//! Every reader examined looks up the nearest-lower bin ([`MerlTable::lookup_nearest`]). The
//! interpolated lookup ([`MerlTable::lookup_interpolated`]) is trilinear in bin-centre
//! coordinates (`u = index + ½` along each axis, using the sqrt mapping for θh), clamps at
//! the θ ends, wraps φd (a circle of period π), and skips invalid neighbours by renormalising
//! the weights of the valid ones. Measured data claims nothing: [`MerlBrdf`] reports no
//! reciprocity or energy claim, and samples `wi` cosine-weighted.
//!
//! References: Matusik, Pfister, Brand, McMillan, "A Data-Driven Reflectance Model",
//! SIGGRAPH 2003; Rusinkiewicz, "A New Change of Variables for Efficient BRDF
//! Representation", EGWR 1998; readers of bbm, wdas/brdf, pbrt-v2 (docs/data-formats.md §1).

use super::atomic::write_atomic;
use super::{is_usable, FileInfo, Provenance, SampleSet, MAX_SAMPLE_VALUE};
use crate::error::{Error, Result};
use crate::geometry::{from_half_diff, to_half_diff, HalfDiff};
use crate::model::params::ParamSpec;
use crate::model::{eval_batch_with, Brdf, BrdfSample, Claims, ModelInfo};
use crate::Rgb;
use glam::{DVec2, DVec3};
use rayon::prelude::*;
use std::f64::consts::{FRAC_PI_2, PI};
use std::io::Write;
use std::path::Path;

/// Bins along θh.
pub const N_THETA_H: usize = 90;
/// Bins along θd.
pub const N_THETA_D: usize = 90;
/// Bins along φd (over `[0, π)`).
pub const N_PHI_D: usize = 180;
/// Bins per channel.
pub const N: usize = N_THETA_H * N_THETA_D * N_PHI_D;
/// The size of the header (three `i32`).
pub const HEADER_BYTES: usize = 12;
/// The size of a complete file.
pub const FILE_BYTES: usize = HEADER_BYTES + 3 * 8 * N;
/// From stored values to `f_r` in 1/sr, per channel (all of pbrt-v2, bbm, wdas use 1.66 for
/// blue; pbrt-v2's comment "1500/1.6" is not what its code does).
pub const SCALE: [f64; 3] = [1.0 / 1500.0, 1.15 / 1500.0, 1.66 / 1500.0];
/// The marker written for bins below the horizon (all channels).
pub const INVALID: f64 = -1.0;

/// `iθh` of a half angle (radians).
#[inline]
#[must_use]
pub fn theta_h_index(theta_h: f64) -> usize {
    if theta_h <= 0.0 {
        return 0;
    }
    let u = (theta_h / FRAC_PI_2).sqrt() * N_THETA_H as f64;
    // `as usize` saturates NaN to 0; clamp covers θh ≥ π/2.
    (u.floor() as usize).min(N_THETA_H - 1)
}

/// `iθd` of a difference angle (radians).
#[inline]
#[must_use]
pub fn theta_d_index(theta_d: f64) -> usize {
    let u = theta_d / FRAC_PI_2 * N_THETA_D as f64;
    (u.max(0.0).floor() as usize).min(N_THETA_D - 1)
}

/// φd folded into `[0, π]` by reciprocity; `π` itself stays (see the module docs).
#[inline]
#[must_use]
pub fn fold_phi_d(phi_d: f64) -> f64 {
    let mut p = phi_d;
    if p < 0.0 {
        p += PI;
    }
    if p > PI {
        p -= PI;
    }
    p
}

/// `iφd` of a difference azimuth (radians, any value in `[−π, 2π)`), after the fold.
#[inline]
#[must_use]
pub fn phi_d_index(phi_d: f64) -> usize {
    let u = fold_phi_d(phi_d) / PI * N_PHI_D as f64;
    (u.max(0.0).floor() as usize).min(N_PHI_D - 1)
}

/// The flat index `iφd + 180·(iθd + 90·iθh)`.
#[inline]
#[must_use]
pub fn flat_index(i_theta_h: usize, i_theta_d: usize, i_phi_d: usize) -> usize {
    i_phi_d + N_PHI_D * (i_theta_d + N_THETA_D * i_theta_h)
}

/// `(iθh, iθd, iφd)` of a flat index.
#[inline]
#[must_use]
pub fn split_index(i: usize) -> (usize, usize, usize) {
    (
        i / (N_PHI_D * N_THETA_D),
        (i / N_PHI_D) % N_THETA_D,
        i % N_PHI_D,
    )
}

/// The bin of `(θh, θd, φd)` as three indices.
#[inline]
#[must_use]
pub fn bin_of_angles(theta_h: f64, theta_d: f64, phi_d: f64) -> (usize, usize, usize) {
    (
        theta_h_index(theta_h),
        theta_d_index(theta_d),
        phi_d_index(phi_d),
    )
}

/// The flat bin of a direction pair, or `None` below the horizon (or for `wi + wo ≈ 0`).
#[inline]
#[must_use]
pub fn bin_of_directions(wi: DVec3, wo: DVec3) -> Option<usize> {
    if wi.z <= 0.0 || wo.z <= 0.0 {
        return None;
    }
    let hd = to_half_diff(wi, wo)?;
    let (a, b, c) = bin_of_angles(hd.theta_h, hd.theta_d, hd.phi_d);
    Some(flat_index(a, b, c))
}

/// The byte offset of channel `c`'s value for flat index `i`.
#[inline]
#[must_use]
pub fn byte_offset(channel: usize, i: usize) -> usize {
    HEADER_BYTES + 8 * (channel * N + i)
}

/// The bin-centre angles `(θh, θd, φd)` in radians.
#[inline]
#[must_use]
pub fn bin_centre(i_theta_h: usize, i_theta_d: usize, i_phi_d: usize) -> (f64, f64, f64) {
    let uh = (i_theta_h as f64 + 0.5) / N_THETA_H as f64;
    (
        uh * uh * FRAC_PI_2,
        (i_theta_d as f64 + 0.5) / N_THETA_D as f64 * FRAC_PI_2,
        (i_phi_d as f64 + 0.5) / N_PHI_D as f64 * PI,
    )
}

/// The bin-centre directions `(wi, wo)` (φh = 0). They may lie below the horizon.
#[inline]
#[must_use]
pub fn bin_centre_directions(i_theta_h: usize, i_theta_d: usize, i_phi_d: usize) -> (DVec3, DVec3) {
    let (theta_h, theta_d, phi_d) = bin_centre(i_theta_h, i_theta_d, i_phi_d);
    from_half_diff(HalfDiff {
        theta_h,
        phi_h: 0.0,
        theta_d,
        phi_d,
    })
}

/// A full MERL table. Values are kept as stored in the file (unscaled, planar), so a
/// table written and read back is bit-identical; lookups apply [`SCALE`].
#[derive(Clone, Debug, PartialEq)]
pub struct MerlTable {
    /// `3·N` stored values: red `[0, N)`, green `[N, 2N)`, blue `[2N, 3N)`.
    raw: Vec<f64>,
}

impl MerlTable {
    /// A table from stored (unscaled) planar values; `raw.len()` must be `3·N`, and every
    /// value finite with its `f_r` at most [`MAX_SAMPLE_VALUE`] (negative values mark bins
    /// without a measurement).
    pub fn from_raw(raw: Vec<f64>) -> Result<Self> {
        if raw.len() != 3 * N {
            return Err(Error::data(
                "MERL table",
                format!("expected {} values (3 x {N}), got {}", 3 * N, raw.len()),
            ));
        }
        if let Some(k) = first_unusable(&raw) {
            return Err(Error::data(
                format!("MERL table[{k}]"),
                unusable_message(&raw, k),
            ));
        }
        Ok(MerlTable { raw })
    }

    /// The stored (unscaled) planar values.
    #[must_use]
    pub fn raw(&self) -> &[f64] {
        &self.raw
    }

    /// The stored value of channel `c` at flat index `i`.
    #[inline]
    #[must_use]
    pub fn raw_value(&self, channel: usize, i: usize) -> f64 {
        self.raw[channel * N + i]
    }

    /// True when all three channels of bin `i` are `≥ 0` (negative marks "no measurement").
    #[inline]
    #[must_use]
    pub fn is_valid(&self, i: usize) -> bool {
        self.raw[i] >= 0.0 && self.raw[N + i] >= 0.0 && self.raw[2 * N + i] >= 0.0
    }

    /// `f_r` (1/sr) of bin `i`, or `None` when the bin is invalid.
    #[inline]
    #[must_use]
    pub fn bin_value(&self, i: usize) -> Option<Rgb> {
        self.is_valid(i).then(|| {
            Rgb::new(
                self.raw[i] * SCALE[0],
                self.raw[N + i] * SCALE[1],
                self.raw[2 * N + i] * SCALE[2],
            )
        })
    }

    /// Reads a `.binary` file: the header and the file's length are checked first (a file
    /// that is not exactly [`FILE_BYTES`] long is refused before its values are read), then
    /// one read of the whole file and a bounds-checked conversion.
    pub fn read(path: &Path) -> Result<Self> {
        use std::io::Read;
        let io = |e| Error::io(path, e);
        let mut f = std::fs::File::open(path).map_err(io)?;
        let len = f.metadata().map_err(io)?.len();
        let mut head = Vec::with_capacity(HEADER_BYTES);
        (&mut f)
            .take(HEADER_BYTES as u64)
            .read_to_end(&mut head)
            .map_err(io)?;
        Self::check_header(path, &head)?;
        Self::check_length(path, len)?;
        let mut bytes = Vec::with_capacity(FILE_BYTES);
        bytes.extend_from_slice(&head);
        // One byte more than a table, so a file that grew meanwhile is still refused.
        f.take((FILE_BYTES - HEADER_BYTES) as u64 + 1)
            .read_to_end(&mut bytes)
            .map_err(io)?;
        Self::from_bytes(path, &bytes)
    }

    /// Checks the 12-byte header (three int32 90, 90, 180).
    fn check_header(path: &Path, bytes: &[u8]) -> Result<()> {
        if bytes.len() < HEADER_BYTES {
            return Err(Error::format(
                path,
                format!("byte {}", bytes.len()),
                format!(
                    "file too short for the MERL header: {} bytes, need 12 (three int32 90, 90, 180)",
                    bytes.len()
                ),
            ));
        }
        let dim = |k: usize| {
            let mut b = [0u8; 4];
            b.copy_from_slice(&bytes[4 * k..4 * k + 4]);
            i32::from_le_bytes(b)
        };
        let dims = [dim(0), dim(1), dim(2)];
        if dims != [90, 90, 180] {
            return Err(Error::format(
                path,
                "byte 0",
                format!(
                    "MERL header dimensions are ({}, {}, {}), expected exactly (90, 90, 180)",
                    dims[0], dims[1], dims[2]
                ),
            ));
        }
        Ok(())
    }

    /// Checks a file length against [`FILE_BYTES`] (the header fixes the table size).
    fn check_length(path: &Path, len: u64) -> Result<()> {
        if len != FILE_BYTES as u64 {
            let what = if len < FILE_BYTES as u64 {
                "truncated"
            } else {
                "too long"
            };
            return Err(Error::format(
                path,
                format!("byte {}", len.min(FILE_BYTES as u64)),
                format!("file is {what}: {len} bytes, a MERL table has exactly {FILE_BYTES}"),
            ));
        }
        Ok(())
    }

    /// Parses the bytes of a `.binary` file; `path` names the file in errors.
    pub fn from_bytes(path: &Path, bytes: &[u8]) -> Result<Self> {
        Self::check_header(path, bytes)?;
        Self::check_length(path, bytes.len() as u64)?;
        let raw: Vec<f64> = bytes[HEADER_BYTES..]
            .chunks_exact(8)
            .map(|c| {
                let mut b = [0u8; 8];
                b.copy_from_slice(c);
                f64::from_le_bytes(b)
            })
            .collect();
        if let Some(k) = first_unusable(&raw) {
            return Err(Error::format(
                path,
                format!("byte {}", HEADER_BYTES + 8 * k),
                unusable_message(&raw, k),
            ));
        }
        Ok(MerlTable { raw })
    }

    /// The file content (header and planar little-endian values).
    #[must_use]
    pub fn to_bytes(&self) -> Vec<u8> {
        let mut out = Vec::with_capacity(FILE_BYTES);
        for d in [90i32, 90, 180] {
            out.extend_from_slice(&d.to_le_bytes());
        }
        for v in &self.raw {
            out.extend_from_slice(&v.to_le_bytes());
        }
        out
    }

    /// Writes a `.binary` file atomically (temporary file, then rename).
    pub fn write(&self, path: &Path) -> Result<()> {
        write_atomic(path, |w: &mut dyn Write| {
            for d in [90i32, 90, 180] {
                w.write_all(&d.to_le_bytes())?;
            }
            // Convert in blocks so the 35 MB never exist twice in memory.
            let mut buf = Vec::with_capacity(8 * 65_536);
            for block in self.raw.chunks(65_536) {
                buf.clear();
                for v in block {
                    buf.extend_from_slice(&v.to_le_bytes());
                }
                w.write_all(&buf)?;
            }
            Ok(())
        })
    }

    /// Fills a table by calling `f(iθh, iθd, iφd, wi, wo)` at every bin centre above the
    /// horizon (in parallel over θh rows); bins below the horizon get [`INVALID`].
    /// `f` returns `f_r` in 1/sr, which is stored divided by [`SCALE`].
    pub fn from_fn<F>(f: F) -> Self
    where
        F: Fn(usize, usize, usize, DVec3, DVec3) -> Rgb + Sync,
    {
        const ROW: usize = N_THETA_D * N_PHI_D;
        let mut interleaved = vec![[0.0f64; 3]; N];
        interleaved
            .par_chunks_mut(ROW)
            .enumerate()
            .for_each(|(ith, row)| {
                for (k, dst) in row.iter_mut().enumerate() {
                    let (itd, ipd) = (k / N_PHI_D, k % N_PHI_D);
                    let (wi, wo) = bin_centre_directions(ith, itd, ipd);
                    *dst = if wi.z <= 0.0 || wo.z <= 0.0 {
                        [INVALID; 3]
                    } else {
                        let v = f(ith, itd, ipd, wi, wo);
                        [v.x / SCALE[0], v.y / SCALE[1], v.z / SCALE[2]]
                    };
                }
            });
        let mut raw = vec![0.0; 3 * N];
        let (r, gb) = raw.split_at_mut(N);
        let (g, b) = gb.split_at_mut(N);
        for (i, v) in interleaved.iter().enumerate() {
            r[i] = v[0];
            g[i] = v[1];
            b[i] = v[2];
        }
        MerlTable { raw }
    }

    /// Tabulates any BRDF at the bin centres (below-horizon bins marked −1).
    pub fn from_brdf(brdf: &dyn Brdf) -> Self {
        Self::from_fn(|_, _, _, wi, wo| brdf.eval(wi, wo))
    }

    /// Bins scattered samples: each valid bin holds the mean of the samples above the
    /// horizon (with usable values: finite, non-negative, at most [`MAX_SAMPLE_VALUE`]) that
    /// fall in it; bins without samples are
    /// marked [`INVALID`]. Samples at bin centres (e.g. the `merl` synthetic pattern)
    /// reproduce [`MerlTable::from_brdf`] exactly.
    #[must_use]
    pub fn from_samples(set: &SampleSet) -> Self {
        let mut acc = vec![[0.0f64; 4]; N];
        for ([wi, wo], v) in set.pairs.iter().zip(&set.values) {
            if !is_usable(*v) {
                continue;
            }
            if let Some(i) = bin_of_directions(*wi, *wo) {
                let a = &mut acc[i];
                a[0] += v.x;
                a[1] += v.y;
                a[2] += v.z;
                a[3] += 1.0;
            }
        }
        let mut raw = vec![INVALID; 3 * N];
        for (i, a) in acc.iter().enumerate() {
            if a[3] > 0.0 {
                for c in 0..3 {
                    // One sample: v / scale exactly as from_brdf stores it.
                    let mean = if a[3] == 1.0 { a[c] } else { a[c] / a[3] };
                    raw[c * N + i] = mean / SCALE[c];
                }
            }
        }
        MerlTable { raw }
    }

    /// Nearest-lower-bin lookup (what every MERL reader does); 0 below the horizon and for
    /// invalid bins.
    #[inline]
    #[must_use]
    pub fn lookup_nearest(&self, wi: DVec3, wo: DVec3) -> Rgb {
        bin_of_directions(wi, wo)
            .and_then(|i| self.bin_value(i))
            .unwrap_or(Rgb::ZERO)
    }

    /// Trilinear lookup in bin-centre coordinates, skipping invalid neighbours (see the
    /// module docs); 0 below the horizon or when all eight neighbours are invalid.
    #[must_use]
    pub fn lookup_interpolated(&self, wi: DVec3, wo: DVec3) -> Rgb {
        if wi.z <= 0.0 || wo.z <= 0.0 {
            return Rgb::ZERO;
        }
        let Some(hd) = to_half_diff(wi, wo) else {
            return Rgb::ZERO;
        };
        self.interpolate_angles(hd.theta_h, hd.theta_d, hd.phi_d)
    }

    /// The interpolated value at `(θh, θd, φd)` (radians, φd unfolded).
    #[must_use]
    pub fn interpolate_angles(&self, theta_h: f64, theta_d: f64, phi_d: f64) -> Rgb {
        // Continuous coordinates whose integers are bin centres.
        let uh = (theta_h.max(0.0) / FRAC_PI_2).sqrt() * N_THETA_H as f64 - 0.5;
        let ud = theta_d.max(0.0) / FRAC_PI_2 * N_THETA_D as f64 - 0.5;
        let up = fold_phi_d(phi_d) / PI * N_PHI_D as f64 - 0.5;
        // θ axes clamp at the ends (constant extrapolation half a bin out).
        let axis = |u: f64, n: usize| -> ([usize; 2], f64) {
            let u = u.clamp(0.0, (n - 1) as f64);
            let i0 = (u.floor() as usize).min(n - 2);
            ([i0, i0 + 1], u - i0 as f64)
        };
        let (ih, th) = axis(uh, N_THETA_H);
        let (id, td) = axis(ud, N_THETA_D);
        // φd wraps: the folded azimuth is a circle of period π.
        let pf = up.floor();
        let tp = up - pf;
        let p0 = (pf as i64).rem_euclid(N_PHI_D as i64) as usize;
        let ip = [p0, (p0 + 1) % N_PHI_D];
        let (mut sum, mut wsum) = (Rgb::ZERO, 0.0);
        for (a, wa) in ih.iter().zip([1.0 - th, th]) {
            for (b, wb) in id.iter().zip([1.0 - td, td]) {
                for (c, wc) in ip.iter().zip([1.0 - tp, tp]) {
                    let w = wa * wb * wc;
                    if w <= 0.0 {
                        continue;
                    }
                    if let Some(v) = self.bin_value(flat_index(*a, *b, *c)) {
                        sum += w * v;
                        wsum += w;
                    }
                }
            }
        }
        if wsum > 0.0 {
            sum / wsum
        } else {
            Rgb::ZERO
        }
    }

    /// The number of invalid bins (any channel negative).
    #[must_use]
    pub fn invalid_count(&self) -> usize {
        (0..N).filter(|&i| !self.is_valid(i)).count()
    }

    /// The number of bins whose centre lies below the horizon (a property of the grid).
    #[must_use]
    pub fn below_horizon_count() -> usize {
        (0..N)
            .filter(|&i| {
                let (a, b, c) = split_index(i);
                let (wi, wo) = bin_centre_directions(a, b, c);
                wi.z <= 0.0 || wo.z <= 0.0
            })
            .count()
    }

    /// The valid bins above the horizon as samples at their bin centres.
    #[must_use]
    pub fn to_samples(&self, provenance: Provenance) -> SampleSet {
        // A MERL table has no φh axis: whatever it holds is isotropic.
        let mut set = SampleSet::new(Provenance {
            isotropic: true,
            ..provenance
        });
        for i in 0..N {
            let Some(v) = self.bin_value(i) else { continue };
            let (a, b, c) = split_index(i);
            let (wi, wo) = bin_centre_directions(a, b, c);
            if wi.z > 0.0 && wo.z > 0.0 {
                set.push(wi, wo, v);
            }
        }
        set
    }

    /// What `brdfkit info` reports: coverage and value range of the valid bins, and the
    /// counts of invalid bins and of bins below the horizon, out of `N` table entries.
    #[must_use]
    pub fn info(&self, file: &Path) -> FileInfo {
        let set = self.to_samples(Provenance {
            file: Some(file.to_path_buf()),
            format: "merl".into(),
            ..Provenance::default()
        });
        let mut info = FileInfo::from_samples(file.to_path_buf(), &set);
        info.samples = N;
        info.invalid = self.invalid_count();
        info.below_horizon = Self::below_horizon_count();
        info.notes.push(format!(
            "{N} bins (90 θh x 90 θd x 180 φd); {} valid bins above the horizon; scales R/1500, 1.15 G/1500, 1.66 B/1500",
            set.len()
        ));
        info
    }
}

/// The first stored value that is not finite or whose `f_r` is above [`MAX_SAMPLE_VALUE`].
fn first_unusable(raw: &[f64]) -> Option<usize> {
    raw.iter()
        .enumerate()
        .position(|(k, v)| !v.is_finite() || v * SCALE[k / N] > MAX_SAMPLE_VALUE)
}

/// Why stored value `k` is refused.
fn unusable_message(raw: &[f64], k: usize) -> String {
    let (v, channel, bin) = (raw[k], ["r", "g", "b"][k / N], k % N);
    if v.is_finite() {
        format!(
            "value {v:e} (channel {channel}, bin {bin}) is f_r = {:e} 1/sr, above {MAX_SAMPLE_VALUE:e}, the largest brdfkit accepts",
            v * SCALE[k / N]
        )
    } else {
        format!("value {v} (channel {channel}, bin {bin}) is not finite")
    }
}

/// How [`MerlBrdf`] looks values up; the default is the nearest bin.
#[derive(Clone, Copy, Debug, Default, PartialEq, Eq)]
pub enum MerlLookup {
    /// Nearest-lower bin (every reference reader).
    #[default]
    Nearest,
    /// Trilinear in bin-centre coordinates, invalid neighbours skipped.
    Interpolated,
}

/// A MERL table as a [`Brdf`]: no parameters, no claims, cosine sampling.
#[derive(Clone, Debug)]
pub struct MerlBrdf {
    pub table: std::sync::Arc<MerlTable>,
    pub lookup: MerlLookup,
}

impl MerlBrdf {
    #[must_use]
    pub fn new(table: MerlTable, lookup: MerlLookup) -> Self {
        MerlBrdf {
            table: std::sync::Arc::new(table),
            lookup,
        }
    }

    #[inline]
    fn eval_inline(&self, wi: DVec3, wo: DVec3) -> Rgb {
        match self.lookup {
            MerlLookup::Nearest => self.table.lookup_nearest(wi, wo),
            MerlLookup::Interpolated => self.table.lookup_interpolated(wi, wo),
        }
    }
}

impl Brdf for MerlBrdf {
    fn info(&self) -> ModelInfo {
        ModelInfo {
            name: "merl",
            variant: match self.lookup {
                MerlLookup::Nearest => None,
                MerlLookup::Interpolated => Some("interpolated"),
            },
            isotropic: true,
            // Measured data claims nothing; `check` reports what it measures.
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
        crate::model::set_no_params("merl", values)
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
    use crate::geometry::spherical_direction;

    fn deg(x: f64) -> f64 {
        x.to_radians()
    }

    #[test]
    fn data_md_bin_mapping_vectors() {
        // (θh, θd, φd) in degrees → indices, flat index, byte offset, bin centre (docs/data-formats.md §1).
        let rows = [
            (
                (1.0, 30.25, 90.25),
                (9, 30, 90),
                151_290,
                1_210_332,
                (1.00278, 30.5, 90.5),
            ),
            (
                (20.0, 45.5, -40.3),
                (42, 45, 139),
                688_639,
                5_509_124,
                (20.06944, 45.5, 139.5),
            ),
            (
                (60.0, 80.7, 200.4),
                (73, 80, 20),
                1_197_020,
                9_576_172,
                (60.025, 80.5, 20.5),
            ),
        ];
        for ((h, d, p), idx, ind, off, centre) in rows {
            let got = bin_of_angles(deg(h), deg(d), deg(p));
            assert_eq!(got, idx, "angles ({h}, {d}, {p})");
            assert_eq!(flat_index(got.0, got.1, got.2), ind);
            assert_eq!(split_index(ind), idx);
            assert_eq!(byte_offset(0, ind), off);
            assert_eq!(byte_offset(1, ind), off + 8 * N);
            let (ch, cd, cp) = bin_centre(idx.0, idx.1, idx.2);
            assert!(
                (ch.to_degrees() - centre.0).abs() < 5e-5,
                "{}",
                ch.to_degrees()
            );
            assert!((cd.to_degrees() - centre.1).abs() < 1e-9);
            assert!((cp.to_degrees() - centre.2).abs() < 1e-9);
        }
        assert_eq!(FILE_BYTES, 34_992_012);
    }

    #[test]
    fn data_md_bin_centre_directions() {
        let (wi, wo) = bin_centre_directions(9, 30, 90);
        assert!(
            (wi - DVec3::new(0.010651, 0.507519, 0.861575))
                .abs()
                .max_element()
                < 1e-6
        );
        assert!(
            (wo - DVec3::new(0.019508, -0.507519, 0.861420))
                .abs()
                .max_element()
                < 1e-6
        );
        let (wi, _) = bin_centre_directions(73, 80, 20);
        assert!((wi.z - -0.7178).abs() < 1e-4, "{}", wi.z);
    }

    #[test]
    fn data_md_half_diff_rows_index_as_documented() {
        // docs/data-formats.md §2: (wi, wo) in (θ°, φ°) → MERL flat index.
        let rows = [
            ((30.0, 0.0), (60.0, 160.0), (39, 44, 29), 639_749),
            ((45.0, 20.0), (10.0, 250.0), (42, 25, 20), 684_920),
            ((70.0, -30.0), (50.0, 100.0), (57, 52, 108), 932_868),
        ];
        for ((ti, pi), (to, po), idx, ind) in rows {
            let wi = spherical_direction(deg(ti), deg(pi));
            let wo = spherical_direction(deg(to), deg(po));
            let hd = to_half_diff(wi, wo).unwrap();
            assert_eq!(bin_of_angles(hd.theta_h, hd.theta_d, hd.phi_d), idx);
            assert_eq!(bin_of_directions(wi, wo), Some(ind));
            // Swapping wi and wo moves φd by π: the same bin after the fold.
            assert_eq!(bin_of_directions(wo, wi), Some(ind));
        }
    }

    #[test]
    fn phi_d_pi_rule_and_fold() {
        assert_eq!(phi_d_index(PI), 179);
        assert_eq!(phi_d_index(-PI), 0);
        assert_eq!(phi_d_index(0.0), 0);
        assert_eq!(phi_d_index(-1e-12), 179);
        assert_eq!(theta_h_index(0.0), 0);
        assert_eq!(theta_h_index(-1.0), 0);
        assert_eq!(theta_h_index(FRAC_PI_2), 89);
        assert_eq!(theta_d_index(FRAC_PI_2), 89);
    }

    #[test]
    fn every_bin_centre_reindexes_to_its_bin() {
        for i in (0..N).step_by(97) {
            let (a, b, c) = split_index(i);
            let (th, td, pd) = bin_centre(a, b, c);
            assert_eq!(flat_index(a, b, c), i);
            assert_eq!(bin_of_angles(th, td, pd), (a, b, c));
            let (wi, wo) = bin_centre_directions(a, b, c);
            if wi.z > 0.0 && wo.z > 0.0 {
                assert_eq!(bin_of_directions(wi, wo), Some(i), "bin {:?}", (a, b, c));
            }
        }
    }

    fn small_table() -> MerlTable {
        // A table whose bin value encodes its position, with a band of invalid bins.
        let mut raw = vec![0.0; 3 * N];
        for i in 0..N {
            let (a, b, c) = split_index(i);
            let v = 1.0 + a as f64 + 0.5 * b as f64 + 0.01 * c as f64;
            for ch in 0..3 {
                raw[ch * N + i] = v;
            }
            if b == 60 {
                raw[i] = -1.0;
            }
        }
        MerlTable::from_raw(raw).unwrap()
    }

    #[test]
    fn interpolation_hits_bin_centres_and_skips_invalid() {
        let t = small_table();
        let (th, td, pd) = bin_centre(20, 30, 40);
        let v = t.interpolate_angles(th, td, pd);
        let want = t.bin_value(flat_index(20, 30, 40)).unwrap();
        assert!((v - want).abs().max_element() < 1e-12, "{v} {want}");
        // Halfway between θd bins 30 and 31 (both valid): the mean.
        let (_, td1, _) = bin_centre(20, 31, 40);
        let v = t.interpolate_angles(th, 0.5 * (td + td1), pd);
        let mean = 0.5 * (want + t.bin_value(flat_index(20, 31, 40)).unwrap());
        assert!((v - mean).abs().max_element() < 1e-12);
        // Between 59 and 60 (60 invalid): only 59 contributes.
        let (_, t59, _) = bin_centre(20, 59, 40);
        let (_, t60, _) = bin_centre(20, 60, 40);
        let v = t.interpolate_angles(th, 0.5 * (t59 + t60), pd);
        let only = t.bin_value(flat_index(20, 59, 40)).unwrap();
        assert!((v - only).abs().max_element() < 1e-12);
        // φd wraps: halfway between bins 179 and 0.
        let v = t.interpolate_angles(th, td, PI - 1e-15);
        let wrap = 0.5
            * (t.bin_value(flat_index(20, 30, 179)).unwrap()
                + t.bin_value(flat_index(20, 30, 0)).unwrap());
        assert!((v - wrap).abs().max_element() < 1e-9, "{v} {wrap}");
    }

    #[test]
    fn binning_samples_averages_per_bin_and_marks_empty_bins() {
        let (wi, wo) = bin_centre_directions(30, 40, 50);
        let i = flat_index(30, 40, 50);
        let mut set = SampleSet::default();
        set.push(wi, wo, Rgb::new(1.0, 2.0, 3.0));
        set.push(wi, wo, Rgb::new(3.0, 4.0, 5.0));
        set.push(wi, wo, Rgb::new(f64::NAN, 0.0, 0.0));
        set.push(-wi, wo, Rgb::ONE);
        let t = MerlTable::from_samples(&set);
        let v = t.bin_value(i).unwrap();
        assert!(
            (v - Rgb::new(2.0, 3.0, 4.0)).abs().max_element() < 1e-12,
            "{v}"
        );
        assert_eq!(t.invalid_count(), N - 1);
    }

    #[test]
    fn huge_values_and_wrong_lengths_are_refused_before_reading() {
        let p = Path::new("x.binary");
        let mut bytes = Vec::with_capacity(FILE_BYTES);
        for d in [90i32, 90, 180] {
            bytes.extend_from_slice(&d.to_le_bytes());
        }
        bytes.resize(FILE_BYTES, 0);
        assert!(MerlTable::from_bytes(p, &bytes).is_ok());
        // Green of bin 5 is 1e308: finite, but f_r = 7.7e304 1/sr.
        let at = byte_offset(1, 5);
        bytes[at..at + 8].copy_from_slice(&1e308f64.to_le_bytes());
        let e = MerlTable::from_bytes(p, &bytes).unwrap_err();
        assert_eq!(e.kind(), crate::error::ErrorKind::Data);
        let m = e.to_string();
        assert!(
            m.contains(&format!("byte {at}"))
                && m.contains("channel g, bin 5")
                && m.contains("1e100"),
            "{m}"
        );
        let mut raw = vec![0.0; 3 * N];
        raw[7] = 1e200;
        let e = MerlTable::from_raw(raw).unwrap_err().to_string();
        assert!(e.starts_with("MERL table[7]:"), "{e}");
        // A 1 TiB (sparse) file with a valid header: refused from its length, at once.
        let dir = tempfile::tempdir().unwrap();
        let big = dir.path().join("big.binary");
        let f = std::fs::File::create(&big).unwrap();
        f.set_len(1 << 40).unwrap();
        drop(f);
        let mut head = std::fs::OpenOptions::new().write(true).open(&big).unwrap();
        for d in [90i32, 90, 180] {
            head.write_all(&d.to_le_bytes()).unwrap();
        }
        drop(head);
        let t = std::time::Instant::now();
        let e = MerlTable::read(&big).unwrap_err().to_string();
        assert!(
            e.contains("too long") && e.contains("1099511627776 bytes"),
            "{e}"
        );
        assert!(t.elapsed().as_secs_f64() < 1.0);
    }

    #[test]
    fn bad_headers_and_sizes_are_reported() {
        let p = Path::new("x.binary");
        let err = MerlTable::from_bytes(p, &[1, 2, 3])
            .unwrap_err()
            .to_string();
        assert!(
            err.contains("x.binary") && err.contains("too short"),
            "{err}"
        );
        let mut head = Vec::new();
        for d in [90i32, 90, 90] {
            head.extend_from_slice(&d.to_le_bytes());
        }
        let err = MerlTable::from_bytes(p, &head).unwrap_err().to_string();
        assert!(
            err.contains("(90, 90, 90)") && err.contains("byte 0"),
            "{err}"
        );
        let mut head = Vec::new();
        for d in [90i32, 90, 180] {
            head.extend_from_slice(&d.to_le_bytes());
        }
        head.extend_from_slice(&1.0f64.to_le_bytes());
        let err = MerlTable::from_bytes(p, &head).unwrap_err().to_string();
        assert!(
            err.contains("truncated") && err.contains("byte 20"),
            "{err}"
        );
    }
}
