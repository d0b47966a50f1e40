//! `results.json` written one case at a time (the same bytes as the whole
//! report's [`ScenarioReport::to_json`], without holding it), and read back
//! one case at a time for `harness merge`.

use std::fmt;
use std::io::Write;
use std::path::Path;

use grasp_pipeline::{CaseReport, RecordingReport, ScenarioReport};
use grasp_scene::Scenario;
use serde::de::{self, DeserializeSeed, MapAccess, SeqAccess, Visitor};
use serde_json::{Map, Value};

use crate::error::OutputError;

pub use grasp_pipeline::RESULTS_FILE_NAME;

/// `results.json` being written: [`ResultsJsonWriter::case`] (or
/// [`ResultsJsonWriter::case_json`]) per case in order, then
/// [`ResultsJsonWriter::finish`].
pub struct ResultsJsonWriter<W: Write> {
    out: W,
    cases: usize,
}

impl<W: Write> ResultsJsonWriter<W> {
    /// Writes the head of the file: everything of `header` but its cases
    /// (which are ignored).
    pub fn new(out: W, header: &ScenarioReport) -> Result<Self, OutputError> {
        let empty = ScenarioReport { cases: Vec::new(), ..header.clone() };
        let text = empty.to_json()?;
        Self::with_head_text(out, &text)
    }

    /// The same from a head read back ([`read_results`]): its fields in order, without `cases`.
    pub fn from_head(out: W, head: &Map<String, Value>) -> Result<Self, OutputError> {
        let mut whole = head.clone();
        whole.insert("cases".into(), Value::Array(Vec::new()));
        let text = serde_json::to_string_pretty(&Value::Object(whole)).map_err(OutputError::json("results.json"))?;
        Self::with_head_text(out, &(text + "\n"))
    }

    fn with_head_text(mut out: W, text: &str) -> Result<Self, OutputError> {
        // the pretty form of an empty report ends with `  "cases": []\n}` (and a newline or not)
        let head =
            text.trim_end_matches('\n').strip_suffix("[]\n}").filter(|h| h.ends_with("\"cases\": ")).ok_or_else(
                || OutputError::Json {
                    what: "the head of results.json",
                    source: de::Error::custom("unexpected layout"),
                },
            )?;
        out.write_all(head.as_bytes()).map_err(io)?;
        out.write_all(b"[").map_err(io)?;
        Ok(Self { out, cases: 0 })
    }

    /// Appends one case.
    pub fn case(&mut self, case: &CaseReport) -> Result<(), OutputError> {
        let text = case_json(case)?;
        self.case_json(&text)
    }

    /// Appends one case already serialised by [`case_json`] (on another thread, say).
    pub fn case_json(&mut self, text: &str) -> Result<(), OutputError> {
        self.out.write_all(if self.cases == 0 { b"\n" } else { b",\n" }).map_err(io)?;
        self.out.write_all(text.as_bytes()).map_err(io)?;
        self.cases += 1;
        Ok(())
    }

    /// Closes the array and the object; returns the writer.
    pub fn finish(mut self) -> Result<W, OutputError> {
        self.out.write_all(if self.cases == 0 { b"]\n}" } else { b"\n  ]\n}" }).map_err(io)?;
        Ok(self.out)
    }
}

/// One case as it appears inside `results.json`'s `cases` array (pretty
/// printed, indented by four spaces, no separator).
pub fn case_json(case: &CaseReport) -> Result<String, OutputError> {
    let text = serde_json::to_string_pretty(case).map_err(OutputError::json("a case of results.json"))?;
    Ok(indent(&text))
}

/// [`case_json`] of a case already turned into a JSON value (a caller that
/// edits fields first, as `--zero-timings` does, or a case read back).
pub fn case_value_json(case: &Value) -> Result<String, OutputError> {
    let text = serde_json::to_string_pretty(case).map_err(OutputError::json("a case of results.json"))?;
    Ok(indent(&text))
}

/// Indents every line by four spaces (JSON strings hold no raw newlines).
fn indent(text: &str) -> String {
    let mut out = String::with_capacity(text.len() + text.len() / 8);
    for (i, line) in text.split('\n').enumerate() {
        if i > 0 {
            out.push('\n');
        }
        out.push_str("    ");
        out.push_str(line);
    }
    out
}

/// A write error of the file (an [`grasp_io::AtomicFile`] names it itself).
fn io(source: std::io::Error) -> OutputError {
    OutputError::Io(grasp_io::IoError::from_io(source, Path::new(RESULTS_FILE_NAME)))
}

