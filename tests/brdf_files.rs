//! The BRDF Explorer files in brdfs/: one per registered model, equal to what
//! `brdfkit export-brdf` writes, parameter blocks equal to the registry's specs, every shader
//! compiled by glslangValidator; and `brdfkit export-brdf` from the command line. Each
//! check is also run on a doctored input to show that it fails.

mod common;

use brdfkit::export::brdf::{
    brdf_file_for_model, parse_brdf_file, shader_glsl, shader_glsl_es, ExplorerParam,
};
use brdfkit::model::params::ParamKind;
use brdfkit::registry;
use common::{brdfkit, expect_usage_error};
use std::path::{Path, PathBuf};
use std::process::Command;

/// How to rewrite brdfs/ (the same as `brdfkit export-brdf MODEL -o brdfs/MODEL.brdf` for
/// every model).
const REGENERATE: &str = "cargo test --test brdf_files write_brdf_files -- --ignored";

#[test]
#[ignore]
fn write_brdf_files() {
    for name in registry::names() {
        let path = brdfs_dir().join(format!("{name}.brdf"));
        let text = brdf_file_for_model(name, None, &[]).unwrap();
        brdfkit::data::atomic::write_bytes_atomic(&path, text.as_bytes()).unwrap();
    }
}

fn brdfs_dir() -> PathBuf {
    Path::new(env!("CARGO_MANIFEST_DIR")).join("brdfs")
}

fn read(path: &Path) -> String {
    std::fs::read_to_string(path).unwrap_or_else(|e| panic!("{}: {e}", path.display()))
}

/// The model names of the `.brdf` files in a folder.
fn brdf_names(dir: &Path) -> Vec<String> {
    let mut names: Vec<String> = std::fs::read_dir(dir)
        .unwrap()
        .filter_map(|e| {
            let name = e.unwrap().file_name().to_string_lossy().into_owned();
            name.strip_suffix(".brdf").map(str::to_string)
        })
        .collect();
    names.sort();
    names
}

/// The registered models without a file and the files without a registered model.
fn coverage(files: &[String]) -> (Vec<String>, Vec<String>) {
    let names = registry::names();
    let missing = names
        .iter()
        .filter(|n| !files.iter().any(|f| f == *n))
        .map(|n| n.to_string())
        .collect();
    let extra = files
        .iter()
        .filter(|f| !names.contains(&f.as_str()))
        .cloned()
        .collect();
    (missing, extra)
}

/// Compares a file's parameter block with the registry's specs of the model's default
/// variant: same names in the same order, `float` for scalars and `color` for RGB, the same
/// min, max and default (bit-equal after parsing), a `# range` for every color.
fn check_against_registry(model: &str, text: &str) -> Result<(), String> {
    let file = parse_brdf_file(model, text).map_err(|e| e.to_string())?;
    let m = registry::build_default(model, None).map_err(|e| e.to_string())?;
    let specs = m.param_specs();
    let values = m.params();
    let names: Vec<&str> = file.params.iter().map(ExplorerParam::name).collect();
    let want: Vec<&str> = specs.iter().map(|s| s.name).collect();
    if names != want {
        return Err(format!("{model}: parameters {names:?}, registry {want:?}"));
    }
    let mut o = 0;
    for (spec, p) in specs.iter().zip(&file.params) {
        match (spec.kind, p) {
            (
                ParamKind::Scalar,
                ExplorerParam::Float {
                    min, max, default, ..
                },
            ) => {
                let got = [*min, *max, *default];
                let want = [spec.min, spec.max, values[o]];
                if got != want {
                    return Err(format!(
                        "{model}: float {} has (min, max, default) {got:?}, registry {want:?}",
                        spec.name
                    ));
                }
            }
            (ParamKind::Rgb, ExplorerParam::Color { range, default, .. }) => {
                if *range != Some((spec.min, spec.max)) {
                    return Err(format!(
                        "{model}: color {} has range {range:?}, registry ({}, {})",
                        spec.name, spec.min, spec.max
                    ));
                }
                if default[..] != values[o..o + 3] {
                    return Err(format!(
                        "{model}: color {} has default {default:?}, registry {:?}",
                        spec.name,
                        &values[o..o + 3]
                    ));
                }
            }
            (kind, p) => {
                return Err(format!(
                    "{model}: {} is {p:?}, registry kind {kind:?}",
                    spec.name
                ))
            }
        }
        o += spec.width();
    }
    if !file
        .shader
        .contains("vec3 BRDF(vec3 L, vec3 V, vec3 N, vec3 X, vec3 Y)")
    {
        return Err(format!(
            "{model}: the shader defines no BRDF(L, V, N, X, Y)"
        ));
    }
    Ok(())
}

