//! Integration tests of the measured-data formats (MERL, NBRDF, CSV/JSON samples), the
//! synthetic patterns and the `info` / `convert` / `synth` commands.
//!
//! Measured data are read from `$BRDFKIT_SHARED_DATA` (tests/common: skipped without them,
//! failed when `CI=true` or `BRDFKIT_REQUIRE_DATA=1`).

mod common;

#[path = "../src/cli/convert.rs"]
mod convert;
#[path = "../src/cli/info.rs"]
mod info;
#[path = "../src/cli/synth.rs"]
mod synth_cli;

use brdfkit::data::convert::{convert as convert_file, ConvertOptions};
use brdfkit::data::format::{self, detect, read_samples, Format, ReadOptions};
use brdfkit::data::merl::{
    self, bin_centre_directions, bin_of_directions, split_index, MerlBrdf, MerlLookup, MerlTable,
    N, SCALE,
};
use brdfkit::data::nbrdf::{NbrdfBrdf, NbrdfFile, NbrdfMaterial};
use brdfkit::data::samples_file::{read_csv, read_json, write_csv, write_json, Units};
use brdfkit::data::synth::{synthesize, Pattern, SynthOptions};
use brdfkit::geometry::{spherical_direction, to_half_diff, SplitMix64};
use brdfkit::{registry, Brdf, Rgb};
use glam::DVec3;
use std::path::{Path, PathBuf};
use std::sync::OnceLock;

/// The measured-data folder; each test that reads it first calls `common::shared_data` with
/// the files it needs (skipped, or failed when the data are required, without them).
fn shared_data() -> PathBuf {
    common::shared_data(&[]).expect("BRDFKIT_SHARED_DATA")
}

fn nbrdf_path() -> PathBuf {
    shared_data().join("nbrdf/merl_nbrdf_weights.json")
}

fn nbrdf() -> &'static NbrdfFile {
    static FILE: OnceLock<NbrdfFile> = OnceLock::new();
    FILE.get_or_init(|| NbrdfFile::read(&nbrdf_path()).expect("NBRDF weights"))
}

fn lambert(kd: &str) -> Box<dyn Brdf> {
    let kv = registry::parse_kv(&[format!("kd={kd}")]).unwrap();
    registry::build("lambert", None, &kv).unwrap()
}

fn deg(x: f64) -> f64 {
    x.to_radians()
}

fn rel(a: f64, b: f64) -> f64 {
    (a - b).abs() / b.abs().max(1e-300)
}

fn files_in(dir: &Path) -> Vec<String> {
    let mut v: Vec<String> = std::fs::read_dir(dir)
        .unwrap()
        .map(|e| e.unwrap().file_name().to_string_lossy().into_owned())
        .collect();
    v.sort();
    v
}

// ---------------------------------------------------- docs/data-formats.md §2

#[test]
fn half_diff_vectors_of_data_md_2() {
    // (wi, wo) in (θ°, φ°) → θh, φh, θd, φd (degrees).
    let rows = [
        (
            (30.0, 0.0),
            (60.0, 160.0),
            [17.530726, 136.652635, 44.251808, -150.538644],
        ),
        (
            (45.0, 20.0),
            (10.0, 250.0),
            [19.831106, 7.407798, 25.935367, 20.638667],
        ),
        (
            (70.0, -30.0),
            (50.0, 100.0),
            [36.841924, 22.684645, 52.027759, -71.448737],
        ),
    ];
    for ((ti, pi), (to, po), want) in rows {
        let wi = spherical_direction(deg(ti), deg(pi));
        let wo = spherical_direction(deg(to), deg(po));
        let hd = to_half_diff(wi, wo).unwrap();
        let got = [hd.theta_h, hd.phi_h, hd.theta_d, hd.phi_d].map(f64::to_degrees);
        for (g, w) in got.iter().zip(want) {
            assert!((g - w).abs() < 1e-5, "{got:?} vs {want:?}");
        }
    }
    // Swapping wi and wo in row 1 gives φd = 29.461356°.
    let wi = spherical_direction(deg(30.0), 0.0);
    let wo = spherical_direction(deg(60.0), deg(160.0));
    let hd = to_half_diff(wo, wi).unwrap();
    assert!((hd.phi_d.to_degrees() - 29.461356).abs() < 1e-5);
}

// ---------------------------------------------------------------- MERL

#[test]
fn every_valid_bin_centre_reindexes_to_its_bin() {
    let mut above = 0;
    for i in 0..N {
        let (a, b, c) = split_index(i);
        let (wi, wo) = bin_centre_directions(a, b, c);
        if wi.z > 0.0 && wo.z > 0.0 {
            above += 1;
            assert_eq!(bin_of_directions(wi, wo), Some(i), "bin ({a}, {b}, {c})");
        }
    }
    assert_eq!(above, 1_096_216);
    assert_eq!(MerlTable::below_horizon_count(), N - above);
}

