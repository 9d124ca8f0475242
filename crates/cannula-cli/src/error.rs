//! The error of a subcommand. Library errors are kept typed until here; `Display` is the one
//! place where they become the message printed as `error: <message>`, naming the file, the
//! key and the problem.

use cannula::ftl::DeploymentError;
use cannula::io::InputError;
use cannula::study::design::NoDesign;
use cannula::study::optimize::OptimizeError;
use cannula::study::paper::StudyError;
use cannula::study::sweep::SweepError;
use cannula::SolveError;

/// A failed command.
#[derive(Debug, thiserror::Error)]
#[non_exhaustive]
pub enum CliError {
    /// The input file could not be read or is invalid.
    #[error(transparent)]
    Input(#[from] InputError),
    /// The file's configuration could not be solved.
    #[error("{file}: {source}")]
    Solve {
        /// The input file, as given.
        file: String,
        /// The solver's error.
        #[source]
        source: SolveError,
    },
    /// The file's deployment could not be solved.
    #[error("{file}: {source}")]
    Deployment {
        /// The input file, as given.
        file: String,
        /// The deployment's error.
        #[source]
        source: DeploymentError,
    },
    /// A sweep could not be built or run.
    #[error("{file}: {source}")]
    Sweep {
        /// The input file, as given.
        file: String,
        /// The sweep's error.
        #[source]
        source: SweepError,
    },
    /// No design of the task's catalog is feasible (the nearest miss in the message).
    #[error("{file}: {source}")]
    Design {
        /// The task file, as given.
        file: String,
        /// Why, with the nearest miss.
        #[source]
        source: Box<NoDesign>,
    },
    /// The optimisation of a deployment failed (bad settings, target or start; nothing
    /// feasible).
    #[error("{file}: {source}")]
    Optimize {
        /// The input file, as given.
        file: String,
        /// The optimiser's error.
        #[source]
        source: OptimizeError,
    },
    /// The paper's study failed.
    #[error("reproduce: {0}")]
    Study(#[source] StudyError),
    /// A command-line flag has a bad value.
    #[error("--{flag}: {problem}")]
    Flag {
        /// The flag, without its dashes.
        flag: String,
        /// What is wrong.
        problem: String,
    },
    /// A file or folder could not be written.
    #[error("{}: cannot {what}: {source}", .path.display())]
    Write {
        /// The path.
        path: std::path::PathBuf,
        /// What was being done ("write the file", "create the folder" …).
        what: String,
        /// The system's error.
        #[source]
        source: std::io::Error,
    },
    /// An output path that cannot take the output: a folder where a file is expected, a
    /// socket, a block device, a file where a folder is expected.
    #[error("{}: cannot {what}: {problem}", .path.display())]
    Output {
        /// The path, as given.
        path: std::path::PathBuf,
        /// What was to be done ("write the file", "create the folder").
        what: String,
        /// What the path is, and what it should be.
        problem: String,
    },
    /// Anything else, as a complete message.
    #[error("{0}")]
    Message(String),
}

impl CliError {
    /// An error with this complete message.
    pub fn new(message: impl Into<String>) -> Self {
        CliError::Message(message.into())
    }

    /// A bad value of flag `--flag`.
    pub fn flag(flag: impl Into<String>, problem: impl Into<String>) -> Self {
        CliError::Flag {
            flag: flag.into(),
            problem: problem.into(),
        }
    }
}