#[test]
fn every_registered_model_has_its_file_and_it_is_the_generators_output() {
    let files = brdf_names(&brdfs_dir());
    let (missing, extra) = coverage(&files);
    assert!(
        missing.is_empty() && extra.is_empty(),
        "brdfs/: missing {missing:?}, not registered {extra:?}; \
         regenerate with {REGENERATE}"
    );
    for name in &files {
        let on_disk = read(&brdfs_dir().join(format!("{name}.brdf")));
        let generated = brdf_file_for_model(name, None, &[]).unwrap();
        assert!(
            on_disk == generated,
            "brdfs/{name}.brdf differs from `brdfkit export-brdf {name}`; regenerate with {REGENERATE}"
        );
        // ASCII only: some GLSL compilers refuse other bytes even in comments.
        assert!(on_disk.is_ascii(), "brdfs/{name}.brdf is not ASCII");
    }
    // The coverage check catches a missing and an unregistered file.
    let mut doctored: Vec<String> = files.iter().filter(|f| *f != "ward").cloned().collect();
    doctored.push("disney".to_string());
    assert_eq!(
        coverage(&doctored),
        (vec!["ward".to_string()], vec!["disney".to_string()])
    );
}

#[test]
fn parameter_blocks_match_the_registry() {
    for name in brdf_names(&brdfs_dir()) {
        let text = read(&brdfs_dir().join(format!("{name}.brdf")));
        check_against_registry(&name, &text).unwrap();
    }
}

#[test]
fn doctored_parameter_blocks_fail() {
    let ggx = read(&brdfs_dir().join("ggx.brdf"));
    let ct = read(&brdfs_dir().join("cook-torrance.brdf"));
    let cases = [
        (
            "ggx",
            ggx.replace("float alpha_x 0.001 1 0.3", "float alpha_x 0.001 1 0.25"),
            "float alpha_x has (min, max, default) [0.001, 1.0, 0.25]",
        ),
        (
            "ggx",
            ggx.replace("float alpha_y 0.001 1 0.3", "float alpha_y 0.0001 1 0.3"),
            "float alpha_y has (min, max, default) [0.0001",
        ),
        (
            "ggx",
            ggx.replace("float alpha_y 0.001 1 0.3\n", ""),
            "parameters [\"kd\", \"ks\", \"alpha_x\"]",
        ),
        (
            "ggx",
            ggx.replace("color ks 1 1 1", "color ks 1 1 0.5"),
            "color ks has default [1.0, 1.0, 0.5]",
        ),
        (
            "ggx",
            ggx.replace("# range ks 0 10", "# range ks 0 1"),
            "color ks has range Some((0.0, 1.0))",
        ),
        (
            "cook-torrance",
            ct.replace("float f0 0 1 0.04", "color f0 0.04 0.04 0.04"),
            "f0 is Color",
        ),
        (
            "ggx",
            ggx.replace("vec3 BRDF(vec3 L", "vec3 brdf(vec3 L"),
            "defines no BRDF",
        ),
    ];
    for (model, text, want) in cases {
        let err = check_against_registry(model, &text).unwrap_err();
        assert!(err.contains(want), "{model}: '{err}' lacks '{want}'");
    }
}

/// The shader of a `.brdf` file in a fragment-shader harness: BRDF Explorer's uniform
/// declarations (floats, bools, colors), the shader section, and a `main` that calls BRDF.
fn harness(version: &str, text: &str) -> String {
    let file = parse_brdf_file("harness", text).unwrap();
    let mut src = format!("#version {version}\n");
    for kind in ["float", "bool", "vec3"] {
        for p in &file.params {
            let k = match p {
                ExplorerParam::Float { .. } => "float",
                ExplorerParam::Bool { .. } => "bool",
                ExplorerParam::Color { .. } => "vec3",
            };
            if k == kind {
                src.push_str(&format!("uniform {k} {};\n", p.name()));
            }
        }
    }
    src.push_str("in vec3 v_l;\nin vec3 v_v;\nout vec4 frag_color;\n");
    src.push_str(&file.shader);
    src.push_str(
        "\nvoid main()\n{\n    vec3 f = BRDF(normalize(v_l), normalize(v_v), vec3(0.0, 0.0, 1.0), \
         vec3(1.0, 0.0, 0.0), vec3(0.0, 1.0, 0.0));\n    frag_color = vec4(f, 1.0);\n}\n",
    );
    src
}

/// Compiles a fragment shader; the validator's output on failure.
fn compile(dir: &Path, name: &str, src: &str) -> Result<(), String> {
    let path = dir.join(format!("{name}.frag"));
    std::fs::write(&path, src).unwrap();
    let out = Command::new("glslangValidator").arg(&path).output().expect(
        "glslangValidator not found: install Debian's glslang-tools \
             (apt-get install -y glslang-tools); scripts/test installs it",
    );
    if out.status.success() {
        Ok(())
    } else {
        Err(format!(
            "{}{}",
            String::from_utf8_lossy(&out.stdout),
            String::from_utf8_lossy(&out.stderr)
        ))
    }
}

