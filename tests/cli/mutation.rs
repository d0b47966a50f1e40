//! The mutation suite (issue 15, item 5): seeded, bounded mutants of problem
//! files, scenarios and MCAP logs go through the binary, and every one must end
//! the documented way: no panic, no crash, no hang, a documented exit code
//! (with `error: FILE...` on exit 2), no results left behind by a failed run,
//! nothing created or changed outside the mutant's `--out`, and `eta`
//! unchanged where the mutation only rescales a direction (directions are
//! normalised) or wraps a number in an even number of negations.
//!
//! Every mutant runs in a directory of its own, `M/`, holding a sentinel file,
//! and the binary runs in `M/a/b/work/` (another sentinel, the mutated input,
//! `--out out`), so that a relative output path or a scenario named `..` or
//! `../../x` can only land inside `M/`, where the snapshot sees it.
//!
//! Default: [`DEFAULT_MUTANTS`] mutants from [`DEFAULT_SEED`] plus every
//! structural cut of the log, a few seconds over 2 threads. `HARNESS_MUTANTS`,
//! `HARNESS_MUTATION_SEED`, `HARNESS_MUTATION_THREADS` and
//! `HARNESS_MUTATION_TIMEOUT_S` change that, and `HARNESS_MUTATION_LOG=FILE` writes one line per
//! mutant (operator, exit code, the first line of stderr) (`scripts/mutation.sh` is the long
//! run). The summary (mutants per operator and per exit code) is printed;
//! `--nocapture` shows it. Failing mutants are kept, with their input, under
//! the temp directory the failure messages name.

use std::collections::BTreeMap;
use std::hash::{Hash, Hasher};
use std::path::{Path, PathBuf};
use std::process::Command;
use std::sync::atomic::{AtomicUsize, Ordering};
use std::sync::Mutex;
use std::time::{Duration, Instant};

use super::common::{root, run_bounded, Finished, SplitMix};

/// Mutants in the default run (the structural cuts of the log come on top).
const DEFAULT_MUTANTS: usize = 1100;
/// The default seed: the same mutants on every run.
const DEFAULT_SEED: u64 = 0x15_0005;
/// The results.json of an "earlier run" that some run mutants find in --out.
const PREVIOUS_RESULTS: &str = "{\"an earlier run\": true}\n";
/// Relative tolerance on `eta` for the mutations that must not change it.
const ETA_RTOL: f64 = 1e-9;

fn env_or<T: std::str::FromStr>(name: &str, default: T) -> T {
    match std::env::var(name) {
        Ok(v) => v.trim().parse().unwrap_or_else(|_| panic!("{name}={v:?} is not a valid value")),
        Err(_) => default,
    }
}

// ---------------------------------------------------------------------------
// The sources that get mutated.

/// The door-handle problem of tests/problems as JSON.
const DOOR_JSON: &str = r#"{
  "task": { "direction": [0.0, 0.0, -1.0], "point": [0.0, 0.0, 0.0], "pitch": "inf" },
  "finger": [
    { "name": "c1", "position": [0.05, 0.02, 0.0], "normal": [0.0, -1.0, 0.0], "tangent": [1.0, 0.0, 0.0],
      "model": "sfce", "mu": 0.2, "e": [1.0, 1.0, 0.03], "fn_max": 20.0 },
    { "name": "c2", "position": [0.05, -0.02, 0.0], "normal": [0.0, 1.0, 0.0], "tangent": [1.0, 0.0, 0.0],
      "model": "sfce", "mu": 0.2, "e": [1.0, 1.0, 0.03], "fn_max": 20.0 }
  ],
  "environment": [
    { "name": "hinge", "model": "fixed", "position": [0.0, 0.0, 0.0], "normal": [0.0, 0.0, 1.0],
      "tangent": [1.0, 0.0, 0.0], "fixed": { "mz": 0.10471975511965977 } }
  ]
}
"#;

#[derive(Clone, Copy, PartialEq, Eq, PartialOrd, Ord, Debug)]
enum Cmd {
    Solve,
    Validate,
    Run,
    Replay,
}

impl Cmd {
    fn name(self) -> &'static str {
        match self {
            Cmd::Solve => "solve",
            Cmd::Validate => "validate",
            Cmd::Run => "run",
            Cmd::Replay => "replay",
        }
    }

    /// The exit codes the README documents for an input this command was given.
    fn allowed(self) -> &'static [i32] {
        match self {
            Cmd::Solve | Cmd::Validate => &[0, 2],
            Cmd::Run => &[0, 1, 2],
            Cmd::Replay => &[0, 2, 4],
        }
    }
}

/// One text source: its file name in the mutant's directory (the scenario's
/// stem is its default name), its text, and the command its mutants go to.
struct TextSource {
    file: &'static str,
    text: String,
    cmd: Cmd,
    /// `eta` of the unmutated source (solve: one value; run: every pose of
    /// every case, in order): what a value-preserving mutation must give.
    baseline: Vec<Option<f64>>,
}

fn scenario_text(file: &str, fewer_steps: Option<(&str, &str)>) -> String {
    let text = std::fs::read_to_string(root().join("scenarios").join(file)).unwrap();
    match fewer_steps {
        Some((from, to)) => {
            assert!(text.contains(from), "{from:?} not in {file}");
            text.replacen(from, to, 1)
        }
        None => text,
    }
}

fn text_sources() -> Vec<TextSource> {
    let problem = |file, text: String| TextSource { file, text, cmd: Cmd::Solve, baseline: vec![] };
    let scenario = |file, text: String, cmd| TextSource { file, text, cmd, baseline: vec![] };
    let door_problem = std::fs::read_to_string(root().join("tests/problems/door_handle_x005_t10.toml")).unwrap();
    // Fewer poses where no pose index is named, to keep a run in milliseconds.
    let door = scenario_text("door_handle.toml", Some(("steps = 60 ", "steps = 12 ")));
    let drawer = scenario_text("drawer.toml", Some(("steps = 30", "steps = 10")));
    let knob = scenario_text("door_knob.toml", Some(("steps = 60", "steps = 12")));
    let screwdriver = scenario_text("screwdriver.toml", None);
    vec![
        problem("door_handle_x005_t10.toml", door_problem),
        problem("rich.toml", std::fs::read_to_string(root().join("tests/problems/every_section.toml")).unwrap()),
        problem("door_handle.json", DOOR_JSON.to_string()),
        scenario("door_handle.toml", door.clone(), Cmd::Validate),
        scenario("drawer.toml", drawer.clone(), Cmd::Validate),
        scenario("door_knob.toml", knob.clone(), Cmd::Validate),
        scenario("screwdriver.toml", screwdriver.clone(), Cmd::Validate),
        scenario("cuboid_pivot.toml", scenario_text("cuboid_pivot.toml", None), Cmd::Validate),
        scenario("cuboid_slide.toml", scenario_text("cuboid_slide.toml", None), Cmd::Validate),
        scenario("door_handle.toml", door, Cmd::Run),
        scenario("drawer.toml", drawer, Cmd::Run),
        scenario("door_knob.toml", knob, Cmd::Run),
        scenario("screwdriver.toml", screwdriver, Cmd::Run),
    ]
}

