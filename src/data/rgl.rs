//! RGL-EPFL measured materials in the `.bsdf` tensor format (Dupuy & Jakob 2018, "An
//! Adaptive Parameterization for Efficient Material Acquisition and Rendering").
//!
//! Two layers:
//!
//! * [`TensorFile`]: the container (docs/data-formats.md §4). `"tensor_file\0"`, version `(1, 0)`, a field
//!   count, then per field `u16` name length, name, `u16` ndim, `u8` dtype, `u64` **absolute**
//!   data offset and `ndim × u64` shape; data little-endian, row-major. Every read is
//!   bounds-checked: a bad file is a one-line [`Error::Format`] naming the file and the byte
//!   offset, never a panic.
//! * [`RglBsdf`]: the material, evaluated and sampled by the published algorithm (brdf-loader's
//!   `powitacq_rgb.inl`, Mitsuba 3's `measured.cpp` and `Marginal2D`):
//!
//! ```text
//! m    = normalize(wi + wo)
//! u(θ) = sqrt(θ / (π/2)),  u(φ) = (φ + π) / (2π)
//! u_m  = (u(θm), u(φm − φi))          (isotropic files; absolute φm otherwise)
//! s    = V⁻¹(u_m | φi, θi)            exact inverse of the bilinear VNDF warp
//! f·cos = max(0, ρ_c(s | φi, θi)) · D(u_m) / (4 σ(u(θi), u(φi)))
//! f_r  = f·cos / cos θo
//! ```
//!
//! Tables are blended over (φi, θi) linearly in radians; the VNDF (and luminance) slices are
//! normalised so their bilinear interpolants integrate to 1 on `[0,1]²` before blending, so the
//! blended CDFs are exactly the CDFs of the blended interpolant.
//!
//! | choice | what we do | why |
//! |---|---|---|
//! | who is `wi` | the table's incident slot holds our `wi` (toward the light) | docs/data-formats.md §4's vectors were made that way |
//! | negative ρ | clamped to 0 (brdf-loader; Mitsuba does not clamp) | out-of-gamut spectra give small negative RGB; `f_r ≥ 0` is a crate invariant |
//! | `jacobian` flag | applied only when the file sets it (Mitsuba) | brdf-loader always applies it; every file seen sets it |
//! | wi on the normal | φi = 0 | Mitsuba 3.9.1 returns the φi = π value there (docs/data-formats.md quirk) |
//! | arithmetic | f64 on the file's f32 tables | docs/data-formats.md's Mitsuba vectors (6 digits) agree to 4e-6 relative |
//! | version | major 1 accepted, any minor | brdf-loader wants exactly (1, 0); Mitsuba is laxer |
//!
//! **Near the horizon** the tables' `f·cos` does not go to 0 as θo → 90° (paper_white at
//! θi = 30°: 0.0092), so `f_r` grows like 1/cos θo within a degree or so of the horizon
//! (0.98 at cos θo = 0.01, 9e9 at 1e-12). This is the data, not the reader (the swapped pair
//! stays near 0.28); fitters should cap θo or weight by cos θo. The division is floored at
//! cos θo = 1e-300 and `f_r` is capped at [`MAX_SAMPLE_VALUE`] (10¹⁰⁰ 1/sr, reached by the
//! measured files only within cos θo ≈ 10⁻¹⁰² of the horizon), so it stays finite, and so
//! does its square, whatever the tables hold.
//!
//! **Sampling.** The published sampler draws the *outgoing* direction given the incident one:
//! a luminance warp `s = L(ξ)`, the VNDF warp `u_m = V(s)`, `m` from `u_m`, then reflection.
//! Our [`Brdf::sample`] draws `wi` given `wo`, so we run that sampler with the roles swapped
//! (`wo` in the table's incident slot) and [`Brdf::pdf`]`(wi, wo)` is the published pdf with
//! the same swap: `p(wi | wo) = V_pdf(u_m) · L_pdf(s) / (2π² u_θ sin θm · 4 (wo·m))`. It is
//! the exact density of what `sample` returns; `f cos θi / pdf` is near-constant because the
//! data is nearly reciprocal. Unlike brdf-loader we do not floor the Jacobian at 1e-6 (an f32
//! guard that touches only θm < 7e-4 rad), so the pdf stays the true density.
//!
//! **Anisotropic files** (n_φi > 2) are handled as Mitsuba does: `wi`, `wo` are mirrored into
//! the measured φ range, with `reduction = round(2π / (φ_last − φ_first))` copies.
//!
//! No claims: measured data is neither exactly reciprocal nor guaranteed energy-conserving.
//!
//! References: J. Dupuy, W. Jakob, ACM TOG 37(6), 2018; rgl-epfl/brdf-loader; Mitsuba 3
//! `src/bsdfs/measured.cpp`, `include/mitsuba/core/distr_2d.h`.

use super::echo;
use super::{FileInfo, Provenance, SampleSet, DEFAULT_MAX_SAMPLES, MAX_SAMPLE_VALUE};
use crate::error::{excerpt_list, Error, Result};
use crate::geometry::spherical_direction;
use crate::model::params::ParamSpec;
use crate::model::{eval_batch_with, Brdf, BrdfSample, Claims, ModelInfo};
use crate::Rgb;
use glam::{DVec2, DVec3};
use std::f64::consts::{FRAC_PI_2, PI, TAU};
use std::path::{Path, PathBuf};
use std::sync::Arc;

// ---------------------------------------------------------------------------------------
// The tensor container
// ---------------------------------------------------------------------------------------

/// The magic at byte 0.
const MAGIC: &[u8; 12] = b"tensor_file\0";

/// Element type of a tensor field (the file's dtype codes 1..=11).
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub enum Dtype {
    U8,
    I8,
    U16,
    I16,
    U32,
    I32,
    U64,
    I64,
    F16,
    F32,
    F64,
}

impl Dtype {
    /// The type for a dtype code, `None` for 0 (invalid) and codes above 11.
    #[must_use]
    pub fn from_code(code: u8) -> Option<Dtype> {
        use Dtype::*;
        Some(match code {
            1 => U8,
            2 => I8,
            3 => U16,
            4 => I16,
            5 => U32,
            6 => I32,
            7 => U64,
            8 => I64,
            9 => F16,
            10 => F32,
            11 => F64,
            _ => return None,
        })
    }

    /// The dtype code written in the file.
    #[must_use]
    pub fn code(self) -> u8 {
        self as u8 + 1
    }

    /// Bytes per element.
    #[must_use]
    pub fn size(self) -> usize {
        use Dtype::*;
        match self {
            U8 | I8 => 1,
            U16 | I16 | F16 => 2,
            U32 | I32 | F32 => 4,
            U64 | I64 | F64 => 8,
        }
    }

    /// A short name for messages (`f32`, `u8`, ...).
    #[must_use]
    pub fn name(self) -> &'static str {
        use Dtype::*;
        match self {
            U8 => "u8",
            I8 => "i8",
            U16 => "u16",
            I16 => "i16",
            U32 => "u32",
            I32 => "i32",
            U64 => "u64",
            I64 => "i64",
            F16 => "f16",
            F32 => "f32",
            F64 => "f64",
        }
    }
}

/// IEEE binary16 to f64 (subnormals, infinities and NaN included).
fn f16_to_f64(bits: u16) -> f64 {
    let sign = if bits & 0x8000 != 0 { -1.0 } else { 1.0 };
    let exp = i32::from((bits >> 10) & 0x1f);
    let frac = f64::from(bits & 0x3ff);
    match exp {
        0 => sign * frac * 2f64.powi(-24),
        31 if frac == 0.0 => sign * f64::INFINITY,
        31 => f64::NAN,
        _ => sign * (1.0 + frac / 1024.0) * 2f64.powi(exp - 15),
    }
}

/// One named array of a tensor file.
#[derive(Clone, Debug, PartialEq)]
pub struct Field {
    pub name: String,
    pub dtype: Dtype,
    /// Row-major shape (last index contiguous).
    pub shape: Vec<usize>,
    /// Absolute byte offset of the data in the file it was read from (recomputed on write).
    pub offset: u64,
    /// The raw little-endian bytes: `shape.iter().product() * dtype.size()` of them.
    pub data: Vec<u8>,
}

impl Field {
    /// A field from values already encoded little-endian.
    #[must_use]
    pub fn new(name: &str, dtype: Dtype, shape: Vec<usize>, data: Vec<u8>) -> Self {
        Field {
            name: name.to_string(),
            dtype,
            shape,
            offset: 0,
            data,
        }
    }

    /// An `f32` field.
    #[must_use]
    pub fn from_f32(name: &str, shape: Vec<usize>, values: &[f32]) -> Self {
        let data = values.iter().flat_map(|v| v.to_le_bytes()).collect();
        Field::new(name, Dtype::F32, shape, data)
    }

