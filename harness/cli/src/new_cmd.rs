//! `harness new NAME [--like TEMPLATE] [--dir DIR]`: a commented starting
//! scenario, copied from one of the shipped scenarios (their header comments
//! say what each models) with its own name, the `#:schema` line pointing at
//! the scenario schema, and a header saying where it came from; the URDF
//! files a template reads are written beside it where its folder has none.
//! `harness new --list`: every template, its description and what it shows.

use std::path::{Path, PathBuf};

use grasp_io::outln;

use crate::{bad, exit};

/// The shipped scenarios a new one can start from, every one of them
/// (compiled in, so that `harness new` works outside the repository too).
const TEMPLATES: &[(&str, &str)] = &[
    ("door_handle", include_str!("../../../scenarios/door_handle.toml")),
    ("door_handle_timed", include_str!("../../../scenarios/door_handle_timed.toml")),
    ("door_handle_arm", include_str!("../../../scenarios/door_handle_arm.toml")),
    ("door_knob", include_str!("../../../scenarios/door_knob.toml")),
    ("drawer", include_str!("../../../scenarios/drawer.toml")),
    ("jar_lid", include_str!("../../../scenarios/jar_lid.toml")),
    ("screwdriver", include_str!("../../../scenarios/screwdriver.toml")),
    ("mug_lift", include_str!("../../../scenarios/mug_lift.toml")),
    ("box_pickup", include_str!("../../../scenarios/box_pickup.toml")),
    ("pinch_hand", include_str!("../../../scenarios/pinch_hand.toml")),
    ("book_push", include_str!("../../../scenarios/book_push.toml")),
    ("book_tip", include_str!("../../../scenarios/book_tip.toml")),
    ("cuboid_pivot", include_str!("../../../scenarios/cuboid_pivot.toml")),
    ("cuboid_pivot_modes", include_str!("../../../scenarios/cuboid_pivot_modes.toml")),
    ("cuboid_pivot_timed", include_str!("../../../scenarios/cuboid_pivot_timed.toml")),
    ("cuboid_pivot_timed_smooth", include_str!("../../../scenarios/cuboid_pivot_timed_smooth.toml")),
    ("cuboid_slide", include_str!("../../../scenarios/cuboid_slide.toml")),
    ("cuboid_slide_modes", include_str!("../../../scenarios/cuboid_slide_modes.toml")),
];

/// The assets the templates read (`urdf = ...`, relative to `assets/`),
/// written next to a new scenario where its folder does not find them.
const ASSETS: &[(&str, &str)] = &[
    ("urdf/planar_arm_3r.urdf", include_str!("../../../assets/urdf/planar_arm_3r.urdf")),
    ("urdf/planar_hand_2f.urdf", include_str!("../../../assets/urdf/planar_hand_2f.urdf")),
];

/// What a template is: its `description` and what it shows beyond a plain
/// grasp along a motion (a timing, a manipulator, a `[plan]`, contact modes).
struct TemplateInfo {
    description: String,
    shows: Vec<&'static str>,
}

fn template_info(text: &str) -> TemplateInfo {
    let file: toml::Table = text.parse().unwrap_or_default();
    let tables = |key: &str| -> Vec<toml::Table> {
        match file.get(key) {
            Some(toml::Value::Array(a)) => a.iter().filter_map(|v| v.as_table().cloned()).collect(),
            _ => Vec::new(),
        }
    };
    let mut shows = Vec::new();
    if tables("motion").iter().any(|m| m.contains_key("duration_s")) {
        shows.push("timed");
    }
    if tables("finger").iter().any(|f| f.contains_key("manipulator")) {
        shows.push("manipulator");
    }
    if file.contains_key("plan") {
        shows.push("plan");
    }
    if file.contains_key("contact_modes") {
        shows.push("modes");
    }
    let description = file.get("description").and_then(|d| d.as_str()).unwrap_or("").to_string();
    TemplateInfo { description, shows }
}

