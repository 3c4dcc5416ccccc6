//! `brdfkit eval --dirs` (batch) and `brdfkit probe` through the real binary: the batch agrees
//! with one-pair evaluations, measured sources evaluate, and bad input exits 2 with one line
//! naming the file, line and field.

mod common;

use common::{assert_usage_error, brdfkit, brdfkit_env, brdfkit_with_stdin};

fn unit(theta_deg: f64, phi_deg: f64) -> [f64; 3] {
    let (t, p) = (theta_deg.to_radians(), phi_deg.to_radians());
    [t.sin() * p.cos(), t.sin() * p.sin(), t.cos()]
}

fn dirs(pairs: &[([f64; 3], [f64; 3])]) -> String {
    let mut s = String::from("# wi.x,wi.y,wi.z,wo.x,wo.y,wo.z\n");
    for (a, b) in pairs {
        s.push_str(&format!(
            "{},{},{},{},{},{}\n",
            a[0], a[1], a[2], b[0], b[1], b[2]
        ));
    }
    s
}

#[test]
fn batch_matches_single_pair_evaluations() {
    let angles = [
        (30.0, 0.0, 30.0, 180.0),
        (60.0, 0.0, 20.0, 150.0),
        (75.0, 0.0, 70.0, 200.0),
        (10.0, 40.0, 100.0, 0.0),
    ];
    let pairs: Vec<_> = angles
        .iter()
        .map(|&(a, b, c, d)| (unit(a, b), unit(c, d)))
        .collect();
    let model = ["eval", "ggx", "-p", "alpha_x=0.5", "-p", "alpha_y=0.1"];
    let mut args = model.to_vec();
    args.extend(["--dirs", "-", "--json"]);
    let batch = brdfkit_with_stdin(&args, Some(&dirs(&pairs))).ok_json();
    assert_eq!(batch["count"], 4);
    let values = batch["values"].as_array().unwrap();
    for (k, &(a, b, c, d)) in angles.iter().enumerate() {
        let (wi, wo) = (format!("{a},{b}"), format!("{c},{d}"));
        let mut one = model.to_vec();
        one.extend(["--wi", &wi, "--wo", &wo, "--deg", "--json"]);
        let single = brdfkit(&one).ok_json();
        for ch in 0..3 {
            let x = values[k][ch].as_f64().unwrap();
            let y = single["value"][ch].as_f64().unwrap();
            assert!(
                (x - y).abs() <= 1e-12 * y.abs().max(1e-300),
                "pair {k}: {x} vs {y}"
            );
        }
    }
    // Below the horizon: 0. At pair 0 the P1 reference value of docs/models.md (ggx αx = 0.5,
    // αy = 0.1).
    assert_eq!(values[3][0].as_f64().unwrap(), 0.0);
    assert!((values[0][0].as_f64().unwrap() - 2.03881).abs() < 1e-5);
}

#[test]
fn batch_from_a_file_and_plain_output() {
    let dir = common::temp_dir();
    let path = dir.path().join("pairs.csv");
    std::fs::write(
        &path,
        dirs(&[
            (unit(0.0, 0.0), unit(0.0, 0.0)),
            (unit(45.0, 0.0), unit(45.0, 180.0)),
        ]),
    )
    .unwrap();
    let r = brdfkit(&[
        "eval",
        "lambert",
        "-p",
        "kd=0.5",
        "--dirs",
        path.to_str().unwrap(),
    ]);
    assert_eq!(r.code, 0, "{}", r.stderr);
    let lines: Vec<&str> = r.stdout.lines().collect();
    assert_eq!(lines.len(), 2);
    let v: f64 = lines[1].split_whitespace().next().unwrap().parse().unwrap();
    assert!((v - 0.5 / std::f64::consts::PI).abs() < 1e-9, "{v}");
}

fn two_pairs() -> String {
    dirs(&[
        (unit(0.0, 0.0), unit(0.0, 0.0)),
        (unit(30.0, 0.0), unit(30.0, 180.0)),
    ])
}

