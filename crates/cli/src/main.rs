//! `crashkit`: the command-line interface. It parses arguments, reads input files, calls
//! the library crates and writes results; it holds no models of its own.

/// `outln!` that ends the command with exit code 1 when stdout cannot be written.
macro_rules! outln {
    () => { $crate::output::write_stdout(format_args!(""), true) };
    ($($t:tt)*) => { $crate::output::write_stdout(format_args!($($t)*), true) };
}

/// `print!` that ends the command with exit code 1 when stdout cannot be written.
#[allow(unused_macros)]
macro_rules! out {
    ($($t:tt)*) => { $crate::output::write_stdout(format_args!($($t)*), false) };
}

/// `errln!` that never fails (a full stderr keeps the command's exit code).
macro_rules! errln {
    ($($t:tt)*) => { $crate::output::write_stderr(format_args!($($t)*)) };
}

mod budget;
mod error;
#[cfg(all(test, unix))]
mod fuzz;
mod interrupt;
mod output;
mod progress;
mod results;
mod run_info;
mod table;

mod assess_cmd;
mod hbm_cmd;
mod injury_cmd;
mod pulse_cmd;
mod rate_cmd;
mod solve_cmd;
mod study_cmd;
mod validate_cmd;
mod vru_cmd;

use clap::{Parser, Subcommand};

/// crashkit: prospective traffic-safety assessment (SAFE-UP D5.8 method).
#[derive(Parser, Debug)]
#[command(name = "crashkit", version, about, long_about = None)]
struct Cli {
    #[command(subcommand)]
    command: Command,
}

#[derive(Subcommand, Debug)]
enum Command {
    /// Injury criteria (HIC, BrIC), CFC filtering and injury risk functions.
    #[command(subcommand)]
    Injury(injury_cmd::InjuryCmd),
    /// Crash pulses: generate from the eigenvector model, inspect, fit a basis, plot.
    #[command(subcommand)]
    Pulse(pulse_cmd::PulseCmd),
    /// Run an explicit-dynamics model file.
    Solve(solve_cmd::SolveArgs),
    /// ISO/TS 18571 objective rating of a model curve against test data.
    Rate(rate_cmd::RateArgs),
    /// Human body models F50 and M50: run one occupant case, export the solver model.
    #[command(subcommand)]
    Hbm(hbm_cmd::HbmCmd),
    /// Run the PMHS validation cases on the body models and rate them (ISO/TS 18571).
    Validate(validate_cmd::ValidateArgs),
    /// VRU scenario simulation and safety-benefit assessment (Demos 2-4).
    #[command(subcommand)]
    Vru(vru_cmd::VruCmd),
    /// Demo 1: run the occupant simulation matrix (Table 7) with its dose-response benefit.
    Matrix(study_cmd::MatrixArgs),
    /// Demo 1: pulse-severity / pulse-shape sweep of one configuration.
    Sweep(study_cmd::SweepArgs),
    /// Join shard results folders of a matrix or sweep.
    Merge(study_cmd::MergeArgs),
    /// Restraint comparison report of a matrix or sweep results folder.
    Report(study_cmd::ReportArgs),
}

/// Restores the default SIGPIPE action, so `crashkit ... | head` ends quietly like other
/// Unix tools instead of failing on a closed stdout (Rust ignores SIGPIPE by default).
#[cfg(unix)]
fn default_sigpipe() {
    // SAFETY: called once at start-up before any thread exists; SIG_DFL is a valid action.
    unsafe {
        libc::signal(libc::SIGPIPE, libc::SIG_DFL);
    }
}

#[cfg(not(unix))]
fn default_sigpipe() {}

fn main() {
    default_sigpipe();
    let cli = Cli::parse();
    let result = match cli.command {
        Command::Injury(c) => injury_cmd::run(c),
        Command::Pulse(c) => pulse_cmd::run(c),
        Command::Solve(a) => solve_cmd::run(a),
        Command::Rate(a) => rate_cmd::run(a),
        Command::Hbm(c) => hbm_cmd::run(c),
        Command::Validate(a) => validate_cmd::run(a),
        Command::Vru(c) => vru_cmd::run(c),
        Command::Matrix(a) => study_cmd::matrix(a),
        Command::Sweep(a) => study_cmd::sweep(a),
        Command::Merge(a) => study_cmd::merge(a),
        Command::Report(a) => study_cmd::report(a),
    };
    if let Err(e) = result {
        errln!("error: {}", input_text::cut_long_tokens(&e.message));
        std::process::exit(e.code);
    }
}
