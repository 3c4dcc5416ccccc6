//! `brdfkit bench`: batch-evaluation throughput of models on random pairs or on pairs from a
//! file (so another implementation can be timed on the same directions in the same run).
//! `brdfkit bench parallax` times the parallax methods instead (`cli/bench_parallax.rs`).

use anyhow::Result;
use brdfkit::bench::{random_pairs, read_pairs_f64, time_batch, time_batch_soa, time_primary};
use brdfkit::registry;
use brdfkit::simd::PairsSoa;
use clap::Args;
use std::path::PathBuf;

#[derive(Args, Debug)]
pub struct BenchArgs {
    /// Models to time (default: every model and variant).
    pub models: Vec<String>,
    /// Variant of the models named.
    #[arg(long)]
    pub variant: Option<String>,
    /// Parameters as key=value (applied to every model named).
    #[arg(short = 'p', long = "param")]
    pub params: Vec<String>,
    /// Raw little-endian f64 file with 6 numbers per pair (wi xyz, wo xyz).
    #[arg(long)]
    pub pairs_file: Option<PathBuf>,
    /// Number of random pairs when no file is given.
    #[arg(long, default_value_t = 1 << 22)]
    pub count: usize,
    /// Seed of the random pairs.
    #[arg(long, default_value_t = 1)]
    pub seed: u64,
    /// Timed repeats (the best is reported).
    #[arg(long, default_value_t = 10)]
    pub repeat: usize,
    /// Time the f32 batch (`eval_batch_f32`, SoA) instead of the f64 one.
    #[arg(long, conflicts_with = "aos")]
    pub f32: bool,
    /// Time `eval_batch` over `[wi, wo]` pairs (the array-of-structures path) for every model,
    /// instead of each model's primary path (the SoA vector path where it has one).
    #[arg(long)]
    pub aos: bool,
    /// Print JSON (an array of timings).
    #[arg(long)]
    pub json: bool,
    /// `bench parallax`: view rays per method.
    #[arg(long, default_value_t = 20_000)]
    pub rays: usize,
    /// `bench parallax`: the step counts to sweep (default 4,8,16,32,64).
    #[arg(long, value_delimiter = ',')]
    pub steps: Vec<u32>,
    /// `bench parallax`: the largest view angle from the normal, degrees.
    #[arg(long, default_value_t = 80.0)]
    pub max_theta: f64,
}

pub fn run(args: &BenchArgs) -> Result<()> {
    // `brdfkit bench parallax`: not a model name, the parallax cost table.
    if args.models.len() == 1 && args.models[0] == "parallax" {
        return super::bench_parallax::run(args);
    }
    let pairs = match &args.pairs_file {
        Some(p) => read_pairs_f64(p)?,
        None => random_pairs(args.count, args.seed),
    };
    let kv = registry::parse_kv(&args.params)?;
    let targets: Vec<(String, Option<String>)> = if args.models.is_empty() {
        registry::all_variants()
            .into_iter()
            .map(|(m, v)| (m.to_string(), v.map(str::to_string)))
            .collect()
    } else {
        args.models
            .iter()
            .map(|m| (m.clone(), args.variant.clone()))
            .collect()
    };
    brdfkit::simd::level_from_env()?;
    // Converted once, outside the timing, as a caller that keeps its pairs in SoA form does.
    let soa64 = (!args.f32 && !args.aos).then(|| PairsSoa::<f64>::from_pairs(&pairs));
    let soa32 = args.f32.then(|| PairsSoa::<f32>::from_pairs(&pairs));
    let mut timings = Vec::new();
    for (name, variant) in &targets {
        let model = registry::build(name, variant.as_deref(), &kv)?;
        let m = model.as_ref();
        timings.push(match (&soa64, &soa32) {
            (Some(soa), _) => time_primary(m, &pairs, soa, args.repeat),
            (None, Some(soa)) => time_batch_soa(m, soa, args.repeat),
            (None, None) => time_batch(m, &pairs, args.repeat),
        });
    }
    if args.json {
        println!("{}", serde_json::to_string_pretty(&timings)?);
    } else {
        println!(
            "{:<20} {:<10} {:>12} {:>14} {:>8} {:>14} {:>9}",
            "model", "variant", "evals", "evals/s", "threads", "path", "precision"
        );
        for t in &timings {
            println!(
                "{:<20} {:<10} {:>12} {:>14.4e} {:>8} {:>14} {:>9}",
                t.model, t.variant, t.evals, t.evals_per_second, t.threads, t.path, t.precision
            );
        }
    }
    Ok(())
}