// ---------------------------------------------------------------------------
// A lexical view of TOML and JSON text: where the numbers, keys and innermost
// arrays are (outside comments), enough to mutate them in place.

#[derive(Clone, Copy)]
struct Span {
    start: usize,
    end: usize,
    in_string: bool,
}

#[derive(Default)]
struct Lexed {
    numbers: Vec<Span>,
    keys: Vec<Span>,
    /// Innermost arrays: the byte offsets of `[` and `]`.
    arrays: Vec<(usize, usize)>,
}

fn lex(text: &str) -> Lexed {
    let b = text.as_bytes();
    let mut lexed = Lexed::default();
    let (mut in_string, mut braces) = (false, 0usize);
    let mut stack: Vec<(usize, bool)> = Vec::new(); // '[' offset, has a nested '['
    let mut line_start = 0;
    let mut i = 0;
    let ident = |c: u8| c.is_ascii_alphanumeric() || c == b'_' || c == b'-';
    while i < b.len() {
        let c = b[i];
        if c == b'\n' {
            line_start = i + 1;
            i += 1;
            continue;
        }
        let starts_number = (c.is_ascii_digit()
            || ((c == b'-' || c == b'+') && b.get(i + 1).is_some_and(u8::is_ascii_digit)))
            && (i == 0 || !(b[i - 1].is_ascii_alphanumeric() || b[i - 1] == b'_' || b[i - 1] == b'.'));
        if starts_number {
            let start = i;
            i += 1;
            while i < b.len() {
                let d = b[i];
                let exp_sign = (d == b'-' || d == b'+') && matches!(b[i - 1], b'e' | b'E');
                if d.is_ascii_digit() || d == b'.' || d == b'_' || d == b'e' || d == b'E' || exp_sign {
                    i += 1;
                } else {
                    break;
                }
            }
            lexed.numbers.push(Span { start, end: i, in_string });
            continue;
        }
        if in_string {
            match c {
                b'\\' => i += 2,
                b'"' => {
                    in_string = false;
                    i += 1;
                }
                _ => i += 1,
            }
            continue;
        }
        match c {
            b'#' => {
                while i < b.len() && b[i] != b'\n' {
                    i += 1;
                }
                continue;
            }
            b'"' => {
                // A JSON key: a string followed by ':'.
                let close = text[i + 1..].find('"').map(|k| i + 1 + k);
                if let Some(close) = close {
                    if text[close + 1..].trim_start().starts_with(':') {
                        lexed.keys.push(Span { start: i + 1, end: close, in_string: true });
                    }
                }
                in_string = true;
            }
            b'{' => braces += 1,
            b'}' => braces = braces.saturating_sub(1),
            b'[' => {
                if stack.is_empty() && braces == 0 && text[line_start..i].trim().is_empty() {
                    // a table header: skip the line
                    while i < b.len() && b[i] != b'\n' {
                        i += 1;
                    }
                    continue;
                }
                if let Some(top) = stack.last_mut() {
                    top.1 = true;
                }
                stack.push((i, false));
            }
            b']' => {
                if let Some((open, nested)) = stack.pop() {
                    if !nested {
                        lexed.arrays.push((open, i));
                    }
                }
            }
            _ if ident(c) && (i == 0 || !ident(b[i - 1])) => {
                let start = i;
                while i < b.len() && ident(b[i]) {
                    i += 1;
                }
                let rest = text[i..].trim_start_matches([' ', '\t']);
                if rest.starts_with('=') && !rest.starts_with("==") {
                    lexed.keys.push(Span { start, end: i, in_string: false });
                }
                continue;
            }
            _ => {}
        }
        i += 1;
    }
    lexed
}

/// The elements of an innermost array (byte ranges, trimmed).
fn elements(text: &str, (open, close): (usize, usize)) -> Vec<(usize, usize)> {
    let mut out = Vec::new();
    let mut start = open + 1;
    let inner = &text[open + 1..close];
    let mut depth = 0i32;
    let mut in_string = false;
    for (k, c) in inner.char_indices() {
        let at = open + 1 + k;
        match c {
            '"' => in_string = !in_string,
            '{' if !in_string => depth += 1,
            '}' if !in_string => depth -= 1,
            ',' if !in_string && depth == 0 => {
                out.push((start, at));
                start = at + 1;
            }
            _ => {}
        }
    }
    out.push((start, close));
    out.into_iter()
        .filter_map(|(s, e)| {
            let slice = &text[s..e];
            let lead = slice.len() - slice.trim_start().len();
            let trail = slice.len() - slice.trim_end().len();
            (lead + trail < slice.len()).then(|| (s + lead, e - trail))
        })
        .collect()
}

fn splice(text: &str, start: usize, end: usize, with: &str) -> String {
    format!("{}{}{}", &text[..start], with, &text[end..])
}

// ---------------------------------------------------------------------------
// The operators on text.

const REPLACEMENTS: &[(&str, &str)] = &[
    ("zero", "0"),
    ("minus_one", "-1"),
    ("max", "1e308"),
    ("min", "-1e308"),
    ("subnormal", "1e-320"),
    ("nan", "nan"),
    ("inf", "inf"),
    ("minus_inf", "-inf"),
    ("huge_int", "123456789012345678901234567890"),
    ("i64_max", "9223372036854775807"),
    ("string", "\"x\""),
    ("overflow", "1e999"),
];

