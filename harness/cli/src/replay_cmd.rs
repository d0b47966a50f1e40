//! `harness replay RUN.mcap (--rrd OUT.rrd | --spawn)`: rebuilds the Rerun
//! recording of a run from its MCAP log alone.
//!
//! A damaged log (cut short, or with unreadable records) is replayed as far
//! as it can be read; what it lost is reported on stderr and the exit code is
//! [`exit::DAMAGED_LOG`] (4), even though the recording was written.
//! `--spawn` without a `rerun` viewer on `PATH` is refused with exit 2.

use std::path::Path;

use grasp_io::{errln, outln};

use crate::{bad, exit};

/// The `rerun` viewer on `PATH`, if any.
#[cfg(feature = "rerun")]
fn viewer_on_path() -> Option<std::path::PathBuf> {
    let path = std::env::var_os("PATH")?;
    std::env::split_paths(&path).map(|d| d.join("rerun")).find(|p| {
        use std::os::unix::fs::PermissionsExt;
        p.metadata().is_ok_and(|m| m.is_file() && m.permissions().mode() & 0o111 != 0)
    })
}

/// Runs the command; returns the exit code.
pub fn run(log: &Path, rrd: Option<&Path>, spawn: bool) -> anyhow::Result<u8> {
    // checked first: without a viewer of its own, --spawn would stream to
    // whatever listens on the viewer's port
    #[cfg(feature = "rerun")]
    if spawn && viewer_on_path().is_none() {
        return Err(bad(format!(
            "--spawn: no `rerun` viewer on PATH. Install the viewer {v} with `cargo install rerun-cli --version {v} \
             --locked` or `pip install rerun-sdk=={v}`, or write a file with --rrd and open it later",
            v = grasp_rerun::RERUN_VERSION
        )));
    }
    let outcome = match grasp_record::read_run(log) {
        Ok(o) => o,
        Err(e @ grasp_record::RecordError::Unreadable { .. }) => {
            errln!("error: {e}")?;
            return Ok(exit::DAMAGED_LOG);
        }
        Err(e) => return Err(bad(e.to_string())),
    };
    let record = &outcome.record;
    let poses: usize = record.cases.iter().map(|c| c.poses.len()).sum();
    let steps: usize =
        record.cases.iter().flat_map(|c| &c.simulation).flat_map(|s| &s.checks).map(|k| k.steps.len()).sum();
    outln!(
        "{}: scenario {}, {} cases, {} poses, {} simulation steps",
        log.display(),
        record.scenario.name,
        record.cases.len(),
        poses,
        steps
    )?;
    if let Some(d) = &outcome.damage {
        grasp_io::stdio::write_stderr(format_args!("{}: {d}", log.display()))?;
    }
    render(record, rrd, spawn)?;
    Ok(if outcome.damage.is_some() { exit::DAMAGED_LOG } else { exit::OK })
}

#[cfg(feature = "rerun")]
fn render(record: &grasp_record::RunRecord, rrd: Option<&Path>, spawn: bool) -> anyhow::Result<()> {
    if let Some(path) = rrd {
        grasp_rerun::write_rrd(path, record)?;
        outln!("wrote {} (open it with the Rerun viewer {})", path.display(), grasp_rerun::RERUN_VERSION)?;
    }
    if spawn {
        grasp_rerun::spawn(record).map_err(|e| {
            // not a bug of the harness: the machine has no viewer (exit 2)
            bad(format!(
                "could not stream to a Rerun viewer ({e}). --spawn starts `rerun` from PATH: install the viewer \
                 {v} with `cargo install rerun-cli --version {v} --locked` or `pip install rerun-sdk=={v}`, \
                 or write a file with --rrd",
                v = grasp_rerun::RERUN_VERSION
            ))
        })?;
    }
    Ok(())
}

#[cfg(not(feature = "rerun"))]
fn render(_: &grasp_record::RunRecord, _: Option<&Path>, _: bool) -> anyhow::Result<()> {
    Err(bad("this harness was built without the `rerun` feature; rebuild with default features to replay into Rerun"))
}
