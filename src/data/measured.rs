//! A measured file as a [`Brdf`]: the one function that opens the formats that define `f_r`
//! at any direction pair ([`open_measured`]), shared by `brdfkit eval --data` and scene
//! materials.
//!
//! | format | evaluator |
//! |---|---|
//! | MERL `.binary` | [`MerlBrdf`] with the lookup of [`MeasuredOptions::lookup`] |
//! | RGL `.bsdf` | [`RglBsdf`] (the published interpolant) |
//! | Cornell `.brdf` | [`CornellBrdf`] (pbrt-v2's scattered-data interpolant) under [`MeasuredOptions::illuminant`] |
//! | NBRDF weights | [`NbrdfBrdf`] of [`MeasuredOptions::material`] (required) |
//!
//! CSV/JSON sample lists and n,k tables are refused: they are not functions of `(wi, wo)`.
//!
//! **The default lookup is [`Lookup::Nearest`]**, the nearest-lower bin every reference MERL
//! reader uses; [`Lookup::Interpolated`] is trilinear between bin centres. Callers choose it
//! explicitly: `brdfkit eval --data` uses the nearest bin unless asked to interpolate, scene
//! materials interpolate (a rendered gradient shows the bins otherwise).

use super::cornell::CornellBrdf;
use super::echo;
use super::format::{detect, Format};
use super::merl::{MerlBrdf, MerlTable};
use super::nbrdf::{NbrdfBrdf, NbrdfFile};
use super::rgl::RglBsdf;
use crate::error::{Error, Result};
use crate::model::Brdf;
use crate::spectral::Illuminant;
use std::path::Path;

/// How a MERL table is looked up (the same type as [`super::merl::MerlLookup`]).
pub use super::merl::MerlLookup as Lookup;

/// How [`open_measured`] reads a file. `Default` detects the format, names no material,
/// looks MERL tables up at the nearest bin and converts Cornell spectra under D65.
#[derive(Clone, Debug, Default, PartialEq)]
pub struct MeasuredOptions {
    /// Skip detection and read as this format.
    pub format: Option<Format>,
    /// The material of an NBRDF weights file (required for those, ignored otherwise).
    pub material: Option<String>,
    /// The MERL lookup (ignored for the other formats); default [`Lookup::Nearest`].
    pub lookup: Lookup,
    /// The illuminant of the Cornell spectral → sRGB conversion (default D65).
    pub illuminant: Illuminant,
}

/// The formats [`open_measured`] evaluates, in the words of its refusal.
pub const EVALUATED_FORMATS: &str = "rgl, merl, cornell or nbrdf";