#[test]
fn merl_write_read_is_bit_exact_and_lookups_agree() {
    let dir = tempfile::tempdir().unwrap();
    let m = lambert("0.2,0.5,0.8");
    let table = MerlTable::from_brdf(m.as_ref());
    let path = dir.path().join("lambert.binary");
    table.write(&path).unwrap();
    assert_eq!(
        std::fs::metadata(&path).unwrap().len(),
        merl::FILE_BYTES as u64
    );
    let back = MerlTable::read(&path).unwrap();
    assert!(back
        .raw()
        .iter()
        .zip(table.raw())
        .all(|(a, b)| a.to_bits() == b.to_bits()));
    assert_eq!(std::fs::read(&path).unwrap(), table.to_bytes());
    assert_eq!(files_in(dir.path()), vec!["lambert.binary"]);
    // Stored values are f_r / scale; below-horizon bins are −1.
    let (wi, wo) = bin_centre_directions(9, 30, 90);
    let i = bin_of_directions(wi, wo).unwrap();
    assert_eq!(back.raw_value(0, i), 0.2 / std::f64::consts::PI / SCALE[0]);
    let below = merl::flat_index(73, 80, 20);
    assert_eq!([0, 1, 2].map(|c| back.raw_value(c, below)), [-1.0; 3]);
    // As a Brdf: nearest and interpolated both reproduce a constant model.
    let want = Rgb::new(0.2, 0.5, 0.8) / std::f64::consts::PI;
    let mut rng = SplitMix64::new(5);
    for lookup in [MerlLookup::Nearest, MerlLookup::Interpolated] {
        let b = MerlBrdf::new(back.clone(), lookup);
        assert_eq!(b.info().name, "merl");
        assert!(!b.info().claims.reciprocal && !b.info().claims.energy_conserving);
        let mut edge = 0;
        for _ in 0..2000 {
            let (wi, wo) = (rng.next_hemisphere(), rng.next_hemisphere());
            // A pair above the horizon can fall in a bin whose centre is below it (marked
            // invalid, as in real MERL files): nearest gives 0 there.
            if back.bin_value(bin_of_directions(wi, wo).unwrap()).is_none() {
                edge += 1;
                continue;
            }
            let v = b.eval(wi, wo);
            assert!(
                (v - want).abs().max_element() < 1e-12,
                "{lookup:?} {wi} {wo}: {v}"
            );
        }
        assert!(edge < 200, "{edge} pairs in edge bins");
        assert_eq!(b.eval(DVec3::new(0.0, 0.6, -0.8), DVec3::Z), Rgb::ZERO);
    }
}

#[test]
fn merl_interpolation_tracks_a_smooth_model_better_than_nearest() {
    let Some(_) = common::shared_data(&["nbrdf/merl_nbrdf_weights.json"]) else {
        return;
    };
    // NBRDF gold as a smooth reference: bin-centre table, then look up off-centre.
    let mat = nbrdf().material("gold-metallic-paint").unwrap();
    let table = mat.to_merl_table();
    let (near, interp) = (
        MerlBrdf::new(table.clone(), MerlLookup::Nearest),
        MerlBrdf::new(table, MerlLookup::Interpolated),
    );
    // Query (θh, θd, φd) with φd in [0, π): the network is not π-periodic in φd, so the
    // folded half would compare the table with the other half of the fit.
    let mut rng = SplitMix64::new(11);
    let (mut en, mut ei, mut n) = (0.0, 0.0, 0);
    while n < 3000 {
        let hd = brdfkit::geometry::HalfDiff {
            theta_h: rng.next_f64() * deg(60.0),
            phi_h: rng.next_f64() * std::f64::consts::TAU,
            theta_d: rng.next_f64() * deg(60.0),
            phi_d: rng.next_f64() * std::f64::consts::PI,
        };
        let (wi, wo) = brdfkit::geometry::from_half_diff(hd);
        if wi.z < 0.2 || wo.z < 0.2 {
            continue;
        }
        let t = mat.eval_angles(hd.theta_h, hd.theta_d, hd.phi_d).y;
        en += (near.eval(wi, wo).y - t).abs() / t.max(1e-3);
        ei += (interp.eval(wi, wo).y - t).abs() / t.max(1e-3);
        n += 1;
    }
    let (en, ei) = (en / n as f64, ei / n as f64);
    eprintln!("mean relative error: nearest {en:.4}, interpolated {ei:.4}");
    assert!(ei < 0.5 * en, "nearest {en}, interpolated {ei}");
}

fn write_bytes(dir: &Path, name: &str, bytes: &[u8]) -> PathBuf {
    let p = dir.join(name);
    std::fs::write(&p, bytes).unwrap();
    p
}

#[test]
fn merl_bad_input_is_reported_with_offset() {
    let dir = tempfile::tempdir().unwrap();
    let good = MerlTable::from_brdf(lambert("0.5").as_ref()).to_bytes();
    // Truncated in the middle of the blue channel.
    let p = write_bytes(dir.path(), "cut.binary", &good[..good.len() - 1000]);
    let e = MerlTable::read(&p).unwrap_err().to_string();
    assert!(
        e.contains("cut.binary") && e.contains("truncated") && e.contains("byte 34991012"),
        "{e}"
    );
    // Too long.
    let mut long = good.clone();
    long.extend_from_slice(&[0; 8]);
    let p = write_bytes(dir.path(), "long.binary", &long);
    let e = MerlTable::read(&p).unwrap_err().to_string();
    assert!(e.contains("too long"), "{e}");
    // Wrong dimensions.
    let mut dims = good.clone();
    dims[8..12].copy_from_slice(&90i32.to_le_bytes());
    let p = write_bytes(dir.path(), "dims.binary", &dims);
    let e = MerlTable::read(&p).unwrap_err().to_string();
    assert!(
        e.contains("(90, 90, 90)") && e.contains("expected exactly (90, 90, 180)"),
        "{e}"
    );
    // NaN at green bin 7.
    let mut nan = good.clone();
    let off = merl::byte_offset(1, 7);
    nan[off..off + 8].copy_from_slice(&f64::NAN.to_le_bytes());
    let p = write_bytes(dir.path(), "nan.binary", &nan);
    let e = MerlTable::read(&p).unwrap_err().to_string();
    assert!(
        e.contains(&format!("byte {off}")) && e.contains("channel g, bin 7"),
        "{e}"
    );
    // Wrong magic / empty, through the dispatcher.
    let p = write_bytes(dir.path(), "text.binary", b"hello world, not a table");
    let e = format::info(&p).unwrap_err().to_string();
    assert!(
        e.contains("text.binary") && e.contains("expected exactly (90, 90, 180)"),
        "{e}"
    );
    let p = write_bytes(dir.path(), "empty.binary", b"");
    let e = format::info(&p).unwrap_err().to_string();
    assert!(e.contains("empty.binary") && e.contains("too short"), "{e}");
    let p = write_bytes(dir.path(), "mystery.xyz", b"\x00\x01\x02");
    let e = format::info(&p).unwrap_err().to_string();
    assert!(
        e.contains("mystery.xyz") && e.contains("unrecognised"),
        "{e}"
    );
}

