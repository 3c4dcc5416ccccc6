//! The brdfs/ shaders run on the CPU in float32 against the Rust models in f64: each
//! shader's GLSL is translated mechanically to C++ (literals get an `f`, swizzles become
//! calls, array constructors become braces) over `tests/support/glsl_float32.hpp`, compiled
//! with the system C++ compiler, and evaluated over a grid of directions and parameter
//! values. Not a GPU run (that is the OpenGL check's job), but the same arithmetic in the same
//! precision, so a formula that differs from the Rust model, or loses float32 precision, shows.

use brdfkit::export::brdf::{parse_brdf_file, ExplorerParam};
use brdfkit::geometry::spherical_direction;
use brdfkit::model::params::{ParamKind, Scale};
use brdfkit::registry;
use glam::DVec3;
use std::io::Write;
use std::path::{Path, PathBuf};
use std::process::{Command, Stdio};

fn root() -> PathBuf {
    Path::new(env!("CARGO_MANIFEST_DIR")).to_path_buf()
}

/// GLSL (the subset the shaders use) to C++ over glsl_float32.hpp.
fn glsl_to_cpp(glsl: &str) -> String {
    // Array constructors `float[N](a, b)` → `{a, b}`.
    let mut s = glsl.to_string();
    while let Some(start) = s.find("float[") {
        let open = start + s[start..].find("](").expect("array constructor") + 1;
        let close = open + s[open..].find(");").expect("end of array constructor");
        s = format!(
            "{}{{{}}};{}",
            &s[..start],
            &s[open + 1..close],
            &s[close + 2..]
        );
    }
    // Swizzles the shaders use.
    for sw in ["xy", "yz"] {
        let pat = format!(".{sw}");
        let mut out = String::new();
        let mut rest = s.as_str();
        while let Some(i) = rest.find(&pat) {
            let after = rest[i + pat.len()..].chars().next().unwrap_or(' ');
            out.push_str(&rest[..i + pat.len()]);
            if !(after.is_ascii_alphanumeric() || after == '_') {
                out.push_str("()");
            }
            rest = &rest[i + pat.len()..];
        }
        out.push_str(rest);
        s = out;
    }
    // Float literals get an `f` so C++ does not compute in double.
    let chars: Vec<char> = s.chars().collect();
    let mut out = String::new();
    let mut i = 0;
    while i < chars.len() {
        let c = chars[i];
        let prev = if i > 0 { chars[i - 1] } else { ' ' };
        if c.is_ascii_digit() && !(prev.is_ascii_alphanumeric() || prev == '_' || prev == '.') {
            let mut j = i;
            let mut is_float = false;
            while j < chars.len() {
                let d = chars[j];
                if d.is_ascii_digit() {
                    j += 1;
                } else if d == '.' {
                    is_float = true;
                    j += 1;
                } else if (d == 'e' || d == 'E')
                    && j + 1 < chars.len()
                    && (chars[j + 1].is_ascii_digit() || chars[j + 1] == '-' || chars[j + 1] == '+')
                {
                    is_float = true;
                    j += 2;
                } else {
                    break;
                }
            }
            out.extend(&chars[i..j]);
            if is_float {
                out.push('f');
            }
            i = j;
        } else {
            out.push(c);
            i += 1;
        }
    }
    out
}

