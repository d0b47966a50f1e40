//! `harness`: the simulation-validation harness for the task-dependent grasp
//! metric. See the README for the commands and exit codes.

mod check_cmd;
mod golden;
mod gws_cmd;
mod plot;
mod replay_cmd;
mod run_cmd;
mod sim_bridge;
mod sim_hook;
mod solve_cmd;
mod table;

use std::path::PathBuf;
use std::process::ExitCode;

use clap::{Parser, Subcommand};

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
}

/// An error that is the user's input's fault (exit code 2).
#[derive(Debug)]
pub struct BadInput(pub anyhow::Error);

impl std::fmt::Display for BadInput {
    fn fmt(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
        write!(f, "{:#}", self.0)
    }
}

impl std::error::Error for BadInput {}

#[derive(Parser)]
#[command(name = "harness", version, about = "Task-dependent grasp metric (SOCP) with simulation validation")]
struct Cli {
    #[command(subcommand)]
    command: Command,
}

#[derive(Subcommand)]
enum Command {
    /// Solve one instantaneous problem file (SPEC section 7).
    Solve {
        /// The problem file (TOML, or JSON for a .json extension).
        file: PathBuf,
        /// Print one JSON object instead of a table.
        #[arg(long)]
        json: bool,
    },
    /// Run scenarios: eta along the motion, results.json, eta.csv, plots.
    Run {
        /// Scenario files or directories (default: every scenario under scenarios/).
        inputs: Vec<PathBuf>,
        /// Output directory.
        #[arg(long, default_value = "out")]
        out: PathBuf,
        /// Skip the simulation check.
        #[arg(long)]
        no_sim: bool,
        /// Skip the recorders (MCAP, Rerun).
        #[arg(long)]
        no_log: bool,
        /// Write each pose's problem file under OUT/<scenario>/problems/.
        #[arg(long)]
        dump_problems: bool,
    },
    /// Check scenario files without solving.
    Validate {
        /// Scenario files or directories.
        #[arg(required = true)]
        inputs: Vec<PathBuf>,
    },
    /// Regression check: run scenarios headless and compare with the golden baselines.
    Check {
        /// Scenario files or directories (default: every scenario under scenarios/).
        inputs: Vec<PathBuf>,
        /// Write or update the goldens (and print what changed) instead of comparing.
        #[arg(long)]
        bless: bool,
        /// A scenario without a golden fails the check.
        #[arg(long)]
        strict: bool,
        /// Write JUnit XML (one test case per scenario case) to this file.
        #[arg(long)]
        junit: Option<PathBuf>,
        /// Write a Markdown summary to this file.
        #[arg(long)]
        summary: Option<PathBuf>,
    },
    /// Rebuild the Rerun recording of a run from its MCAP log (exit 4: damaged log).
    Replay {
        /// The run's log (OUT/<scenario>/run.mcap).
        log: PathBuf,
        /// Write the recording to this .rrd file.
        #[arg(long, required_unless_present = "spawn")]
        rrd: Option<PathBuf>,
        /// Stream it to a Rerun viewer started from PATH (needs the viewer installed).
        #[arg(long)]
        spawn: bool,
    },
    /// The grasp wrench space at one pose, restricted to 2 or 3 wrench axes.
    Gws {
        /// The scenario file.
        scenario: PathBuf,
        /// Case id, as in results.json (e.g. "x_E=0.12/lift").
        #[arg(long)]
        case: String,
        /// Pose index along the motion.
        #[arg(long)]
        pose: usize,
        /// Wrench axes of {b}: fx, fy, fz, tx, ty, tz.
        #[arg(long, default_value = "fx,fz,ty")]
        axes: String,
        /// Number of directions (even angles in 2D, a Fibonacci sphere in 3D).
        #[arg(long, default_value_t = 2000)]
        directions: usize,
        /// Restrict to the plane AXIS=VALUE (e.g. ty=0).
        #[arg(long)]
        slice: Option<String>,
        /// Output directory.
        #[arg(long, default_value = "out")]
        out: PathBuf,
        /// Skip the recordings (gws.mcap, gws.rrd).
        #[arg(long)]
        no_log: bool,
    },
}

fn run(cli: Cli) -> anyhow::Result<u8> {
    match cli.command {
        Command::Solve { file, json } => solve_cmd::run(&file, json),
        Command::Run { inputs, out, no_sim, no_log, dump_problems } => {
            run_cmd::run(&run_cmd::RunOptions { inputs, out, no_sim, no_log, dump_problems })
        }
        Command::Validate { inputs } => run_cmd::validate(&inputs),
        Command::Check { inputs, bless, strict, junit, summary } => {
            check_cmd::run(&check_cmd::CheckOptions { inputs, bless, strict, junit, summary })
        }
        Command::Replay { log, rrd, spawn } => replay_cmd::run(&log, rrd.as_deref(), spawn),
        Command::Gws { scenario, case, pose, axes, directions, slice, out, no_log } => {
            gws_cmd::run(&gws_cmd::GwsOptions { scenario, case, pose, axes, directions, slice, out, no_log })
        }
    }
}

fn main() -> ExitCode {
    let cli = Cli::parse();
    match run(cli) {
        Ok(code) => ExitCode::from(code),
        Err(e) => {
            if let Some(bad) = e.downcast_ref::<BadInput>() {
                eprintln!("error: {bad}");
                ExitCode::from(exit::BAD_INPUT)
            } else {
                eprintln!("internal error: {e:#}");
                ExitCode::from(exit::INTERNAL)
            }
        }
    }
}