// ---------------------------------------------------------------- NBRDF

#[test]
fn nbrdf_file_has_100_materials() {
    let Some(_) = common::shared_data(&["nbrdf/merl_nbrdf_weights.json"]) else {
        return;
    };
    let f = nbrdf();
    let names = f.names();
    assert_eq!(names.len(), 100);
    assert_eq!(names[0], "alum-bronze");
    assert_eq!(*names.last().unwrap(), "yellow-plastic");
    assert!(names.contains(&"gold-metallic-paint") && names.contains(&"chrome"));
    let fi = format::info(&nbrdf_path()).unwrap();
    assert_eq!((fi.format.as_str(), fi.samples), ("nbrdf", 100));
    assert_eq!(detect(&nbrdf_path()).unwrap(), Format::Nbrdf);
}

#[test]
fn nbrdf_test_vectors_of_data_md_5() {
    let Some(_) = common::shared_data(&["nbrdf/merl_nbrdf_weights.json"]) else {
        return;
    };
    // material, (θh, θd, φd)°, output, output at φd + 180°.
    let rows = [
        (
            "gold-metallic-paint",
            [0.0, 30.0, 90.0],
            [0.552064, 0.392287, 0.116505],
            [0.549726, 0.390732, 0.115269],
        ),
        (
            "gold-metallic-paint",
            [20.0, 10.0, 45.0],
            [0.036695, 0.026247, 0.010208],
            [0.035894, 0.024907, 0.009543],
        ),
        (
            "chrome",
            [0.0, 30.0, 90.0],
            [619.276698, 678.630389, 676.732311],
            [569.117723, 600.249729, 593.174269],
        ),
        (
            "chrome",
            [0.5, 30.0, 90.0],
            [30.356398, 24.190382, 22.267152],
            [30.187539, 23.421177, 21.449485],
        ),
    ];
    for (name, [h, d, p], want, want_flip) in rows {
        let m = nbrdf().material(name).unwrap();
        for (phi, w) in [(p, want), (p + 180.0, want_flip)] {
            let got = m.eval_angles(deg(h), deg(d), deg(phi));
            for c in 0..3 {
                // The table prints 6 decimals: 1e-5 relative, or half a unit in the last place.
                assert!(
                    rel(got[c], w[c]) < 1e-5 || (got[c] - w[c]).abs() <= 5e-7,
                    "{name} ({h}, {d}, {phi}): {got} vs {w:?}"
                );
            }
        }
    }
    // The input vector of row 2.
    let x = NbrdfMaterial::input(deg(20.0), deg(10.0), deg(45.0));
    let want = [0.342020, 0.0, 0.939693, 0.122788, 0.122788, 0.984808];
    assert!(
        x.iter().zip(want).all(|(a, b)| (a - b).abs() < 1e-6),
        "{x:?}"
    );
    // Through the Brdf interface: d is built from wi (the light).
    let m = nbrdf().material("gold-metallic-paint").unwrap();
    let b = NbrdfBrdf::new(m.clone());
    let (wi, wo) = brdfkit::geometry::from_half_diff(brdfkit::geometry::HalfDiff {
        theta_h: deg(20.0),
        phi_h: deg(33.0),
        theta_d: deg(10.0),
        phi_d: deg(45.0),
    });
    let v = b.eval(wi, wo);
    assert!(
        rel(v.x, 0.036695) < 2e-5 && rel(v.z, 0.010208) < 5e-5,
        "{v}"
    );
    assert_eq!(b.info().name, "nbrdf");
}

#[test]
fn nbrdf_merl_table_matches_the_network_and_round_trips() {
    let Some(_) = common::shared_data(&["nbrdf/merl_nbrdf_weights.json"]) else {
        return;
    };
    let dir = tempfile::tempdir().unwrap();
    let m = nbrdf().material("gold-metallic-paint").unwrap();
    let table = m.to_merl_table();
    let mut rng = SplitMix64::new(3);
    let mut checked = 0;
    while checked < 2000 {
        let i = (rng.next_u64() % N as u64) as usize;
        let (a, b, c) = split_index(i);
        let (wi, wo) = bin_centre_directions(a, b, c);
        match table.bin_value(i) {
            Some(v) => {
                let want = m.eval(wi, wo);
                assert!(
                    (v - want).abs().max_element() <= 1e-9 * want.max_element().max(1.0),
                    "{v} {want}"
                );
                checked += 1;
            }
            None => assert!(wi.z <= 0.0 || wo.z <= 0.0),
        }
    }
    let path = dir.path().join("gold.binary");
    table.write(&path).unwrap();
    let back = MerlTable::read(&path).unwrap();
    assert!(back
        .raw()
        .iter()
        .zip(table.raw())
        .all(|(a, b)| a.to_bits() == b.to_bits()));
}