#[test]
fn every_shader_compiles_as_glsl_410_and_450() {
    let dir = common::temp_dir();
    for name in brdf_names(&brdfs_dir()) {
        let text = read(&brdfs_dir().join(format!("{name}.brdf")));
        // 410: BRDF Explorer's templates; 450 core: the OpenGL run of the shaders.
        for version in ["410", "450 core"] {
            let tag = format!("{name}-{}", version.replace(' ', "-"));
            if let Err(e) = compile(dir.path(), &tag, &harness(version, &text)) {
                panic!("brdfs/{name}.brdf does not compile as GLSL {version}:\n{e}");
            }
        }
    }
}

/// The GLSL ES 3.00 form (`brdfkit view`'s WebGL2 sphere and lobe) in a fragment shader of
/// the form the page writes.
fn es_harness(source: &str) -> String {
    format!(
        "#version 300 es\nprecision highp float;\nprecision highp int;\n{source}\n\
         in vec3 v_l;\nin vec3 v_v;\nout vec4 frag_color;\nvoid main()\n{{\n    \
         vec3 f = BRDF(normalize(v_l), normalize(v_v), vec3(0.0, 0.0, 1.0), \
         vec3(1.0, 0.0, 0.0), vec3(0.0, 1.0, 0.0));\n    frag_color = vec4(f, 1.0);\n}}\n"
    )
}

#[test]
fn every_shader_compiles_as_glsl_es_300() {
    let dir = common::temp_dir();
    for name in registry::names() {
        let model = registry::build_default(name, None).unwrap();
        let es = shader_glsl_es(model.as_ref()).unwrap();
        let code = es
            .source
            .lines()
            .map(|l| l.split("//").next().unwrap_or(""));
        assert!(
            !code.clone().any(|l| l.contains("double")),
            "{name}: double in its ES form"
        );
        if let Err(e) = compile(dir.path(), &format!("{name}-es"), &es_harness(&es.source)) {
            panic!("{name}: the ES form does not compile as GLSL ES 3.00:\n{e}");
        }
    }
    // The desktop form of a shader with double does not: the ES form is needed.
    let text = read(&brdfs_dir().join("phong.brdf"));
    let desktop = harness("300 es\nprecision highp float;", &text);
    let err = compile(dir.path(), "phong-desktop-as-es", &desktop).unwrap_err();
    assert!(err.contains("double"), "{err}");
}

#[test]
fn a_broken_shader_does_not_compile() {
    let dir = common::temp_dir();
    let text = read(&brdfs_dir().join("beckmann.brdf"));
    compile(dir.path(), "ok", &harness("450 core", &text)).unwrap();
    // A parameter the shader uses but the block does not declare.
    let undeclared = text.replace("float m 0.001 1 0.3\n", "");
    let err = compile(dir.path(), "undeclared", &harness("450 core", &undeclared)).unwrap_err();
    assert!(err.contains("'m'") && err.contains("undeclared"), "{err}");
    // A syntax error.
    let broken = text.replace("return 0.25 /", "return 0.25 / /");
    assert!(compile(dir.path(), "syntax", &harness("450 core", &broken)).is_err());
}

/// The float32 erfcx of beckmann_smith.glsl, with its coefficients read from the GLSL
/// source, against libm's erfc in f64: the Beckmann shader's accuracy rests on it.
fn erfcx_f32_max_rel_err(glsl: &str) -> f64 {
    let start = glsl
        .find("float bk_erfcx(float a)")
        .expect("bk_erfcx in the GLSL");
    let body = &glsl[start..start + glsl[start..].find("\n}").unwrap()];
    let exp_arg = &body[body.find("exp(").unwrap() + 4..];
    let coeffs: Vec<f32> = exp_arg
        .split(|c: char| !(c.is_ascii_digit() || c == '.' || c == '-' || c == 'e'))
        .filter_map(|t| t.parse::<f32>().ok())
        .filter(|v| *v != 0.0)
        .collect();
    assert_eq!(coeffs.len(), 10, "coefficients {coeffs:?}");
    let erfcx = |a: f32| -> f32 {
        let t = 1.0 / (1.0 + 0.5 * a);
        let mut p = coeffs[9];
        for c in coeffs[1..9].iter().rev() {
            p = c + t * p;
        }
        t * (coeffs[0] + t * p).exp()
    };
    (1..=6000)
        .map(|k| {
            let a = k as f32 * 1e-3;
            let want = libm::erfc(f64::from(a)) * (f64::from(a) * f64::from(a)).exp();
            (f64::from(erfcx(a)) / want - 1.0).abs()
        })
        .fold(0.0, f64::max)
}