const DIRECTION_KEYS: &[&str] = &["normal", "tangent", "approach", "axis", "direction"];
const RESCALE: &[(&str, f64)] = &[("1e-6", 1e-6), ("1e3", 1e3), ("1e150", 1e150)];
/// Even depths keep the value (`-(-x) = x`); the deep ones probe the
/// expression parser's recursion limit.
const NESTING: &[usize] = &[2, 64, 1000, 100_000];
/// Scenario names that try to leave `--out`; `@MDIR@` becomes the mutant's
/// own directory (an absolute path outside `--out`).
const HOSTILE_NAMES: &[(&str, &str)] = &[
    ("dotdot", ".."),
    ("dot", "."),
    ("up2", "../.."),
    ("up3_file", "../../../escape"),
    ("inner_up", "a/../../b"),
    ("slash", "/"),
    ("empty", ""),
    ("nested", "x/y"),
    ("partial", ".door_handle.partial"),
    ("long", "@LONG@"),
    ("nul", "a\\u0000b"),
    ("absolute", "@MDIR@/absolute"),
];

/// What a value-preserving mutant must give: the source's `eta`.
#[derive(Clone, Copy, PartialEq)]
enum Expect {
    Anything,
    /// Exit 0 and the same `eta` (a rescaled direction).
    SameEta,
    /// Exit 0 with the same `eta`, or exit 2 (an expression parser may refuse
    /// deep nesting).
    SameEtaOrRefused,
}

struct TextMutant {
    op: String,
    text: Vec<u8>,
    expect: Expect,
}

/// One mutant of `text`, or `None` where the operator found nothing to act on.
fn mutate_text(text: &str, cmd: Cmd, rng: &mut SplitMix) -> Option<TextMutant> {
    let lexed = lex(text);
    let json = text.trim_start().starts_with('{');
    let scenario = matches!(cmd, Cmd::Validate | Cmd::Run);
    let with = |op: String, t: String, expect| Some(TextMutant { op, text: t.into_bytes(), expect });
    let lines: Vec<&str> = text.split_inclusive('\n').collect();
    let code_lines: Vec<usize> = (0..lines.len())
        .filter(|&k| {
            let t = lines[k].trim();
            !t.is_empty() && !t.starts_with('#')
        })
        .collect();
    // Weights: the value-preserving operators only where `eta` is compared.
    let ops: &[(&str, u32)] = if cmd == Cmd::Validate {
        &[
            ("delete_line", 2),
            ("duplicate_line", 1),
            ("number", 6),
            ("drop_element", 2),
            ("add_element", 2),
            ("near_miss_key", 3),
            ("truncate", 2),
            ("flip_byte", 3),
            ("deep_nesting", 2),
            ("hostile_name", 0),
        ]
    } else if scenario {
        &[
            ("delete_line", 2),
            ("duplicate_line", 1),
            ("number", 4),
            ("drop_element", 1),
            ("add_element", 1),
            ("near_miss_key", 1),
            ("truncate", 1),
            ("flip_byte", 2),
            ("deep_nesting", 2),
            ("rescale", 4),
            ("reformat_number", 1),
            ("comment", 1),
            ("swap_lines", 1),
            ("hostile_name", 3),
        ]
    } else {
        &[
            ("delete_line", 2),
            ("duplicate_line", 1),
            ("number", 6),
            ("drop_element", 2),
            ("add_element", 2),
            ("near_miss_key", 3),
            ("truncate", 2),
            ("flip_byte", 3),
            ("deep_nesting", 1),
            ("rescale", 4),
            ("reformat_number", 1),
            ("comment", 1),
            ("swap_lines", 1),
        ]
    };
    let total: u32 = ops.iter().map(|o| o.1).sum();
    let mut roll = (rng.next_u64() % total as u64) as u32;
    let op = ops.iter().find(|o| {
        if roll < o.1 {
            true
        } else {
            roll -= o.1;
            false
        }
    })?;
    match op.0 {
        "delete_line" => {
            let k = *rng.pick(&code_lines);
            let t: String = lines.iter().enumerate().filter(|(j, _)| *j != k).map(|(_, l)| *l).collect();
            with("delete_line".into(), t, Expect::Anything)
        }
        "duplicate_line" => {
            let k = *rng.pick(&code_lines);
            let line = if lines[k].ends_with('\n') { lines[k].to_string() } else { format!("\n{}", lines[k]) };
            let t = format!("{}{}{}", lines[..=k].concat(), line, lines[k + 1..].concat());
            with("duplicate_line".into(), t, Expect::Anything)
        }
        "number" => {
            let n = *rng.pick(&lexed.numbers);
            let (name, value) = *rng.pick(REPLACEMENTS);
            with(format!("number:{name}"), splice(text, n.start, n.end, value), Expect::Anything)
        }
        "drop_element" | "add_element" => {
            let arr = *rng.pick(&lexed.arrays);
            let elems = elements(text, arr);
            if elems.is_empty() {
                return None;
            }
            let k = rng.below(elems.len());
            let (s, e) = elems[k];
            let t = if op.0 == "add_element" {
                splice(text, e, e, &format!(", {}", &text[s..e]))
            } else if k + 1 < elems.len() {
                splice(text, s, elems[k + 1].0, "")
            } else if k > 0 {
                splice(text, elems[k - 1].1, e, "")
            } else {
                splice(text, s, e, "")
            };
            with(op.0.into(), t, Expect::Anything)
        }
        "near_miss_key" => {
            let key = *rng.pick(&lexed.keys);
            let name = &text[key.start..key.end];
            let chars: Vec<char> = name.chars().collect();
            let (how, new) = match rng.below(4) {
                0 if chars.len() >= 2 => {
                    let k = rng.below(chars.len() - 1);
                    let mut c = chars.clone();
                    c.swap(k, k + 1);
                    ("swap", c.into_iter().collect())
                }
                1 if chars.len() >= 2 => {
                    let k = rng.below(chars.len());
                    let mut c = chars.clone();
                    c.remove(k);
                    ("drop", c.into_iter().collect())
                }
                2 => ("upper", name.to_ascii_uppercase()),
                _ => ("plural", format!("{name}s")),
            };
            with(format!("near_miss_key:{how}"), splice(text, key.start, key.end, &new), Expect::Anything)
        }
        "truncate" => {
            // the bytes, not the text: a cut may split a character
            let mut bytes = text.as_bytes().to_vec();
            bytes.truncate(rng.below(bytes.len()));
            Some(TextMutant { op: "truncate".into(), text: bytes, expect: Expect::Anything })
        }
        "flip_byte" => {
            let mut bytes = text.as_bytes().to_vec();
            let k = rng.below(bytes.len());
            bytes[k] ^= 1 + rng.below(255) as u8;
            Some(TextMutant { op: "flip_byte".into(), text: bytes, expect: Expect::Anything })
        }
        "deep_nesting" => {
            // outside a string: the scenario's numbers may be expressions
            let candidates: Vec<Span> = lexed.numbers.iter().copied().filter(|n| scenario || !n.in_string).collect();
            let n = *rng.pick(&candidates);
            let depth = *rng.pick(NESTING);
            let inner = format!("{}{}{}", "-(".repeat(depth), &text[n.start..n.end], ")".repeat(depth));
            let value = if n.in_string { inner } else { format!("\"{inner}\"") };
            // a scenario evaluates the expression to the same number; a problem
            // file takes numbers only
            let expect = if scenario && cmd == Cmd::Run { Expect::SameEtaOrRefused } else { Expect::Anything };
            with(format!("deep_nesting:{depth}"), splice(text, n.start, n.end, &value), expect)
        }
        "rescale" => {
            let directions: Vec<(usize, usize)> = lexed
                .arrays
                .iter()
                .copied()
                .filter(|&(open, _)| {
                    let before = text[..open].trim_end();
                    let before = before.strip_suffix('=').or_else(|| before.strip_suffix(':'));
                    before.is_some_and(|b| {
                        let b = b.trim_end().trim_end_matches('"');
                        DIRECTION_KEYS.iter().any(|k| b.ends_with(k))
                    })
                })
                .filter(|&arr| {
                    let e = elements(text, arr);
                    e.len() == 3 && e.iter().all(|&(s, t)| text[s..t].parse::<f64>().is_ok())
                })
                .collect();
            if directions.is_empty() {
                return None;
            }
            let arr = *rng.pick(&directions);
            let (name, factor) = *rng.pick(RESCALE);
            let scaled: Vec<String> = elements(text, arr)
                .iter()
                .map(|&(s, t)| format!("{:e}", text[s..t].parse::<f64>().unwrap() * factor))
                .collect();
            let t = splice(text, arr.0 + 1, arr.1, &scaled.join(", "));
            with(format!("rescale:{name}"), t, Expect::SameEta)
        }
        "reformat_number" => {
            // the same float written another way: 0.2 -> 2e-1
            let floats: Vec<(Span, f64)> = lexed
                .numbers
                .iter()
                .filter(|n| !n.in_string && text[n.start..n.end].contains(['.', 'e', 'E']))
                .filter_map(|n| Some((*n, text[n.start..n.end].parse::<f64>().ok().filter(|x| x.is_finite())?)))
                .collect();
            if floats.is_empty() {
                return None;
            }
            let (n, x) = *rng.pick(&floats);
            with("reformat_number".into(), splice(text, n.start, n.end, &format!("{x:e}")), Expect::SameEta)
        }
        "comment" | "swap_lines" if json => None,
        "comment" => {
            let k = rng.below(lines.len() + 1);
            let t = format!("{}# a comment = [1, \"x\"]\n{}", lines[..k].concat(), lines[k..].concat());
            with("comment".into(), t, Expect::SameEta)
        }
        "swap_lines" => {
            // two adjacent `key = value` lines of one table: the order of keys is free
            let simple = |l: &str| {
                let t = l.trim();
                let count = |c| t.matches(c).count();
                t.starts_with(|c: char| c.is_ascii_alphabetic())
                    && t.contains(" = ")
                    && count('[') == count(']')
                    && count('{') == count('}')
            };
            let pairs: Vec<usize> =
                (0..lines.len().saturating_sub(1)).filter(|&k| simple(lines[k]) && simple(lines[k + 1])).collect();
            if pairs.is_empty() {
                return None;
            }
            let k = *rng.pick(&pairs);
            let line = |l: &str| if l.ends_with('\n') { l.to_string() } else { format!("{l}\n") };
            let t =
                format!("{}{}{}{}", lines[..k].concat(), line(lines[k + 1]), line(lines[k]), lines[k + 2..].concat());
            with("swap_lines".into(), t, Expect::SameEta)
        }
        "hostile_name" => {
            let (label, name) = *rng.pick(HOSTILE_NAMES);
            let name = if name == "@LONG@" { "n".repeat(300) } else { name.to_string() };
            let line = format!("name = \"{name}\"\n");
            let t = match lines.iter().position(|l| l.starts_with("name = ")) {
                Some(k) => format!("{}{}{}", lines[..k].concat(), line, lines[k + 1..].concat()),
                None => format!("{line}{text}"),
            };
            with(format!("hostile_name:{label}"), t, Expect::Anything)
        }
        _ => unreachable!(),
    }
}

