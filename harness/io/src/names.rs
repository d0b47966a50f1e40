//! The names a writer uses beside its outputs, and how messages show them.
//!
//! For an output `NAME` (a file or a folder) in folder `DIR`:
//! `DIR/.NAME.partial-<pid>` is what process `<pid>` is writing,
//! `DIR/.NAME.old-<pid>` the earlier output while it is being replaced (only
//! where the file system cannot swap two folders in one step), and
//! and `DIR/.harness.lock` the folder's locks (a byte an output). None of them
//! is ever output.

use std::path::{Component, Path, PathBuf};

/// `.NAME.partial-<pid>` of this process.
#[must_use]
pub fn partial_name(name: &str) -> String {
    format!(".{name}.partial-{}", std::process::id())
}

/// `.NAME.old-<pid>` of this process.
#[must_use]
pub(crate) fn old_name(name: &str) -> String {
    format!(".{name}.old-{}", std::process::id())
}

/// What a leftover `entry` of folder `DIR` is to the output `NAME` beside it.
#[derive(Debug, PartialEq, Eq)]
pub(crate) enum Leftover {
    /// A partial output (`.NAME.partial`, `.NAME.partial-<pid>`).
    Partial,
    /// An earlier output set aside during a replacement (`.NAME.old-<pid>`).
    Old,
}

/// Whether `entry` is a leftover of output `name`.
pub(crate) fn leftover(entry: &str, name: &str) -> Option<Leftover> {
    let rest = entry.strip_prefix('.')?.strip_prefix(name)?;
    let pid_or_empty = |s: &str| s.is_empty() || (s.starts_with('-') && s[1..].chars().all(|c| c.is_ascii_digit()));
    if let Some(tail) = rest.strip_prefix(".partial") {
        return pid_or_empty(tail).then_some(Leftover::Partial);
    }
    if let Some(tail) = rest.strip_prefix(".old") {
        return (tail.len() > 1 && pid_or_empty(tail)).then_some(Leftover::Old);
    }
    None
}

/// `path` with every `.NAME.partial[-pid]` component shown as `NAME`.
pub(crate) fn shown(path: &Path) -> PathBuf {
    path.components()
        .map(|c| match c {
            Component::Normal(n) => {
                let s = n.to_string_lossy();
                match s.strip_prefix('.').and_then(|r| r.rsplit_once(".partial")) {
                    Some((name, tail))
                        if !name.is_empty()
                            && (tail.is_empty()
                                || (tail.starts_with('-') && tail[1..].chars().all(|c| c.is_ascii_digit()))) =>
                    {
                        PathBuf::from(name)
                    }
                    _ => PathBuf::from(n),
                }
            }
            other => PathBuf::from(other.as_os_str()),
        })
        .collect()
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn leftovers_are_told_apart_from_outputs() {
        assert_eq!(leftover(".drawer.partial", "drawer"), Some(Leftover::Partial));
        assert_eq!(leftover(".drawer.partial-123", "drawer"), Some(Leftover::Partial));
        assert_eq!(leftover(".drawer.old-9", "drawer"), Some(Leftover::Old));
        for not in ["drawer", ".drawer.lock", ".drawer_2.partial", ".drawer.partialx", ".drawer.old", ".drawer.old-x"] {
            assert_eq!(leftover(not, "drawer"), None, "{not}");
        }
    }

    #[test]
    fn messages_show_a_staging_folder_by_its_final_name() {
        assert_eq!(shown(Path::new("out/.drawer.partial-77/run.rrd")), Path::new("out/drawer/run.rrd"));
        assert_eq!(shown(Path::new("out/x/.run.mcap.partial-1")), Path::new("out/x/run.mcap"));
        assert_eq!(shown(Path::new("/a/.b.partialz")), Path::new("/a/.b.partialz"));
    }
}
