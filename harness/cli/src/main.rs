//! `harness`: the simulation-validation harness for the task-dependent grasp
//! metric. See the README for the commands and exit codes.

mod check_cmd;
mod gws_cmd;
mod merge_cmd;
mod new_cmd;
mod plan_cmd;
mod plan_map;
mod plot;
mod replay_cmd;
mod run_cmd;
mod solve_cmd;
mod sweep;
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
    /// Standard output was closed early (`harness solve --json | head`): the
    /// harness stops quietly, as a program killed by SIGPIPE would (128 + 13).
    pub const BROKEN_PIPE: i32 = 141;
}

/// An error in the binary's own arguments that is the user's fault (exit
/// code 2); the library crates' errors are classified by
/// [`grasp_pipeline::is_bad_input`].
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
    /// Threads for the cases of `run` and `check` and the probes of `gws`
    /// (default: every core). Results are the same whatever the number.
    #[arg(long, global = true, value_name = "N")]
    jobs: Option<usize>,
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
        /// Skip the plots (eta.svg, eta.png).
        #[arg(long)]
        no_plots: bool,
        /// Write each pose's problem file under OUT/<scenario>/problems/.
        #[arg(long)]
        dump_problems: bool,
        /// Run shard I of N (0-based): a contiguous slice of the cases of all the
        /// scenarios given; `harness merge` combines the shards' --out folders.
        #[arg(long, value_name = "I/N")]
        shard: Option<sweep::Shard>,
        /// For big sweeps: every pose in poses.csv.gz only (results.json keeps each
        /// case's global result and verdict, without its poses; no eta.csv).
        #[arg(long)]
        compact: bool,
        /// Write every timing field (solve_us, wall_ms, ...) as 0, so that two runs
        /// (or a merge and a run) compare byte for byte.
        #[arg(long)]
        zero_timings: bool,
        /// Add each finger's wrench at the optimum ({b}: fx_n ... tz_nm) to poses.csv.gz.
        #[arg(long)]
        wrenches: bool,
    },
    /// Write a commented starting scenario, copied from a shipped one.
    New {
        /// The new scenario's name (its file NAME.toml and its output folder).
        name: String,
        /// The shipped scenario to start from.
        #[arg(long, default_value = "door_handle")]
        like: String,
        /// Where to write NAME.toml (default: scenarios/ when it exists, else the current directory).
        #[arg(long)]
        dir: Option<PathBuf>,
    },
    /// Check scenario files without solving.
    Validate {
        /// Scenario files or directories.
        #[arg(required = true)]
        inputs: Vec<PathBuf>,
        /// Warnings about what a scenario means (a support that touches nothing, a joint
        /// off the motion's axis) are errors (exit 2).
        #[arg(long)]
        strict: bool,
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
        /// Check shard I of N (0-based) of the cases (a CI matrix), as `run --shard`.
        #[arg(long, value_name = "I/N")]
        shard: Option<sweep::Shard>,
    },
    /// Combine the output folders of `run --shard I/N` (every shard once) into
    /// what one run would have written.
    Merge {
        /// The shards' output folders (the --out of each `run --shard`).
        #[arg(required = true)]
        shards: Vec<PathBuf>,
        /// Output directory.
        #[arg(long)]
        out: PathBuf,
    },
    /// Where to grasp: rank finger placements by eta* over the whole motion (SPEC section 11).
    Plan {
        /// The scenario file.
        scenario: PathBuf,
        /// Candidates file (JSON list of {"id", "fingers": {"c1": {"at", "approach"}}});
        /// default: sample from the scenario's [plan] table.
        #[arg(long, value_name = "FILE")]
        candidates: Option<PathBuf>,
        /// The variant to plan of a scenario with swept parameters, as in case ids (e.g. "x_c=0.2").
        #[arg(long, value_name = "PARAMS")]
        variant: Option<String>,
        /// How many of the best per task to keep and print.
        #[arg(long, default_value_t = 10, value_name = "K")]
        top: usize,
        /// Print every candidate as JSON, in file order, instead of the table.
        #[arg(long)]
        json: bool,
        /// Output directory (OUT/<scenario>/plan/).
        #[arg(long, default_value = "out")]
        out: PathBuf,
        /// Skip the simulation check of the best placements.
        #[arg(long)]
        no_sim: bool,
        /// Skip the map's recordings (map.rrd, map.mcap).
        #[arg(long)]
        no_log: bool,
        /// Refine the best K of each task by a local search over the fingers' surface
        /// coordinates; the best placement written is then the refined one.
        #[arg(long)]
        refine: bool,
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
    if let Some(jobs) = cli.jobs {
        if jobs == 0 {
            return Err(BadInput(anyhow::anyhow!("--jobs: give at least 1 thread")).into());
        }
        rayon::ThreadPoolBuilder::new().num_threads(jobs).build_global()?;
    }
    match cli.command {
        Command::Solve { file, json } => solve_cmd::run(&file, json),
        Command::Run {
            inputs,
            out,
            no_sim,
            no_log,
            no_plots,
            dump_problems,
            shard,
            compact,
            zero_timings,
            wrenches,
        } => run_cmd::run(&run_cmd::RunOptions {
            inputs,
            out,
            no_sim,
            no_log,
            no_plots,
            dump_problems,
            shard,
            compact,
            zero_timings,
            wrenches,
        }),
        Command::Validate { inputs, strict } => run_cmd::validate(&inputs, strict),
        Command::New { name, like, dir } => new_cmd::run(&name, &like, dir.as_deref()),
        Command::Check { inputs, bless, strict, junit, summary, shard } => {
            check_cmd::run(&check_cmd::CheckOptions { inputs, bless, strict, junit, summary, shard })
        }
        Command::Plan { scenario, candidates, variant, top, json, out, no_sim, no_log, refine } => {
            plan_cmd::run(&plan_cmd::PlanOptions {
                scenario,
                candidates,
                variant,
                top,
                json,
                out,
                no_sim,
                no_log,
                refine,
            })
        }
        Command::Merge { shards, out } => merge_cmd::run(&shards, &out),
        Command::Replay { log, rrd, spawn } => replay_cmd::run(&log, rrd.as_deref(), spawn),
        Command::Gws { scenario, case, pose, axes, directions, slice, out, no_log } => {
            gws_cmd::run(&gws_cmd::GwsOptions { scenario, case, pose, axes, directions, slice, out, no_log })
        }
    }
}