// ---------------------------------------------------------------------------
// The MCAP log and its mutants.

/// The top-level records of an MCAP file: `(start, end)` byte offsets, after
/// the 8-byte magic (opcode u8, length u64 little-endian, content).
fn mcap_records(bytes: &[u8]) -> Vec<(usize, usize)> {
    let mut out = Vec::new();
    let mut at = 8;
    while at + 9 <= bytes.len() {
        let len = u64::from_le_bytes(bytes[at + 1..at + 9].try_into().unwrap()) as usize;
        let end = at + 9 + len;
        if end > bytes.len() {
            break;
        }
        out.push((at, end));
        at = end;
    }
    out
}

enum LogMutation {
    Cut(usize),
    Flip(usize, u8),
}

/// Every structural cut (each record boundary, each chunk's start and end,
/// one byte either side of a chunk boundary) and `random` seeded cuts inside
/// records and byte flips.
fn log_mutants(bytes: &[u8], random: usize, rng: &mut SplitMix) -> Vec<(String, LogMutation)> {
    let records = mcap_records(bytes);
    let summary = mcap::Summary::read(bytes).expect("the log's summary reads").expect("the log has a summary");
    assert!(!summary.chunk_indexes.is_empty(), "the log has chunks");
    let mut cuts = std::collections::BTreeSet::new();
    for &(start, _) in &records {
        cuts.insert(start);
    }
    cuts.insert(0);
    cuts.insert(8);
    for chunk in &summary.chunk_indexes {
        let start = chunk.chunk_start_offset as usize;
        let end = start + chunk.chunk_length as usize;
        assert!(records.iter().any(|r| r.0 == start), "a chunk index points at a record");
        for at in [start - 1, start, start + 1, end - 1, end, end + 1] {
            cuts.insert(at);
        }
    }
    cuts.retain(|&c| c < bytes.len());
    let mut out: Vec<(String, LogMutation)> =
        cuts.into_iter().map(|c| ("log_cut:boundary".to_string(), LogMutation::Cut(c))).collect();
    let data_end = records.iter().find(|r| bytes[r.0] == 0x0f).map(|r| r.0).unwrap_or(bytes.len());
    for k in 0..random {
        let (start, end) = *rng.pick(&records);
        out.push(match k % 4 {
            0 => ("log_cut:inside_record".into(), LogMutation::Cut(start + 1 + rng.below(end - start - 1))),
            1 => ("log_cut:record_header".into(), LogMutation::Cut(start + 1 + rng.below(8))),
            2 => {
                let at = rng.below(bytes.len());
                let region = if at < data_end { "data" } else { "summary" };
                (format!("log_flip:{region}"), LogMutation::Flip(at, 1 + rng.below(255) as u8))
            }
            _ => {
                ("log_flip:record_length".into(), LogMutation::Flip(start + 1 + rng.below(8), 1 + rng.below(255) as u8))
            }
        });
    }
    out
}