#[test]
fn the_beckmann_shaders_erfcx_is_accurate_in_float32() {
    let glsl = shader_glsl("beckmann").unwrap();
    let err = erfcx_f32_max_rel_err(&glsl);
    println!("beckmann.brdf erfcx, float32: max relative error {err:.2e} on (0, 6]");
    assert!(err < 1e-6, "{err:e}");
    // One wrong digit in one coefficient is caught.
    let doctored = glsl.replace("0.37409196", "0.37409296");
    assert!(erfcx_f32_max_rel_err(&doctored) > 1e-6);
}

#[test]
fn cli_export_brdf_of_a_model_and_a_fit() {
    let dir = common::temp_dir();
    let out = dir.path().join("ggx.brdf");
    let r = brdfkit(&["export-brdf", "ggx", "-o", out.to_str().unwrap()]);
    assert_eq!(r.code, 0, "{}", r.stderr);
    assert_eq!(read(&out), read(&brdfs_dir().join("ggx.brdf")));
    // -p values become the defaults; stdout without -o.
    let r = brdfkit(&[
        "export-brdf",
        "ggx",
        "-p",
        "alpha_x=0.5",
        "-p",
        "kd=0.1,0.2,0.3",
    ]);
    assert_eq!(r.code, 0, "{}", r.stderr);
    assert!(
        r.stdout.contains("\nfloat alpha_x 0.001 1 0.5\n"),
        "{}",
        r.stdout
    );
    assert!(
        r.stdout.contains("\ncolor kd 0.1 0.2 0.3\n"),
        "{}",
        r.stdout
    );

    // A fit: its values are the defaults, per channel for RGB.
    let csv = dir.path().join("b.csv");
    let fit = dir.path().join("fit.json");
    let r = brdfkit(&[
        "synth",
        "beckmann",
        "-p",
        "m=0.2",
        "-p",
        "kd=0.1,0.2,0.05",
        "-p",
        "ks=0.6",
        "--pattern",
        "uniform",
        "--count",
        "2000",
        "-o",
        csv.to_str().unwrap(),
    ]);
    assert_eq!(r.code, 0, "{}", r.stderr);
    let r = brdfkit(&[
        "fit",
        csv.to_str().unwrap(),
        "--model",
        "beckmann",
        "-o",
        fit.to_str().unwrap(),
    ]);
    assert_eq!(r.code, 0, "{}", r.stderr);
    let report: serde_json::Value = serde_json::from_str(&read(&fit)).unwrap();
    let out = dir.path().join("fit.brdf");
    let r = brdfkit(&[
        "export-brdf",
        fit.to_str().unwrap(),
        "-o",
        out.to_str().unwrap(),
    ]);
    assert_eq!(r.code, 0, "{}", r.stderr);
    let text = read(&out);
    let file = parse_brdf_file("fit.brdf", &text).unwrap();
    for p in &file.params {
        let fitted = &report["params"][p.name()];
        match p {
            ExplorerParam::Float { default, .. } => {
                assert_eq!(Some(*default), fitted.as_f64(), "{}", p.name());
            }
            ExplorerParam::Color { default, .. } => {
                let want: Vec<f64> = fitted
                    .as_array()
                    .unwrap()
                    .iter()
                    .map(|v| v.as_f64().unwrap())
                    .collect();
                assert_eq!(default.to_vec(), want, "{}", p.name());
            }
            ExplorerParam::Bool { .. } => panic!("no bool parameters"),
        }
    }
    assert!(text.contains("defaults: fitted to"), "{text}");
    let m = match &file.params[2] {
        ExplorerParam::Float { default, .. } => *default,
        other => panic!("{other:?}"),
    };
    assert!((m - 0.2).abs() < 0.01, "fitted m = {m}");

    // Bad input: one line, exit 2.
    expect_usage_error(
        &["export-brdf", "ggx", "--variant", "isotropic"],
        &["--variant: ggx isotropic", "default variant only"],
    );
    expect_usage_error(
        &["export-brdf", "cook-torrance", "-p", "fresnel=conductor"],
        &[
            "fresnel=conductor is not implemented",
            "fresnel=schlick only",
        ],
    );
    expect_usage_error(
        &["export-brdf", "disney"],
        &["unknown model 'disney'", "ggx"],
    );
    expect_usage_error(
        &["export-brdf", fit.to_str().unwrap(), "--variant", "lecture"],
        &["--variant lecture", "its own variant"],
    );
    expect_usage_error(
        &["export-brdf", "ggx", "-p", "m=0.3"],
        &["no parameter 'm'"],
    );
    let r = brdfkit(&[
        "export-brdf",
        dir.path().join("none.json").to_str().unwrap(),
    ]);
    assert_eq!(
        r.code, 3,
        "a missing fit file is an I/O error: {}",
        r.stderr
    );
}