/// Compiles the C++ program of one `.brdf` file: uniforms as globals, read from stdin in
/// block order, then one `L V` pair per line (frame N = z, X = x, Y = y), f_r printed.
fn compile(dir: &Path, name: &str, text: &str) -> PathBuf {
    let file = parse_brdf_file(name, text).unwrap();
    let mut decl = String::new();
    let mut read = String::new();
    for p in &file.params {
        match p {
            ExplorerParam::Float { .. } => {
                decl.push_str(&format!("float {};\n", p.name()));
                read.push_str(&format!(
                    "    if (scanf(\"%f\", &{}) != 1) return 2;\n",
                    p.name()
                ));
            }
            ExplorerParam::Color { .. } => {
                decl.push_str(&format!("vec3 {};\n", p.name()));
                read.push_str(&format!(
                    "    if (scanf(\"%f %f %f\", &{0}.x, &{0}.y, &{0}.z) != 3) return 2;\n",
                    p.name()
                ));
            }
            ExplorerParam::Bool { .. } => panic!("no bool parameters expected"),
        }
    }
    let header = root().join("tests/support/glsl_float32.hpp");
    let src = format!(
        "#include \"{}\"\nnamespace glsl {{\n{decl}\n{}\n}}\nint main() {{\n    using namespace glsl;\n{read}\
         float l[3], v[3];\n    while (scanf(\"%f %f %f %f %f %f\", &l[0], &l[1], &l[2], &v[0], &v[1], &v[2]) == 6) {{\n\
         vec3 f = BRDF(vec3(l[0], l[1], l[2]), vec3(v[0], v[1], v[2]), vec3(0.0f, 0.0f, 1.0f), \
         vec3(1.0f, 0.0f, 0.0f), vec3(0.0f, 1.0f, 0.0f));\n        printf(\"%.9g %.9g %.9g\\n\", f.x, f.y, f.z);\n    }}\n    return 0;\n}}\n",
        header.display(),
        glsl_to_cpp(&file.shader)
    );
    let cpp = dir.join(format!("{name}.cpp"));
    std::fs::write(&cpp, src).unwrap();
    let exe = dir.join(name);
    let out = Command::new("c++")
        .args(["-O1", "-ffp-contract=off", "-fno-fast-math", "-o"])
        .arg(&exe)
        .arg(&cpp)
        .output()
        .expect("a C++ compiler (c++) runs");
    assert!(
        out.status.success(),
        "{name}: the translated shader does not compile:\n{}",
        String::from_utf8_lossy(&out.stderr)
    );
    exe
}

/// Runs the program on parameter values and direction pairs; f_r per pair.
fn run(exe: &Path, params: &[f32], pairs: &[(DVec3, DVec3)]) -> Vec<[f64; 3]> {
    let mut input = String::new();
    for p in params {
        input.push_str(&format!("{p:e} "));
    }
    input.push('\n');
    for (l, v) in pairs {
        input.push_str(&format!(
            "{:e} {:e} {:e} {:e} {:e} {:e}\n",
            l.x as f32, l.y as f32, l.z as f32, v.x as f32, v.y as f32, v.z as f32
        ));
    }
    // Input from a file: writing a pipe while the child fills its stdout pipe would deadlock.
    let path = exe.with_extension("in");
    std::fs::File::create(&path)
        .unwrap()
        .write_all(input.as_bytes())
        .unwrap();
    let out = Command::new(exe)
        .stdin(Stdio::from(std::fs::File::open(&path).unwrap()))
        .output()
        .unwrap();
    assert!(out.status.success());
    String::from_utf8(out.stdout)
        .unwrap()
        .lines()
        .map(|l| {
            let v: Vec<f64> = l.split_whitespace().map(|t| t.parse().unwrap()).collect();
            [v[0], v[1], v[2]]
        })
        .collect()
}

/// The grid: θ to 85° (both), several azimuths, and the mirror configurations; plus, for
/// each direction, views 0.05° to 4° off its mirror direction in θ and in φ, the flanks of
/// the narrow lobes (at n = 1e5 Phong falls to 1e-6 of its peak within 0.9°).
fn pairs() -> Vec<(DVec3, DVec3)> {
    let thetas = [0.0, 5.0, 20.0, 35.0, 50.0, 65.0, 75.0, 85.0];
    let phis = [0.0, 40.0, 90.0, 135.0, 180.0, 250.0, 320.0];
    let angles: Vec<(f64, f64)> = thetas
        .iter()
        .flat_map(|t| phis.iter().map(move |p| (*t, *p)))
        .collect();
    let dir = |(t, p): (f64, f64)| spherical_direction(t.to_radians(), p.to_radians());
    // What the shader sees: directions rounded to float32.
    let r = |w: DVec3| {
        DVec3::new(
            f64::from(w.x as f32),
            f64::from(w.y as f32),
            f64::from(w.z as f32),
        )
    };
    let mut out = Vec::new();
    for &l in &angles {
        for &v in &angles {
            out.push((r(dir(l)), r(dir(v))));
        }
        for off in [0.05, 0.2, 1.0, 4.0] {
            let (t, p) = (l.0.max(1.0), l.1 + 180.0);
            out.push((r(dir(l)), r(dir((t + off, p)))));
            out.push((r(dir(l)), r(dir((t, p + off)))));
        }
    }
    out
}