#[test]
fn data_evaluates_rgl_and_cornell_and_refuses_nbrdf_without_material() {
    let Some(data) = common::shared_data(&[
        "rgl/paper_white_rgb.bsdf",
        "cornell/cayman.brdf",
        "nbrdf/merl_nbrdf_weights.json",
    ]) else {
        return;
    };
    let text = two_pairs();
    let rgl = data.join("rgl/paper_white_rgb.bsdf");
    let r = brdfkit_with_stdin(
        &[
            "eval",
            "--data",
            rgl.to_str().unwrap(),
            "--dirs",
            "-",
            "--json",
        ],
        Some(&text),
    )
    .ok_json();
    assert_eq!(r["model"], "rgl");
    let v = r["values"][0][0].as_f64().unwrap();
    // Mitsuba 3's `measured` gives 0.278319 at normal incidence (tests/python checks 10⁴ pairs).
    assert!((v - 0.278319).abs() < 1e-5, "{v}");
    let cornell = data.join("cornell/cayman.brdf");
    let r = brdfkit_with_stdin(
        &[
            "eval",
            "--data",
            cornell.to_str().unwrap(),
            "--dirs",
            "-",
            "--json",
        ],
        Some(&text),
    )
    .ok_json();
    assert_eq!(r["count"], 2);
    let nbrdf = data.join("nbrdf/merl_nbrdf_weights.json");
    let r = brdfkit_with_stdin(
        &["eval", "--data", nbrdf.to_str().unwrap(), "--dirs", "-"],
        Some(&text),
    );
    assert_usage_error(&r, &["--material NAME"]);
}

#[test]
fn data_refuses_sample_lists() {
    let dir = common::temp_dir();
    let csv = dir.path().join("s.csv");
    std::fs::write(&csv, "# brdfkit samples v1 units=radians\n").unwrap();
    let r = brdfkit_with_stdin(
        &["eval", "--data", csv.to_str().unwrap(), "--dirs", "-"],
        Some(&two_pairs()),
    );
    assert_usage_error(
        &r,
        &["s.csv", "list of samples", "rgl, merl, cornell or nbrdf"],
    );
}

#[test]
fn bad_dirs_exit_2_naming_file_line_and_field() {
    let dir = common::temp_dir();
    let path = dir.path().join("bad.csv");
    std::fs::write(&path, "0,0,1,0,0,1\n# ok\n0,0,1,0,zero,1\n").unwrap();
    let p = path.to_str().unwrap();
    assert_usage_error(
        &brdfkit(&["eval", "ggx", "--dirs", p]),
        &["bad.csv: line 3", "field wo.y", "'zero'"],
    );
    assert_usage_error(
        &brdfkit_with_stdin(&["eval", "ggx", "--dirs", "-"], Some("0,0,1,0,0.5,1\n")),
        &["<stdin>: line 1", "wo has length", "unit vector"],
    );
    assert_usage_error(
        &brdfkit_with_stdin(&["eval", "ggx", "--dirs", "-"], Some("0,0,1\n")),
        &["<stdin>: line 1", "6 comma-separated numbers"],
    );
    assert_usage_error(
        &brdfkit_with_stdin(&["eval", "ggx", "--dirs", "-"], Some("\n")),
        &["no direction pairs"],
    );
    // --dirs and --wi together, --data with a model: clap refuses.
    assert_eq!(
        brdfkit(&["eval", "ggx", "--dirs", p, "--wi", "0,0"]).code,
        2
    );
    assert_eq!(brdfkit(&["eval", "ggx", "--data", p, "--dirs", p]).code, 2);
}

#[test]
fn probe_outputs_and_errors() {
    let s = brdfkit(&["probe", "srgb", "--count", "3"]).ok_json();
    assert_eq!(s["encode_u8"], serde_json::json!([0, 188, 255]));
    assert_eq!(s["decode_u8"].as_array().unwrap().len(), 256);
    assert_usage_error(
        &brdfkit(&["probe", "srgb", "--count", "1"]),
        &["--count", "expected 2"],
    );
    assert_usage_error(
        &brdfkit(&["probe", "conductor", "unobtainium"]),
        &["unobtainium", "gold, silver, copper, aluminium"],
    );
    let dir = common::temp_dir();
    let exr = dir.path().join("toon.exr");
    let r = brdfkit(&[
        "bake",
        "toon",
        "--tones",
        "2",
        "--width",
        "4",
        "-o",
        exr.to_str().unwrap(),
    ]);
    assert_eq!(r.code, 0, "{}", r.stderr);
    let l = brdfkit_with_stdin(
        &["probe", "lut", exr.to_str().unwrap(), "--points", "-"],
        Some("0.125,0.5\n"),
    )
    .ok_json();
    assert_eq!(l["width"], 4);
    assert_eq!(l["values"][0][0], l["texels"][0]);
    assert_usage_error(
        &brdfkit_with_stdin(
            &["probe", "lut", exr.to_str().unwrap(), "--points", "-"],
            Some("0.1\n"),
        ),
        &["<stdin>: line 1", "expected u,v"],
    );
}

