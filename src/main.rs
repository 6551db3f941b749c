//! The `insideout` command line: the demo, dataset generation, training, evaluation, the
//! paper's experiment end to end, the studies, the benchmarks, and the docs' tables.

mod cmd;

use clap::{Parser, Subcommand};

/// Inside-out human tracking for robot arms (UR10 + ToF rings, rapier + burn).
#[derive(Parser, Debug)]
#[command(version, about)]
struct Cli {
    #[command(subcommand)]
    cmd: Cmd,
}

#[derive(Subcommand, Debug)]
enum Cmd {
    /// Run the environment; print steps/s and sensor statistics.
    Demo(cmd::demo::Args),
    /// Simulate and write a dataset (.npy + meta.json).
    Generate(cmd::generate::Args),
    /// Train a detector on a dataset.
    Train(cmd::train::Args),
    /// Evaluate a detector on a dataset's test split.
    Eval(cmd::eval::Args),
    /// Reproduce the paper: data, network, filters, table and figure.
    Paper(cmd::paper::Args),
    /// The mismatched-priors study: the paper pipeline on persons the trackers are not told.
    Priors(cmd::priors::Args),
    /// Speed and separation monitoring (ISO/TS 15066) closed loop on each tracker, scored.
    Safety(cmd::safety::Args),
    /// The layout study: a grid of sensor layouts through the paper pipeline, one row each.
    Study(cmd::study::Args),
    /// Everyone in each shipped scene tracked, scored with GOSPA and CLEAR MOT.
    Cells(cmd::cells::Args),
    /// Record closed-loop episodes as MCAP files (ROS 2 messages, Foxglove's scene).
    Record(cmd::record::Args),
    /// Replay MCAP logs through the association, trackers and SSM controller.
    Replay(cmd::replay::Args),
    /// Quick benchmarks of every hot path, optionally as JSON.
    Bench(cmd::bench::Args),
    /// Render the docs' results tables from the run reports in docs/*.json (or check them).
    Report(cmd::report::Args),
}

fn main() -> std::process::ExitCode {
    // Before any thread starts: training reuses each step's memory instead of faulting it in
    // afresh (learn/src/train/heap.rs has the measurement).
    insideout_learn::train::retain_freed_memory();
    let result = match Cli::parse().cmd {
        Cmd::Demo(a) => cmd::demo::run(a),
        Cmd::Generate(a) => cmd::generate::run(a),
        Cmd::Train(a) => cmd::train::run(a),
        Cmd::Eval(a) => cmd::eval::run(a),
        Cmd::Paper(a) => cmd::paper::run(a),
        Cmd::Priors(a) => cmd::priors::run(a),
        Cmd::Safety(a) => cmd::safety::run(a),
        Cmd::Study(a) => cmd::study::run(a),
        Cmd::Cells(a) => cmd::cells::run(a),
        Cmd::Record(a) => cmd::record::run(a),
        Cmd::Replay(a) => cmd::replay::run(a),
        Cmd::Bench(a) => cmd::bench::run(a),
        Cmd::Report(a) => cmd::report::run(a),
    };
    match result {
        Ok(()) => std::process::ExitCode::SUCCESS,
        Err(e) => {
            // The error chain in one line, each cause once (typed errors already quote their
            // source); a user's bad input is not a crash, so no backtrace.
            let mut msg = e.to_string();
            for cause in e.chain().skip(1) {
                let c = cause.to_string();
                if !msg.contains(&c) {
                    msg = format!("{msg}: {c}");
                }
            }
            eprintln!("error: {msg}");
            std::process::ExitCode::FAILURE
        }
    }
}
