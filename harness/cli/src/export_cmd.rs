//! `harness export-mjcf SCENARIO --case ID --pose K [-o FILE]`: one solved
//! pose as a MuJoCo MJCF model (grasp-output's `mjcf`), its meshes written
//! beside it, every file whole or not at all; bad input (an unknown case, a
//! pose out of range or without an optimum, a mesh MuJoCo cannot take) is
//! refused before anything is written (exit 2).

use std::path::{Path, PathBuf};

use grasp_io::outln;
use grasp_scene::Scenario;

use crate::exit;

/// `harness export-mjcf`.
pub fn run(scenario: &Path, case: &str, pose: usize, out: Option<&Path>) -> anyhow::Result<u8> {
    let scenario = Scenario::load(scenario)?;
    let xml_path = out.map_or_else(|| PathBuf::from(format!("{}_pose{pose}.xml", scenario.name)), Path::to_path_buf);
    if xml_path.extension().is_none_or(|e| e != "xml") {
        return Err(crate::bad(format!("-o/--out: give a file name ending in .xml, not {}", xml_path.display())));
    }
    let stem = xml_path.file_stem().map_or_else(|| "model".into(), |s| s.to_string_lossy().to_string());
    let model = grasp_output::mjcf::export_pose(&scenario, case, pose, &stem)?;
    for path in model.write(&xml_path)? {
        outln!("wrote {}", path.display())?;
    }
    Ok(exit::OK)
}
