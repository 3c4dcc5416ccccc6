//! Texture files: OpenEXR (f32 or f16, through the `exr` crate), PNG (8- or 16-bit, through
//! `png`), the JSON sidecar, and reading height maps from PNG.
//!
//! Every file is written atomically: the bytes go to a temporary file in the same folder,
//! which is then renamed over the target, so a reader never sees half a texture and a failed
//! bake leaves the old file in place (`data::atomic::write_bytes_atomic`, shared by every
//! writer of the crate).
//!
//! Channel layout: EXR channels are named `R`, `G`, `B`, `A` in order (EXR sorts them by
//! name on disk; readers look them up by name). PNG: 1 channel = grey, 2 = grey + alpha
//! (loaded as RG by `stb_image` and most engines), 3 = RGB, 4 = RGBA. PNG stores `[0, 1]`; a
//! value outside is an error rather than a silent clamp.

use super::{Baked, Lut, Manifest};
use crate::error::{Error, Result};
use std::path::{Path, PathBuf};

/// How texels are stored on disk.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub enum Format {
    ExrF32,
    ExrF16,
    Png8,
    Png16,
}

impl Format {
    /// The manifest name (`exr-f32`, `exr-f16`, `png-8`, `png-16`).
    #[must_use]
    pub fn name(self) -> &'static str {
        match self {
            Format::ExrF32 => "exr-f32",
            Format::ExrF16 => "exr-f16",
            Format::Png8 => "png-8",
            Format::Png16 => "png-16",
        }
    }

    /// The format for a file name: `.exr` (f32 unless `half`) or `.png` (`bits` 8 or 16).
    pub fn from_path(path: &Path, half: bool, bits: u8) -> Result<Self> {
        let ext = path
            .extension()
            .and_then(|e| e.to_str())
            .map(str::to_ascii_lowercase);
        match (ext.as_deref(), bits) {
            (Some("exr"), _) => Ok(if half { Format::ExrF16 } else { Format::ExrF32 }),
            (Some("png"), 8) => Ok(Format::Png8),
            (Some("png"), 16) => Ok(Format::Png16),
            (Some("png"), b) => Err(Error::InvalidInput {
                what: "--bits".to_string(),
                message: format!("got {b}, PNG takes 8 or 16"),
            }),
            _ => Err(Error::InvalidInput {
                what: path.display().to_string(),
                message: "unknown texture extension, expected .exr or .png".to_string(),
            }),
        }
    }
}

pub use crate::data::atomic::write_bytes_atomic;

/// Encodes a table as an OpenEXR file in memory (one layer, channels R, G, B, A in use order).
pub fn encode_exr(lut: &Lut, half: bool) -> Result<Vec<u8>> {
    use exr::prelude::*;
    const NAMES: [&str; 4] = ["R", "G", "B", "A"];
    let plane = |c: usize| -> Vec<f32> {
        (0..lut.width * lut.height)
            .map(|i| lut.data[i * lut.channels + c])
            .collect()
    };
    let channels: SmallVec<[AnyChannel<FlatSamples>; 4]> = (0..lut.channels)
        .map(|c| {
            let samples = if half {
                FlatSamples::F16(plane(c).into_iter().map(f16::from_f32).collect())
            } else {
                FlatSamples::F32(plane(c))
            };
            AnyChannel::new(NAMES[c], samples)
        })
        .collect();
    let layer = Layer::new(
        (lut.width, lut.height),
        LayerAttributes::named("brdfkit"),
        Encoding::SMALL_LOSSLESS,
        AnyChannels::sort(channels),
    );
    let mut cursor = std::io::Cursor::new(Vec::new());
    Image::from_layer(layer)
        .write()
        .to_buffered(&mut cursor)
        .map_err(|e| crate::error::Error::InvalidInput {
            what: "EXR encoder".to_string(),
            message: e.to_string(),
        })?;
    Ok(cursor.into_inner())
}

