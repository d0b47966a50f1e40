//! The documentation runs: every fenced block of `README.md` and `docs/*.md`
//! is run with the built binary or explicitly marked as not run, and every
//! relative link (with its `#section`) resolves inside the repository.
//! The rules a block's info string follows are in docs/README.md ("How the
//! blocks on these pages are tested"); this module is their one
//! implementation.

use super::common::{root, run_bounded};
use std::path::{Path, PathBuf};
use std::process::Command;
use std::time::{Duration, Instant};

/// How long one documented command may take (the whole suite takes seconds).
const COMMAND_TIMEOUT: Duration = Duration::from_secs(120);

/// What the scratch folder copies from the repository (what the documented
/// commands read).
const COPIED: &[&str] = &[
    "scenarios",
    "assets/urdf",
    "assets/fonts",
    "assets/foxglove",
    "tests/problems",
    "harness/scene/schema",
    "harness/metric/schema",
    "harness/pipeline/schema",
];

/// The first words a runnable `sh` line may start with.
const ALLOWED_COMMANDS: &[&str] = &["harness", "ls", "cat", "head", "zcat", "grep", "cmp", "test"];

/// One fenced code block.
struct Block {
    /// The page, relative to the repository.
    page: String,
    /// The line of its opening fence (1-based).
    line: usize,
    /// Its info string (after the fence).
    info: String,
    /// Its text, de-indented to the fence.
    body: String,
}

/// The pages whose blocks are run: README.md and every docs/*.md.
fn pages() -> Vec<PathBuf> {
    let mut pages = vec![root().join("README.md")];
    let mut docs: Vec<PathBuf> = std::fs::read_dir(root().join("docs"))
        .expect("docs/ exists")
        .map(|e| e.expect("a docs/ entry").path())
        .filter(|p| p.extension().is_some_and(|e| e == "md"))
        .collect();
    docs.sort();
    pages.extend(docs);
    pages
}

fn relative(path: &Path) -> String {
    path.strip_prefix(root()).unwrap_or(path).display().to_string()
}

/// A fence opening or closing line: its indentation, its marker (three or
/// more backticks or tildes) and what follows it.
fn fence(line: &str) -> Option<(usize, String, String)> {
    let indent = line.len() - line.trim_start().len();
    let rest = line.trim_start();
    let ch = rest.chars().next().filter(|c| *c == '`' || *c == '~')?;
    let n = rest.chars().take_while(|c| *c == ch).count();
    (n >= 3).then(|| (indent, rest[..n].to_string(), rest[n..].trim().to_string()))
}

/// Every fenced block of a page, and its lines outside blocks (for headings and links).
fn parse(page: &str, text: &str) -> (Vec<Block>, Vec<(usize, String)>) {
    let mut blocks = Vec::new();
    let mut prose = Vec::new();
    let mut open: Option<(usize, String, usize, String, Vec<String>)> = None;
    for (i, line) in text.lines().enumerate() {
        match &mut open {
            None => match fence(line) {
                Some((indent, marker, info)) => open = Some((indent, marker, i + 1, info, Vec::new())),
                None => prose.push((i + 1, line.to_string())),
            },
            Some((indent, marker, start, info, body)) => {
                if fence(line).is_some_and(|(_, m, rest)| m.starts_with(marker.as_str()) && rest.is_empty()) {
                    blocks.push(Block {
                        page: page.to_string(),
                        line: *start,
                        info: std::mem::take(info),
                        body: body.join("\n") + "\n",
                    });
                    open = None;
                } else {
                    let cut = line.len() - line.trim_start().len();
                    body.push(line[cut.min(*indent)..].to_string());
                }
            }
        }
    }
    assert!(open.is_none(), "{page}: a code block is not closed");
    (blocks, prose)
}

/// A block's info string, read.
#[derive(Default)]
struct Info {
    lang: String,
    no_run: bool,
    scenario: bool,
    problem: bool,
    file: Option<String>,
    exit: i32,
    unknown: Vec<String>,
}

