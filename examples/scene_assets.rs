//! Writes the textures and meshes the example scenes in `examples/scenes/` use, all made by
//! brdfkit itself (run: `cargo run --release --example scene_assets`; the files are small
//! and committed, so the scenes render without this step).
//!
//! | file | what |
//! |---|---|
//! | `assets/cube-{px,nx,py,ny,pz,nz}.png` | the studio environment as a cube map, 64² per face |
//! | `assets/paraboloid-{front,back}.png` | the same, dual paraboloid, 112² |
//! | `assets/spheremap.png` | the same, sphere map, 160² |
//! | `assets/height.png`, `assets/normal.png` | 8 × 8 raised-cosine bumps, 128² (16-bit), and its normal map (`lut::normal_map`, central, strength 3) |
//! | `assets/bricks-height.png`, `assets/bricks-normal.png` | 4 courses of bricks in running bond with mortar grooves, 128² (16-bit), and its normal map (strength 3): the parallax scenes |
//! | `assets/checker.png` | an sRGB base-colour checker |
//! | `assets/torus.obj` | a torus with normals and UVs |
//!
//! The studio environment is the procedural sky with a coloured checker floor and three
//! soft light panels, so reflections show which mapping distorts where.

use brdfkit::lut::io::{encode_png, save, write_bytes_atomic, Format, HeightMap};
use brdfkit::lut::normal_map::{bake_normal_map, NormalEncoding, NormalMethod};
use brdfkit::lut::Lut;
use brdfkit::scene::env::{MappedEnv, Mapping, Sky};
use brdfkit::scene::texture::linear_to_srgb;
use brdfkit::Rgb;
use glam::DVec3;
use std::f64::consts::PI;
use std::fmt::Write;
use std::path::Path;

fn studio(d: DVec3) -> Rgb {
    let sky = Sky::default();
    let mut c = sky.radiance(d);
    if d.y < -0.02 {
        // Checker floor on the plane y = −1, seen from the origin.
        let t = -1.0 / d.y;
        let (x, z) = (d.x * t, d.z * t);
        let even = ((x.floor() + z.floor()) as i64).rem_euclid(2) == 0;
        let fade = (-0.02 * (x * x + z * z)).exp();
        let tile = if even {
            Rgb::new(0.7, 0.2, 0.15)
        } else {
            Rgb::new(0.1, 0.25, 0.6)
        };
        c = c * (1.0 - fade) + tile * fade;
    }
    for (dir, col) in [
        (DVec3::new(-0.8, 0.3, 0.5), Rgb::new(4.0, 3.6, 3.0)),
        (DVec3::new(0.9, 0.2, -0.3), Rgb::new(1.0, 2.0, 4.0)),
        (DVec3::new(0.0, 0.9, -0.4), Rgb::new(3.0, 3.0, 3.0)),
    ] {
        let g = d.dot(dir.normalize()).acos() / 0.15;
        c += col * (-(g * g * g * g)).exp();
    }
    c
}

fn png_srgb(path: &Path, w: usize, h: usize, data: &[f32]) {
    let lut = Lut {
        width: w,
        height: h,
        channels: 3,
        data: data
            .iter()
            .map(|&v| linear_to_srgb(f64::from(v).clamp(0.0, 1.0)) as f32)
            .collect(),
    };
    write_bytes_atomic(path, &encode_png(&lut, 8).expect("in range")).expect("written");
}