/// Encodes a table as PNG (`bits` 8 or 16). Values must lie in `[0, 1]`.
pub fn encode_png(lut: &Lut, bits: u8) -> Result<Vec<u8>> {
    let (lo, hi) = lut.range();
    // f32 rounding of a value meant to be exactly 0 or 1 is allowed.
    if !(lo >= -1e-6 && hi <= 1.0 + 1e-6) {
        return Err(Error::InvalidInput {
            what: "PNG texture".to_string(),
            message: format!(
                "values span [{lo}, {hi}], PNG holds [0, 1]; write .exr or use a log encoding"
            ),
        });
    }
    let colour = match lut.channels {
        1 => png::ColorType::Grayscale,
        2 => png::ColorType::GrayscaleAlpha,
        3 => png::ColorType::Rgb,
        _ => png::ColorType::Rgba,
    };
    let depth = match bits {
        8 => png::BitDepth::Eight,
        16 => png::BitDepth::Sixteen,
        b => {
            return Err(Error::InvalidInput {
                what: "--bits".to_string(),
                message: format!("got {b}, PNG takes 8 or 16"),
            })
        }
    };
    let mut raw = Vec::with_capacity(lut.data.len() * usize::from(bits / 8));
    for &v in &lut.data {
        let v = f64::from(v).clamp(0.0, 1.0);
        if bits == 8 {
            raw.push((v * 255.0).round() as u8);
        } else {
            raw.extend_from_slice(&((v * 65535.0).round() as u16).to_be_bytes());
        }
    }
    let mut out = Vec::new();
    {
        let err = |e: png::EncodingError| Error::InvalidInput {
            what: "PNG encoder".to_string(),
            message: e.to_string(),
        };
        let mut enc = png::Encoder::new(&mut out, lut.width as u32, lut.height as u32);
        enc.set_color(colour);
        enc.set_depth(depth);
        let mut w = enc.write_header().map_err(err)?;
        w.write_image_data(&raw).map_err(err)?;
        w.finish().map_err(err)?;
    }
    Ok(out)
}

/// The sidecar's path: `FILE.exr` → `FILE.exr.json`.
#[must_use]
pub fn manifest_path(texture: &Path) -> PathBuf {
    let mut s = texture.as_os_str().to_os_string();
    s.push(".json");
    PathBuf::from(s)
}

/// Writes a bake's texture in `format` and its manifest beside it (both atomically); returns
/// the manifest as written (with `file` and `format` filled in).
pub fn save(path: &Path, baked: &Baked, format: Format) -> Result<Manifest> {
    let bytes = match format {
        Format::ExrF32 => encode_exr(&baked.lut, false)?,
        Format::ExrF16 => encode_exr(&baked.lut, true)?,
        Format::Png8 => encode_png(&baked.lut, 8)?,
        Format::Png16 => encode_png(&baked.lut, 16)?,
    };
    let mut manifest = baked.manifest.clone();
    manifest.file = path
        .file_name()
        .map(|n| n.to_string_lossy().into_owned())
        .unwrap_or_default();
    manifest.format = format.name().to_string();
    write_bytes_atomic(path, &bytes)?;
    let json = serde_json::to_string_pretty(&manifest).map_err(|e| Error::InvalidInput {
        what: "manifest".to_string(),
        message: e.to_string(),
    })?;
    write_bytes_atomic(&manifest_path(path), json.as_bytes())?;
    Ok(manifest)
}

/// A grey height field in `[0, 1]`, row 0 the top of the image.
#[derive(Clone, Debug, PartialEq)]
pub struct HeightMap {
    pub width: usize,
    pub height: usize,
    pub data: Vec<f64>,
}

impl HeightMap {
    /// Height at `(x, y)`.
    #[inline]
    #[must_use]
    pub fn at(&self, x: usize, y: usize) -> f64 {
        self.data[y * self.width + x]
    }
}

/// Reads a height map from PNG: 8- or 16-bit grey, grey + alpha, RGB or RGBA (the mean of
/// R, G, B; alpha ignored), palette images expanded. Anything else is a one-line error.
pub fn read_height_png(path: &Path) -> Result<HeightMap> {
    let bytes = std::fs::read(path).map_err(|e| Error::io(path, e))?;
    decode_height_png(&bytes).map_err(|message| Error::Format {
        path: path.to_path_buf(),
        location: "image".to_string(),
        message,
    })
}

/// A decoded PNG: size, channel count and every sample scaled to `[0, 1]` (8- or 16-bit),
/// row 0 first; palette images are expanded.
pub(crate) struct PngSamples {
    pub width: usize,
    pub height: usize,
    pub channels: usize,
    pub samples: Vec<f64>,
}

/// Decodes PNG bytes into [`PngSamples`] (shared by height maps here and the scene's
/// textures); the error is the message only.
pub(crate) fn decode_png_samples(bytes: &[u8]) -> std::result::Result<PngSamples, String> {
    let mut decoder = png::Decoder::new(std::io::Cursor::new(bytes));
    decoder.set_transformations(png::Transformations::EXPAND);
    let mut reader = decoder
        .read_info()
        .map_err(|e| format!("not a PNG image ({e})"))?;
    let mut buf = vec![0; reader.output_buffer_size()];
    let info = reader
        .next_frame(&mut buf)
        .map_err(|e| format!("cannot decode PNG ({e})"))?;
    let (w, h) = (info.width as usize, info.height as usize);
    if w == 0 || h == 0 {
        return Err(format!("image is {w}×{h}, expected at least 1×1"));
    }
    let channels = match info.color_type {
        png::ColorType::Grayscale => 1,
        png::ColorType::GrayscaleAlpha => 2,
        png::ColorType::Rgb => 3,
        png::ColorType::Rgba => 4,
        png::ColorType::Indexed => return Err("palette PNG was not expanded".to_string()),
    };
    let n = w * h * channels;
    let samples = if info.bit_depth == png::BitDepth::Sixteen {
        buf[..2 * n]
            .chunks_exact(2)
            .map(|b| f64::from(u16::from_be_bytes([b[0], b[1]])) / 65535.0)
            .collect()
    } else {
        buf[..n].iter().map(|&b| f64::from(b) / 255.0).collect()
    };
    Ok(PngSamples {
        width: w,
        height: h,
        channels,
        samples,
    })
}