#[test]
fn nbrdf_bad_input_names_material_and_field() {
    let Some(_) = common::shared_data(&["nbrdf/merl_nbrdf_weights.json"]) else {
        return;
    };
    let dir = tempfile::tempdir().unwrap();
    let text = std::fs::read_to_string(nbrdf_path()).unwrap();
    // Drop one value from chrome's b3 (the last field of each material).
    let start = text.find("\"chrome\"").unwrap();
    let b3 = start + text[start..].find("\"b3\": [").unwrap() + "\"b3\": [".len();
    let comma = b3 + text[b3..].find(',').unwrap();
    let broken = format!("{}{}", &text[..b3], &text[comma + 1..]);
    let p = write_bytes(dir.path(), "w.json", broken.as_bytes());
    let e = NbrdfFile::read(&p).unwrap_err().to_string();
    assert!(
        e.contains("w.json") && e.contains("material 'chrome'") && e.contains("b3"),
        "{e}"
    );
    let p = write_bytes(dir.path(), "cut.json", &text.as_bytes()[..5000]);
    let e = NbrdfFile::read(&p).unwrap_err().to_string();
    assert!(e.contains("cut.json") && e.contains("line"), "{e}");
    let e = read_samples(&nbrdf_path(), &ReadOptions::default())
        .unwrap_err()
        .to_string();
    assert!(
        e.contains("material") && !e.contains("--") && e.contains("alum-bronze"),
        "{e}"
    );
    let e = nbrdf().material("gold").unwrap_err().to_string();
    assert!(e.contains("no material 'gold'"), "{e}");
}

// ---------------------------------------------------------------- CSV / JSON

#[test]
fn csv_and_json_round_trip_in_both_units() {
    let dir = tempfile::tempdir().unwrap();
    let mut set = synthesize(
        lambert("0.3,0.6,0.9").as_ref(),
        &SynthOptions {
            pattern: Pattern::Uniform,
            count: Some(300),
            noise: 0.05,
            seed: 9,
            ..SynthOptions::default()
        },
    )
    .unwrap();
    set.weights = Some((0..300).map(|i| 1.0 + i as f64).collect());
    for units in [Units::Degrees, Units::Radians] {
        let csv = dir.path().join(format!("s-{}.csv", units.name()));
        let json = dir.path().join(format!("s-{}.json", units.name()));
        write_csv(&csv, &set, units).unwrap();
        write_json(&json, &set, units).unwrap();
        assert_eq!(
            read_csv(&csv).unwrap().values,
            set.values,
            "CSV keeps every bit"
        );
        for back in [read_csv(&csv).unwrap(), read_json(&json).unwrap()] {
            assert_eq!(back.len(), 300);
            // CSV is exact; serde_json's default float parser may be 1 ulp off.
            for (a, b) in back.values.iter().zip(&set.values) {
                assert!(((*a - *b).abs() / *b).max_element() <= 3e-16, "{a} vs {b}");
            }
            assert_eq!(back.weights, set.weights);
            assert_eq!(back.provenance.notes, set.provenance.notes);
            for (a, b) in back.pairs.iter().zip(&set.pairs) {
                assert!((a[0] - b[0]).length() < 1e-13 && (a[1] - b[1]).length() < 1e-13);
            }
        }
        assert_eq!(detect(&csv).unwrap(), Format::Csv);
        assert_eq!(detect(&json).unwrap(), Format::Json);
    }
}