fn info(s: &str) -> Info {
    let mut words = s.split_whitespace();
    let mut out = Info { lang: words.next().unwrap_or("").to_string(), ..Info::default() };
    for w in words {
        match w {
            "not-run" => out.no_run = true,
            "scenario" => out.scenario = true,
            "problem" => out.problem = true,
            _ => {
                if let Some(f) = w.strip_prefix("file:") {
                    out.file = Some(f.to_string());
                } else if let Some(code) = w.strip_prefix("exit:").and_then(|c| c.parse().ok()) {
                    out.exit = code;
                } else {
                    out.unknown.push(w.to_string());
                }
            }
        }
    }
    out
}

/// The pages a crate compiles as doctests (`#[doc = include_str!("../../../PAGE")]`).
fn doctested_pages() -> Vec<String> {
    let mut pages = Vec::new();
    for crate_dir in std::fs::read_dir(root().join("harness")).expect("harness/ exists") {
        let lib = crate_dir.expect("a crate folder").path().join("src/lib.rs");
        let Ok(text) = std::fs::read_to_string(&lib) else { continue };
        for part in text.split("include_str!(\"../../../").skip(1) {
            if let Some(end) = part.find("\")") {
                pages.push(part[..end].to_string());
            }
        }
    }
    pages
}

fn copy_tree(from: &Path, to: &Path) {
    std::fs::create_dir_all(to).expect("a scratch folder");
    for entry in std::fs::read_dir(from).expect("a folder to copy") {
        let entry = entry.expect("a folder entry");
        let target = to.join(entry.file_name());
        if entry.file_type().expect("a file type").is_dir() {
            copy_tree(&entry.path(), &target);
        } else {
            std::fs::copy(entry.path(), &target).expect("a copied file");
        }
    }
}

/// A scratch copy of what the documented commands need, with `harness` on `PATH` in `bin/`.
fn scratch(page: &str) -> PathBuf {
    let stem = page.replace(['/', '.'], "_");
    let dir = std::env::temp_dir().join(format!("harness-docs-{}-{stem}", std::process::id()));
    let _ = std::fs::remove_dir_all(&dir);
    for part in COPIED {
        copy_tree(&root().join(part), &dir.join(part));
    }
    let bin = dir.join(".bin");
    std::fs::create_dir_all(&bin).expect("a bin folder");
    std::os::unix::fs::symlink(env!("CARGO_BIN_EXE_harness"), bin.join("harness")).expect("harness on PATH");
    dir
}

/// The command lines of an `sh` block: continuations joined, comments and blank lines dropped.
fn command_lines(body: &str) -> Vec<String> {
    let mut lines = Vec::new();
    let mut current = String::new();
    for line in body.lines() {
        let trimmed = line.trim();
        if current.is_empty() && (trimmed.is_empty() || trimmed.starts_with('#')) {
            continue;
        }
        match trimmed.strip_suffix('\\') {
            Some(head) => {
                current.push_str(head.trim_end());
                current.push(' ');
            }
            None => {
                current.push_str(trimmed);
                lines.push(std::mem::take(&mut current));
            }
        }
    }
    if !current.is_empty() {
        lines.push(current);
    }
    lines
}

/// Why a runnable line may not run, if it may not.
fn refused(line: &str) -> Option<String> {
    let first = line.split_whitespace().next().unwrap_or("");
    if first == "for" {
        let body = line.split(" do ").nth(1).unwrap_or("");
        return (!body.trim_start().starts_with("harness ")).then(|| "a `for` loop must run `harness`".to_string());
    }
    (!ALLOWED_COMMANDS.contains(&first))
        .then(|| format!("`{first}` is not run by the docs test: put it in a block marked `not-run`"))
}

/// Runs one command line in `dir` and checks its exit code.
fn run_line(dir: &Path, line: &str, want: i32) -> Result<(), String> {
    let path = format!("{}:{}", dir.join(".bin").display(), std::env::var("PATH").unwrap_or_default());
    let mut cmd = Command::new("sh");
    cmd.arg("-c").arg(line).current_dir(dir).env("PATH", path);
    let done = run_bounded(cmd, COMMAND_TIMEOUT);
    let stderr = String::from_utf8_lossy(&done.stderr);
    let stdout = String::from_utf8_lossy(&done.stdout);
    if done.timed_out {
        return Err(format!("`{line}` ran longer than {COMMAND_TIMEOUT:?}"));
    }
    if stderr.contains("panicked") {
        return Err(format!("`{line}` panicked: {stderr}"));
    }
    if done.code != Some(want) {
        return Err(format!(
            "`{line}` exited {:?}, the page says {want}\nstdout:\n{}\nstderr:\n{}",
            done.code,
            tail(&stdout),
            tail(&stderr)
        ));
    }
    Ok(())
}