// ---------------------------------------------------------------------------
// Running one mutant.

struct Mutant {
    /// The mutant's number among those of its command.
    seq: usize,
    cmd: Cmd,
    source: String,
    file: String,
    op: String,
    input: Vec<u8>,
    expect: Expect,
    baseline: Vec<Option<f64>>,
}

/// A file tree's contents: path -> (length, hash), for before/after.
fn snapshot(dir: &Path, skip: Option<&Path>, into: &mut BTreeMap<PathBuf, (u64, u64)>) {
    let Ok(entries) = std::fs::read_dir(dir) else { return };
    for entry in entries.flatten() {
        let path = entry.path();
        if Some(path.as_path()) == skip {
            continue;
        }
        let meta = std::fs::symlink_metadata(&path).unwrap();
        if meta.is_dir() {
            into.insert(path.clone(), (0, 0));
            snapshot(&path, skip, into);
        } else {
            let mut h = std::collections::hash_map::DefaultHasher::new();
            std::fs::read(&path).unwrap_or_default().hash(&mut h);
            into.insert(path, (meta.len(), h.finish()));
        }
    }
}

fn files_named(dir: &Path, name: &str, into: &mut Vec<PathBuf>) {
    let Ok(entries) = std::fs::read_dir(dir) else { return };
    for entry in entries.flatten() {
        let path = entry.path();
        if path.is_dir() {
            files_named(&path, name, into);
        }
        if path.file_name().is_some_and(|n| n.to_string_lossy().contains(name)) {
            into.push(path);
        }
    }
}

/// `eta` of every pose of every case of a results.json, in order.
fn run_etas(results: &Path) -> Result<Vec<Option<f64>>, String> {
    let text = std::fs::read_to_string(results).map_err(|e| format!("results.json unreadable: {e}"))?;
    let v: serde_json::Value = serde_json::from_str(&text).map_err(|e| format!("results.json is not JSON: {e}"))?;
    let cases = v["cases"].as_array().ok_or("results.json without cases")?;
    Ok(cases
        .iter()
        .flat_map(|c| c["poses"].as_array().cloned().unwrap_or_default())
        .map(|p| p["eta"].as_f64())
        .collect())
}

fn same_eta(a: &[Option<f64>], b: &[Option<f64>]) -> Result<(), String> {
    if a.len() != b.len() {
        return Err(format!("{} values of eta instead of {}", a.len(), b.len()));
    }
    for (k, (x, y)) in a.iter().zip(b).enumerate() {
        let ok = match (x, y) {
            (Some(x), Some(y)) => (x - y).abs() <= ETA_RTOL * x.abs().max(y.abs()),
            (None, None) => true,
            _ => false,
        };
        if !ok {
            return Err(format!("eta[{k}] = {x:?}, unmutated {y:?}"));
        }
    }
    Ok(())
}

struct Outcome {
    code: String,
    /// The first line of stderr (for `HARNESS_MUTATION_LOG`).
    first_error: String,
    failures: Vec<String>,
    /// `eta` where the command reports it (solve, run) and exited 0.
    etas: Option<Vec<Option<f64>>>,
}

fn text_of(b: &[u8]) -> String {
    String::from_utf8_lossy(b).into_owned()
}