#[test]
fn sample_file_bad_input() {
    let dir = tempfile::tempdir().unwrap();
    let head = "# brdfkit samples v1 units=deg\ntheta_i,phi_i,theta_o,phi_o,r,g,b\n";
    let cases: [(&str, String, &str); 6] = [
        ("empty.csv", String::new(), "line 1: empty file"),
        ("nosamples.csv", head.to_string(), "no samples"),
        ("nan.csv", format!("{head}10,0,10,180,0.1,0.1,0.1\n10,0,10,180,0.1,NaN,0.1\n"), "line 4: g = NaN"),
        ("neg.csv", format!("{head}10,0,10,180,-1e101,0.1,0.1\n"), "line 3: r = -1e101"),
        ("field.json", r#"{"format": "brdfkit-samples", "version": 1, "units": "deg", "extra": 1, "samples": []}"#.into(), "unknown field `extra`"),
        ("inf.json", r#"{"format": "brdfkit-samples", "version": 1, "units": "rad", "samples": [{"theta_i": 0.1, "phi_i": 0, "theta_o": 0.2, "phi_o": 1e999, "value": [1, 1, 1]}]}"#.into(), "line 1"),
    ];
    for (name, text, msg) in cases {
        let p = write_bytes(dir.path(), name, text.as_bytes());
        let e = read_samples(&p, &ReadOptions::default())
            .unwrap_err()
            .to_string();
        assert!(e.contains(name) && e.contains(msg), "{name}: {e}");
    }
}

// ---------------------------------------------------------------- synth and the CLI

#[test]
fn synth_then_info_round_trips() {
    let dir = tempfile::tempdir().unwrap();
    let out = dir.path().join("cornell.csv");
    synth_cli::run(&synth_cli::SynthArgs {
        model: "lambert".into(),
        variant: None,
        params: vec!["kd=0.5,0.4,0.3".into()],
        pattern: Some("cornell".into()),
        count: None,
        noise: 0.0,
        seed: 1,
        max_samples: brdfkit::data::DEFAULT_MAX_SAMPLES,
        output: out.clone(),
    })
    .unwrap();
    let fi = format::info(&out).unwrap();
    assert_eq!(
        (fi.format.as_str(), fi.samples, fi.invalid, fi.below_horizon),
        ("csv", 1439, 0, 0)
    );
    let [ti, to] = [fi.theta_i_deg.unwrap(), fi.theta_o_deg.unwrap()];
    assert!(
        (ti[0] - 10.0).abs() < 1e-9 && (ti[1] - 80.0).abs() < 1e-9,
        "{ti:?}"
    );
    assert!(
        to[0].abs() < 1e-9 && (to[1] - 79.047).abs() < 1e-3,
        "{to:?}"
    );
    let r = fi.value_range.unwrap();
    assert!(
        (r[0][0] - 0.5 / std::f64::consts::PI).abs() < 1e-12
            && (r[2][1] - 0.3 / std::f64::consts::PI).abs() < 1e-12
    );
    info::run(&info::InfoArgs {
        file: out.clone(),
        json: false,
    })
    .unwrap();
    let text = info::report(&info::InfoArgs {
        file: out.clone(),
        json: true,
    })
    .unwrap();
    let v: serde_json::Value = serde_json::from_str(&text).unwrap();
    assert_eq!(v["format"], "csv");
    assert_eq!(v["samples"], 1439);

    // .binary: the merl pattern fills every valid bin; reading it back gives the model.
    let bin = dir.path().join("l.binary");
    synth_cli::run(&synth_cli::SynthArgs {
        model: "lambert".into(),
        variant: None,
        params: vec!["kd=0.5,0.4,0.3".into()],
        pattern: None,
        count: None,
        noise: 0.0,
        seed: 1,
        max_samples: brdfkit::data::DEFAULT_MAX_SAMPLES,
        output: bin.clone(),
    })
    .unwrap();
    let fi = format::info(&bin).unwrap();
    assert_eq!((fi.format.as_str(), fi.samples), ("merl", N));
    assert_eq!(fi.invalid, N - 1_096_216);
    assert_eq!(fi.below_horizon, N - 1_096_216);
    let want = MerlTable::from_brdf(lambert("0.5,0.4,0.3").as_ref());
    assert_eq!(MerlTable::read(&bin).unwrap(), want);
    // A subset with noise: only `count` bins are valid.
    synth_cli::run(&synth_cli::SynthArgs {
        model: "lambert".into(),
        variant: None,
        params: vec![],
        pattern: Some("merl".into()),
        count: Some(5000),
        noise: 0.01,
        seed: 2,
        max_samples: brdfkit::data::DEFAULT_MAX_SAMPLES,
        output: bin.clone(),
    })
    .unwrap();
    assert_eq!(format::info(&bin).unwrap().invalid, N - 5000);
    // A non-MERL pattern cannot make a table.
    let e = synth_cli::run(&synth_cli::SynthArgs {
        model: "lambert".into(),
        variant: None,
        params: vec![],
        pattern: Some("uniform".into()),
        count: Some(10),
        noise: 0.0,
        seed: 1,
        max_samples: brdfkit::data::DEFAULT_MAX_SAMPLES,
        output: dir.path().join("u.binary"),
    })
    .unwrap_err()
    .to_string();
    assert!(e.contains("--pattern merl"), "{e}");
    assert!(!dir.path().join("u.binary").exists());
}

#[test]
fn convert_nbrdf_material_to_merl_and_samples() {
    let Some(_) = common::shared_data(&["nbrdf/merl_nbrdf_weights.json"]) else {
        return;
    };
    let dir = tempfile::tempdir().unwrap();
    let out = dir.path().join("gold.binary");
    convert::run(&convert::ConvertArgs {
        input: nbrdf_path(),
        output: out.clone(),
        to: None,
        material: Some("gold-metallic-paint".into()),
        illuminant: "D65".into(),
        max_samples: brdfkit::data::DEFAULT_MAX_SAMPLES,
        units: "deg".into(),
        gamut: "keep".into(),
        allow_drop: false,
        json: false,
    })
    .unwrap();
    let table = MerlTable::read(&out).unwrap();
    assert_eq!(
        table,
        nbrdf()
            .material("gold-metallic-paint")
            .unwrap()
            .to_merl_table()
    );
    // MERL → JSON → MERL (binned back at the bin centres) is exact up to angle round-off.
    let json = dir.path().join("gold.json");
    convert::run(&convert::ConvertArgs {
        input: out.clone(),
        output: json.clone(),
        to: None,
        material: None,
        illuminant: "D65".into(),
        max_samples: brdfkit::data::DEFAULT_MAX_SAMPLES,
        units: "rad".into(),
        gamut: "keep".into(),
        allow_drop: false,
        json: false,
    })
    .unwrap();
    assert_eq!(format::info(&json).unwrap().samples, 1_096_216);
    let back = dir.path().join("back.bin");
    convert::run(&convert::ConvertArgs {
        input: json,
        output: back.clone(),
        to: Some("merl".into()),
        material: None,
        illuminant: "D65".into(),
        max_samples: brdfkit::data::DEFAULT_MAX_SAMPLES,
        units: "deg".into(),
        gamut: "keep".into(),
        allow_drop: false,
        json: false,
    })
    .unwrap();
    // Values pass through f_r = raw·scale and back: equal to an ulp or two.
    let back = MerlTable::read(&back).unwrap();
    for (a, b) in back.raw().iter().zip(table.raw()) {
        assert!((a - b).abs() <= 1e-15 * b.abs(), "{a} vs {b}");
    }
    // The info report lists the materials.
    let text = info::report(&info::InfoArgs {
        file: nbrdf_path(),
        json: true,
    })
    .unwrap();
    let v: serde_json::Value = serde_json::from_str(&text).unwrap();
    assert_eq!(v["materials"].as_array().unwrap().len(), 100);
    assert_eq!(v["format"], "nbrdf");
    // Missing material: a clear error and no output file.
    let miss = dir.path().join("miss.binary");
    let e = convert::run(&convert::ConvertArgs {
        input: nbrdf_path(),
        output: miss.clone(),
        to: None,
        material: None,
        illuminant: "D65".into(),
        max_samples: brdfkit::data::DEFAULT_MAX_SAMPLES,
        units: "deg".into(),
        gamut: "keep".into(),
        allow_drop: false,
        json: false,
    })
    .unwrap_err()
    .to_string();
    assert!(e.contains("--material"), "{e}");
    assert!(!miss.exists());
}

#[test]
fn failed_conversion_leaves_no_partial_file() {
    let Some(_) = common::shared_data(&["nbrdf/merl_nbrdf_weights.json"]) else {
        return;
    };
    let dir = tempfile::tempdir().unwrap();
    // The destination is a non-empty folder: the final rename must fail (also as root).
    let out = dir.path().join("out.binary");
    std::fs::create_dir(&out).unwrap();
    std::fs::write(out.join("keep"), b"x").unwrap();
    let e = convert::run(&convert::ConvertArgs {
        input: nbrdf_path(),
        output: out.clone(),
        to: None,
        material: Some("chrome".into()),
        illuminant: "D65".into(),
        max_samples: brdfkit::data::DEFAULT_MAX_SAMPLES,
        units: "deg".into(),
        gamut: "keep".into(),
        allow_drop: false,
        json: false,
    })
    .unwrap_err()
    .to_string();
    assert!(e.contains("out.binary"), "{e}");
    assert_eq!(files_in(dir.path()), vec!["out.binary"]);
    assert_eq!(files_in(&out), vec!["keep"]);
    // Same for a CSV written by synth.
    let csv = dir.path().join("s.csv");
    std::fs::create_dir(&csv).unwrap();
    std::fs::write(csv.join("keep"), b"x").unwrap();
    assert!(synth_cli::run(&synth_cli::SynthArgs {
        model: "lambert".into(),
        variant: None,
        params: vec![],
        pattern: Some("uniform".into()),
        count: Some(100),
        noise: 0.0,
        seed: 1,
        max_samples: brdfkit::data::DEFAULT_MAX_SAMPLES,
        output: csv.clone(),
    })
    .is_err());
    assert_eq!(files_in(dir.path()), vec!["out.binary", "s.csv"]);
}

#[test]
fn info_reads_every_shared_file_and_measured_formats_read_as_samples() {
    let Some(_) = common::shared_data(&[
        "cornell/krylon_blue.brdf",
        "rgl/paper_white_rgb.bsdf",
        "spectral/Au_nk_Johnson.yml",
        "nbrdf/merl_nbrdf_weights.json",
    ]) else {
        return;
    };
    let mut seen = 0;
    for dir in ["cornell", "rgl", "nbrdf", "spectral"] {
        for entry in std::fs::read_dir(shared_data().join(dir)).unwrap() {
            let path = entry.unwrap().path();
            let ext = path.extension().and_then(|e| e.to_str()).unwrap_or("");
            if !["brdf", "bsdf", "json", "yml"].contains(&ext) {
                continue; // the CIE CSV tables are built into the crate, not a BRDF format
            }
            let i = format::info(&path).unwrap_or_else(|e| panic!("{}: {e}", path.display()));
            assert!(i.samples > 0, "{}", path.display());
            seen += 1;
        }
    }
    assert_eq!(seen, 4 + 5 + 1 + 5);
    let cornell = shared_data().join("cornell/krylon_blue.brdf");
    let set = read_samples(&cornell, &ReadOptions::default()).unwrap();
    assert_eq!(set.len(), 1439);
    assert!(set
        .provenance
        .colour
        .as_deref()
        .unwrap_or("")
        .contains("D65"));
    let rgl = shared_data().join("rgl/paper_white_rgb.bsdf");
    assert_eq!(detect(&rgl).unwrap(), Format::Rgl);
    let set = read_samples(&rgl, &ReadOptions::default()).unwrap();
    assert!(set.len() > 1000 && set.values.iter().all(|v| v.is_finite()));
    let nk = shared_data().join("spectral/Au_nk_Johnson.yml");
    let e = read_samples(&nk, &ReadOptions::default())
        .unwrap_err()
        .to_string();
    assert!(e.contains("refractive index"), "{e}");
}

#[test]
fn cornell_pattern_is_the_files_layout() {
    let Some(_) = common::shared_data(&["cornell"]) else {
        return;
    };
    // Parse the direction columns of every Cornell file (comments, numWls, wavelengths,
    // then records of 4 + numWls numbers) and compare with the synthetic layout as sets.
    let want = brdfkit::data::synth::cornell_pairs();
    for name in ["acryl_blue", "cayman", "krylon_blue", "mystique"] {
        let text =
            std::fs::read_to_string(shared_data().join(format!("cornell/{name}.brdf"))).unwrap();
        let nums: Vec<f64> = text
            .lines()
            .flat_map(|l| l.split('#').next().unwrap_or("").split_whitespace())
            .map(|t| t.parse::<f64>().unwrap())
            .collect();
        let bands = nums[0] as usize;
        let records: Vec<&[f64]> = nums[1 + bands..].chunks(4 + bands).collect();
        assert_eq!(records.len(), want.len(), "{name}");
        let mut unmatched = want.clone();
        for r in records {
            let wi = spherical_direction(r[0], r[1]);
            let wo = spherical_direction(r[2], r[3]);
            // The files print radians with 6 decimals.
            let k = unmatched
                .iter()
                .position(|[a, b]| (*a - wi).length() < 2e-6 && (*b - wo).length() < 2e-6)
                .unwrap_or_else(|| panic!("{name}: record {r:?} not in the synthetic layout"));
            unmatched.swap_remove(k);
        }
        assert!(unmatched.is_empty());
    }
}

#[test]
fn truncated_and_corrupted_inputs_never_panic() {
    use brdfkit::data::samples_file::{parse_csv, parse_json};
    let dir = tempfile::tempdir().unwrap();
    let set = synthesize(
        lambert("0.5").as_ref(),
        &SynthOptions {
            pattern: Pattern::Uniform,
            count: Some(4),
            noise: 0.0,
            seed: 1,
            ..SynthOptions::default()
        },
    )
    .unwrap();
    let (csv, json) = (dir.path().join("a.csv"), dir.path().join("a.json"));
    write_csv(&csv, &set, Units::Degrees).unwrap();
    write_json(&json, &set, Units::Degrees).unwrap();
    let csv_text = std::fs::read_to_string(&csv).unwrap();
    let json_text = std::fs::read_to_string(&json).unwrap();
    let mut rng = SplitMix64::new(17);
    let (mut csv_ok, mut json_ok) = (0, 0);
    for cut in 0..csv_text.len().max(json_text.len()) {
        // Every prefix, and every prefix with one byte replaced by a random ASCII byte.
        for text in [&csv_text, &json_text] {
            if cut > text.len() {
                continue;
            }
            let prefix = &text[..cut];
            let mut bytes = text.as_bytes().to_vec();
            let k = (rng.next_u64() % bytes.len() as u64) as usize;
            bytes[k] = b' ' + (rng.next_u64() % 94) as u8;
            let corrupted = String::from_utf8(bytes).unwrap();
            for t in [prefix, corrupted.as_str()] {
                if parse_csv(&csv, t).is_ok() {
                    csv_ok += 1;
                }
                if parse_json(&json, t).is_ok() {
                    json_ok += 1;
                }
                let _ = NbrdfFile::parse(&json, t);
            }
        }
    }
    // Some prefixes of the CSV (ending after a full row) parse; the JSON only when whole.
    assert!(csv_ok > 0 && json_ok > 0, "{csv_ok} {json_ok}");
    let p = Path::new("r.binary");
    for len in [0, 3, 11, 12, 13, 100, 4096] {
        let mut bytes = vec![0u8; len];
        if len >= 12 {
            for (k, d) in [90i32, 90, 180].iter().enumerate() {
                bytes[4 * k..4 * k + 4].copy_from_slice(&d.to_le_bytes());
            }
        }
        assert!(MerlTable::from_bytes(p, &bytes).is_err());
    }
}

// ---------------------------------------------------------------- open_measured, limits

#[test]
fn open_measured_gives_each_formats_evaluator_with_the_lookup_asked_for() {
    if common::shared_data(&["nbrdf/merl_nbrdf_weights.json", "cornell/cayman.brdf"]).is_none() {
        return;
    }
    use brdfkit::data::cornell::CornellBrdf;
    use brdfkit::data::{open_measured, Lookup, MeasuredOptions};
    let dir = tempfile::tempdir().unwrap();
    let bin = dir.path().join("m.binary");
    let table = nbrdf().material("chrome").unwrap().to_merl_table();
    table.write(&bin).unwrap();
    let cornell = shared_data().join("cornell/cayman.brdf");
    let cb = CornellBrdf::open(&cornell, brdfkit::spectral::Illuminant::D65).unwrap();
    let near = MerlBrdf::new(table.clone(), MerlLookup::Nearest);
    let interp = MerlBrdf::new(table, MerlLookup::Interpolated);
    let nb = NbrdfBrdf::new(nbrdf().material("chrome").unwrap());
    let open = |p: &Path, material: Option<&str>, lookup: Lookup| {
        open_measured(
            p,
            &MeasuredOptions {
                material: material.map(str::to_string),
                lookup,
                ..MeasuredOptions::default()
            },
        )
        .unwrap_or_else(|e| panic!("{e}"))
    };
    let cases: Vec<(Box<dyn Brdf>, &dyn Brdf)> = vec![
        (open(&bin, None, Lookup::default()), &near),
        (open(&bin, None, Lookup::Interpolated), &interp),
        (open(&cornell, None, Lookup::Nearest), &cb),
        (open(&nbrdf_path(), Some("chrome"), Lookup::Nearest), &nb),
    ];
    let mut rng = SplitMix64::new(5);
    for (got, want) in &cases {
        assert_eq!(got.info(), want.info());
        for _ in 0..200 {
            let (wi, wo) = (rng.next_hemisphere(), rng.next_hemisphere());
            assert_eq!(got.eval(wi, wo), want.eval(wi, wo));
        }
    }
}

#[test]
fn read_samples_counts_against_max_samples() {
    if common::shared_data(&["cornell/cayman.brdf"]).is_none() {
        return;
    }
    let dir = tempfile::tempdir().unwrap();
    let cornell = shared_data().join("cornell/cayman.brdf");
    let n = read_samples(&cornell, &ReadOptions::default())
        .unwrap()
        .len() as u64;
    let with = |max: u64| ReadOptions {
        max_samples: max,
        ..ReadOptions::default()
    };
    let e = read_samples(&cornell, &with(n - 1)).unwrap_err();
    assert_eq!(e.kind(), brdfkit::error::ErrorKind::Limit, "{e}");
    assert_eq!(read_samples(&cornell, &with(n)).unwrap().len() as u64, n);
    let csv = dir.path().join("s.csv");
    write_csv(
        &csv,
        &synthesize(
            lambert("0.5").as_ref(),
            &SynthOptions {
                count: Some(50),
                ..SynthOptions::default()
            },
        )
        .unwrap(),
        Units::Degrees,
    )
    .unwrap();
    assert!(read_samples(&csv, &with(49)).is_err());
    assert_eq!(read_samples(&csv, &with(50)).unwrap().len(), 50);
}

// ---------------------------------------------------------------- lossless conversion

/// Cornell → CSV and JSON keeps every sample, out-of-gamut (negative) channels as computed:
/// what is read back is what the Cornell reader gives, value for value.
#[test]
fn cornell_to_samples_keeps_negative_channels() {
    let Some(data) = common::shared_data(&["cornell/cayman.brdf"]) else {
        return;
    };
    let src = data.join("cornell/cayman.brdf");
    let original = read_samples(&src, &ReadOptions::default()).unwrap();
    let negative = original
        .values
        .iter()
        .filter(|v| v.min_element() < 0.0)
        .count();
    assert_eq!((original.len(), negative), (1439, 1409));
    let dir = tempfile::tempdir().unwrap();
    for (name, to) in [("c.csv", Format::Csv), ("c.json", Format::Json)] {
        let out = dir.path().join(name);
        let mut opts = ConvertOptions::new(to);
        opts.units = Units::Radians;
        let report = convert_file(&src, &out, &opts).unwrap();
        assert_eq!(
            (report.samples_written, report.negative_kept, report.clamped),
            (1439, 1409, 0),
            "{name}"
        );
        assert!(report.dropped.is_empty(), "{name}: {report:?}");
        let back = read_samples(&out, &ReadOptions::default()).unwrap();
        assert_eq!(back.values, original.values, "{name}: values as computed");
        for (a, b) in back.pairs.iter().zip(&original.pairs) {
            assert!((a[0] - b[0]).length() < 1e-12 && (a[1] - b[1]).length() < 1e-12);
        }
    }
    // --gamut clamp on a CSV target: the same samples, no channel below 0, and the count.
    let clamped = dir.path().join("clamped.csv");
    let r = common::brdfkit(&[
        "convert",
        src.to_str().unwrap(),
        clamped.to_str().unwrap(),
        "--gamut",
        "clamp",
        "--json",
    ]);
    let v = r.ok_json();
    assert_eq!(
        (v["clamped"].as_u64(), v["samples_written"].as_u64()),
        (Some(1409), Some(1439))
    );
    let back = read_samples(&clamped, &ReadOptions::default()).unwrap();
    assert!(back.values.iter().all(|v| v.min_element() >= 0.0));
}

/// Cornell → MERL: 1409 of cayman's 1439 samples have a negative channel, which a MERL table
/// cannot hold. Refused (exit 2, the counts, the reason and both ways forward, no file) by
/// default; `--gamut clamp` bins every sample; `--allow-drop` writes the 30 others and says so.
#[test]
fn cornell_to_merl_refuses_to_drop_silently() {
    let Some(data) = common::shared_data(&["cornell/cayman.brdf"]) else {
        return;
    };
    let src = data.join("cornell/cayman.brdf");
    let dir = tempfile::tempdir().unwrap();
    let out = dir.path().join("c.binary");
    let run = |extra: &[&str]| {
        let mut a = vec!["convert", src.to_str().unwrap(), out.to_str().unwrap()];
        a.extend(extra);
        common::brdfkit(&a)
    };
    common::assert_usage_error(
        &run(&[]),
        &[
            "cayman.brdf",
            "would leave 1409 of 1439 samples behind",
            "negative channel",
            "--gamut clamp",
            "--allow-drop",
        ],
    );
    assert!(!out.exists(), "a refused conversion writes nothing");

    let r = run(&["--gamut", "clamp"]);
    assert_eq!(r.code, 0, "{}", r.stderr);
    assert!(
        r.stderr
            .contains("1409 with negative channels clamped to 0"),
        "{}",
        r.stderr
    );
    let table = MerlTable::read(&out).unwrap();
    // 1439 samples, 17 of them sharing a bin with another: 1430 bins.
    assert_eq!(N - table.invalid_count(), 1430);
    assert!(r.stderr.contains("17 averaged"), "{}", r.stderr);

    let r = run(&["--allow-drop", "--json"]);
    let v = r.ok_json();
    assert_eq!(v["dropped"][0]["reason"], "negative-channel");
    assert_eq!(v["dropped"][0]["count"], 1409);
    assert!(r.stderr.contains("1409 left behind"), "{}", r.stderr);
    assert_eq!(N - MerlTable::read(&out).unwrap().invalid_count(), 30);

    common::assert_usage_error(
        &run(&["--gamut", "clip"]),
        &["--gamut", "'clip'", "keep", "clamp"],
    );
}