    /// A `u8` field.
    #[must_use]
    pub fn from_u8(name: &str, shape: Vec<usize>, values: &[u8]) -> Self {
        Field::new(name, Dtype::U8, shape, values.to_vec())
    }

    /// The number of elements.
    #[must_use]
    pub fn len(&self) -> usize {
        self.shape.iter().product()
    }

    /// True when the field holds no element.
    #[must_use]
    pub fn is_empty(&self) -> bool {
        self.len() == 0
    }

    /// Every element converted to f64 (exact for all dtypes but 64-bit integers above 2⁵³).
    #[must_use]
    pub fn to_f64(&self) -> Vec<f64> {
        /// Decodes `N`-byte little-endian elements with `f`.
        fn each<const N: usize>(b: &[u8], f: impl Fn([u8; N]) -> f64) -> Vec<f64> {
            b.chunks_exact(N)
                .map(|c| {
                    let mut a = [0u8; N];
                    a.copy_from_slice(c);
                    f(a)
                })
                .collect()
        }
        let b = &self.data;
        match self.dtype {
            Dtype::U8 => each(b, |a: [u8; 1]| f64::from(a[0])),
            Dtype::I8 => each(b, |a: [u8; 1]| f64::from(a[0] as i8)),
            Dtype::U16 => each(b, |a| f64::from(u16::from_le_bytes(a))),
            Dtype::I16 => each(b, |a| f64::from(i16::from_le_bytes(a))),
            Dtype::F16 => each(b, |a| f16_to_f64(u16::from_le_bytes(a))),
            Dtype::U32 => each(b, |a| f64::from(u32::from_le_bytes(a))),
            Dtype::I32 => each(b, |a| f64::from(i32::from_le_bytes(a))),
            Dtype::F32 => each(b, |a| f64::from(f32::from_le_bytes(a))),
            Dtype::U64 => each(b, |a| u64::from_le_bytes(a) as f64),
            Dtype::I64 => each(b, |a| i64::from_le_bytes(a) as f64),
            Dtype::F64 => each(b, f64::from_le_bytes),
        }
    }
}

/// A parsed tensor file: its version and fields, in file order.
#[derive(Clone, Debug, PartialEq)]
pub struct TensorFile {
    /// The file it was read from (used in every error message).
    pub path: PathBuf,
    /// `(major, minor)`; only major 1 is accepted.
    pub version: (u8, u8),
    pub fields: Vec<Field>,
}

/// A bounds-checked little-endian reader over the file bytes.
struct Cursor<'a> {
    bytes: &'a [u8],
    pos: usize,
    path: &'a Path,
}

impl<'a> Cursor<'a> {
    fn take(&mut self, n: usize, what: &str) -> Result<&'a [u8]> {
        let end = self.pos.checked_add(n).filter(|&e| e <= self.bytes.len());
        match end {
            Some(end) => {
                let s = &self.bytes[self.pos..end];
                self.pos = end;
                Ok(s)
            }
            None => Err(format_error(
                self.path,
                self.pos,
                format!(
                    "truncated header: {what} needs {n} bytes, file has {} bytes",
                    self.bytes.len()
                ),
            )),
        }
    }

    fn u8(&mut self, what: &str) -> Result<u8> {
        Ok(self.take(1, what)?[0])
    }

    fn u16(&mut self, what: &str) -> Result<u16> {
        let b = self.take(2, what)?;
        Ok(u16::from_le_bytes([b[0], b[1]]))
    }

    fn u32(&mut self, what: &str) -> Result<u32> {
        let b = self.take(4, what)?;
        Ok(u32::from_le_bytes([b[0], b[1], b[2], b[3]]))
    }

    fn u64(&mut self, what: &str) -> Result<u64> {
        let b = self.take(8, what)?;
        let mut a = [0u8; 8];
        a.copy_from_slice(b);
        Ok(u64::from_le_bytes(a))
    }
}

/// A shape or a list of numbers as a message shows it: `[a, b, …]`, at most 8 items.
fn list_text<T: std::fmt::Display>(items: &[T]) -> String {
    format!("[{}]", excerpt_list(items, 8))
}

fn format_error(path: &Path, byte: usize, message: String) -> Error {
    Error::Format {
        path: path.to_path_buf(),
        location: format!("byte {byte}"),
        message,
    }
}

impl TensorFile {
    /// Reads and parses a tensor file.
    pub fn open(path: impl AsRef<Path>) -> Result<Self> {
        let path = path.as_ref();
        let bytes = std::fs::read(path).map_err(|e| Error::io(path, e))?;
        Self::parse(path, &bytes)
    }

    /// Parses tensor-file bytes; `path` only names the file in errors.
    pub fn parse(path: impl AsRef<Path>, bytes: &[u8]) -> Result<Self> {
        let path = path.as_ref();
        let mut c = Cursor {
            bytes,
            pos: 0,
            path,
        };
        let magic = c.take(12, "magic")?;
        if magic != MAGIC {
            return Err(format_error(
                path,
                0,
                "not a tensor file: magic is not \"tensor_file\\0\"".into(),
            ));
        }
        let version = (c.u8("version")?, c.u8("version")?);
        if version.0 != 1 {
            return Err(format_error(
                path,
                12,
                format!(
                    "unsupported tensor file version {}.{} (expected 1.x)",
                    version.0, version.1
                ),
            ));
        }
        let n_fields = c.u32("field count")?;
        // A record needs at least 2 + 2 + 1 + 8 bytes: reject absurd counts before allocating.
        if u64::from(n_fields) * 13 > bytes.len() as u64 {
            return Err(format_error(
                path,
                14,
                format!(
                    "field count {n_fields} cannot fit in a {}-byte file",
                    bytes.len()
                ),
            ));
        }
        // The whole header first, so that a cut inside it is reported as such.
        struct Record {
            name: String,
            dtype: Dtype,
            shape: Vec<u64>,
            offset: u64,
            offset_at: usize,
        }
        let mut records: Vec<Record> = Vec::with_capacity(n_fields as usize);
        for _ in 0..n_fields {
            let record_at = c.pos;
            let name_len = c.u16("field name length")? as usize;
            let name = c.take(name_len, "field name")?;
            let name = String::from_utf8(name.to_vec())
                .map_err(|_| format_error(path, record_at + 2, "field name is not UTF-8".into()))?;
            if records.iter().any(|r| r.name == name) {
                return Err(format_error(
                    path,
                    record_at,
                    format!("field '{}' appears twice", echo(&name)),
                ));
            }
            let ndim = c.u16("ndim")? as usize;
            let code_at = c.pos;
            let code = c.u8("dtype")?;
            let dtype = Dtype::from_code(code).ok_or_else(|| {
                format_error(
                    path,
                    code_at,
                    format!(
                        "field '{}': unknown dtype code {code} (expected 1..=11)",
                        echo(&name)
                    ),
                )
            })?;
            let offset_at = c.pos;
            let offset = c.u64("data offset")?;
            let mut shape = Vec::with_capacity(ndim.min(16));
            for _ in 0..ndim {
                shape.push(c.u64("shape")?);
            }
            records.push(Record {
                name,
                dtype,
                shape,
                offset,
                offset_at,
            });
        }
        let mut fields: Vec<Field> = Vec::with_capacity(records.len());
        // (offset, end, where the offset is written) per field, to check placement below.
        let mut extents = Vec::with_capacity(records.len());
        for r in records {
            let name = &r.name;
            let size = r
                .shape
                .iter()
                .try_fold(r.dtype.size() as u64, |acc, &d| acc.checked_mul(d));
            let end = size.and_then(|s| r.offset.checked_add(s));
            let end = match end {
                Some(e) if e <= bytes.len() as u64 => e,
                _ => {
                    return Err(format_error(
                        path,
                        r.offset_at,
                        format!(
                            "field '{}': {} data of shape {} at offset {} runs past the end of the {}-byte file",
                            echo(name),
                            r.dtype.name(),
                            list_text(&r.shape),
                            r.offset,
                            bytes.len()
                        ),
                    ))
                }
            };
            extents.push((r.offset, end, r.offset_at));
            fields.push(Field {
                dtype: r.dtype,
                shape: r.shape.iter().map(|&d| d as usize).collect(),
                offset: r.offset,
                data: bytes[r.offset as usize..end as usize].to_vec(),
                name: r.name,
            });
        }
        let header_end = c.pos as u64;
        // Data must lie after the header and fields must not overlap: a corrupted offset or
        // a shape larger than the stored data shows up here.
        let mut order: Vec<usize> = (0..fields.len()).collect();
        order.sort_by_key(|&i| extents[i].0);
        let mut prev_end = header_end;
        let mut prev_name = "the header".to_string();
        for &i in &order {
            let (off, end, at) = extents[i];
            if off < prev_end && end > off {
                return Err(format_error(
                    path,
                    at,
                    format!(
                        "field '{}': data at offset {off} overlaps {prev_name} (which ends at byte {prev_end})",
                        echo(&fields[i].name)
                    ),
                ));
            }
            if end > off {
                prev_end = end;
                prev_name = format!("field '{}'", echo(&fields[i].name));
            }
        }
        Ok(TensorFile {
            path: path.to_path_buf(),
            version,
            fields,
        })
    }

