//! `slosh sweep`: a case matrix from a sweep file, run on all cores, resumable, with a summary CSV.

use super::Failure;
use slosh::Error;
use slosh::output::progress::Progress;
use slosh::sweep::{self, Options, Outcome, Plan, spec::SweepSpec};
use std::io::Write;
use std::path::PathBuf;
use std::time::Instant;

#[derive(clap::Args, Debug)]
pub struct SweepArgs {
    /// Sweep file (TOML): records × fills × methods × resolutions; examples/small_sweep.toml shows every key
    #[arg(value_name = "SWEEP.toml")]
    file: PathBuf,
    /// Summary table [default: <output>/<sweep file stem>_summary.csv]
    #[arg(long, value_name = "FILE")]
    summary: Option<PathBuf>,
    /// Cases run at once [default: one per core]
    #[arg(long, value_name = "N")]
    jobs: Option<usize>,
    /// Run at most N cases that have no complete file (0: only summarise what is there)
    #[arg(long, value_name = "N")]
    max_cases: Option<usize>,
    /// Print the cases as JSON lines (key, files, record, scale, duration, scene) and run nothing
    #[arg(long)]
    list: bool,
    /// No progress (a bar on a terminal, a line every 10 % or 30 s elsewhere) and no closing line; failed cases are still reported
    #[arg(long, short)]
    quiet: bool,
}

pub fn sweep(args: &SweepArgs) -> Result<(), Failure> {
    let spec = SweepSpec::from_file(&args.file).map_err(|e| Error::Invalid(e.to_string()))?;
    if let Some(n) = args.jobs {
        slosh::check_threads(n).map_err(|allowed| Error::Invalid(format!("--jobs {n}: {allowed}")))?;
    }
    slosh::interrupt::install().map_err(|e| Error::Io(format!("cannot handle Ctrl-C: {e}")))?;
    let plan = Plan::new(&spec);
    if args.list {
        // Written, not println!'d: a closed pipe (`slosh sweep --list | head`) ends the listing quietly.
        let mut out = std::io::stdout().lock();
        for line in plan.describe(&spec) {
            if writeln!(out, "{line}").is_err() {
                break;
            }
        }
        return Ok(());
    }
    let summary = args.summary.clone().unwrap_or_else(|| {
        let stem = args.file.file_stem().map_or("sweep".into(), |s| s.to_string_lossy().into_owned());
        spec.output.join(format!("{stem}_summary.csv"))
    });
    let progress = Progress::cases(plan.cases.len(), !args.quiet);
    let start = Instant::now();
    let options = Options { jobs: args.jobs, max_cases: args.max_cases };
    let results =
        sweep::run(&plan, options, &|r| progress.case_done(&r.case.key)).map_err(|e| Error::Invalid(e.to_string()))?;
    progress.finish();
    // Even with --quiet: a script that silences the progress must still learn which cases failed
    // and why. Before the summary is written, so that a summary that cannot be written loses none.
    for r in &results {
        if let Outcome::Failed(e) = &r.outcome {
            eprintln!("failed {}: {e}", r.case.key);
        }
    }
    sweep::summary::write(&summary, &results)?;
    let count = |f: fn(&Outcome) -> bool| results.iter().filter(|r| f(&r.outcome)).count();
    let ran = count(|o| matches!(o, Outcome::Done { reused: false, .. }));
    let reused = count(|o| matches!(o, Outcome::Done { reused: true, .. }));
    let failed = count(|o| matches!(o, Outcome::Failed(_)));
    let not_run = count(|o| matches!(o, Outcome::NotRun));
    if !args.quiet {
        println!(
            "{} cases: {ran} run, {reused} reused, {failed} failed, {not_run} not run; {:.1} s wall → {}",
            results.len(),
            start.elapsed().as_secs_f64(),
            summary.display()
        );
    }
    if let Some(signal) = slosh::interrupt::requested() {
        return Err(Failure::Interrupted { signal, summary });
    }
    if failed > 0 {
        return Err(Failure::Cases { failed, total: results.len(), summary });
    }
    Ok(())
}
