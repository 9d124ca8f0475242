//! The `cannula` command: solve concentric tube robots and analyse follow-the-leader
//! deployment. Input files follow docs/file-format.md, the JSON output docs/json-output.md.
//!
//! Each subcommand lives in its own module under `commands/` and returns the complete text
//! for standard output, which is printed only when the command succeeds (on standard error
//! instead when an output file went to standard output, `-o -`); errors go to standard error
//! as `error: <message>` with exit status 1. SIGINT, SIGTERM and SIGHUP remove the
//! temporary files of unfinished outputs and exit with status 128 + the signal's number
//! (docs/limits.md "Output paths").

mod commands;
mod destination;
mod error;
mod findings;
mod outdir;
mod output;
mod plot;
mod plot3d;
mod progress;
mod report;
mod scurve;
mod shapes;
mod temporaries;
mod view;

use std::io::Write;
use std::process::ExitCode;

use clap::{Parser, Subcommand};

/// Mechanics of concentric tube robots.
#[derive(Debug, Parser)]
#[command(name = "cannula", version, about, long_about = None)]
struct Cli {
    #[command(subcommand)]
    command: Command,
}

#[derive(Debug, Subcommand)]
enum Command {
    /// Solve the robot's shape in the file's [configuration]
    Solve(commands::solve::SolveArgs),
    /// Analyse the file's [deployment]: follow-the-leader error E, exact-FTL verdict, λ
    Ftl(commands::ftl::FtlArgs),
    /// Plan a deployment that reaches the file's [configuration] following the leader
    Plan(commands::plan::PlanArgs),
    /// Find the deployment to the file's [configuration] with the least follow-the-leader error
    Optimize(commands::optimize::OptimizeArgs),
    /// Regenerate the paper's study (Fig. 3–5) as plots, data and a report
    Reproduce(commands::reproduce::ReproduceArgs),
    /// Vary one input of a file and write E or the tip position against it
    Sweep(commands::sweep::SweepArgs),
    /// Choose catalog tubes and a follow-the-leader deployment that reach a target
    Design(commands::design::DesignArgs),
    /// Trace every equilibrium as one tube's rotation runs over a full turn: folds and snaps
    Branches(commands::branches::BranchesArgs),
    /// Can the tubes snap at the file's extensions, however they are turned?
    Stability(commands::stability::StabilityArgs),
    /// Cycle one tube's rotation under the file's [friction]: the hysteresis loop, its width,
    /// dead band and energy per cycle
    Hysteresis(commands::hysteresis::HysteresisArgs),
    /// Write an interactive 3-D page (self-contained HTML) of the file's deployment or shape
    View(commands::view::ViewArgs),
    /// Fit a tube's precurvature profile to its measured free centreline (a CSV of points)
    TubeFromShape(commands::tube_from_shape::TubeFromShapeArgs),
}

impl Command {
    fn run(&self) -> Result<String, error::CliError> {
        match self {
            Command::Solve(args) => commands::solve::run(args),
            Command::Ftl(args) => commands::ftl::run(args),
            Command::Plan(args) => commands::plan::run(args),
            Command::Optimize(args) => commands::optimize::run(args),
            Command::Reproduce(args) => commands::reproduce::run(args),
            Command::Sweep(args) => commands::sweep::run(args),
            Command::Design(args) => commands::design::run(args),
            Command::Branches(args) => commands::branches::run(args),
            Command::Stability(args) => commands::stability::run(args),
            Command::Hysteresis(args) => commands::hysteresis::run(args),
            Command::View(args) => commands::view::run(args),
            Command::TubeFromShape(args) => commands::tube_from_shape::run(args),
        }
    }
}

fn main() -> ExitCode {
    temporaries::remove_on_signals();
    let cli = Cli::parse();
    match cli.command.run() {
        // An output file took standard output: the command's text goes to standard error.
        Ok(text) if destination::stdout_taken() => {
            eprint!("{text}");
            ExitCode::SUCCESS
        }
        Ok(text) => {
            let mut stdout = std::io::stdout().lock();
            match stdout
                .write_all(text.as_bytes())
                .and_then(|()| stdout.flush())
            {
                Ok(()) => ExitCode::SUCCESS,
                // The reader went away (e.g. `| head`): nothing more to say.
                Err(e) if e.kind() == std::io::ErrorKind::BrokenPipe => ExitCode::SUCCESS,
                Err(e) => {
                    eprintln!("error: cannot write to standard output: {e}");
                    ExitCode::FAILURE
                }
            }
        }
        Err(e) => {
            eprintln!("error: {e}");
            ExitCode::FAILURE
        }
    }
}