    /// The field called `name`, or an error naming the file and the field.
    pub fn field(&self, name: &str) -> Result<&Field> {
        self.fields
            .iter()
            .find(|f| f.name == name)
            .ok_or_else(|| Error::Format {
                path: self.path.clone(),
                location: "header".into(),
                message: format!("missing field '{}'", echo(name)),
            })
    }

    /// True when the file has a field called `name`.
    #[must_use]
    pub fn has_field(&self, name: &str) -> bool {
        self.fields.iter().any(|f| f.name == name)
    }

    /// The field `name` as f64 values, checked to have `dtype` and `ndim` dimensions.
    pub fn values(&self, name: &str, dtype: Dtype, ndim: usize) -> Result<(Vec<usize>, Vec<f64>)> {
        let f = self.field(name)?;
        if f.dtype != dtype || f.shape.len() != ndim {
            return Err(Error::Format {
                path: self.path.clone(),
                location: format!("byte {}", f.offset),
                message: format!(
                    "field '{}' is {} with shape {}; expected {} with {ndim} dimensions",
                    echo(name),
                    f.dtype.name(),
                    list_text(&f.shape),
                    dtype.name()
                ),
            });
        }
        Ok((f.shape.clone(), f.to_f64()))
    }

    /// Encodes the file: the header, then each field's data aligned to 8 bytes, with the
    /// offsets recomputed (the layout Mitsuba's writer produces).
    #[must_use]
    pub fn to_bytes(&self) -> Vec<u8> {
        let header_len: usize = 18
            + self
                .fields
                .iter()
                .map(|f| 2 + f.name.len() + 2 + 1 + 8 + 8 * f.shape.len())
                .sum::<usize>();
        let align = |x: usize| x.div_ceil(8) * 8;
        let mut offsets = Vec::with_capacity(self.fields.len());
        let mut pos = align(header_len);
        for f in &self.fields {
            offsets.push(pos);
            pos = align(pos + f.data.len());
        }
        let mut out = Vec::with_capacity(pos);
        out.extend_from_slice(MAGIC);
        out.extend_from_slice(&[self.version.0, self.version.1]);
        out.extend_from_slice(&(self.fields.len() as u32).to_le_bytes());
        for (f, off) in self.fields.iter().zip(&offsets) {
            out.extend_from_slice(&(f.name.len() as u16).to_le_bytes());
            out.extend_from_slice(f.name.as_bytes());
            out.extend_from_slice(&(f.shape.len() as u16).to_le_bytes());
            out.push(f.dtype.code());
            out.extend_from_slice(&(*off as u64).to_le_bytes());
            for d in &f.shape {
                out.extend_from_slice(&(*d as u64).to_le_bytes());
            }
        }
        for (f, off) in self.fields.iter().zip(&offsets) {
            out.resize(*off, 0);
            out.extend_from_slice(&f.data);
        }
        out.resize(align(out.len()), 0);
        out
    }
}

// ---------------------------------------------------------------------------------------
// Interpolants and the marginal-conditional warp (Mitsuba's `Marginal2D`)
// ---------------------------------------------------------------------------------------

/// The `i ∈ [0, size − 2]` with `pred(i)` true and `pred(i + 1)` false, for a predicate that
/// is true then false (Mitsuba's `find_interval`, same clamping at both ends).
#[inline]
fn find_interval(size: usize, pred: impl Fn(usize) -> bool) -> usize {
    let (mut first, mut len) = (1usize, size.saturating_sub(2));
    while len > 0 {
        let half = len >> 1;
        let middle = first + half;
        if pred(middle) {
            first = middle + 1;
            len -= half + 1;
        } else {
            len = half;
        }
    }
    (first - 1).min(size.saturating_sub(2))
}

/// The interval of `p` among increasing `nodes` and its linear weight, clamped to the
/// ends; a single node gets weight 1 (docs/data-formats.md §4 "Grid conventions").
#[inline]
fn param_interval(nodes: &[f64], p: f64) -> (usize, f64) {
    if nodes.len() < 2 {
        return (0, 0.0);
    }
    let i = find_interval(nodes.len(), |k| nodes[k] <= p);
    let t = ((p - nodes[i]) / (nodes[i + 1] - nodes[i])).clamp(0.0, 1.0);
    (i, t)
}

/// Up to four table slices and their weights: the multilinear blend over (φi, θi).
#[derive(Clone, Copy, Debug)]
struct Blend {
    slice: [usize; 4],
    weight: [f64; 4],
    n: usize,
}

impl Blend {
    /// The blend at `(phi_i, theta_i)`; slices are laid out `[φi][θi]`.
    #[inline]
    fn new(phi_nodes: &[f64], theta_nodes: &[f64], phi_i: f64, theta_i: f64) -> Self {
        let n_theta = theta_nodes.len();
        let (it, tt) = param_interval(theta_nodes, theta_i);
        let it1 = (it + 1).min(n_theta - 1);
        if phi_nodes.len() < 2 {
            return Blend {
                slice: [it, it1, 0, 0],
                weight: [1.0 - tt, tt, 0.0, 0.0],
                n: 2,
            };
        }
        let (ip, tp) = param_interval(phi_nodes, phi_i);
        let (a, b) = (ip * n_theta, (ip + 1) * n_theta);
        Blend {
            slice: [a + it, a + it1, b + it, b + it1],
            weight: [
                (1.0 - tp) * (1.0 - tt),
                (1.0 - tp) * tt,
                tp * (1.0 - tt),
                tp * tt,
            ],
            n: 4,
        }
    }

    /// `Σ_k w_k data[slice_k · slice_len + index]`.
    #[inline]
    fn lookup(&self, data: &[f64], index: usize, slice_len: usize) -> f64 {
        let mut v = 0.0;
        for k in 0..self.n {
            v += self.weight[k] * data[self.slice[k] * slice_len + index];
        }
        v
    }

    /// [`Blend::lookup`] of an interleaved pair (one cache line for both values).
    #[inline]
    fn lookup2(&self, data: &[[f64; 2]], index: usize, slice_len: usize) -> [f64; 2] {
        let mut v = [0.0; 2];
        for k in 0..self.n {
            let d = data[self.slice[k] * slice_len + index];
            v[0] += self.weight[k] * d[0];
            v[1] += self.weight[k] * d[1];
        }
        v
    }
}

/// The cell of `u ∈ [0,1]` on `n` border-aligned nodes and the fraction inside it.
#[inline]
fn cell(u: f64, n: usize) -> (usize, f64) {
    let x = u.clamp(0.0, 1.0) * (n - 1) as f64;
    let i = (x as usize).min(n - 2);
    (i, x - i as f64)
}

/// A plain bilinear interpolant on a `w × h` node grid over `[0,1]²` (x fastest): `ndf`,
/// `sigma`. Not normalised.
#[derive(Clone, Debug)]
struct Grid {
    w: usize,
    h: usize,
    data: Vec<f64>,
}

impl Grid {
    #[inline]
    fn eval(&self, u: DVec2) -> f64 {
        let (x, fx) = cell(u.x, self.w);
        let (y, fy) = cell(u.y, self.h);
        let i = y * self.w + x;
        let d = &self.data;
        let c0 = (1.0 - fx) * d[i] + fx * d[i + 1];
        let c1 = (1.0 - fx) * d[i + self.w] + fx * d[i + self.w + 1];
        (1.0 - fy) * c0 + fy * c1
    }
}

/// `f ∈ [0, 1]` with `a f + (b − a) f²/2 = t`: the inverse CDF inside one cell of a linear
/// density from `a` to `b`. The form `2t / (a + √(a² + 2t(b − a)))` is the stable root of
/// Mitsuba's quadratic and needs no special case when `a ≈ b`.
#[inline]
fn solve_linear_cdf(a: f64, b: f64, t: f64) -> f64 {
    let den = a + (a * a + 2.0 * t * (b - a)).max(0.0).sqrt();
    if den > 0.0 {
        (2.0 * t / den).clamp(0.0, 1.0)
    } else {
        0.0
    }
}

/// A stack of 2D densities on a `w × h` node grid with their CDFs, one per (φi, θi) slice,
/// each normalised so its bilinear interpolant integrates to 1 over `[0,1]²`. CDFs are in
/// index units (cell width 1), as in Mitsuba, so blending slices blends CDFs exactly.
/// Values and CDFs are interleaved so that one lookup touches one cache line per row.
#[derive(Clone, Debug)]
struct Warp2D {
    w: usize,
    h: usize,
    /// `[slice][y][x]`: (normalised node value, running trapezoid integral along x).
    nodes: Vec<[f64; 2]>,
    /// `[slice][y]`: (row total, running integral of the row totals along y, ending at 1).
    rows: Vec<[f64; 2]>,
}

