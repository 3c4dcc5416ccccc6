//! `brdfkit survey SOURCES... --out DIR`: fit every model to every material of a database
//! into DIR/results.jsonl (resumable; the library's `survey` module does the work).

use anyhow::Result;
use brdfkit::fit::FitOptions;
use brdfkit::survey::{self, Plan, Row};
use clap::Args;
use indicatif::{ProgressBar, ProgressStyle};
use std::io::IsTerminal;
use std::path::PathBuf;

#[derive(Args, Debug)]
pub struct SurveyArgs {
    /// Measured files, folders of them, NBRDF weights files (every material, or --material).
    #[arg(required = true)]
    pub sources: Vec<PathBuf>,
    /// Models to fit: `all` or a comma-separated list (each in the variant chosen for the
    /// data: the isotropic variant of an anisotropic model on isotropic data).
    #[arg(long, default_value = "all")]
    pub models: String,
    /// Losses, comma-separated: l2, cosine, log, relative.
    #[arg(long, default_value = "cosine")]
    pub losses: String,
    /// Grazing cutoff of the cosine loss in degrees.
    #[arg(long, default_value_t = 80.0)]
    pub cutoff: f64,
    /// The survey folder: results.jsonl is appended to there, and a rerun skips what it holds.
    #[arg(long)]
    pub out: PathBuf,
    /// The one material of each NBRDF weights file to fit.
    #[arg(long)]
    pub material: Option<String>,
    /// Number of deterministic starts per fit.
    #[arg(long, default_value_t = 4)]
    pub starts: usize,
    /// Fit each material on a random subset of N samples.
    #[arg(long, value_name = "N")]
    pub subsample: Option<usize>,
    /// Print the summary as JSON.
    #[arg(long)]
    pub json: bool,
}

pub fn run(args: &SurveyArgs) -> Result<()> {
    let fit = FitOptions {
        starts: args.starts,
        subsample: args.subsample,
        ..FitOptions::default()
    };
    fit.validate()?;
    let (materials, skipped) = survey::expand(&args.sources, args.material.as_deref())?;
    let plan = Plan {
        materials,
        models: survey::parse_models(&args.models)?,
        losses: survey::parse_losses(&args.losses, args.cutoff)?,
        fit,
    };
    let total = plan.task_ids().len() as u64;
    let bar = if std::io::stderr().is_terminal() {
        ProgressBar::new(total)
    } else {
        ProgressBar::hidden()
    };
    bar.set_style(
        ProgressStyle::with_template("{bar:30} {pos}/{len} tasks {elapsed} ETA {eta} {msg}")
            .unwrap_or_else(|_| ProgressStyle::default_bar()),
    );
    let progress = |done: usize, _total: usize, row: &Row| {
        bar.set_position(done as u64);
        bar.set_message(row.task.clone());
    };
    let summary = survey::run(&plan, &args.out, Some(&progress))?;
    bar.finish_and_clear();
    if args.json {
        let mut v = serde_json::to_value(&summary)?;
        v["skipped_files"] = skipped
            .iter()
            .map(|(p, why)| serde_json::json!({"file": p, "reason": why}))
            .collect();
        println!("{}", serde_json::to_string_pretty(&v)?);
        return Ok(());
    }
    for (p, why) in &skipped {
        println!("skipped {}: {why}", p.display());
    }
    println!(
        "{} materials, {} tasks: {} fitted, {} failed, {} already in {}",
        summary.materials,
        summary.tasks,
        summary.ok,
        summary.errors,
        summary.skipped,
        summary.table.display()
    );
    if summary.dropped_partial {
        println!("dropped the partial last line of an interrupted run (its task ran again)");
    }
    Ok(())
}