/// Parameter sets: the defaults, and values at a quarter, half, three quarters and the end
/// of each range (in the spec's scale: n = 17.8, 316, 5623, 1e5 for Phong) with coloured
/// albedos. Every value is rounded to float32, the precision of the shader's uniforms, so that
/// both sides see the same parameters (Lafortune's `cxy` rounded alone moves its lobe by
/// `n · 6e-8`).
fn parameter_sets(model: &str) -> Vec<Vec<(String, String)>> {
    let m = registry::build_default(model, None).unwrap();
    let mut sets = vec![Vec::new()];
    for frac in [0.25, 0.5, 0.75, 1.0] {
        let mut kv = Vec::new();
        for s in m.param_specs() {
            let v = match (s.kind, s.name) {
                (ParamKind::Rgb, "kd") => "0.2,0.5,0.8".to_string(),
                (ParamKind::Rgb, _) => "0.9,0.6,0.3".to_string(),
                (ParamKind::Scalar, _) => {
                    let x = match s.scale {
                        Scale::Log => (s.min.ln() + frac * (s.max.ln() - s.min.ln())).exp(),
                        Scale::Linear => s.min + frac * (s.max - s.min),
                    };
                    format!("{}", float32_within(x, s.min, s.max))
                }
            };
            kv.push((s.name.to_string(), as_float32(&v)));
        }
        sets.push(kv);
    }
    sets
}

/// `x` rounded to float32, moved by one float32 step back into `[min, max]` if rounding
/// left the range (the end of σ's range, π/2, rounds up).
fn float32_within(x: f64, min: f64, max: f64) -> f64 {
    let mut y = x as f32;
    if f64::from(y) > max {
        y = f32::from_bits(y.to_bits() - 1);
    } else if f64::from(y) < min {
        y = f32::from_bits(y.to_bits() + 1);
    }
    f64::from(y)
}

/// A `-p` value (`x` or `r,g,b`) with each number rounded to float32.
fn as_float32(v: &str) -> String {
    v.split(',')
        .map(|x| format!("{}", f64::from(x.parse::<f64>().unwrap() as f32)))
        .collect::<Vec<_>>()
        .join(",")
}

/// Every shader must match its model to this relative error (floor 1e-20 1/sr) over the
/// whole grid, the largest exponents of each range included.
const TOLERANCE: f64 = 1e-4;

/// The worst error of one shader over the grid and parameter sets: its relative error
/// against the Rust model at the same float32 vectors, and where; and, reported only, the
/// worst error against the model at the directions of those vectors (normalized in f64).
/// The two references differ: a float32 "unit" vector has length 1 ± 1.2e-7, and
/// `max(0, r·wo)^n` turns that into `n · 1.2e-7` (Phong at n = 1e5: 6e-3), as a half vector
/// from `wi + wo` tilts by the difference of the two lengths. `tag` names the files; `model`
/// the registry model the shader must equal.
fn worst_error(dir: &Path, model: &str, tag: &str, text: &str) -> (f64, String, f64) {
    let exe = compile(dir, tag, text);
    let pairs = pairs();
    let mut worst = (0.0, String::new(), 0.0);
    for kv in parameter_sets(model) {
        let name = model;
        let model = registry::build(name, None, &kv).unwrap();
        let params: Vec<f32> = model.params().iter().map(|v| *v as f32).collect();
        let got = run(&exe, &params, &pairs);
        assert_eq!(got.len(), pairs.len(), "{name}: output lines");
        for ((l, v), g) in pairs.iter().zip(&got) {
            let want = model.eval(*l, *v).to_array();
            let at_direction = model.eval(l.normalize(), v.normalize()).to_array();
            for c in 0..3 {
                // Relative, with a floor far below any value a shader can show.
                let rel = |w: f64| (g[c] - w).abs() / w.abs().max(1e-20);
                worst.2 = f64::max(worst.2, rel(at_direction[c]));
                let err = rel(want[c]);
                if err > worst.0 {
                    worst.0 = err;
                    worst.1 = format!(
                        "{kv:?} L={l} V={v} channel {c}: float32 {:.7e}, Rust {:.7e}",
                        g[c], want[c]
                    );
                }
            }
        }
    }
    worst
}