fn tail(s: &str) -> String {
    let lines: Vec<&str> = s.lines().collect();
    lines[lines.len().saturating_sub(40)..].join("\n")
}

/// Runs (or checks the marking of) one block; `Ok(true)` when it ran.
fn run_block(block: &Block, dir: &Path, doctested: &[String]) -> Result<bool, String> {
    let i = info(&block.info);
    if !i.unknown.is_empty() {
        return Err(format!(
            "unknown words {:?} in the info string {:?} (the words are `not-run`, `scenario`, `problem`, \
             `file:PATH`, `exit:N`; rustdoc warns about `no-run` and `=` in README.md's blocks)",
            i.unknown, block.info
        ));
    }
    if i.no_run {
        return Ok(false);
    }
    match i.lang.as_str() {
        "text" => Ok(false),
        "rust" if doctested.contains(&block.page) => Ok(false),
        "rust" => Err("a `rust` block on a page no crate compiles as doctests: mark it `not-run`".into()),
        "sh" | "bash" => {
            let lines = command_lines(&block.body);
            if lines.is_empty() {
                return Err("an `sh` block without a command".into());
            }
            for line in &lines {
                if let Some(why) = refused(line) {
                    return Err(why);
                }
                run_line(dir, line, i.exit)?;
            }
            Ok(true)
        }
        "toml" | "json" => {
            let role = match (i.scenario, i.problem, i.lang.as_str()) {
                (true, false, "toml") => Some("validate"),
                (false, true, _) => Some("solve"),
                (false, false, "json") => None,
                _ => {
                    return Err(
                        "a `toml` block is `toml scenario`, `toml problem` or `not-run` (a fragment of a file)".into()
                    )
                }
            };
            let Some(file) = i.file.clone().or_else(|| role.map(|_| format!("block-{}.{}", block.line, i.lang))) else {
                return Err("a `json` block needs `file:PATH` (what later blocks read), or `not-run`".into());
            };
            let path = dir.join(&file);
            std::fs::create_dir_all(path.parent().expect("a file in the scratch folder")).expect("a folder");
            std::fs::write(&path, &block.body).expect("the block written");
            if let Some(command) = role {
                run_line(dir, &format!("harness {command} '{file}'"), i.exit)?;
            }
            Ok(true)
        }
        "" => Err("a block without an info string (README.md's are compiled as Rust doctests): give it one".into()),
        other => Err(format!("`{other}` blocks are not run: mark it `not-run`")),
    }
}

#[test]
fn every_block_of_the_readme_and_the_docs_runs_or_is_marked_no_run() {
    let start = Instant::now();
    let doctested = doctested_pages();
    let mut failures = Vec::new();
    let mut ran = Vec::new();
    for path in pages() {
        let page = relative(&path);
        let text = std::fs::read_to_string(&path).expect("a page");
        let (blocks, _) = parse(&page, &text);
        let dir = scratch(&page);
        let mut count = 0;
        for block in &blocks {
            match run_block(block, &dir, &doctested) {
                Ok(true) => count += 1,
                Ok(false) => {}
                Err(why) => failures.push(format!("{}:{}: {why}", block.page, block.line)),
            }
        }
        ran.push((page, count));
        let _ = std::fs::remove_dir_all(&dir);
    }
    assert!(failures.is_empty(), "{} documented blocks failed:\n\n{}", failures.len(), failures.join("\n\n"));
    // the runner must have found the blocks it runs: the README's walk-through and the guide at least
    let count = |p: &str| ran.iter().find(|(page, _)| page == p).map_or(0, |(_, n)| *n);
    assert!(count("README.md") >= 3, "README.md: only {} blocks ran ({ran:?})", count("README.md"));
    assert!(count("docs/guide.md") >= 5, "docs/guide.md: only {} blocks ran ({ran:?})", count("docs/guide.md"));
    println!("documented blocks run per page: {ran:?} in {:.1} s", start.elapsed().as_secs_f64());
}

