//! The accuracy table of docs/performance.md ("The vector path: accuracy"): for every
//! registered variant with a vector path, its f64 lanes at each level this CPU runs against
//! the scalar `eval` (worst and 99th-percentile distance in ulp), and its f32 batch against
//! the f64 `eval` (worst and 99th-percentile relative error, count of non-finite values), on
//! random pairs and on the hard cases of `check` (`check::finite::hard_pairs`).
//! `cargo run --release --example simd_accuracy`.

use brdfkit::check::finite::hard_pairs;
use brdfkit::geometry::SplitMix64;
use brdfkit::simd::{ulps, Level, PairsSoa, RgbSoa};
use brdfkit::{registry, Brdf};
use glam::DVec3;

/// Worst and 99th percentile.
fn stats(mut v: Vec<f64>) -> (f64, f64) {
    v.sort_by(f64::total_cmp);
    let p99 = v[(v.len() * 99) / 100];
    (*v.last().unwrap(), p99)
}

fn f64_row(model: &dyn Brdf, level: Level, pairs: &[[DVec3; 2]]) -> (f64, f64) {
    let soa = PairsSoa::<f64>::from_pairs(pairs);
    let mut out = RgbSoa::zeros(pairs.len());
    model.eval_soa_at(level, &soa, &mut out);
    let mut d = Vec::new();
    for (i, [wi, wo]) in pairs.iter().enumerate() {
        let want = model.eval(*wi, *wo).to_array();
        let got = out.get(i).to_array();
        d.extend(got.into_iter().zip(want).map(|(g, w)| ulps(g, w)));
    }
    stats(d)
}

/// f32 against f64 `eval` at the f32-rounded directions: relative error where the f64 value
/// is a normal f32 (above 1.2e-38), and the count of non-finite f32 results.
fn f32_row(model: &dyn Brdf, pairs: &[[DVec3; 2]]) -> (f64, f64, usize) {
    let soa = PairsSoa::<f32>::from_pairs(pairs);
    let mut out = RgbSoa::<f32>::zeros(pairs.len());
    model.eval_batch_f32(&soa, &mut out);
    let (mut rel, mut bad) = (Vec::new(), 0);
    for i in 0..pairs.len() {
        let [wi, wo] = soa.pair(i);
        let want = model.eval(wi, wo).to_array();
        let got = out.get(i).to_array();
        for (g, w) in got.into_iter().zip(want) {
            if !g.is_finite() {
                bad += 1;
            } else if w.abs() > f64::from(f32::MIN_POSITIVE) && w.is_finite() {
                rel.push((g - w).abs() / w.abs());
            }
        }
    }
    let (worst, p99) = stats(rel);
    (worst, p99, bad)
}

fn main() {
    let mut rng = SplitMix64::new(2026);
    let random: Vec<[DVec3; 2]> = (0..200_000)
        .map(|_| [rng.next_hemisphere(), rng.next_hemisphere()])
        .collect();
    let hard = hard_pairs();
    let levels: Vec<Level> = [Level::Baseline, Level::Avx2, Level::Avx512]
        .into_iter()
        .filter(|l| *l <= Level::detected())
        .collect();
    println!("detected level: {}", Level::detected().name());
    println!(
        "| model | variant | f64 ulp, random: worst / p99 ({}) | f64 ulp, hard: worst / p99 | f32 rel. error, random: worst / p99 | non-finite | f32 rel. error, hard: worst / p99 | non-finite |",
        levels.iter().map(|l| l.name()).collect::<Vec<_>>().join(" = ")
    );
    println!("|---|---|---:|---:|---:|---:|---:|---:|");
    for (name, variant) in registry::all_variants() {
        let model = registry::build_default(name, variant).unwrap();
        if !model.simd_path() {
            continue;
        }
        // Every level gives the same bits (tested); the table shows the widest and checks it.
        let rows: Vec<_> = levels
            .iter()
            .map(|l| {
                (
                    f64_row(model.as_ref(), *l, &random),
                    f64_row(model.as_ref(), *l, &hard),
                )
            })
            .collect();
        assert!(
            rows.windows(2).all(|w| w[0] == w[1]),
            "{name}: levels differ"
        );
        let ((rw, rp), (hw, hp)) = rows[0];
        let (fw, fp, fb) = f32_row(model.as_ref(), &random);
        let (gw, gp, gb) = f32_row(model.as_ref(), &hard);
        println!(
            "| {name} | {} | {rw:.0} / {rp:.0} | {hw:.0} / {hp:.0} | {fw:.1e} / {fp:.1e} | {fb} | {gw:.1e} / {gp:.1e} | {gb} |",
            variant.unwrap_or("default")
        );
    }
}