/// Every timing field of a case (`solve_us`, and the simulation's
/// `wall_ms`, `wall_us`, `max_pose_wall_us`) set to 0, so that two runs
/// compare byte for byte (`harness run --zero-timings`).
pub fn zero_timings(value: &mut Value) {
    match value {
        Value::Object(m) => {
            for (k, v) in m.iter_mut() {
                if (k == "solve_us" || k.contains("wall")) && v.is_number() {
                    *v = serde_json::json!(0.0);
                } else {
                    zero_timings(v);
                }
            }
        }
        Value::Array(a) => a.iter_mut().for_each(zero_timings),
        _ => {}
    }
}

/// The head of a `results.json` with no cases: what [`ResultsJsonWriter::new`] takes.
#[must_use]
pub fn report_header(scenario: &Scenario, recording: RecordingReport, poses_file: Option<String>) -> ScenarioReport {
    ScenarioReport {
        scenario: scenario.name.clone(),
        file: scenario.path.display().to_string(),
        recording,
        poses_file,
        cases: Vec::new(),
    }
}

/// What [`read_results`] hands over, in the file's order.
pub enum ResultsItem<'a> {
    /// The fields before `cases`, in order.
    Head(&'a Map<String, Value>),
    /// One case, as it is parsed.
    Case(Value),
}

/// Reads a `results.json` one case at a time: first its head (the fields
/// before `cases`), then each case as it is parsed, so a shard of any size
/// is read in bounded memory. A file that is not a results file of this
/// harness (not JSON, cut short, `cases` missing or not last) is bad input
/// naming the file.
pub fn read_results(
    path: &Path,
    on: impl FnMut(ResultsItem<'_>) -> Result<(), OutputError>,
) -> Result<(), OutputError> {
    let file = std::fs::File::open(path).map_err(grasp_io::reading(path))?;
    let mut failure: Option<OutputError> = None;
    let mut de = serde_json::Deserializer::from_reader(std::io::BufReader::with_capacity(1 << 16, file));
    let visitor = FileVisitor { on, failure: &mut failure };
    let parsed = serde::Deserializer::deserialize_map(&mut de, visitor).and_then(|saw| {
        de.end()?;
        Ok(saw)
    });
    if let Some(e) = failure {
        return Err(e);
    }
    match parsed {
        Ok(true) => Ok(()),
        Ok(false) => {
            Err(OutputError::bad(format!("{}: not a results.json of this harness (no cases)", path.display())))
        }
        Err(e) => Err(OutputError::bad(format!("{}: not a results.json of this harness ({e})", path.display()))),
    }
}

struct FileVisitor<'a, F> {
    on: F,
    failure: &'a mut Option<OutputError>,
}

impl<'de, F: FnMut(ResultsItem<'_>) -> Result<(), OutputError>> Visitor<'de> for FileVisitor<'_, F> {
    type Value = bool;

    fn expecting(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        f.write_str("a results.json object")
    }

    fn visit_map<A: MapAccess<'de>>(mut self, mut map: A) -> Result<bool, A::Error> {
        let mut fields = Map::new();
        let mut saw_cases = false;
        while let Some(key) = map.next_key::<String>()? {
            if saw_cases {
                return Err(de::Error::custom(format!("`{key}` after `cases`")));
            }
            if key == "cases" {
                if let Err(e) = (self.on)(ResultsItem::Head(&fields)) {
                    *self.failure = Some(e);
                    return Err(de::Error::custom("stopped"));
                }
                map.next_value_seed(CasesSeed { on: &mut self.on, failure: self.failure })?;
                saw_cases = true;
            } else {
                let v: Value = map.next_value()?;
                fields.insert(key, v);
            }
        }
        Ok(saw_cases)
    }
}

struct CasesSeed<'a, F> {
    on: &'a mut F,
    failure: &'a mut Option<OutputError>,
}

impl<'de, F: FnMut(ResultsItem<'_>) -> Result<(), OutputError>> DeserializeSeed<'de> for CasesSeed<'_, F> {
    type Value = ();

    fn deserialize<D: serde::Deserializer<'de>>(self, d: D) -> Result<(), D::Error> {
        d.deserialize_seq(self)
    }
}

impl<'de, F: FnMut(ResultsItem<'_>) -> Result<(), OutputError>> Visitor<'de> for CasesSeed<'_, F> {
    type Value = ();

    fn expecting(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        f.write_str("an array of cases")
    }

    fn visit_seq<A: SeqAccess<'de>>(self, mut seq: A) -> Result<(), A::Error> {
        while let Some(v) = seq.next_element::<Value>()? {
            if let Err(e) = (self.on)(ResultsItem::Case(v)) {
                *self.failure = Some(e);
                return Err(de::Error::custom("stopped"));
            }
        }
        Ok(())
    }
}