fn run_mutant(m: &Mutant, mdir: &Path, timeout: Duration) -> Outcome {
    let work = mdir.join("a/b/work");
    let out = work.join("out");
    std::fs::create_dir_all(&out).unwrap();
    std::fs::write(mdir.join("sentinel.txt"), "outside --out\n").unwrap();
    std::fs::write(work.join("sentinel.txt"), "the working directory\n").unwrap();
    let mut input = m.input.clone();
    if m.op.starts_with("hostile_name") {
        let t = text_of(&input).replace("@MDIR@", &mdir.display().to_string());
        input = t.into_bytes();
    }
    std::fs::write(work.join(&m.file), &input).unwrap();
    // Every other run mutant finds the results of an earlier run in its --out:
    // a failed run must leave them as they were, a successful one replace them.
    let previous = (m.cmd == Cmd::Run && m.seq % 2 == 1).then(|| {
        let stem = m.file.trim_end_matches(".toml");
        let path = out.join(stem).join("results.json");
        std::fs::create_dir_all(path.parent().unwrap()).unwrap();
        std::fs::write(&path, PREVIOUS_RESULTS).unwrap();
        path
    });

    let mut cmd = Command::new(env!("CARGO_BIN_EXE_harness"));
    cmd.current_dir(&work);
    match m.cmd {
        Cmd::Solve => cmd.args(["solve", &m.file, "--json"]),
        Cmd::Validate => cmd.args(["validate", &m.file]),
        Cmd::Run => cmd.args(["run", "--no-sim", "--no-log", "--out", "out", &m.file]),
        Cmd::Replay => cmd.args(["replay", &m.file, "--rrd", "out/replay.rrd"]),
    };
    // solve and validate write nothing at all; run and replay only under out/
    let writes = matches!(m.cmd, Cmd::Run | Cmd::Replay);
    let skip = writes.then_some(out.as_path());
    let mut before = BTreeMap::new();
    snapshot(mdir, skip, &mut before);

    let Finished { code, stdout, stderr, timed_out } = run_bounded(cmd, timeout);
    let err = text_of(&stderr);
    let mut failures = Vec::new();
    let label = match code {
        _ if timed_out => "hang".to_string(),
        Some(c) => c.to_string(),
        None => "signal".to_string(),
    };
    if timed_out {
        failures.push(format!("hang: killed after {timeout:?}"));
    } else if code.is_none() {
        failures.push(format!("killed by a signal (a crash: stack overflow, abort, out of memory); stderr: {err}"));
    }
    if err.contains("panicked") || code == Some(101) {
        failures.push(format!("panic: {err}"));
    }
    if let Some(c) = code {
        if !m.cmd.allowed().contains(&c) && c != 101 {
            failures.push(format!("exit {c} is not documented for {}: {err}", m.cmd.name()));
        }
        if c == 2 && !(err.starts_with("error:") && err.contains(m.file.as_str())) {
            failures.push(format!("exit 2 without `error: {}...`: {err}", m.file));
        }
    }

    let mut after = BTreeMap::new();
    snapshot(mdir, skip, &mut after);
    if before != after {
        let changed: Vec<String> = before
            .keys()
            .chain(after.keys())
            .filter(|p| before.get(*p) != after.get(*p))
            .map(|p| p.strip_prefix(mdir).unwrap_or(p).display().to_string())
            .collect::<std::collections::BTreeSet<_>>()
            .into_iter()
            .collect();
        failures.push(format!("touched outside --out: {changed:?}"));
    }

    let ok = code == Some(0);
    let etas: Option<Result<Vec<Option<f64>>, String>> = match m.cmd {
        Cmd::Solve if ok => Some(solve_eta(&stdout)),
        Cmd::Solve => {
            if !stdout.is_empty() {
                failures.push(format!("partial output on stdout with exit {label}: {}", text_of(&stdout)));
            }
            None
        }
        Cmd::Run => {
            let mut results = Vec::new();
            files_named(&out, "results.json", &mut results);
            if let Some(previous) = &previous {
                let kept = std::fs::read(previous).is_ok_and(|b| b == PREVIOUS_RESULTS.as_bytes());
                if kept {
                    results.retain(|r| r != previous);
                }
                // a run that succeeded wrote its results elsewhere only if
                // the mutation renamed the scenario
                let stem = m.file.trim_end_matches(".toml");
                let renamed = results.iter().all(|r| {
                    let v: serde_json::Value =
                        serde_json::from_slice(&std::fs::read(r).unwrap_or_default()).unwrap_or_default();
                    v["scenario"].as_str() != Some(stem)
                });
                if kept && ok && !renamed {
                    failures.push("exit 0 left the earlier results.json in place".into());
                }
                if !kept && !ok {
                    failures.push(format!("exit {label} changed the earlier results.json"));
                }
            }
            let mut partial = Vec::new();
            files_named(&out, ".partial", &mut partial);
            if !partial.is_empty() && m.op != "hostile_name:partial" {
                failures.push(format!("partial output left: {partial:?}"));
            }
            if code.is_some_and(|c| c >= 2) || code.is_none() {
                if !results.is_empty() {
                    failures.push(format!("exit {label} left {results:?}"));
                }
                None
            } else if results.len() == 1 {
                Some(run_etas(&results[0]))
            } else {
                Some(Err(format!("exit {label} with results files {results:?}")))
            }
        }
        Cmd::Replay => {
            let rrd = out.join("replay.rrd");
            if ok && std::fs::metadata(&rrd).map(|m| m.len()).unwrap_or(0) == 0 {
                failures.push("exit 0 without a recording".into());
            }
            if code == Some(2) && rrd.exists() {
                failures.push("exit 2 left a recording".into());
            }
            // a damaged log is replayed as far as it can be read; only one
            // with nothing readable (an error) leaves no recording
            let written = std::fs::metadata(&rrd).is_ok_and(|m| m.len() > 0);
            if code == Some(4) && !written && !err.starts_with("error:") {
                failures.push(format!("exit 4 without a recording or an error: {err}"));
            }
            None
        }
        Cmd::Validate => None,
    };
    if let Some(Err(e)) = &etas {
        failures.push(e.clone());
    }
    match m.expect {
        Expect::Anything => {}
        Expect::SameEta | Expect::SameEtaOrRefused => match &etas {
            Some(Ok(etas)) => {
                if let Err(e) = same_eta(etas, &m.baseline) {
                    failures.push(format!("a silent change of eta: {e}"));
                }
            }
            Some(Err(_)) => {}
            None if m.expect == Expect::SameEtaOrRefused && code == Some(2) => {}
            None => failures.push(format!("a value-preserving mutation was refused (exit {label}): {err}")),
        },
    }
    let first_error = err.lines().next().unwrap_or("").to_string();
    Outcome { code: label, first_error, failures, etas: etas.and_then(Result::ok) }
}

/// `eta` from `solve --json`, checking the documented shape on the way.
fn solve_eta(stdout: &[u8]) -> Result<Vec<Option<f64>>, String> {
    let v: serde_json::Value = serde_json::from_slice(stdout)
        .map_err(|e| format!("solve --json printed no JSON ({e}): {}", text_of(stdout)))?;
    let status = v["status"].as_str().unwrap_or("");
    let eta = v["eta"].as_f64();
    match status {
        "optimal" if eta.is_some_and(f64::is_finite) => Ok(vec![eta]),
        "infeasible" | "unbounded" | "solver_failure" | "blocked" if v["eta"].is_null() => Ok(vec![None]),
        _ => Err(format!("status {status:?} with eta {}", v["eta"])),
    }
}

// ---------------------------------------------------------------------------
// The suite.

fn baseline(src: &TextSource, base: &Path, timeout: Duration) -> Vec<Option<f64>> {
    let m = Mutant {
        seq: 0,
        cmd: src.cmd,
        source: src.file.into(),
        file: src.file.into(),
        op: "unmutated".into(),
        input: src.text.clone().into_bytes(),
        expect: Expect::Anything,
        baseline: vec![],
    };
    let mdir = base.join(format!("baseline-{}-{}", src.cmd.name(), src.file));
    let outcome = run_mutant(&m, &mdir, timeout);
    assert_eq!(outcome.code, "0", "the unmutated {} fails: {:?}", src.file, outcome.failures);
    assert!(outcome.failures.is_empty(), "the unmutated {}: {:?}", src.file, outcome.failures);
    let etas = outcome.etas.unwrap_or_default();
    std::fs::remove_dir_all(&mdir).unwrap();
    etas
}

