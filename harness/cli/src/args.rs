//! The command line: one `#[derive(Args)]` group per set of options that
//! several commands share, flattened where they apply, and each command's
//! options turned into the library's options in one place.

use std::path::PathBuf;

use clap::{Args, Parser, Subcommand};
use grasp_output::shard::Shard;

/// The harness's command line.
#[derive(Parser)]
#[command(name = "harness", version, about = "Task-dependent grasp metric (SOCP) with simulation validation")]
pub struct Cli {
    /// Threads for the cases of `run` and `check` and the probes of `gws`
    /// (default: every core). Results are the same whatever the number.
    #[arg(long, global = true, value_name = "N")]
    pub jobs: Option<usize>,
    /// The command.
    #[command(subcommand)]
    pub command: Command,
}

/// Scenario files or folders (default: every scenario under scenarios/).
#[derive(Args, Clone)]
pub struct Scenarios {
    /// Scenario files or directories (default: every scenario under scenarios/).
    pub inputs: Vec<PathBuf>,
}

/// Where outputs go.
#[derive(Args, Clone)]
pub struct Out {
    /// Output directory.
    #[arg(long, default_value = "out")]
    pub out: PathBuf,
}

/// `--shard I/N`.
#[derive(Args, Clone, Copy)]
pub struct ShardArg {
    /// Shard I of N (0-based): a contiguous slice of the cases of all the
    /// scenarios given; `harness merge` combines the shards' --out folders.
    #[arg(long, value_name = "I/N")]
    pub shard: Option<Shard>,
}

/// What a command may skip.
#[derive(Args, Clone, Copy)]
pub struct Skips {
    /// Skip the simulation check.
    #[arg(long)]
    pub no_sim: bool,
    /// Skip the recordings (MCAP, Rerun).
    #[arg(long)]
    pub no_log: bool,
}

/// `harness run`.
#[derive(Args)]
pub struct RunArgs {
    #[command(flatten)]
    pub scenarios: Scenarios,
    #[command(flatten)]
    pub out: Out,
    #[command(flatten)]
    pub skips: Skips,
    /// Skip the plots (eta.svg, eta.png).
    #[arg(long)]
    pub no_plots: bool,
    /// Write each pose's problem file under OUT/<scenario>/problems/.
    #[arg(long)]
    pub dump_problems: bool,
    #[command(flatten)]
    pub shard: ShardArg,
    /// For big sweeps: every pose in poses.csv.gz only (results.json keeps each
    /// case's global result and verdict, without its poses; no eta.csv).
    #[arg(long)]
    pub compact: bool,
    /// Write every timing field (solve_us, wall_ms, ...) as 0, so that two runs
    /// (or a merge and a run) compare byte for byte.
    #[arg(long)]
    pub zero_timings: bool,
    /// Add each finger's wrench at the optimum ({b}: fx_n ... tz_nm) to poses.csv.gz.
    #[arg(long)]
    pub wrenches: bool,
    /// The derivatives of eta at every optimal pose (`gradients` of each pose in
    /// results.json) and of eta* at its argmin (`global_gradients`); docs/gradients.md.
    #[arg(long)]
    pub gradients: bool,
}

impl RunArgs {
    /// The output layer's options.
    #[must_use]
    pub fn output_options(&self) -> grasp_output::run::RunOptions {
        grasp_output::run::RunOptions {
            out: self.out.out.clone(),
            simulate: !self.skips.no_sim,
            log: !self.skips.no_log,
            plots: !self.no_plots,
            dump_problems: self.dump_problems,
            shard: self.shard.shard,
            compact: self.compact,
            zero_timings: self.zero_timings,
            wrenches: self.wrenches,
        }
    }
}

/// `harness check`.
#[derive(Args)]
pub struct CheckArgs {
    #[command(flatten)]
    pub scenarios: Scenarios,
    /// Write or update the goldens (and print what changed) instead of comparing.
    #[arg(long)]
    pub bless: bool,
    /// A scenario without a golden fails the check.
    #[arg(long)]
    pub strict: bool,
    /// Write JUnit XML (one test case per scenario case) to this file.
    #[arg(long)]
    pub junit: Option<PathBuf>,
    /// Write a Markdown summary to this file.
    #[arg(long)]
    pub summary: Option<PathBuf>,
    #[command(flatten)]
    pub shard: ShardArg,
}