impl Warp2D {
    /// Builds the CDFs; `Err(slice)` names a slice that integrates to zero or less.
    fn new(w: usize, h: usize, raw: &[f64]) -> std::result::Result<Self, usize> {
        let n = w * h;
        let slices = raw.len() / n;
        let mut nodes = vec![[0.0; 2]; raw.len()];
        let mut rows = vec![[0.0; 2]; slices * h];
        for s in 0..slices {
            let src = &raw[s * n..(s + 1) * n];
            let nd = &mut nodes[s * n..(s + 1) * n];
            let rw = &mut rows[s * h..(s + 1) * h];
            for y in 0..h {
                let mut sum = 0.0;
                nd[y * w][0] = src[y * w];
                for x in 0..w - 1 {
                    sum += 0.5 * (src[y * w + x] + src[y * w + x + 1]);
                    nd[y * w + x + 1] = [src[y * w + x + 1], sum];
                }
                rw[y][0] = sum;
            }
            let mut sum = 0.0;
            for y in 0..h - 1 {
                sum += 0.5 * (rw[y][0] + rw[y + 1][0]);
                rw[y + 1][1] = sum;
            }
            if !(sum > 0.0 && sum.is_finite()) {
                return Err(s);
            }
            let norm = 1.0 / sum;
            nd.iter_mut().chain(rw.iter_mut()).for_each(|v| {
                v[0] *= norm;
                v[1] *= norm;
            });
        }
        Ok(Warp2D { w, h, nodes, rows })
    }

    /// `(w − 1)(h − 1)`: index-unit densities times this are densities on `[0,1]²`.
    #[inline]
    fn inv_cell_area(&self) -> f64 {
        ((self.w - 1) * (self.h - 1)) as f64
    }

    /// The blended density at `u`.
    #[inline]
    fn eval(&self, b: &Blend, u: DVec2) -> f64 {
        let (x, fx) = cell(u.x, self.w);
        let (y, fy) = cell(u.y, self.h);
        let (n, w) = (self.w * self.h, self.w);
        let i = y * w + x;
        let d = |k| b.lookup2(&self.nodes, k, n)[0];
        let c0 = (1.0 - fx) * d(i) + fx * d(i + 1);
        let c1 = (1.0 - fx) * d(i + w) + fx * d(i + w + 1);
        ((1.0 - fy) * c0 + fy * c1) * self.inv_cell_area()
    }

    /// The exact inverse of [`Warp2D::sample`]: `u ↦ (s, density at u)`, where
    /// `s_x = ∫₀^{u_x} g(x, u_y) dx / R(u_y)`, `s_y = ∫₀^{u_y} R / ∫₀¹ R` (docs/data-formats.md §4 step 4).
    #[inline]
    fn invert(&self, b: &Blend, u: DVec2) -> (DVec2, f64) {
        let (x, fx) = cell(u.x, self.w);
        let (y, fy) = cell(u.y, self.h);
        let (n, w) = (self.w * self.h, self.w);
        let i = y * w + x;
        let nd = |k| b.lookup2(&self.nodes, k, n);
        let ([v00, cd0], [v10, _]) = (nd(i), nd(i + 1));
        let ([v01, cd1], [v11, _]) = (nd(i + w), nd(i + w + 1));
        let c0 = (1.0 - fy) * v00 + fy * v01;
        let c1 = (1.0 - fy) * v10 + fy * v11;
        let pdf = (1.0 - fx) * c0 + fx * c1;
        // X: the partial cell (trapezoid from c0 to the value at fx) plus the row CDF so
        // far, over the row total, all interpolated between rows y and y + 1.
        let sx = fx * (c0 + 0.5 * fx * (c1 - c0)) + (1.0 - fy) * cd0 + fy * cd1;
        let [r0, marg] = b.lookup2(&self.rows, y, self.h);
        let [r1, _] = b.lookup2(&self.rows, y + 1, self.h);
        let row = (1.0 - fy) * r0 + fy * r1;
        let sx = if row > 0.0 { sx / row } else { 0.0 };
        // Y: the partial row interval of the linear row total plus the marginal CDF.
        let sy = fy * (r0 + 0.5 * fy * (r1 - r0)) + marg;
        (DVec2::new(sx, sy), pdf * self.inv_cell_area())
    }

    /// Warps a uniform `u ∈ [0,1]²` to the blended density: marginal in y (rows), then
    /// conditional in x. Returns the point and its density.
    #[inline]
    fn sample(&self, b: &Blend, u: DVec2) -> (DVec2, f64) {
        let (w, h, n) = (self.w, self.h, self.w * self.h);
        let u = u.clamp(DVec2::ZERO, DVec2::ONE);
        let rows = |k| b.lookup2(&self.rows, k, h);
        let nd = |k| b.lookup2(&self.nodes, k, n);
        let row = find_interval(h, |k| rows(k)[1] < u.y);
        let [r0, marg] = rows(row);
        let [r1, _] = rows(row + 1);
        let fy = solve_linear_cdf(r0, r1, u.y - marg);
        let target = u.x * ((1.0 - fy) * r0 + fy * r1);
        let base = row * w;
        let cond_at = |k| (1.0 - fy) * nd(base + k)[1] + fy * nd(base + w + k)[1];
        let col = find_interval(w, |k| cond_at(k) < target);
        let i = base + col;
        let c0 = (1.0 - fy) * nd(i)[0] + fy * nd(i + w)[0];
        let c1 = (1.0 - fy) * nd(i + 1)[0] + fy * nd(i + w + 1)[0];
        let fx = solve_linear_cdf(c0, c1, target - cond_at(col));
        let pdf = ((1.0 - fx) * c0 + fx * c1) * self.inv_cell_area();
        let p = DVec2::new(
            (col as f64 + fx) / (w - 1) as f64,
            (row as f64 + fy) / (h - 1) as f64,
        );
        (p, pdf)
    }
}

// ---------------------------------------------------------------------------------------
// The measured material
// ---------------------------------------------------------------------------------------

/// `u(θ) = sqrt(θ / (π/2))`: the node spacing is dense near the normal.
#[inline]
fn theta2u(theta: f64) -> f64 {
    (theta * (2.0 / PI)).sqrt()
}

#[inline]
fn u2theta(u: f64) -> f64 {
    u * u * FRAC_PI_2
}

/// `u(φ) = (φ + π) / (2π)`.
#[inline]
fn phi2u(phi: f64) -> f64 {
    (phi + PI) * (1.0 / TAU)
}

#[inline]
fn u2phi(u: f64) -> f64 {
    (2.0 * u - 1.0) * PI
}

/// `θ = 2 asin(|v − ẑ| / 2)`: acos(v.z) without its loss of precision at the pole.
#[inline]
fn elevation(v: DVec3) -> f64 {
    let dist = (v.x * v.x + v.y * v.y + (v.z - 1.0) * (v.z - 1.0)).sqrt();
    2.0 * (0.5 * dist).min(1.0).asin()
}

/// `atan2(y, x)`, with `+0.0` added so that a direction on the pole has φ = 0 (not π
/// from a negative zero).
#[inline]
fn azimuth(v: DVec3) -> f64 {
    (v.y + 0.0).atan2(v.x + 0.0)
}

/// drjit's `mulsign_neg(v, s)`: `v` when `s` has its sign bit set, `−v` otherwise.
#[inline]
fn mulsign_neg(v: f64, s: f64) -> f64 {
    if s.is_sign_negative() {
        v
    } else {
        -v
    }
}

/// Everything `eval` and `pdf` share for one (table-incident, table-outgoing) pair.
#[derive(Clone, Copy, Debug)]
struct Query {
    blend: Blend,
    u_wi: DVec2,
    u_m: DVec2,
    /// The half vector, in the (mirrored) table frame.
    m: DVec3,
    /// `a · m` of the incident-slot direction `a`: the reflection Jacobian's factor.
    a_dot_m: f64,
    /// The inverted VNDF sample: where the rgb and luminance tables are read.
    s: DVec2,
    vndf_pdf: f64,
}

#[derive(Debug)]
struct Tables {
    path: PathBuf,
    description: String,
    phi_i: Vec<f64>,
    theta_i: Vec<f64>,
    isotropic: bool,
    /// Mirror copies of the measured φ range (1 = none).
    reduction: i32,
    jacobian: bool,
    ndf: Grid,
    sigma: Grid,
    vndf: Warp2D,
    luminance: Warp2D,
    /// `[φi][θi][channel][y][x]`.
    rgb: Vec<f64>,
    rgb_w: usize,
    rgb_h: usize,
}

