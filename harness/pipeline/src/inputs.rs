//! The scenarios a command is given: files, or folders of `*.toml` files
//! (default: `scenarios/`), every one loaded before anything runs.

use std::path::PathBuf;

use grasp_scene::Scenario;

use crate::error::PipelineError;

/// Where the bundled scenarios are, and what `harness run` and `harness
/// check` take without arguments.
pub const DEFAULT_SCENARIO_DIR: &str = "scenarios";

fn input(message: String) -> PipelineError {
    PipelineError::Input { message }
}

/// The scenario files named by `inputs` (folders: their `*.toml`, sorted;
/// none: [`DEFAULT_SCENARIO_DIR`]).
pub fn scenario_files(inputs: &[PathBuf]) -> Result<Vec<PathBuf>, PipelineError> {
    let inputs = if inputs.is_empty() { vec![PathBuf::from(DEFAULT_SCENARIO_DIR)] } else { inputs.to_vec() };
    let mut files = Vec::new();
    for i in inputs {
        if i.is_dir() {
            let mut found: Vec<PathBuf> = std::fs::read_dir(&i)
                .map_err(|source| PipelineError::Io { path: i.clone(), source })?
                .filter_map(|e| e.ok().map(|e| e.path()))
                .filter(|p| p.extension().is_some_and(|x| x == "toml"))
                .collect();
            found.sort();
            if found.is_empty() {
                return Err(input(format!("{}: no scenario files (*.toml) in this directory", i.display())));
            }
            files.extend(found);
        } else if i.is_file() {
            files.push(i);
        } else {
            return Err(input(format!("{}: no such scenario file or directory", i.display())));
        }
    }
    Ok(files)
}

/// Loads every scenario of `inputs` first, so that a bad file stops the
/// command before any output. Two scenarios of one name would write the same
/// `OUT/<name>`: bad input.
pub fn load_scenarios(inputs: &[PathBuf]) -> Result<Vec<Scenario>, PipelineError> {
    let scenarios: Vec<Scenario> =
        scenario_files(inputs)?.iter().map(|f| Scenario::load(f)).collect::<Result<_, _>>()?;
    for (i, s) in scenarios.iter().enumerate() {
        if let Some(first) = scenarios[..i].iter().find(|o| o.name == s.name) {
            return Err(input(format!(
                "{}: name: scenario {:?} is also the name of {}; both would write OUT/{}: give each scenario its own `name`",
                s.path.display(),
                s.name,
                first.path.display(),
                s.name
            )));
        }
    }
    Ok(scenarios)
}
