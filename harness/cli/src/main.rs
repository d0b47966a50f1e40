//! `harness`: the simulation-validation harness for the task-dependent grasp
//! metric. It parses the command line, calls the library crates, prints and
//! exits (README: commands and exit codes); every output file is
//! grasp-output's, written whole or not at all.

mod args;
mod check_cmd;
mod export_cmd;
mod gws_cmd;
mod new_cmd;
mod plan_cmd;
mod replay_cmd;
mod run_cmd;
mod solve_cmd;
mod table;

use std::process::ExitCode;

use clap::Parser;
use grasp_io::{errln, IoError};

use args::{Cli, Command};

/// Exit codes (documented in the README).
pub mod exit {
    /// Everything ran; every check that was expected to pass passed.
    pub const OK: u8 = 0;
    /// A check that was expected to pass failed.
    pub const CHECK_FAILED: u8 = 1;
    /// Bad input: a file that cannot be read or is not valid.
    pub const BAD_INPUT: u8 = 2;
    /// An internal error (a bug, or an output that could not be written).
    pub const INTERNAL: u8 = 3;
    /// `harness replay`: the MCAP log is damaged (cut short or unreadable in
    /// part); what could be read was replayed and the loss reported on stderr.
    pub const DAMAGED_LOG: u8 = 4;
    /// Standard output was closed early (`harness solve --json | head`): the
    /// harness stops quietly, as a program killed by SIGPIPE would (128 + 13).
    pub const BROKEN_PIPE: u8 = 141;
}

/// An error in the binary's own arguments that is the user's fault (exit
/// code 2); the library crates' errors are classified by
/// [`grasp_pipeline::is_bad_input`] and their own `is_bad_input`.
#[derive(Debug)]
pub struct BadInput(pub String);

impl std::fmt::Display for BadInput {
    fn fmt(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
        f.write_str(&self.0)
    }
}

impl std::error::Error for BadInput {}

/// A bad-input error with this message.
pub fn bad(message: impl Into<String>) -> anyhow::Error {
    BadInput(message.into()).into()
}

fn run(cli: Cli) -> anyhow::Result<u8> {
    if let Some(jobs) = cli.jobs {
        if jobs == 0 {
            return Err(bad("--jobs: give at least 1 thread"));
        }
        rayon::ThreadPoolBuilder::new().num_threads(jobs).build_global()?;
    }
    match cli.command {
        Command::Solve { file, json, gradients } => solve_cmd::run(&file, json, gradients),
        Command::Run(a) => run_cmd::run(&a),
        Command::Validate { inputs, strict } => run_cmd::validate(&inputs, strict),
        Command::New { list: true, .. } => new_cmd::list(),
        Command::New { name, like, dir, .. } => {
            new_cmd::run(name.as_deref().unwrap_or_default(), &like, dir.as_deref())
        }
        Command::Check(a) => check_cmd::run(&a),
        Command::Plan(a) => plan_cmd::run(&a),
        Command::Merge { shards, out } => {
            for m in grasp_output::merge::merge(&shards, &out)? {
                grasp_io::outln!(
                    "{}: merged {} shards, {} cases ({}) -> {}",
                    m.name,
                    m.shards,
                    m.cases,
                    m.file,
                    m.dir.display()
                )?;
            }
            Ok(exit::OK)
        }
        Command::Replay { log, rrd, spawn } => replay_cmd::run(&log, rrd.as_deref(), spawn),
        Command::Gws(a) => gws_cmd::run(&a),
        Command::ExportMjcf { scenario, case, pose, out } => export_cmd::run(&scenario, &case, pose, out.as_deref()),
    }
}

/// The file error in `e`'s chain, also where it sits inside an `io::Error`
/// (a writer handing back the error of the file it writes).
fn io_error(e: &anyhow::Error) -> Option<&IoError> {
    // the library errors keep it as their source (not transparent), so it is in the chain
    e.chain().find_map(|c| {
        c.downcast_ref::<IoError>()
            .or_else(|| c.downcast_ref::<std::io::Error>().and_then(|io| io.get_ref()?.downcast_ref::<IoError>()))
    })
}

/// The one classification of every command's errors: bad input (exit 2) or internal (exit 3).
fn exit_code(e: &anyhow::Error) -> u8 {
    let bad_input = e.chain().any(|c| {
        c.is::<BadInput>()
            || c.downcast_ref::<grasp_output::OutputError>().is_some_and(grasp_output::OutputError::is_bad_input)
            || c.downcast_ref::<grasp_plan::PlanError>().is_some_and(grasp_plan::PlanError::is_bad_input)
    });
    if bad_input || grasp_pipeline::is_bad_input(e.as_ref()) {
        exit::BAD_INPUT
    } else {
        exit::INTERNAL
    }
}

/// Reports `e` once and returns the exit code: a closed standard output is
/// 141 and says nothing; a file that could not be written is said alone
/// ("disk full while writing out/drawer/run.rrd"), without the layers above it.
fn report(e: &anyhow::Error) -> u8 {
    if let Some(io) = io_error(e) {
        if io.is_broken_pipe() {
            return exit::BROKEN_PIPE;
        }
        let _ = errln!("error: {io}");
        // an input that cannot be read is the input's fault; an output that cannot be written is not
        return if matches!(io, IoError::Read { .. }) { exit::BAD_INPUT } else { exit::INTERNAL };
    }
    let code = exit_code(e);
    let _ = if code == exit::BAD_INPUT { errln!("error: {e:#}") } else { errln!("internal error: {e:#}") };
    code
}

fn main() -> ExitCode {
    let cli = match Cli::try_parse() {
        Ok(cli) => cli,
        Err(e) => {
            // usage errors to stderr with 2; --help and --version to stdout, checked like every print
            if e.use_stderr() {
                let _ = e.print();
                return ExitCode::from(exit::BAD_INPUT);
            }
            let printed = grasp_io::out!("{}", e.render()).and_then(|()| grasp_io::stdio::flush_stdout());
            return ExitCode::from(match printed {
                Ok(()) => exit::OK,
                Err(io) => report(&io.into()),
            });
        }
    };
    let outcome = run(cli).and_then(|code| {
        grasp_io::stdio::flush_stdout()?;
        Ok(code)
    });
    ExitCode::from(match outcome {
        Ok(code) => code,
        Err(e) => report(&e),
    })
}