/// An RGL-EPFL measured material (RGB `.bsdf` file) as a [`Brdf`]. Cloning shares the
/// tables.
#[derive(Clone, Debug)]
pub struct RglBsdf {
    t: Arc<Tables>,
}

/// A file-content error located at the data of a field.
fn field_error(tf: &TensorFile, name: &str, message: String) -> Error {
    let location = tf
        .field(name)
        .map_or_else(|_| "header".to_string(), |f| format!("byte {}", f.offset));
    Error::Format {
        path: tf.path.clone(),
        location,
        message: format!("field '{name}': {message}"),
    }
}

impl RglBsdf {
    /// Reads an RGB `.bsdf` file and builds the interpolants and warps. Checks every shape
    /// the algorithm relies on (as brdf-loader does) and that the tables are finite.
    pub fn open(path: impl AsRef<Path>) -> Result<Self> {
        Self::from_tensor(&TensorFile::open(path)?)
    }

    /// Builds the material from a parsed tensor file.
    pub fn from_tensor(tf: &TensorFile) -> Result<Self> {
        if !tf.has_field("rgb") && tf.has_field("spectra") {
            return Err(field_error(
                tf,
                "spectra",
                "spectral .bsdf files are not supported; use the _rgb variant of the material"
                    .into(),
            ));
        }
        tf.values("description", Dtype::U8, 1)?;
        let description = String::from_utf8_lossy(&tf.field("description")?.data)
            .trim_end_matches('\0')
            .to_string();
        let (_, phi_i) = tf.values("phi_i", Dtype::F32, 1)?;
        let (_, theta_i) = tf.values("theta_i", Dtype::F32, 1)?;
        let (ndf_shape, ndf) = tf.values("ndf", Dtype::F32, 2)?;
        let (sigma_shape, sigma) = tf.values("sigma", Dtype::F32, 2)?;
        let (vndf_shape, vndf) = tf.values("vndf", Dtype::F32, 4)?;
        let (lum_shape, lum) = tf.values("luminance", Dtype::F32, 4)?;
        let (rgb_shape, rgb) = tf.values("rgb", Dtype::F32, 5)?;
        let (jac_shape, jac) = tf.values("jacobian", Dtype::U8, 1)?;

        let (n_phi, n_theta) = (phi_i.len(), theta_i.len());
        let bad = |name: &str, msg: String| Err(field_error(tf, name, msg));
        for (name, nodes) in [("phi_i", &phi_i), ("theta_i", &theta_i)] {
            if nodes.is_empty() || nodes.iter().any(|v| !v.is_finite()) {
                return bad(name, "expected one or more finite angles".into());
            }
            if nodes.windows(2).any(|p| p[1] <= p[0]) {
                return bad(
                    name,
                    format!("angles must increase strictly: {}", list_text(nodes)),
                );
            }
        }
        let grid_ok = |s: &[usize]| s.iter().all(|&d| d >= 2);
        for (name, shape) in [("ndf", &ndf_shape), ("sigma", &sigma_shape)] {
            if !grid_ok(shape) {
                return bad(
                    name,
                    format!("shape {}: need at least 2 × 2 nodes", list_text(shape)),
                );
            }
        }
        for (name, shape) in [("vndf", &vndf_shape), ("luminance", &lum_shape)] {
            if shape[0] != n_phi || shape[1] != n_theta || !grid_ok(&shape[2..]) {
                return bad(
                    name,
                    format!(
                        "shape {} does not match [n_phi_i = {n_phi}, n_theta_i = {n_theta}, H ≥ 2, W ≥ 2]",
                        list_text(shape)
                    ),
                );
            }
        }
        if rgb_shape[0] != n_phi
            || rgb_shape[1] != n_theta
            || rgb_shape[2] != 3
            || rgb_shape[3] != lum_shape[2]
            || rgb_shape[4] != lum_shape[3]
        {
            return bad(
                "rgb",
                format!(
                    "shape {} does not match [{n_phi}, {n_theta}, 3, {}, {}] (luminance grid)",
                    list_text(&rgb_shape),
                    lum_shape[2],
                    lum_shape[3]
                ),
            );
        }
        if jac_shape != [1] {
            return bad(
                "jacobian",
                format!("shape {}, expected [1]", list_text(&jac_shape)),
            );
        }
        for (name, v) in [
            ("ndf", &ndf),
            ("sigma", &sigma),
            ("vndf", &vndf),
            ("luminance", &lum),
            ("rgb", &rgb),
        ] {
            if let Some(i) = v.iter().position(|x| !x.is_finite()) {
                return bad(name, format!("value {i} is not finite"));
            }
        }
        for (name, v) in [("ndf", &ndf), ("vndf", &vndf), ("luminance", &lum)] {
            if let Some(i) = v.iter().position(|&x| x < 0.0) {
                return bad(name, format!("value {i} = {} is negative", v[i]));
            }
        }
        if let Some(i) = sigma.iter().position(|&x| x <= 0.0) {
            return bad("sigma", format!("value {i} = {} is not positive", sigma[i]));
        }

        let isotropic = n_phi <= 2;
        let reduction = if isotropic {
            1
        } else {
            let span = phi_i[n_phi - 1] - phi_i[0];
            (TAU / span).round() as i32
        };
        if !(1..=4).contains(&reduction) || reduction == 3 {
            return bad(
                "phi_i",
                format!("measured φ range gives {reduction} mirror copies; expected 1, 2 or 4"),
            );
        }
        let warp = |name: &str, shape: &[usize], raw: &[f64]| {
            Warp2D::new(shape[3], shape[2], raw).map_err(|s| {
                field_error(
                    tf,
                    name,
                    format!("slice {s} integrates to zero; cannot be sampled"),
                )
            })
        };
        let vndf = warp("vndf", &vndf_shape, &vndf)?;
        let luminance = warp("luminance", &lum_shape, &lum)?;
        Ok(RglBsdf {
            t: Arc::new(Tables {
                path: tf.path.clone(),
                description,
                phi_i,
                theta_i,
                isotropic,
                reduction,
                jacobian: jac[0] != 0.0,
                ndf: Grid {
                    w: ndf_shape[1],
                    h: ndf_shape[0],
                    data: ndf,
                },
                sigma: Grid {
                    w: sigma_shape[1],
                    h: sigma_shape[0],
                    data: sigma,
                },
                vndf,
                luminance,
                rgb,
                rgb_w: rgb_shape[4],
                rgb_h: rgb_shape[3],
            }),
        })
    }

    /// The material description stored in the file.
    #[must_use]
    pub fn description(&self) -> &str {
        &self.t.description
    }

    /// The file it was read from.
    #[must_use]
    pub fn path(&self) -> &Path {
        &self.t.path
    }

    /// The θi nodes of the tables (radians).
    #[must_use]
    pub fn theta_i_nodes(&self) -> &[f64] {
        &self.t.theta_i
    }

    /// The φi nodes of the tables (radians; one node for isotropic files).
    #[must_use]
    pub fn phi_i_nodes(&self) -> &[f64] {
        &self.t.phi_i
    }

    /// `(vndf W × H, rgb W × H)`: the table resolutions.
    #[must_use]
    pub fn table_sizes(&self) -> ([usize; 2], [usize; 2]) {
        ([self.t.vndf.w, self.t.vndf.h], [self.t.rgb_w, self.t.rgb_h])
    }

    /// The signs that mirror a direction into the measured φ range (Mitsuba: `sy = w.y`,
    /// `sx = w.x` for 4 copies, else `sy`; a negative sign keeps the component).
    #[inline]
    fn reduction_signs(&self, w: DVec3) -> (f64, f64) {
        if self.t.reduction >= 2 {
            let sy = w.y;
            let sx = if self.t.reduction == 4 { w.x } else { sy };
            (sx, sy)
        } else {
            (-1.0, -1.0)
        }
    }

    #[inline]
    fn flip(w: DVec3, (sx, sy): (f64, f64)) -> DVec3 {
        DVec3::new(mulsign_neg(w.x, sx), mulsign_neg(w.y, sy), w.z)
    }

    /// The shared front half of eval and pdf, in the table's roles: `a` in the incident slot,
    /// `b` outgoing. Both must be above the horizon.
    #[inline]
    fn query(&self, a: DVec3, b: DVec3) -> Query {
        let t = &*self.t;
        let signs = self.reduction_signs(a);
        let (a, b) = (Self::flip(a, signs), Self::flip(b, signs));
        // a.z, b.z > 0, so a + b is never zero, but its length can underflow for opposite
        // grazing directions; m is then the normal.
        let m = (a + b).normalize_or(DVec3::Z);
        let (theta_a, phi_a) = (elevation(a), azimuth(a));
        let (theta_m, phi_m) = (elevation(m), azimuth(m));
        let u_wi = DVec2::new(theta2u(theta_a), phi2u(phi_a));
        let rel = if t.isotropic { phi_m - phi_a } else { phi_m };
        let mut u_m = DVec2::new(theta2u(theta_m), phi2u(rel));
        u_m.y -= u_m.y.floor();
        let blend = Blend::new(&t.phi_i, &t.theta_i, phi_a, theta_a);
        let (s, vndf_pdf) = t.vndf.invert(&blend, u_m);
        Query {
            blend,
            u_wi,
            u_m,
            m,
            a_dot_m: a.dot(m),
            s,
            vndf_pdf,
        }
    }