/// GitHub's anchor of a heading: lower case, punctuation dropped, spaces as hyphens.
fn slug(heading: &str) -> String {
    heading
        .trim()
        .to_lowercase()
        .chars()
        .filter(|c| c.is_alphanumeric() || matches!(c, ' ' | '-' | '_'))
        .map(|c| if c == ' ' { '-' } else { c })
        .collect()
}

fn anchors(path: &Path) -> Vec<String> {
    let text = std::fs::read_to_string(path).unwrap_or_default();
    let (_, prose) = parse(&relative(path), &text);
    prose.iter().filter_map(|(_, l)| l.strip_prefix('#')).map(|h| slug(h.trim_start_matches('#'))).collect()
}

/// Every `](target)` of a line.
fn links(line: &str) -> Vec<String> {
    line.split("](").skip(1).filter_map(|rest| rest.find(')').map(|end| rest[..end].to_string())).collect()
}

#[test]
fn every_link_of_the_docs_resolves_inside_the_repository() {
    let repo = root().canonicalize().expect("the repository");
    let mut failures = Vec::new();
    let mut pages = pages();
    pages.push(root().join("ARCHITECTURE.md"));
    for path in pages {
        let page = relative(&path);
        let text = std::fs::read_to_string(&path).expect("a page");
        for (n, line) in text.lines().enumerate() {
            // spelt in pieces, so that this line does not name what it looks for
            for outside in [concat!("shared", "/"), concat!("SPEC", ".md"), concat!("SPEC", " section"), "/work/"] {
                if line.contains(outside) {
                    failures.push(format!("{page}:{}: refers outside the repository ({outside:?})", n + 1));
                }
            }
        }
        let (_, prose) = parse(&page, &text);
        for (n, line) in &prose {
            for target in links(line) {
                if target.starts_with("http://") || target.starts_with("https://") || target.starts_with("mailto:") {
                    continue;
                }
                let (file, anchor) = target.split_once('#').unwrap_or((&target, ""));
                let resolved = if file.is_empty() { path.clone() } else { path.parent().expect("a folder").join(file) };
                match resolved.canonicalize() {
                    Ok(p) if p.starts_with(&repo) => {
                        if !anchor.is_empty()
                            && p.extension().is_some_and(|e| e == "md")
                            && !anchors(&p).contains(&anchor.to_string())
                        {
                            failures.push(format!("{page}:{n}: no section #{anchor} in {file}"));
                        }
                    }
                    Ok(_) => failures.push(format!("{page}:{n}: {target} is outside the repository")),
                    Err(_) => failures.push(format!("{page}:{n}: {target} does not exist")),
                }
            }
        }
    }
    assert!(failures.is_empty(), "{} broken links:\n{}", failures.len(), failures.join("\n"));
}

#[test]
fn the_block_reader_finds_indented_fences_and_reads_info_strings() {
    let text = "# T\n\n- a list item:\n\n  ```sh exit:2\n  harness solve x.toml \\\n    --json\n  ```\n\n```toml scenario file:a/b.toml\nname = \"x\"\n```\n";
    let (blocks, prose) = parse("t.md", text);
    assert_eq!(blocks.len(), 2);
    assert_eq!(blocks[0].line, 5);
    assert_eq!(command_lines(&blocks[0].body), vec!["harness solve x.toml --json"]);
    let i = info(&blocks[0].info);
    assert_eq!((i.lang.as_str(), i.exit, i.no_run), ("sh", 2, false));
    let i = info(&blocks[1].info);
    assert!(i.scenario && i.file.as_deref() == Some("a/b.toml"));
    assert_eq!(blocks[1].body, "name = \"x\"\n");
    assert!(prose.iter().any(|(_, l)| l == "# T"));
    assert_eq!(info("sh no-run").unknown, vec!["no-run"]);
    assert!(info("python not-run").no_run);
    assert!(refused("cargo run --release -- run").is_some());
    assert!(refused("for i in 0 1; do harness run --shard $i/2 x.toml; done").is_none());
    assert!(refused("for i in 0 1; do rm -rf $i; done").is_some());
    assert_eq!(slug("Recordings: run.mcap, run.rrd, harness replay"), "recordings-runmcap-runrrd-harness-replay");
    assert_eq!(slug("Verdicts and model_disagrees"), "verdicts-and-model_disagrees");
}