#[test]
fn mutants_of_problems_scenarios_and_logs_end_the_documented_way() {
    let start = Instant::now();
    let requested: usize = env_or("HARNESS_MUTANTS", DEFAULT_MUTANTS);
    let seed: u64 = env_or("HARNESS_MUTATION_SEED", DEFAULT_SEED);
    let threads: usize = env_or("HARNESS_MUTATION_THREADS", 2usize).max(1);
    let timeout = Duration::from_secs_f64(env_or("HARNESS_MUTATION_TIMEOUT_S", 10.0));
    let base = std::env::temp_dir().join(format!("harness-mutation-{}", std::process::id()));
    let _ = std::fs::remove_dir_all(&base);
    std::fs::create_dir_all(&base).unwrap();
    let mut rng = SplitMix::new(seed);

    // The text mutants: shares of the count per command.
    let mut sources = text_sources();
    for src in &mut sources {
        src.baseline = baseline(src, &base, timeout);
    }
    let share = |cmd: Cmd| match cmd {
        Cmd::Solve => 0.46,
        Cmd::Validate => 0.26,
        Cmd::Run => 0.20,
        Cmd::Replay => 0.0,
    };
    let mut mutants = Vec::new();
    for cmd in [Cmd::Solve, Cmd::Validate, Cmd::Run] {
        let of_cmd: Vec<&TextSource> = sources.iter().filter(|s| s.cmd == cmd).collect();
        let want = (requested as f64 * share(cmd)).round() as usize;
        let mut k = 0;
        while k < want {
            let src = of_cmd[k % of_cmd.len()];
            // an operator with nothing to act on (no array, no name) draws again
            let Some(t) = mutate_text(&src.text, cmd, &mut rng) else { continue };
            mutants.push(Mutant {
                seq: k,
                cmd,
                source: src.file.into(),
                file: src.file.into(),
                op: t.op,
                input: t.text,
                expect: t.expect,
                baseline: src.baseline.clone(),
            });
            k += 1;
        }
    }

    // The log: the door handle's, written by the binary (replay needs the
    // `rerun` feature; without it replay refuses every log with exit 2).
    let mut log_count = 0;
    if cfg!(feature = "rerun") {
        let log_dir = base.join("log");
        let o = Command::new(env!("CARGO_BIN_EXE_harness"))
            .current_dir(root())
            .args(["run", "--no-sim", "--out"])
            .arg(&log_dir)
            .arg(root().join("scenarios/door_handle.toml"))
            .output()
            .unwrap();
        assert_eq!(o.status.code(), Some(0), "{}", text_of(&o.stderr));
        let log = std::fs::read(log_dir.join("door_handle/run.mcap")).unwrap();
        let random = requested.saturating_sub(mutants.len());
        {
            let log_mutants = log_mutants(&log, random, &mut rng);
            log_count += log_mutants.len();
            for (seq, (op, mutation)) in log_mutants.into_iter().enumerate() {
                let mut bytes = log.clone();
                match mutation {
                    LogMutation::Cut(at) => bytes.truncate(at),
                    LogMutation::Flip(at, x) => bytes[at] ^= x,
                }
                mutants.push(Mutant {
                    seq,
                    cmd: Cmd::Replay,
                    source: "door_handle/run.mcap".into(),
                    file: "run.mcap".into(),
                    op,
                    input: bytes,
                    expect: Expect::Anything,
                    baseline: vec![],
                });
            }
        }
        // the intact log replays with exit 0 (checked like a mutant)
        mutants.push(Mutant {
            seq: 0,
            cmd: Cmd::Replay,
            source: "door_handle/run.mcap".into(),
            file: "run.mcap".into(),
            op: "log_intact".into(),
            input: log.clone(),
            expect: Expect::Anything,
            baseline: vec![],
        });
    }

    // Run them over `threads` workers.
    let next = AtomicUsize::new(0);
    let results: Mutex<Vec<(usize, Outcome)>> = Mutex::new(Vec::new());
    std::thread::scope(|s| {
        for _ in 0..threads {
            s.spawn(|| loop {
                let k = next.fetch_add(1, Ordering::Relaxed);
                let Some(m) = mutants.get(k) else { break };
                let mdir = base.join(format!("m{k:05}"));
                let outcome = run_mutant(m, &mdir, timeout);
                if outcome.failures.is_empty() {
                    let _ = std::fs::remove_dir_all(&mdir);
                } else {
                    // keep the mutant's input beside its directory
                    let _ = std::fs::write(base.join(format!("m{k:05}.input")), &m.input);
                }
                results.lock().unwrap().push((k, outcome));
            });
        }
    });
    let mut results = results.into_inner().unwrap();
    results.sort_by_key(|r| r.0);
    if let Ok(path) = std::env::var("HARNESS_MUTATION_LOG") {
        // one line per mutant: id, command, source, operator, exit, stderr's first line
        let lines: String = results
            .iter()
            .map(|(k, o)| {
                let m = &mutants[*k];
                format!("{k}\t{}\t{}\t{}\t{}\t{}\n", m.cmd.name(), m.source, m.op, o.code, o.first_error)
            })
            .collect();
        std::fs::write(&path, lines).unwrap();
    }

    // The summary.
    let mut per_op: BTreeMap<(Cmd, String), BTreeMap<String, usize>> = BTreeMap::new();
    let mut per_code: BTreeMap<(Cmd, String), usize> = BTreeMap::new();
    let mut failures = Vec::new();
    for (k, outcome) in &results {
        let m = &mutants[*k];
        *per_op.entry((m.cmd, m.op.clone())).or_default().entry(outcome.code.clone()).or_default() += 1;
        *per_code.entry((m.cmd, outcome.code.clone())).or_default() += 1;
        for f in &outcome.failures {
            failures.push(format!(
                "mutant {k} ({} {} of {}, kept in {}): {f}",
                m.cmd.name(),
                m.op,
                m.source,
                base.join(format!("m{k:05}")).display()
            ));
        }
    }
    println!("mutation suite: seed {seed:#x}, {} mutants ({log_count} of the log), {threads} threads", results.len());
    println!("  {:<9} {:<28} {:>6}  exit codes", "command", "operator", "count");
    for ((cmd, op), codes) in &per_op {
        let n: usize = codes.values().sum();
        let codes: Vec<String> = codes.iter().map(|(c, n)| format!("{c}: {n}")).collect();
        println!("  {:<9} {:<28} {:>6}  {}", cmd.name(), op, n, codes.join(", "));
    }
    for ((cmd, code), n) in &per_code {
        println!("  {} exit {code}: {n}", cmd.name());
    }
    let hangs = results.iter().filter(|r| r.1.code == "hang").count();
    let panics = results.iter().filter(|r| r.1.failures.iter().any(|f| f.starts_with("panic"))).count();
    let eta_changes =
        results.iter().filter(|r| r.1.failures.iter().any(|f| f.starts_with("a silent change of eta"))).count();
    let escapes = results.iter().filter(|r| r.1.failures.iter().any(|f| f.starts_with("touched outside"))).count();
    println!(
        "  {} failing mutants: {panics} panics, {hangs} hangs, {eta_changes} silent changes of eta, {escapes} touched outside --out; {:.1} s",
        results.iter().filter(|r| !r.1.failures.is_empty()).count(),
        start.elapsed().as_secs_f64()
    );
    if failures.is_empty() {
        let _ = std::fs::remove_dir_all(&base);
    }
    for f in failures.iter().take(40) {
        println!("FAIL {f}");
    }
    assert!(failures.is_empty(), "{} failures, the first: {}", failures.len(), failures[0]);
    if std::env::var("HARNESS_MUTANTS").is_err() {
        assert!(results.len() >= 1000, "{} mutants", results.len());
    }
}