/// Opens a measured file as a [`Brdf`] (see the module docs). An NBRDF file without
/// `material` is an argument error on `material` that lists the file's materials; a sample
/// list or an n,k table is a data error naming the file. An option that applies to another
/// format only (`material` to NBRDF files, an interpolated `lookup` to MERL tables) is an
/// argument error on that option, not silently ignored.
pub fn open_measured(path: &Path, opts: &MeasuredOptions) -> Result<Box<dyn Brdf>> {
    let format = match opts.format {
        Some(f) => f,
        None => detect(path)?,
    };
    if opts.material.is_some() && format != Format::Nbrdf {
        return Err(Error::argument(
            "material",
            format!(
                "{}: applies to NBRDF weights files, this is a {} file",
                path.display(),
                format.name()
            ),
        ));
    }
    if opts.lookup == Lookup::Interpolated && format != Format::Merl {
        return Err(Error::argument(
            "lookup",
            format!(
                "{}: interpolated lookup applies to MERL tables, this is a {} file",
                path.display(),
                format.name()
            ),
        ));
    }
    let brdf: Box<dyn Brdf> = match format {
        Format::Merl => Box::new(MerlBrdf::new(MerlTable::read(path)?, opts.lookup)),
        Format::Rgl => Box::new(RglBsdf::open(path)?),
        Format::Cornell => Box::new(CornellBrdf::open(path, opts.illuminant)?),
        Format::Nbrdf => {
            let file = NbrdfFile::read(path)?;
            Box::new(NbrdfBrdf::new(file.require(opts.material.as_deref())?))
        }
        other @ (Format::Csv | Format::Json | Format::Nk) => {
            let what = if other == Format::Nk {
                "a refractive index table"
            } else {
                "a list of samples"
            };
            return Err(Error::format(
                path,
                "format",
                format!(
                    "a {} file is {what}, not a function of (wi, wo); measured sources are {EVALUATED_FORMATS}",
                    echo(other.name())
                ),
            ));
        }
    };
    Ok(brdf)
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::data::merl::{bin_centre, bin_centre_directions, N};
    use crate::error::ErrorKind;
    use glam::DVec3;

    /// A MERL table whose values vary smoothly, written to a temporary file.
    fn merl_file(dir: &Path) -> std::path::PathBuf {
        let t = MerlTable::from_fn(|a, b, c, _, _| {
            let v = 0.1 + 0.01 * a as f64 + 0.002 * b as f64 + 0.0001 * c as f64;
            crate::Rgb::splat(v)
        });
        let p = dir.join("t.binary");
        t.write(&p).unwrap();
        p
    }

    #[test]
    fn the_lookup_option_chooses_nearest_or_interpolated() {
        let dir = tempfile::tempdir().unwrap();
        let p = merl_file(dir.path());
        let near = open_measured(&p, &MeasuredOptions::default()).unwrap();
        let interp = open_measured(
            &p,
            &MeasuredOptions {
                lookup: Lookup::Interpolated,
                ..MeasuredOptions::default()
            },
        )
        .unwrap();
        assert_eq!(near.info().variant, None);
        assert_eq!(interp.info().variant, Some("interpolated"));
        // A quarter of a bin off a centre: nearest returns the bin value, the interpolant
        // moves toward the neighbour.
        let (th, td, pd) = bin_centre(30, 40, 50);
        let (_, td1, _) = bin_centre(30, 41, 50);
        let (wi, wo) = crate::geometry::from_half_diff(crate::geometry::HalfDiff {
            theta_h: th,
            phi_h: 0.0,
            theta_d: td + 0.25 * (td1 - td),
            phi_d: pd,
        });
        let table = MerlTable::read(&p).unwrap();
        let at_centre = table
            .bin_value(crate::data::merl::flat_index(30, 40, 50))
            .unwrap();
        assert_eq!(near.eval(wi, wo), at_centre);
        let f = interp.eval(wi, wo);
        assert!((f.x - (at_centre.x + 0.25 * 0.002)).abs() < 1e-9, "{f}");
        // Both agree at a bin centre.
        let (wi, wo) = bin_centre_directions(30, 40, 50);
        assert!(
            (near.eval(wi, wo) - interp.eval(wi, wo))
                .abs()
                .max_element()
                < 1e-12
        );
        assert_eq!(N, 1_458_000);
    }

    #[test]
    fn sample_lists_and_missing_materials_are_refused_with_their_kind() {
        let dir = tempfile::tempdir().unwrap();
        let csv = dir.path().join("s.csv");
        std::fs::write(
            &csv,
            "# brdfkit samples v1 units=deg\ntheta_i,phi_i,theta_o,phi_o,r,g,b\n10,0,10,180,1,1,1\n",
        )
        .unwrap();
        let e = open_measured(&csv, &MeasuredOptions::default())
            .err()
            .expect("refused");
        assert_eq!(e.kind(), ErrorKind::Data);
        let m = e.to_string();
        assert!(m.contains("s.csv") && m.contains("list of samples"), "{m}");
        assert!(m.contains(EVALUATED_FORMATS), "{m}");

        let row = |n: usize| format!("[{}]", vec!["0.01"; n].join(","));
        let mat = |r: usize, c: usize| format!("[{}]", vec![row(c); r].join(","));
        let body = format!(
            r#"{{"w1": {}, "b1": {}, "w2": {}, "b2": {}, "w3": {}, "b3": {}}}"#,
            mat(6, 21),
            row(21),
            mat(21, 21),
            row(21),
            mat(21, 3),
            row(3)
        );
        let json = dir.path().join("w.json");
        std::fs::write(&json, format!(r#"{{"a": {body}, "b": {body}}}"#)).unwrap();
        let e = open_measured(&json, &MeasuredOptions::default())
            .err()
            .expect("refused");
        assert_eq!(e.kind(), ErrorKind::Argument);
        assert!(matches!(&e, Error::InvalidArgument { param, .. } if param == "material"));
        assert!(
            e.to_string().contains("2 materials; name one (a, b)"),
            "{e}"
        );
        let b = open_measured(
            &json,
            &MeasuredOptions {
                material: Some("b".into()),
                ..MeasuredOptions::default()
            },
        )
        .unwrap();
        assert_eq!(b.info().name, "nbrdf");
        let v = b.eval(DVec3::Z, DVec3::Z);
        assert!(v.is_finite() && v.min_element() > 0.0, "{v}");
    }

    #[test]
    fn an_option_of_another_format_is_refused_by_name() {
        let dir = tempfile::tempdir().unwrap();
        let p = merl_file(dir.path());
        let with_material = MeasuredOptions {
            material: Some("gold".into()),
            ..MeasuredOptions::default()
        };
        let e = open_measured(&p, &with_material).err().unwrap();
        assert_eq!(e.kind(), ErrorKind::Argument);
        assert!(
            e.to_string().starts_with("material: ") && e.to_string().contains("merl"),
            "{e}"
        );
        let csv = dir.path().join("s.csv");
        std::fs::write(&csv, "# brdfkit samples v1 units=deg\ntheta_i,phi_i,theta_o,phi_o,r,g,b\n10,0,20,180,0.1,0.1,0.1\n").unwrap();
        let interpolated = MeasuredOptions {
            format: Some(Format::Merl),
            lookup: Lookup::Interpolated,
            ..MeasuredOptions::default()
        };
        // The MERL table takes the option...
        assert!(open_measured(&p, &interpolated).is_ok());
        // ...another format is refused on it.
        let e = open_measured(
            &csv,
            &MeasuredOptions {
                format: None,
                ..interpolated
            },
        )
        .err()
        .unwrap();
        assert_eq!(e.kind(), ErrorKind::Argument);
        assert!(e.to_string().starts_with("lookup: "), "{e}");
    }
}