/// `harness plan`.
#[derive(Args)]
pub struct PlanArgs {
    /// The scenario file.
    pub scenario: PathBuf,
    /// Candidates file (JSON list of {"id", "fingers": {"c1": {"at", "approach"}}});
    /// default: sample from the scenario's [plan] table.
    #[arg(long, value_name = "FILE")]
    pub candidates: Option<PathBuf>,
    /// The variant to plan of a scenario with swept parameters, as in case ids (e.g. "x_c=0.2").
    #[arg(long, value_name = "PARAMS")]
    pub variant: Option<String>,
    /// How many of the best per task to keep and print.
    #[arg(long, default_value_t = 10, value_name = "K")]
    pub top: usize,
    /// Print every candidate as JSON, in file order, instead of the table.
    #[arg(long)]
    pub json: bool,
    #[command(flatten)]
    pub out: Out,
    #[command(flatten)]
    pub skips: Skips,
    /// Refine the best K of each task by a local search over the fingers' surface
    /// coordinates; the best placement written is then the refined one.
    #[arg(long)]
    pub refine: bool,
    /// How --refine moves a placement: projected gradient ascent on the object's
    /// surface (`gradient`) or a compass search without derivatives (`compass`).
    #[arg(long, value_enum, default_value_t = RefineArg::Gradient, value_name = "METHOD", requires = "refine")]
    pub refine_method: RefineArg,
}

/// `--refine-method`.
#[derive(Clone, Copy, Debug, PartialEq, Eq, clap::ValueEnum)]
pub enum RefineArg {
    /// Projected gradient ascent from d eta / d position at the pose of the minimum.
    Gradient,
    /// A compass (pattern) search over the surface coordinates.
    Compass,
}

/// `harness gws`.
#[derive(Args)]
pub struct GwsArgs {
    /// The scenario file.
    pub scenario: PathBuf,
    /// Case id, as in results.json (e.g. "x_E=0.12/lift").
    #[arg(long)]
    pub case: String,
    /// Pose index along the motion.
    #[arg(long)]
    pub pose: usize,
    /// Wrench axes of {b}: fx, fy, fz, tx, ty, tz [default: fx,fz,ty; where the set is
    /// unbounded along those (a hinge), axes along which it is bounded].
    #[arg(long)]
    pub axes: Option<String>,
    /// Number of directions (even angles in 2D, a Fibonacci sphere in 3D).
    #[arg(long, default_value_t = 2000)]
    pub directions: usize,
    /// Restrict to the plane AXIS=VALUE (e.g. ty=0).
    #[arg(long)]
    pub slice: Option<String>,
    #[command(flatten)]
    pub out: Out,
    /// Skip the recordings (gws.mcap, gws.rrd).
    #[arg(long)]
    pub no_log: bool,
}

/// The commands.
#[derive(Subcommand)]
pub enum Command {
    /// Solve one instantaneous problem file (docs/problem-format.md).
    Solve {
        /// The problem file (TOML, or JSON for a .json extension).
        file: PathBuf,
        /// Print one JSON object instead of a table.
        #[arg(long)]
        json: bool,
        /// Also the derivatives of eta with respect to every datum (docs/gradients.md):
        /// a `gradients` object beside `eta` in --json. A problem with no optimum has
        /// none (exit code 2).
        #[arg(long)]
        gradients: bool,
    },
    /// Run scenarios: eta along the motion, results.json, eta.csv, plots.
    Run(RunArgs),
    /// Write a commented starting scenario, copied from a shipped one.
    New {
        /// The new scenario's name (its file NAME.toml and its output folder).
        #[arg(required_unless_present = "list")]
        name: Option<String>,
        /// The shipped scenario to start from (`--list` names them all).
        #[arg(long, default_value = "door_handle")]
        like: String,
        /// List the shipped scenarios a new one can start from, with what each shows.
        #[arg(long, conflicts_with_all = ["name", "dir"])]
        list: bool,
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
    Check(CheckArgs),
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
    /// Where to grasp: rank finger placements by eta* over the whole motion (docs/plan.md).
    Plan(PlanArgs),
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
    Gws(GwsArgs),
    /// Write one solved pose as a MuJoCo MJCF model, meshes beside it (docs/mujoco.md).
    ExportMjcf {
        /// The scenario file.
        scenario: PathBuf,
        /// The case's id (as in results.json: `x_c=0.05/turn`).
        #[arg(long)]
        case: String,
        /// The pose's index along the motion (0-based).
        #[arg(long)]
        pose: usize,
        /// The model's file (default: <scenario>_pose<K>.xml in the current directory).
        #[arg(short = 'o', long = "out")]
        out: Option<PathBuf>,
    },
}