// ---------------------------------------------------------------------------
// Defects the mutants found, asserted as documented; ignored until fixed.

/// The door problem with one textual replacement, through `solve --json`.
fn solve_door_with(from: &str, to: &str) -> (Option<i32>, serde_json::Value) {
    let text = std::fs::read_to_string(root().join("tests/problems/door_handle_x005_t10.toml")).unwrap();
    assert!(text.contains(from), "{from:?}");
    let dir = std::env::temp_dir().join(format!("harness-mutation-extreme-{}", std::process::id()));
    std::fs::create_dir_all(&dir).unwrap();
    let file = dir.join(format!("door_{}.toml", to.replace(['[', ']', ',', ' ', '.'], "_")));
    std::fs::write(&file, text.replacen(from, to, 1)).unwrap();
    let mut cmd = Command::new(env!("CARGO_BIN_EXE_harness"));
    cmd.arg("solve").arg(&file).arg("--json");
    let f = run_bounded(cmd, Duration::from_secs(10));
    let v = serde_json::from_slice(&f.stdout).unwrap_or(serde_json::Value::Null);
    (f.code, v)
}

/// `solve` on an extreme but finite number either refuses the file (exit 2)
/// or reports a status that is true: `optimal` only with the right `eta`
/// (here known in closed form), never `infeasible` for a grasp that holds.
#[test]
fn extreme_finite_numbers_never_give_a_wrong_status_or_eta() {
    // eta = 20 (x_c + mu H/2) + 20 max(0, mu H/2 - x_c) - k_t theta, H/2 = 0.02
    let theta_k = 0.10471975511965977;
    let closed = |fn_max: f64, mu: f64| fn_max * (0.05 + mu * 0.02) + fn_max * (mu * 0.02 - 0.05).max(0.0) - theta_k;
    let cases: Vec<(String, &str, String, Option<f64>)> = vec![
        // fn_max = 1e15 N: clarabel answers `optimal`, eta = 3.2e6 instead of 5.4e13
        ("fn_max".into(), "fn_max = 20.0", "fn_max = 1e15".into(), Some(closed(1e15, 0.2))),
        ("fn_max".into(), "fn_max = 20.0", "fn_max = 1e20".into(), Some(closed(1e20, 0.2))),
        // mu = 1e100: `infeasible`; eta = 8e99
        ("mu".into(), "mu = 0.2", "mu = 1e100".into(), Some(closed(20.0, 1e100))),
        // e_n = 1e-300 (m_n held at ~0, which the optimum does not use): `infeasible`; eta = 0.97528
        ("e_n".into(), "e = [1.0, 1.0, 0.03]", "e = [1.0, 1.0, 1e-300]".into(), Some(closed(20.0, 0.2))),
        ("e_n".into(), "e = [1.0, 1.0, 0.03]", "e = [1.0, 1.0, 1e-320]".into(), Some(closed(20.0, 0.2))),
    ];
    // at the documented limits (grasp_metric::MAX_WRENCH, MAX_FRICTION,
    // ELLIPSE_RANGE) the file is accepted and the answer is right
    let at_limits: Vec<(String, &str, String, Option<f64>)> = vec![
        ("fn_max".into(), "fn_max = 20.0", "fn_max = 1e9".into(), Some(closed(1e9, 0.2))),
        // only c1's mu changes (the first `mu = 0.2`): c2 keeps 0.2 and adds nothing
        ("mu".into(), "mu = 0.2", "mu = 1e3".into(), Some(20.0 * (0.05 + 1e3 * 0.02) - theta_k)),
        ("e_n".into(), "e = [1.0, 1.0, 0.03]", "e = [1.0, 1.0, 1e-9]".into(), Some(closed(20.0, 0.2))),
    ];
    let mut wrong = Vec::new();
    for (what, from, to, want) in cases.iter().chain(&at_limits) {
        let (code, v) = solve_door_with(from, to);
        let must_solve = at_limits.iter().any(|c| &c.2 == to);
        if code == Some(2) && !must_solve {
            continue; // refused as bad input: documented
        }
        let status = v["status"].as_str().unwrap_or("?");
        let eta = v["eta"].as_f64();
        let right = match (status, eta, want) {
            ("optimal", Some(eta), Some(want)) => (eta - want).abs() <= 1e-6 * want.abs(),
            ("solver_failure", None, _) => true, // an honest failure
            _ => false,
        };
        if !right {
            wrong.push(format!(
                "{what} `{to}`: exit {code:?}, {status}, eta {eta:?} by {} (want {want:?})",
                v["solver"]
            ));
        }
    }
    assert!(wrong.is_empty(), "{wrong:#?}");
}
