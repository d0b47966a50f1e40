//! What `harness gws` writes: `OUT/<scenario>/gws/<case>_pose<K>_<axes>[_<slice>]/`
//! with `boundary.csv`, `boundary.obj`, `boundary.svg` / `boundary.png`,
//! `gws.json` and the recordings (`gws.mcap`, `gws.rrd`), staged and
//! swapped into place under the scenario folder's lock.

use std::path::{Path, PathBuf};

use grasp_io::{OutputLock, StagedDir};
use grasp_pipeline::gws::GwsBoundary;
use grasp_scene::Scenario;

use crate::error::OutputError;
use crate::plot;

/// Writes the boundary's folder under `out` (recordings unless `log` is
/// false or the scenario turns them off); returns the folder.
pub fn write_gws(out: &Path, scenario: &Scenario, b: &GwsBoundary, log: bool) -> Result<PathBuf, OutputError> {
    let scenario_dir = out.join(&scenario.name);
    std::fs::create_dir_all(out).map_err(grasp_io::writing(out))?;
    let lock = OutputLock::acquire(&scenario_dir)?;
    let gws_dir = scenario_dir.join("gws");
    std::fs::create_dir_all(&gws_dir).map_err(grasp_io::writing(&gws_dir))?;
    let target = gws_dir.join(b.dir_name());
    let staged = StagedDir::create_under(&target, &lock)?;
    let dir = staged.path();
    grasp_io::write_file(&dir.join("boundary.csv"), b.to_csv().as_bytes())?;
    grasp_io::write_file(&dir.join("boundary.obj"), b.to_obj().as_bytes())?;
    plot::write_boundary_plots(dir, &b.axes, &b.boundary, &b.faces)?;
    grasp_io::write_file(&dir.join("gws.json"), b.to_json()?.as_bytes())?;
    if log && scenario.output.record {
        let surface = b.surface();
        if scenario.output.mcap {
            grasp_record::write_gws_mcap(dir, &surface)?;
        }
        #[cfg(feature = "rerun")]
        if scenario.output.rerun {
            grasp_rerun::write_gws_rrd(dir, &surface)?;
        }
    }
    staged.commit()?;
    drop(lock);
    Ok(target)
}