/// `harness new --list`: one line a template.
pub fn list() -> anyhow::Result<u8> {
    let width = TEMPLATES.iter().map(|(n, _)| n.len()).max().unwrap_or(0);
    outln!("{:width$}  {:11}  description", "template", "shows")?;
    for (name, text) in TEMPLATES {
        let info = template_info(text);
        let shows = if info.shows.is_empty() { "-".to_string() } else { info.shows.join(",") };
        outln!("{name:width$}  {shows:11}  {}", info.description)?;
    }
    outln!("start from one with: harness new NAME --like TEMPLATE")?;
    Ok(exit::OK)
}

/// The assets `template` reads that `dir` does not find (next to the file
/// or in `../assets/`, where the scenario reader looks): written into `dir`.
fn missing_assets(template: &str, dir: &Path) -> Vec<(&'static str, &'static str)> {
    ASSETS
        .iter()
        .filter(|(rel, _)| template.contains(&format!("\"{rel}\"")))
        .filter(|(rel, _)| !dir.join(rel).is_file() && !dir.join("..").join("assets").join(rel).is_file())
        .copied()
        .collect()
}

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
        return Err(bad(format!(
            "--like {like:?}: no such scenario; start from one of {} (`harness new --list` says what each shows)",
            names.join(", ")
        )));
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
    for (rel, text) in missing_assets(template, &dir) {
        let asset = dir.join(rel);
        if let Some(parent) = asset.parent() {
            std::fs::create_dir_all(parent).map_err(|e| grasp_io::IoError::write(parent, &e))?;
        }
        grasp_io::write_file(&asset, text.as_bytes())?;
        outln!("wrote {} (the URDF file {like} reads)", asset.display())?;
    }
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
            for (rel, asset) in missing_assets(template, &dir) {
                std::fs::create_dir_all(dir.join(rel).parent().unwrap()).unwrap();
                std::fs::write(dir.join(rel), asset).unwrap();
            }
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
    fn every_shipped_scenario_is_a_template_and_says_what_it_shows() {
        let scenarios = std::path::Path::new(env!("CARGO_MANIFEST_DIR")).join("../../scenarios");
        let mut shipped: Vec<String> = std::fs::read_dir(&scenarios)
            .unwrap()
            .filter_map(|e| e.unwrap().file_name().into_string().ok()?.strip_suffix(".toml").map(str::to_string))
            .collect();
        shipped.sort();
        let mut names: Vec<String> = TEMPLATES.iter().map(|(n, _)| n.to_string()).collect();
        names.sort();
        assert_eq!(names, shipped);
        let shows = |name: &str| template_info(TEMPLATES.iter().find(|(n, _)| *n == name).unwrap().1).shows;
        assert_eq!(shows("door_handle_timed"), ["timed"]);
        assert_eq!(shows("door_handle_arm"), ["manipulator"]);
        assert_eq!(shows("pinch_hand"), ["manipulator"]);
        assert_eq!(shows("box_pickup"), ["plan"]);
        assert_eq!(shows("book_push"), ["modes"]);
        assert!(shows("door_knob").is_empty());
        for (name, text) in TEMPLATES {
            assert!(!template_info(text).description.is_empty(), "{name} has no description");
        }
    }

    #[test]
    fn a_urdf_the_folder_does_not_find_is_written_beside_the_file() {
        let arm = TEMPLATES.iter().find(|(n, _)| *n == "door_handle_arm").unwrap().1;
        let scenarios = std::path::Path::new(env!("CARGO_MANIFEST_DIR")).join("../../scenarios");
        assert!(missing_assets(arm, &scenarios).is_empty(), "the repository's ../assets holds it");
        let elsewhere = std::env::temp_dir().join(format!("grasp-new-assets-{}", std::process::id()));
        std::fs::create_dir_all(&elsewhere).unwrap();
        let missing: Vec<&str> = missing_assets(arm, &elsewhere).iter().map(|(rel, _)| *rel).collect();
        assert_eq!(missing, ["urdf/planar_arm_3r.urdf"]);
        std::fs::remove_dir_all(&elsewhere).unwrap();
    }

    #[test]
    fn names_that_are_not_plain_file_names_are_refused() {
        for bad in ["", ".", "..", "a/b", "a b", &"x".repeat(101)] {
            assert!(check_name(bad).is_err(), "{bad:?}");
        }
        check_name("my_lid-2.v1").unwrap();
    }
}