    /// `ρ(s)` per channel (clamped at 0) times `D(u_m) / (4σ(u_wi))`: the file's `f·cos`.
    #[inline]
    fn reflectance(&self, q: &Query) -> Rgb {
        let t = &*self.t;
        let (w, h) = (t.rgb_w, t.rgb_h);
        let plane = w * h;
        let (x, fx) = cell(q.s.x, w);
        let (y, fy) = cell(q.s.y, h);
        let i = y * w + x;
        let mut rho = [0.0; 3];
        for (c, r) in rho.iter_mut().enumerate() {
            let d = |k: usize| q.blend.lookup(&t.rgb, c * plane + k, 3 * plane);
            let c0 = (1.0 - fx) * d(i) + fx * d(i + 1);
            let c1 = (1.0 - fx) * d(i + w) + fx * d(i + w + 1);
            // Out-of-gamut spectra leave small negative RGB (brdf-loader clamps too).
            *r = ((1.0 - fy) * c0 + fy * c1).max(0.0);
        }
        let rho = Rgb::from_array(rho);
        if t.jacobian {
            rho * (t.ndf.eval(q.u_m) / (4.0 * t.sigma.eval(q.u_wi)))
        } else {
            rho
        }
    }

    /// The value the published readers return: `f_r · cos θo` with `wi` in the table's
    /// incident slot. Zero below the horizon.
    #[inline]
    #[must_use]
    pub fn eval_cos(&self, wi: DVec3, wo: DVec3) -> Rgb {
        if !(wi.z > 0.0 && wo.z > 0.0) {
            return Rgb::ZERO;
        }
        self.reflectance(&self.query(wi, wo))
    }

    /// The inverted VNDF sample `s` at which `eval(wi, wo)` reads the rgb table (for tests
    /// and plots); `None` below the horizon.
    #[must_use]
    pub fn vndf_sample_coords(&self, wi: DVec3, wo: DVec3) -> Option<DVec2> {
        (wi.z > 0.0 && wo.z > 0.0).then(|| self.query(wi, wo).s)
    }

    /// The published sampler's density of `b` given `a` in the incident slot.
    #[inline]
    fn table_pdf(&self, a: DVec3, b: DVec3) -> f64 {
        if !(a.z > 0.0 && b.z > 0.0) {
            return 0.0;
        }
        let q = self.query(a, b);
        let lum = self.t.luminance.eval(&q.blend, q.s);
        let sin_theta_m = (q.m.x * q.m.x + q.m.y * q.m.y).sqrt();
        // dω_m = 2π² u_θ sin θm du; dω_b = 4 (a·m) dω_m (reflection).
        let jac = 2.0 * PI * PI * q.u_m.x * sin_theta_m * 4.0 * q.a_dot_m;
        if jac > 0.0 {
            q.vndf_pdf * lum / jac
        } else {
            0.0
        }
    }

    /// How many samples [`RglBsdf::to_samples`] makes with these arguments (before making
    /// them: the caller checks it against its limit).
    #[must_use]
    pub fn sample_count(&self, theta_i: Option<&[f64]>, n_theta_o: usize, n_phi_o: usize) -> u64 {
        let t = &*self.t;
        let nodes = match theta_i {
            Some(v) => v.len(),
            None => t.theta_i.iter().filter(|&&x| x.cos() > 1e-6).count(),
        };
        let phis = if t.isotropic { 1 } else { t.phi_i.len() };
        [nodes, phis, n_theta_o, n_phi_o]
            .iter()
            .try_fold(1u64, |acc, &n| acc.checked_mul(n as u64))
            .unwrap_or(u64::MAX)
    }

    /// A sample set on a grid, for fitting. `theta_i`: the incidence angles (radians);
    /// `None` takes the file's own θi nodes below 90°. For each, `wo` covers the hemisphere
    /// at bin centres: θo = (k + ½)/n_theta_o · 90°, φo − φi = (j + ½)/n_phi_o · 360° − 180°.
    /// Anisotropic files repeat this at each φi node; isotropic ones use φi = 0.
    /// No weights are set (each sample stands for `sin θo Δθ Δφ` of solid angle).
    #[must_use]
    pub fn to_samples(
        &self,
        theta_i: Option<&[f64]>,
        n_theta_o: usize,
        n_phi_o: usize,
    ) -> SampleSet {
        let t = &*self.t;
        let nodes: Vec<f64> = match theta_i {
            Some(v) => v.to_vec(),
            None => t
                .theta_i
                .iter()
                .copied()
                .filter(|&x| x.cos() > 1e-6)
                .collect(),
        };
        let phis: Vec<f64> = if t.isotropic {
            vec![0.0]
        } else {
            t.phi_i.clone()
        };
        let mut set = SampleSet::new(Provenance {
            file: Some(t.path.clone()),
            format: "rgl".into(),
            isotropic: t.isotropic,
            colour: Some(
                "RGB tables as stored in the RGL-EPFL file; negative (out-of-gamut) values clamped to 0"
                    .into(),
            ),
            notes: vec![
                format!("material: {}", t.description),
                format!(
                    "grid: {} θi × {n_theta_o} θo × {n_phi_o} Δφ at bin centres{}",
                    nodes.len(),
                    if t.isotropic { "" } else { " per φi node" }
                ),
            ],
        });
        for &phi_i in &phis {
            for &theta_i in &nodes {
                let wi = spherical_direction(theta_i, phi_i);
                if wi.z <= 0.0 {
                    continue;
                }
                for k in 0..n_theta_o {
                    let theta_o = (k as f64 + 0.5) / n_theta_o as f64 * FRAC_PI_2;
                    for j in 0..n_phi_o {
                        let dphi = (j as f64 + 0.5) / n_phi_o as f64 * TAU - PI;
                        let wo = spherical_direction(theta_o, phi_i + dphi);
                        set.push(wi, wo, self.eval(wi, wo));
                    }
                }
            }
        }
        set
    }
}

/// What `brdfkit info` prints for an RGL `.bsdf` file: the description, θi nodes, table
/// sizes and the raw rgb table range in `notes`; `value_range` is that of `f_r` on the
/// [`RglBsdf::to_samples`] grid at the file's θi nodes (32 θo × 64 Δφ); `invalid` counts rgb
/// table positions with a negative channel (clamped to 0 on evaluation).
pub fn info(path: impl AsRef<Path>) -> Result<FileInfo> {
    let path = path.as_ref();
    let tf = TensorFile::open(path)?;
    let brdf = RglBsdf::from_tensor(&tf)?;
    let t = &*brdf.t;
    Error::check_limit(
        &format!("{}: samples of the RGL summary grid", path.display()),
        brdf.sample_count(None, 32, 64),
        DEFAULT_MAX_SAMPLES,
        "max_samples",
    )?;
    let set = brdf.to_samples(None, 32, 64);
    let mut fi = FileInfo::from_samples(path.to_path_buf(), &set);
    let plane = t.rgb_w * t.rgb_h;
    let positions = t.rgb.len() / 3;
    let mut range = [[f64::INFINITY, f64::NEG_INFINITY]; 3];
    let mut negative = 0;
    for slice in 0..positions / plane {
        for k in 0..plane {
            let v: [f64; 3] = std::array::from_fn(|c| t.rgb[(slice * 3 + c) * plane + k]);
            if v.iter().any(|&x| x < 0.0) {
                negative += 1;
            }
            for c in 0..3 {
                range[c][0] = range[c][0].min(v[c]);
                range[c][1] = range[c][1].max(v[c]);
            }
        }
    }
    let deg: Vec<String> = t
        .theta_i
        .iter()
        .map(|x| format!("{:.3}", x.to_degrees()))
        .collect();
    fi.format = "rgl".into();
    fi.samples = positions;
    fi.invalid = negative;
    fi.below_horizon = 0;
    fi.theta_i_deg = Some([
        t.theta_i[0].to_degrees(),
        t.theta_i[t.theta_i.len() - 1].to_degrees(),
    ]);
    fi.notes = vec![
        format!("description: {}", t.description),
        format!("tensor file version {}.{}", tf.version.0, tf.version.1),
        format!(
            "{}; φi nodes: {}; θi nodes (°): {}",
            if t.isotropic { "isotropic" } else { "anisotropic" },
            t.phi_i.len(),
            deg.join(", ")
        ),
        format!(
            "tables: ndf {}×{}, sigma {}×{}, vndf {}×{}, luminance {}×{}, rgb 3×{}×{} per (φi, θi) slice; jacobian {}",
            t.ndf.h, t.ndf.w, t.sigma.h, t.sigma.w, t.vndf.h, t.vndf.w,
            t.luminance.h, t.luminance.w, t.rgb_h, t.rgb_w,
            if t.jacobian { "on" } else { "off" }
        ),
        format!(
            "rgb table range (reflectance on the warped square, before D/(4σ)): r [{:.6}, {:.6}], g [{:.6}, {:.6}], b [{:.6}, {:.6}]",
            range[0][0], range[0][1], range[1][0], range[1][1], range[2][0], range[2][1]
        ),
        format!("rgb table positions with a negative channel: {negative} of {positions}"),
        "value_range: f_r (1/sr) on a 32 θo × 64 Δφ grid at the θi nodes below 90°".into(),
    ];
    Ok(fi)
}