#[test]
fn probe_reads_the_measured_data() {
    let Some(data) = common::shared_data(&["spectral/Au_nk_Johnson.yml", "cornell/cayman.brdf"])
    else {
        return;
    };
    let spectral = data.join("spectral");
    let g = brdfkit(&[
        "probe",
        "conductor",
        "gold",
        "--spectral-dir",
        spectral.to_str().unwrap(),
    ])
    .ok_json();
    // Gold's red F0 leaves the sRGB gamut (docs/data-formats.md: 1.035044).
    assert!((g["f0_linear_srgb"][0].as_f64().unwrap() - 1.035).abs() < 1e-3);
    let cornell = data.join("cornell/cayman.brdf");
    let c = brdfkit(&["probe", "colour", cornell.to_str().unwrap()]).ok_json();
    assert_eq!(
        c["spectra"].as_array().unwrap().len(),
        c["linear_srgb"].as_array().unwrap().len()
    );
}

#[test]
fn probe_conductor_preset_needs_a_spectral_dir_and_says_so() {
    // No --spectral-dir and no BRDFKIT_SHARED_DATA: a usage error naming both (no default
    // folder outside the repository is guessed).
    let r = brdfkit_env(
        &["probe", "conductor", "gold"],
        None,
        &[("BRDFKIT_SHARED_DATA", None)],
    );
    assert_usage_error(
        &r,
        &[
            "gold",
            "Au_nk_Johnson.yml",
            "--spectral-dir",
            "BRDFKIT_SHARED_DATA",
        ],
    );
    // A folder without the file: the error names the path it tried.
    let dir = common::temp_dir();
    let r = brdfkit_env(
        &["probe", "conductor", "gold"],
        None,
        &[("BRDFKIT_SHARED_DATA", Some(dir.path().to_str().unwrap()))],
    );
    assert_eq!(r.code, 3, "{}", r.stderr);
    assert!(r.stderr.contains("Au_nk_Johnson.yml"), "{}", r.stderr);
}

#[test]
fn f32_batch_is_close_to_f64_and_the_same_on_every_simd_level() {
    let angles = [
        (30.0, 0.0, 30.0, 180.0),
        (60.0, 10.0, 20.0, 150.0),
        (75.0, 0.0, 70.0, 200.0),
    ];
    let pairs: Vec<_> = angles
        .iter()
        .map(|&(a, b, c, d)| (unit(a, b), unit(c, d)))
        .collect();
    let input = dirs(&pairs);
    for model in ["phong", "ward", "ggx"] {
        let run = |extra: &[&str], level: Option<&str>| {
            let mut args = vec!["eval", model, "--dirs", "-", "--json"];
            args.extend(extra);
            brdfkit_env(&args, Some(&input), &[("BRDFKIT_SIMD", level)]).ok_json()
        };
        let f64s = run(&[], None);
        let f32s = run(&["--f32"], None);
        assert_eq!(f32s["precision"], "f32");
        assert_eq!(f64s["precision"], "f64");
        for k in 0..pairs.len() {
            for c in 0..3 {
                let (x, y) = (
                    f32s["values"][k][c].as_f64().unwrap(),
                    f64s["values"][k][c].as_f64().unwrap(),
                );
                assert!(
                    (x - y).abs() <= 1e-5 * y.abs(),
                    "{model} pair {k}: {x} vs {y}"
                );
            }
        }
        // Every level prints the same f32 values (the vector path's lanes agree to the bit).
        for level in ["baseline", "avx2", "avx512"] {
            let v = run(&["--f32"], Some(level));
            assert_eq!(v["values"], f32s["values"], "{model} at {level}");
        }
    }
    // A bad level is a usage error naming the variable; --f32 needs --dirs.
    let r = brdfkit_env(
        &["eval", "phong", "--dirs", "-", "--f32"],
        Some(&input),
        &[("BRDFKIT_SIMD", Some("sse9"))],
    );
    assert_usage_error(&r, &["BRDFKIT_SIMD", "sse9", "avx2"]);
    let r = brdfkit(&["eval", "phong", "--wi", "0,0", "--wo", "0,0", "--f32"]);
    assert_usage_error(&r, &["--f32", "--dirs"]);
}