#[test]
/// Every shader within 1e-4 relative of its Rust model (floor 1e-20 1/sr) at every pair and
/// parameter set, exponents up to the end of their ranges (n = 1e5) included.
fn shaders_compute_the_rust_models_in_float32() {
    let dir = tempfile::tempdir().unwrap();
    let mut failures = Vec::new();
    for name in registry::names() {
        let text = std::fs::read_to_string(root().join(format!("brdfs/{name}.brdf"))).unwrap();
        let (err, at, dir) = worst_error(dir.path(), name, name, &text);
        println!(
            "{name:18} worst: relative error {err:.2e} (against the directions {dir:.2e}) ({at})"
        );
        if err > TOLERANCE {
            failures.push(format!("{name}: {err:.2e} at {at}"));
        }
    }
    assert!(failures.is_empty(), "{}", failures.join("\n"));
}

#[test]
fn a_shader_that_differs_from_its_model_is_caught() {
    let dir = tempfile::tempdir().unwrap();
    let text = std::fs::read_to_string(root().join("brdfs/ggx.brdf")).unwrap();
    // The separable Smith G instead of the height-correlated one (what Mitsuba uses).
    let doctored = text.replace(
        "return 0.25 / (wi.z * wo.z + wo.z * bk_ggx_excess(wi) + wi.z * bk_ggx_excess(wo));",
        "return 0.25 / ((wi.z + bk_ggx_excess(wi)) * (wo.z + bk_ggx_excess(wo)));",
    );
    let doctored = doctored.replace(
        "float vis = 0.25 / (wi.z * wo.z + wo.z * bk_ggx_excess(wi) + wi.z * bk_ggx_excess(wo));",
        "float vis = 0.25 / ((wi.z + bk_ggx_excess(wi)) * (wo.z + bk_ggx_excess(wo)));",
    );
    assert_ne!(doctored, text, "the doctoring must change the shader");
    let (err, _, _) = worst_error(dir.path(), "ggx", "ggx-separable", &doctored);
    assert!(err > 1e-2, "separable G went unnoticed: {err:e}");
}

#[test]
/// The float32 loss the shaders avoid is caught: Phong with `pow(max(dot(r, wo), 0), n)`
/// (the form before `bk_pow_1m`) misses 1e-4 at the large exponents.
fn a_shader_that_loses_float32_precision_is_caught() {
    let dir = tempfile::tempdir().unwrap();
    let text = std::fs::read_to_string(root().join("brdfs/phong.brdf")).unwrap();
    let doctored = text.replace(
        "bk_pow_1m(d, n)",
        "pow(max(-wi.x * wo.x - wi.y * wo.y + wi.z * wo.z, 0.0), n)",
    );
    assert_ne!(doctored, text, "the doctoring must change the shader");
    let (err, at, _) = worst_error(dir.path(), "phong", "phong-pow", &doctored);
    println!("pow(r.wo, n): relative error {err:.2e} ({at})");
    assert!(
        err > TOLERANCE,
        "pow(r.wo, n) went unnoticed: {err:e} ({at})"
    );
}

#[test]
fn translation_to_cpp() {
    let cpp = glsl_to_cpp(
        "const float A[2] = float[2](0.5, 1e-3);\nfloat f(vec3 w) { return length(w.xy) + 2.0 * w.yz.x + exp2(1.5) + A[1]; }",
    );
    assert_eq!(
        cpp,
        "const float A[2] = {0.5f, 1e-3f};\nfloat f(vec3 w) { return length(w.xy()) + 2.0f * w.yz().x + exp2(1.5f) + A[1]; }"
    );
}
