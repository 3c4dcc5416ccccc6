//! `brdfkit bench parallax`: every parallax method × step count on random view rays, error
//! against the exact intersection and time per ray (`brdfkit::surface::cost`,
//! docs/parallax.md).

use super::bench::BenchArgs;
use anyhow::Result;
use brdfkit::surface::cost::{
    parallax_cost, sphere_pom_seconds, test_fields, CostRow, CostSettings,
};

pub fn run(args: &BenchArgs) -> Result<()> {
    let settings = CostSettings {
        rays: args.rays,
        steps: if args.steps.is_empty() {
            CostSettings::default().steps
        } else {
            args.steps.clone()
        },
        max_theta: args.max_theta.to_radians(),
        seed: args.seed,
        repeats: args.repeat,
        ..CostSettings::default()
    };
    if let Some(bad) = settings.steps.iter().find(|&&n| n == 0) {
        anyhow::bail!("--steps: got {bad}, expected step counts ≥ 1");
    }
    let rows = parallax_cost(&settings)?;
    let fields = test_fields()?;
    let (pixels, wall) = sphere_pom_seconds(&fields[0].1, 512, settings.repeats)?;
    if args.json {
        let v = serde_json::json!({
            "rows": rows,
            "sphere_512_pom": { "pixels": pixels, "seconds_one_thread": wall },
        });
        println!("{}", serde_json::to_string_pretty(&v)?);
    } else {
        print!("{}", markdown(&rows));
        println!(
            "\nPOM (defaults) on a 512×512 sphere, one thread: {pixels} pixels in {:.1} ms ({:.0} ns/pixel)",
            wall * 1e3,
            wall * 1e9 / pixels as f64
        );
    }
    Ok(())
}

/// The rows as a Markdown table (the defaults marked with `*`).
fn markdown(rows: &[CostRow]) -> String {
    let mut s = String::from(
        "| field | method | steps | mean error (texels) | p99 | max | ns/ray |\n|---|---|---:|---:|---:|---:|---:|\n",
    );
    for r in rows {
        let steps = match (r.steps, r.default) {
            (0, _) => "–".to_string(),
            (n, true) => format!("{n}*"),
            (n, false) => n.to_string(),
        };
        s.push_str(&format!(
            "| {} | {} | {} | {:.3} | {:.2} | {:.2} | {:.0} |\n",
            r.field,
            r.method,
            steps,
            r.mean_error_texels,
            r.p99_error_texels,
            r.max_error_texels,
            r.ns_per_ray
        ));
    }
    s
}