/// The one classification of every command's errors: bad input (exit 2) or internal (exit 3).
fn exit_code(e: &anyhow::Error) -> u8 {
    let err: &(dyn std::error::Error + 'static) = e.as_ref();
    let plan_bad =
        e.chain().any(|c| c.downcast_ref::<grasp_plan::PlanError>().is_some_and(grasp_plan::PlanError::is_bad_input));
    if e.downcast_ref::<BadInput>().is_some() || plan_bad || grasp_pipeline::is_bad_input(err) {
        exit::BAD_INPUT
    } else {
        exit::INTERNAL
    }
}

/// `println!` panics when standard output is a closed pipe; end quietly instead.
fn quiet_on_broken_pipe() {
    let default = std::panic::take_hook();
    std::panic::set_hook(Box::new(move |info| {
        let message = info
            .payload()
            .downcast_ref::<String>()
            .map(String::as_str)
            .or_else(|| info.payload().downcast_ref::<&str>().copied())
            .unwrap_or_default();
        if message.starts_with("failed printing to stdout") && message.contains("Broken pipe") {
            std::process::exit(exit::BROKEN_PIPE);
        }
        default(info);
    }));
}

fn main() -> ExitCode {
    quiet_on_broken_pipe();
    let cli = Cli::parse();
    match run(cli) {
        Ok(code) => ExitCode::from(code),
        Err(e) => {
            let code = exit_code(&e);
            if code == exit::BAD_INPUT {
                eprintln!("error: {e:#}");
            } else {
                eprintln!("internal error: {e:#}");
            }
            ExitCode::from(code)
        }
    }
}
