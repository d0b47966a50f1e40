//! `harness new NAME [--like TEMPLATE] [--dir DIR]`: a commented starting
//! scenario, copied from one of the shipped scenarios (their header comments
//! say what each models) with its own name, the `#:schema` line pointing at
//! the scenario schema, and a header saying where it came from.

use std::path::{Path, PathBuf};

use grasp_io::outln;

use crate::{bad, exit};

/// The shipped scenarios a new one can start from (compiled in, so that
/// `harness new` works outside the repository too). `door_handle_arm` reads
/// a URDF file relative to `scenarios/`, so it is not offered.
const TEMPLATES: &[(&str, &str)] = &[
    ("door_handle", include_str!("../../../scenarios/door_handle.toml")),
    ("cuboid_pivot", include_str!("../../../scenarios/cuboid_pivot.toml")),
    ("cuboid_slide", include_str!("../../../scenarios/cuboid_slide.toml")),
    ("drawer", include_str!("../../../scenarios/drawer.toml")),
    ("screwdriver", include_str!("../../../scenarios/screwdriver.toml")),
    ("door_knob", include_str!("../../../scenarios/door_knob.toml")),
    ("jar_lid", include_str!("../../../scenarios/jar_lid.toml")),
    ("mug_lift", include_str!("../../../scenarios/mug_lift.toml")),
    ("book_push", include_str!("../../../scenarios/book_push.toml")),
    ("book_tip", include_str!("../../../scenarios/book_tip.toml")),
];

/// Where the scenario schema lives in the repository.
const SCHEMA_IN_REPO: &str = "harness/scene/schema/scenario.schema.json";

/// The `#:schema` target seen from `dir`: the repository's schema when `dir`
/// lies inside a checkout (relative), else `None`.
fn schema_from(dir: &Path) -> Option<String> {
    let dir = dir.canonicalize().ok()?;
    for (up, root) in dir.ancestors().enumerate() {
        if root.join(SCHEMA_IN_REPO).is_file() {
            return Some(format!("{}{SCHEMA_IN_REPO}", "../".repeat(up)));
        }
    }
    None
}

/// A scenario's name is its output folder: a plain file name.
fn check_name(name: &str) -> anyhow::Result<()> {
    let ok = !name.is_empty()
        && name.chars().count() <= grasp_scene::limits::MAX_NAME_CHARS
        && name != "."
        && name != ".."
        && name.chars().all(|c| c.is_ascii_alphanumeric() || matches!(c, '_' | '-' | '.'));
    if ok {
        Ok(())
    } else {
        Err(bad(format!(
            "NAME {name:?}: a scenario's name names its output folder: 1 to {} letters, digits, `_`, `-` or `.` \
             (not `.` or `..`)",
            grasp_scene::limits::MAX_NAME_CHARS
        )))
    }
}

/// The new file's text: `template` with its own name and a header.
fn starting_file(name: &str, like: &str, template: &str, schema: &str) -> String {
    let mut out = format!(
        "#:schema {schema}\n\
         # {name}: a new scenario, started from the shipped `{like}` (harness new {name} --like {like}).\n\
         # Change what it models below; `harness validate {name}.toml` checks it (`--strict`: what it\n\
         # means at pose 0 as well), `harness run {name}.toml` evaluates it. The README's \"Format,\n\
         # annotated\" documents every field, loads and the expression grammar.\n\
         # What {like} models (its own header):\n"
    );
    let mut named = false;
    for line in template.lines() {
        if line.starts_with("#:schema") {
            continue;
        }
        if !named && line.starts_with("name = ") {
            out.push_str(&format!("name = \"{name}\"\n"));
            named = true;
        } else {
            out.push_str(line);
            out.push('\n');
        }
    }
    out
}

/// `harness new`.
pub fn run(name: &str, like: &str, dir: Option<&Path>) -> anyhow::Result<u8> {
    check_name(name)?;
    let Some((_, template)) = TEMPLATES.iter().find(|(n, _)| *n == like) else {
        let names: Vec<&str> = TEMPLATES.iter().map(|(n, _)| *n).collect();
        return Err(bad(format!("--like {like:?}: no such scenario; start from one of {}", names.join(", "))));
    };
    let dir: PathBuf = match dir {
        Some(d) => d.to_path_buf(),
        None if Path::new("scenarios").is_dir() => PathBuf::from("scenarios"),
        None => PathBuf::from("."),
    };
    if !dir.is_dir() {
        return Err(bad(format!("--dir {}: no such directory", dir.display())));
    }
    let path = dir.join(format!("{name}.toml"));
    if path.exists() {
        return Err(bad(format!("{}: already exists; choose another NAME or remove the file", path.display())));
    }
    let schema = match schema_from(&dir) {
        Some(s) => s,
        None => {
            // outside a checkout: the schema next to the file
            let local = dir.join("scenario.schema.json");
            if !local.exists() {
                grasp_io::write_file(&local, grasp_scene::scenario_schema().as_bytes())?;
                outln!("wrote {}", local.display())?;
            }
            "scenario.schema.json".to_string()
        }
    };
    grasp_io::write_file(&path, starting_file(name, like, template, &schema).as_bytes())?;
    outln!("wrote {} (from {like}); check it with: harness validate {}", path.display(), path.display())?;
    Ok(exit::OK)
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn every_template_reads_as_a_scenario_under_its_new_name() {
        let dir = std::env::temp_dir().join(format!("grasp-new-{}", std::process::id()));
        std::fs::create_dir_all(&dir).unwrap();
        for (like, template) in TEMPLATES {
            let text = starting_file("mine", like, template, "scenario.schema.json");
            assert!(text.starts_with("#:schema scenario.schema.json\n# mine: a new scenario"), "{like}");
            assert_eq!(text.matches("#:schema").count(), 1, "{like}");
            let path = dir.join(format!("{like}.toml"));
            std::fs::write(&path, &text).unwrap();
            let s = grasp_scene::Scenario::load(&path).unwrap_or_else(|e| panic!("{like}: {e}"));
            assert_eq!(s.name, "mine", "{like}");
        }
        std::fs::remove_dir_all(&dir).unwrap();
    }

    #[test]
    fn inside_the_repository_the_schema_line_is_relative_to_the_file() {
        let scenarios = std::path::Path::new(env!("CARGO_MANIFEST_DIR")).join("../../scenarios");
        assert_eq!(schema_from(&scenarios).as_deref(), Some("../harness/scene/schema/scenario.schema.json"));
        let shipped = TEMPLATES[0].1.lines().next().unwrap();
        assert_eq!(shipped, "#:schema ../harness/scene/schema/scenario.schema.json");
    }

    #[test]
    fn names_that_are_not_plain_file_names_are_refused() {
        for bad in ["", ".", "..", "a/b", "a b", &"x".repeat(101)] {
            assert!(check_name(bad).is_err(), "{bad:?}");
        }
        check_name("my_lid-2.v1").unwrap();
    }
}