impl Brdf for RglBsdf {
    fn info(&self) -> ModelInfo {
        ModelInfo {
            name: "rgl",
            variant: None,
            isotropic: self.t.isotropic,
            claims: Claims::NONE,
        }
    }

    /// `f_r = f·cos / cos θo` (the tables hold `f_r cos θo`).
    #[inline]
    fn eval(&self, wi: DVec3, wo: DVec3) -> Rgb {
        if !(wi.z > 0.0 && wo.z > 0.0) {
            return Rgb::ZERO;
        }
        // f·cos does not vanish at the horizon in the measured tables, so f_r grows like
        // 1/cos θo there; the floor keeps it finite for subnormal cos θo, and the cap keeps
        // it (and its square) finite for any finite table.
        (self.reflectance(&self.query(wi, wo)) / wo.z.max(1e-300)).min(Rgb::splat(MAX_SAMPLE_VALUE))
    }

    fn param_specs(&self) -> Vec<ParamSpec> {
        Vec::new()
    }

    fn params(&self) -> Vec<f64> {
        Vec::new()
    }

    fn set_params(&mut self, values: &[f64]) -> Result<()> {
        if values.is_empty() {
            Ok(())
        } else {
            Err(Error::ParamCount {
                model: "rgl".into(),
                expected: 0,
                got: values.len(),
            })
        }
    }

    /// The published sampler with the roles swapped: `wo` in the table's incident slot,
    /// luminance warp, VNDF warp, reflect about `m`. `uc` is unused (one lobe).
    fn sample(&self, wo: DVec3, _uc: f64, u: DVec2) -> Option<BrdfSample> {
        // NaN fails too.
        if wo.z.is_nan() || wo.z <= 0.0 {
            return None;
        }
        let t = &*self.t;
        let signs = self.reduction_signs(wo);
        let a = Self::flip(wo, signs);
        let (theta_a, phi_a) = (elevation(a), azimuth(a));
        let blend = Blend::new(&t.phi_i, &t.theta_i, phi_a, theta_a);
        // Mitsuba and brdf-loader feed (u.y, u.x) to the warps.
        let (s, lum_pdf) = t.luminance.sample(&blend, DVec2::new(u.y, u.x));
        let (u_m, vndf_pdf) = t.vndf.sample(&blend, s);
        let theta_m = u2theta(u_m.x);
        let phi_m = u2phi(u_m.y) + if t.isotropic { phi_a } else { 0.0 };
        let m = spherical_direction(theta_m, phi_m);
        let a_dot_m = a.dot(m);
        let b = 2.0 * a_dot_m * m - a;
        if b.z.is_nan() || b.z <= 0.0 {
            return None;
        }
        let jac = 2.0 * PI * PI * u_m.x * theta_m.sin() * 4.0 * a_dot_m;
        let pdf = vndf_pdf * lum_pdf / jac;
        if !(pdf > 0.0 && pdf.is_finite()) {
            return None;
        }
        Some(BrdfSample {
            wi: Self::flip(b, signs),
            pdf,
        })
    }

    /// The density of [`RglBsdf::sample`]: the published pdf with `wo` in the incident slot.
    fn pdf(&self, wi: DVec3, wo: DVec3) -> f64 {
        self.table_pdf(wo, wi)
    }

    fn eval_batch(&self, pairs: &[[DVec3; 2]], out: &mut [Rgb]) {
        eval_batch_with(pairs, out, |wi, wo| self.eval(wi, wo));
    }