/// [`read_height_png`] on bytes; the error is the message only.
pub fn decode_height_png(bytes: &[u8]) -> std::result::Result<HeightMap, String> {
    let png = decode_png_samples(bytes)?;
    let (channels, s) = (png.channels, &png.samples);
    // Grey images use their one channel; colour images the mean of R, G, B.
    let used = if channels >= 3 { 3 } else { 1 };
    let data = (0..png.width * png.height)
        .map(|p| (0..used).map(|c| s[p * channels + c]).sum::<f64>() / used as f64)
        .collect();
    Ok(HeightMap {
        width: png.width,
        height: png.height,
        data,
    })
}

#[cfg(test)]
mod tests {
    use super::*;

    fn ramp(w: usize, h: usize, c: usize) -> Lut {
        let mut lut = Lut::new(w, h, c).unwrap();
        for (i, v) in lut.data.iter_mut().enumerate() {
            *v = i as f32 / (w * h * c) as f32;
        }
        lut
    }

    #[test]
    fn exr_round_trips_f32_and_f16() {
        use exr::prelude::*;
        let lut = ramp(5, 3, 2);
        for half in [false, true] {
            let bytes = encode_exr(&lut, half).unwrap();
            let image = read()
                .no_deep_data()
                .largest_resolution_level()
                .all_channels()
                .all_layers()
                .all_attributes()
                .from_buffered(std::io::Cursor::new(bytes))
                .unwrap();
            let layer = &image.layer_data[0];
            assert_eq!(layer.size, Vec2(5, 3));
            let names: Vec<String> = layer
                .channel_data
                .list
                .iter()
                .map(|c| c.name.to_string())
                .collect();
            assert_eq!(names, ["G", "R"]);
            let g = &layer.channel_data.list[0].sample_data;
            for i in 0..15 {
                let want = lut.data[i * 2 + 1];
                let got = g.value_by_flat_index(i).to_f32();
                let tol = if half { 1e-3 } else { 0.0 };
                assert!(
                    (got - want).abs() <= tol * want.max(1e-3),
                    "{got} vs {want}"
                );
            }
        }
    }

    #[test]
    fn png_round_trips_through_the_height_reader() {
        // A 16-bit grey PNG written by us reads back to within the quantization step.
        let lut = ramp(4, 3, 1);
        let bytes = encode_png(&lut, 16).unwrap();
        let h = decode_height_png(&bytes).unwrap();
        assert_eq!((h.width, h.height), (4, 3));
        for (a, b) in h.data.iter().zip(&lut.data) {
            assert!((a - f64::from(*b)).abs() < 1.0 / 65535.0);
        }
        let rgb = encode_png(&ramp(2, 2, 3), 8).unwrap();
        assert_eq!(decode_height_png(&rgb).unwrap().data.len(), 4);
    }

    #[test]
    fn png_refuses_values_outside_unit_range() {
        let mut lut = ramp(2, 2, 1);
        lut.data[0] = 1.5;
        let err = encode_png(&lut, 8).unwrap_err().to_string();
        assert!(err.contains("PNG holds [0, 1]"), "{err}");
    }

    #[test]
    fn not_an_image_is_a_one_line_error() {
        let err = decode_height_png(b"hello, world").unwrap_err();
        assert!(
            err.starts_with("not a PNG image") && !err.contains('\n'),
            "{err}"
        );
    }

    #[test]
    fn atomic_write_replaces_and_leaves_no_temporary() {
        let dir = tempfile::tempdir().unwrap();
        let p = dir.path().join("a.bin");
        write_bytes_atomic(&p, b"one").unwrap();
        write_bytes_atomic(&p, b"two").unwrap();
        assert_eq!(std::fs::read(&p).unwrap(), b"two");
        assert_eq!(std::fs::read_dir(dir.path()).unwrap().count(), 1);
        assert!(write_bytes_atomic(&dir.path().join("no/such/dir/x"), b"x").is_err());
    }
}