fn main() {
    let dir = Path::new(env!("CARGO_MANIFEST_DIR")).join("examples/scenes/assets");
    std::fs::create_dir_all(&dir).expect("folder");
    // Environments. PNG is 8-bit sRGB in [0, 1]: the panels clip there, so the scenes give
    // these maps an `intensity`.
    let scale = 0.25;
    for (m, n, names) in [
        (
            Mapping::Cube,
            64,
            vec![
                "cube-px", "cube-nx", "cube-py", "cube-ny", "cube-pz", "cube-nz",
            ],
        ),
        (
            Mapping::DualParaboloid,
            112,
            vec!["paraboloid-front", "paraboloid-back"],
        ),
        (Mapping::SphereMap, 160, vec!["spheremap"]),
    ] {
        let env = MappedEnv::bake(m, n, |d| studio(d) * scale);
        for (f, name) in env.faces.iter().zip(names) {
            png_srgb(&dir.join(format!("{name}.png")), f.width, f.height, &f.data);
        }
    }
    // Height map: smooth round bumps (raised cosine) on an 8 × 8 grid; its normal map by the
    // baker.
    let (w, h) = (128, 128);
    let data: Vec<f64> = (0..w * h)
        .map(|i| {
            let (x, y) = (
                (i % w) as f64 / w as f64 * 8.0,
                (i / w) as f64 / h as f64 * 8.0,
            );
            let (fx, fy) = (x.fract() - 0.5, y.fract() - 0.5);
            let r = 2.0 * (fx * fx + fy * fy).sqrt();
            if r < 1.0 {
                0.5 * (1.0 + (PI * r).cos())
            } else {
                0.0
            }
        })
        .collect();
    let hm = HeightMap {
        width: w,
        height: h,
        data: data.clone(),
    };
    let hl = Lut {
        width: w,
        height: h,
        channels: 1,
        data: data.iter().map(|&v| v as f32).collect(),
    };
    write_bytes_atomic(
        &dir.join("height.png"),
        &encode_png(&hl, 16).expect("range"),
    )
    .expect("written");
    let nm =
        bake_normal_map(&hm, 3.0, NormalMethod::Central, NormalEncoding::Rgb, true).expect("bake");
    save(&dir.join("normal.png"), &nm, Format::Png16).expect("written");
    let _ = std::fs::remove_file(dir.join("normal.png.json"));
    // Bricks for the parallax scenes: 4 courses × 2 bricks in running bond, mortar grooves
    // at height 0 with a bevel one texel wide: sharp walls that show what each method misses.
    let bricks: Vec<f64> = (0..w * h)
        .map(|i| {
            let (x, y) = ((i % w) as f64 + 0.5, (i / w) as f64 + 0.5);
            let (bw, bh) = (w as f64 / 2.0, h as f64 / 4.0);
            let row = (y / bh).floor();
            let xs = x + if row as i64 % 2 == 1 { bw / 2.0 } else { 0.0 };
            let (fx, fy) = (xs.rem_euclid(bw), y.rem_euclid(bh));
            let edge = fx.min(bw - fx).min(fy).min(bh - fy);
            let mortar = 3.0;
            ((edge - mortar) / 2.0).clamp(0.0, 1.0)
        })
        .collect();
    let bl = Lut {
        width: w,
        height: h,
        channels: 1,
        data: bricks.iter().map(|&v| v as f32).collect(),
    };
    write_bytes_atomic(
        &dir.join("bricks-height.png"),
        &encode_png(&bl, 16).expect("range"),
    )
    .expect("written");
    let bm = HeightMap {
        width: w,
        height: h,
        data: bricks,
    };
    let bn =
        bake_normal_map(&bm, 3.0, NormalMethod::Central, NormalEncoding::Rgb, true).expect("bake");
    save(&dir.join("bricks-normal.png"), &bn, Format::Png16).expect("written");
    let _ = std::fs::remove_file(dir.join("bricks-normal.png.json"));
    // Base colour checker (sRGB).
    let checker: Vec<f32> = (0..64 * 64)
        .flat_map(|i| {
            let even = ((i % 64) / 8 + (i / 64) / 8) % 2 == 0;
            if even {
                [0.8f32, 0.75, 0.6]
            } else {
                [0.15, 0.3, 0.5]
            }
        })
        .collect();
    png_srgb(&dir.join("checker.png"), 64, 64, &checker);
    // Torus: R = 0.7, r = 0.3, 32 × 16 segments, smooth normals, uv (4, 1) repeats.
    let (nu, nv) = (32, 16);
    let mut obj = String::from("# torus R = 0.7, r = 0.3 (examples/scene_assets.rs)\n");
    for i in 0..=nu {
        for j in 0..=nv {
            let (u, v) = (
                2.0 * PI * i as f64 / nu as f64,
                2.0 * PI * j as f64 / nv as f64,
            );
            let n = DVec3::new(v.cos() * u.cos(), v.sin(), v.cos() * u.sin());
            let p = DVec3::new(0.7 * u.cos(), 0.0, 0.7 * u.sin()) + 0.3 * n;
            let _ = writeln!(
                obj,
                "v {:.5} {:.5} {:.5}\nvn {:.5} {:.5} {:.5}\nvt {:.5} {:.5}",
                p.x,
                p.y,
                p.z,
                n.x,
                n.y,
                n.z,
                4.0 * i as f64 / nu as f64,
                j as f64 / nv as f64
            );
        }
    }
    for i in 0..nu {
        for j in 0..nv {
            let k = |a: usize, b: usize| a * (nv + 1) + b + 1;
            let (a, b, c, d) = (k(i, j), k(i + 1, j), k(i + 1, j + 1), k(i, j + 1));
            let _ = writeln!(obj, "f {a}/{a}/{a} {d}/{d}/{d} {c}/{c}/{c} {b}/{b}/{b}");
        }
    }
    write_bytes_atomic(&dir.join("torus.obj"), obj.as_bytes()).expect("written");
    println!("wrote {}", dir.display());
}