    fn clone_box(&self) -> Box<dyn Brdf> {
        Box::new(self.clone())
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::geometry::SplitMix64;

    #[test]
    fn every_dtype_round_trips() {
        let mut fields = Vec::new();
        let enc = |dtype: Dtype, bytes: Vec<u8>, n: usize| Field::new("x", dtype, vec![n], bytes);
        let cases: Vec<(Dtype, Vec<u8>, Vec<f64>)> = vec![
            (Dtype::U8, vec![0, 7, 255], vec![0.0, 7.0, 255.0]),
            (Dtype::I8, vec![0x80, 0xff, 5], vec![-128.0, -1.0, 5.0]),
            (
                Dtype::U16,
                [65535u16, 3].iter().flat_map(|v| v.to_le_bytes()).collect(),
                vec![65535.0, 3.0],
            ),
            (
                Dtype::I16,
                [-300i16, 2].iter().flat_map(|v| v.to_le_bytes()).collect(),
                vec![-300.0, 2.0],
            ),
            (
                Dtype::U32,
                [4_000_000_000u32]
                    .iter()
                    .flat_map(|v| v.to_le_bytes())
                    .collect(),
                vec![4e9],
            ),
            (
                Dtype::I32,
                [-70_000i32].iter().flat_map(|v| v.to_le_bytes()).collect(),
                vec![-70_000.0],
            ),
            (
                Dtype::U64,
                [1u64 << 40].iter().flat_map(|v| v.to_le_bytes()).collect(),
                vec![(1u64 << 40) as f64],
            ),
            (
                Dtype::I64,
                [-5i64].iter().flat_map(|v| v.to_le_bytes()).collect(),
                vec![-5.0],
            ),
            // f16: 1.0, -2.0, 65504 (max), 2^-24 (smallest subnormal), +inf.
            (
                Dtype::F16,
                [0x3c00u16, 0xc000, 0x7bff, 0x0001, 0x7c00]
                    .iter()
                    .flat_map(|v| v.to_le_bytes())
                    .collect(),
                vec![1.0, -2.0, 65504.0, 2f64.powi(-24), f64::INFINITY],
            ),
            (
                Dtype::F32,
                [0.1f32, -3.5]
                    .iter()
                    .flat_map(|v| v.to_le_bytes())
                    .collect(),
                vec![f64::from(0.1f32), -3.5],
            ),
            (
                Dtype::F64,
                [0.1f64].iter().flat_map(|v| v.to_le_bytes()).collect(),
                vec![0.1],
            ),
        ];
        for (k, (dtype, bytes, want)) in cases.iter().enumerate() {
            assert_eq!(Dtype::from_code(dtype.code()), Some(*dtype));
            let mut f = enc(*dtype, bytes.clone(), want.len());
            f.name = format!("f{k}");
            fields.push(f);
        }
        let tf = TensorFile {
            path: "mem".into(),
            version: (1, 0),
            fields,
        };
        let bytes = tf.to_bytes();
        assert_eq!(bytes.len() % 8, 0);
        let back = TensorFile::parse("mem", &bytes).expect("parses");
        for (k, (dtype, _, want)) in cases.iter().enumerate() {
            let f = back.field(&format!("f{k}")).expect("field");
            assert_eq!(f.dtype, *dtype);
            assert_eq!(f.offset % 8, 0, "alignment");
            assert_eq!(f.to_f64(), *want, "{dtype:?}");
        }
        assert!(Dtype::from_code(0).is_none() && Dtype::from_code(12).is_none());
        assert!(f16_to_f64(0x7e00).is_nan());
    }

    #[test]
    fn absurd_field_count_is_rejected_without_allocating() {
        let mut b = MAGIC.to_vec();
        b.extend_from_slice(&[1, 0]);
        b.extend_from_slice(&u32::MAX.to_le_bytes());
        let err = TensorFile::parse("mem", &b).unwrap_err().to_string();
        assert!(
            err.contains("byte 14") && err.contains("field count"),
            "{err}"
        );
    }

    #[test]
    fn a_header_with_255_dimensions_gives_a_short_message() {
        let mut b = MAGIC.to_vec();
        b.extend_from_slice(&[1, 0]);
        b.extend_from_slice(&1u32.to_le_bytes());
        b.extend_from_slice(&1u16.to_le_bytes());
        b.push(b'x');
        b.extend_from_slice(&255u16.to_le_bytes());
        b.push(10);
        b.extend_from_slice(&0u64.to_le_bytes());
        for _ in 0..255 {
            b.extend_from_slice(&2u64.to_le_bytes());
        }
        let e = TensorFile::parse("mem", &b).unwrap_err().to_string();
        assert!(e.contains("2, 2, 2, 2, 2, 2, 2, 2, … (255 in all)"), "{e}");
        assert!(e.len() < 400, "{} bytes: {e}", e.len());
        // A field name of 60 000 bytes is shortened too.
        let mut b = MAGIC.to_vec();
        b.extend_from_slice(&[1, 0]);
        b.extend_from_slice(&1u32.to_le_bytes());
        b.extend_from_slice(&60_000u16.to_le_bytes());
        b.extend(std::iter::repeat_n(b'n', 60_000));
        b.extend_from_slice(&1u16.to_le_bytes());
        b.push(99);
        let e = TensorFile::parse("mem", &b).unwrap_err().to_string();
        assert!(e.len() < 400 && e.contains("(60000 characters)"), "{e}");
    }

    /// A valid isotropic tensor file with `n_theta` θi nodes and 2 × 2 tables.
    fn tiny_rgl(n_theta: usize) -> TensorFile {
        let thetas: Vec<f32> = (0..n_theta)
            .map(|k| k as f32 / n_theta as f32 * 1.5)
            .collect();
        let ones = |n: usize| vec![1.0f32; n];
        TensorFile {
            path: "tiny.bsdf".into(),
            version: (1, 0),
            fields: vec![
                Field::from_u8("description", vec![4], b"tiny"),
                Field::from_f32("phi_i", vec![1], &[0.0]),
                Field::from_f32("theta_i", vec![n_theta], &thetas),
                Field::from_f32("ndf", vec![2, 2], &ones(4)),
                Field::from_f32("sigma", vec![2, 2], &ones(4)),
                Field::from_f32("vndf", vec![1, n_theta, 2, 2], &ones(4 * n_theta)),
                Field::from_f32("luminance", vec![1, n_theta, 2, 2], &ones(4 * n_theta)),
                Field::from_f32("rgb", vec![1, n_theta, 3, 2, 2], &ones(12 * n_theta)),
                Field::from_u8("jacobian", vec![1], &[1]),
            ],
        }
    }

    #[test]
    fn the_sample_grid_is_limited_before_it_is_made() {
        let dir = tempfile::tempdir().unwrap();
        let path = dir.path().join("tiny.bsdf");
        std::fs::write(&path, tiny_rgl(3).to_bytes()).unwrap();
        let b = RglBsdf::open(&path).unwrap();
        let n = b.sample_count(None, 45, 90);
        assert_eq!(n, 3 * 45 * 90);
        assert_eq!(b.to_samples(None, 45, 90).len() as u64, n);
        let read = |max: u64| {
            crate::data::format::read_samples(
                &path,
                &crate::data::format::ReadOptions {
                    max_samples: max,
                    ..Default::default()
                },
            )
        };
        let e = read(n - 1).unwrap_err();
        assert_eq!(e.kind(), crate::error::ErrorKind::Limit, "{e}");
        assert_eq!(read(n).unwrap().len() as u64, n);
        // 2500 θi nodes in a 200 KB file would be 10 million samples: refused by default.
        std::fs::write(&path, tiny_rgl(2500).to_bytes()).unwrap();
        let t = std::time::Instant::now();
        let e = read(crate::data::DEFAULT_MAX_SAMPLES).unwrap_err();
        assert_eq!(e.kind(), crate::error::ErrorKind::Limit, "{e}");
        assert!(t.elapsed().as_secs_f64() < 5.0);
        assert!(b.eval(DVec3::Z, DVec3::Z).is_finite());
    }

    #[test]
    fn f_r_is_capped_for_any_finite_table() {
        let mut tf = tiny_rgl(2);
        for f in &mut tf.fields {
            if f.name == "rgb" {
                *f = Field::from_f32("rgb", vec![1, 2, 3, 2, 2], &[3e38; 24]);
            }
            if f.name == "sigma" {
                *f = Field::from_f32("sigma", vec![2, 2], &[1e-38; 4]);
            }
        }
        let b = RglBsdf::from_tensor(&tf).unwrap();
        let wo = DVec3::new(1.0, 0.0, 1e-300);
        let f = b.eval(DVec3::Z, wo);
        assert!(f.is_finite() && f.max_element() <= MAX_SAMPLE_VALUE, "{f}");
        assert_eq!(f.max_element(), MAX_SAMPLE_VALUE);
    }

    #[test]
    fn find_interval_matches_mitsuba() {
        let nodes = [0.0, 1.0, 2.0, 3.0];
        let f = |p: f64| find_interval(4, |i| nodes[i] <= p);
        assert_eq!(
            [f(-1.0), f(0.0), f(0.5), f(1.0), f(2.9), f(3.0), f(9.0)],
            [0, 0, 0, 1, 2, 2, 2]
        );
        assert_eq!(param_interval(&nodes, 2.25), (2, 0.25));
        assert_eq!(param_interval(&nodes, 5.0), (2, 1.0));
        assert_eq!(param_interval(&[0.3], 5.0), (0, 0.0));
    }

    /// A random positive 2-slice table, blended at an arbitrary weight.
    fn random_warp(w: usize, h: usize, seed: u64) -> (Warp2D, Blend) {
        let mut rng = SplitMix64::new(seed);
        let raw: Vec<f64> = (0..2 * w * h).map(|_| 0.05 + rng.next_f64()).collect();
        let warp = Warp2D::new(w, h, &raw).expect("positive");
        let blend = Blend::new(&[0.0], &[0.0, 1.0], 0.0, 0.3);
        (warp, blend)
    }

    #[test]
    fn warp_invert_is_the_inverse_of_sample() {
        let (warp, blend) = random_warp(7, 5, 3);
        let mut rng = SplitMix64::new(4);
        for _ in 0..10_000 {
            let u = rng.next_2d();
            let (p, pdf) = warp.sample(&blend, u);
            let (back, pdf2) = warp.invert(&blend, p);
            assert!((back - u).abs().max_element() < 1e-12, "{u} → {p} → {back}");
            assert!((pdf - pdf2).abs() < 1e-12 * pdf, "{pdf} vs {pdf2}");
            assert!((warp.eval(&blend, p) - pdf).abs() < 1e-12 * pdf);
        }
    }

    #[test]
    fn blended_warp_density_integrates_to_one_and_matches_the_cdf() {
        let (warp, blend) = random_warp(6, 9, 8);
        // ∫ density = 1 by a fine midpoint rule; the CDF at the far corner is (1, 1).
        let n = 600;
        let mut sum = 0.0;
        for i in 0..n {
            for j in 0..n {
                let u = DVec2::new((i as f64 + 0.5) / n as f64, (j as f64 + 0.5) / n as f64);
                sum += warp.eval(&blend, u);
            }
        }
        sum /= (n * n) as f64;
        assert!((sum - 1.0).abs() < 1e-5, "∫ = {sum}");
        let (s, _) = warp.invert(&blend, DVec2::ONE);
        assert!((s - DVec2::ONE).abs().max_element() < 1e-12, "{s}");
        // s_y at u_y is the marginal mass below u_y: check one value by quadrature.
        let uy = 0.37;
        let mut mass = 0.0;
        for i in 0..n {
            for j in 0..n {
                let u = DVec2::new(
                    (i as f64 + 0.5) / n as f64,
                    (j as f64 + 0.5) / n as f64 * uy,
                );
                mass += warp.eval(&blend, u);
            }
        }
        mass *= uy / (n * n) as f64;
        let (s, _) = warp.invert(&blend, DVec2::new(1.0, uy));
        assert!((s.y - mass).abs() < 1e-5, "{} vs {mass}", s.y);
    }

    #[test]
    fn solve_linear_cdf_inverts_the_cell_cdf() {
        for (a, b) in [
            (1.0, 1.0),
            (1.0, 3.0),
            (3.0, 1.0),
            (0.0, 2.0),
            (2.0, 0.0),
            (1.0, 1.0 + 1e-9),
        ] {
            for k in 0..=10 {
                let f = f64::from(k) / 10.0;
                let t = a * f + (b - a) * f * f / 2.0;
                let g = solve_linear_cdf(a, b, t);
                assert!((g - f).abs() < 1e-9, "a={a} b={b} f={f} → {g}");
            }
        }
        assert_eq!(solve_linear_cdf(0.0, 0.0, 0.0), 0.0);
    }

    #[test]
    fn zero_slice_is_an_error() {
        let raw = vec![0.0; 2 * 3 * 3];
        assert_eq!(Warp2D::new(3, 3, &raw).unwrap_err(), 0);
    }
}
