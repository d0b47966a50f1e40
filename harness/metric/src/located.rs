//! What the file readers share (the problem file here, the scenario file in
//! `grasp-scene`): one error that names its place in a file, one locator that
//! maps a field path such as `finger[0].mu` or `object.center_of_mass` to a
//! line and column (TOML through toml's spans, JSON through a small scanner),
//! arrays of an exact length, and the normalisation of directions.
//!
//! Field paths are keys joined by `.` with array indices in brackets:
//! `finger[1].e[2]`, `validation.expect_cases.x_c=0.1/turn` (a key is taken
//! verbatim, dots and all, when it exists).

use std::collections::HashMap;
use std::fmt;
use std::marker::PhantomData;
use std::ops::Range;
use std::path::{Path, PathBuf};

use nalgebra::{Unit, Vector3};
use serde::de::{Deserialize, Deserializer, Error as _, SeqAccess, Visitor};
use serde::ser::{Serialize, Serializer};

/// A bad input file: where (file, 1-based line and column) and what (the
/// field as a path, and a message saying what is wrong and what would be
/// valid).
///
/// Displayed as `file:line:column: field: message`. When the place is not
/// known (`line == 0`: the field is not written in the file, e.g. a required
/// top-level table) it is `file: field: message`; with an empty field (a
/// syntax error) the `field: ` part is left out.
#[derive(Clone, Debug, PartialEq, Eq)]
pub struct LocatedError {
    /// The file's path.
    pub file: PathBuf,
    /// 1-based line; 0 when unknown.
    pub line: usize,
    /// 1-based column (in characters); 0 when unknown.
    pub column: usize,
    /// The field as a path, e.g. `finger[1].mu` (empty for a syntax error).
    pub field: String,
    /// What is wrong and what would be valid.
    pub message: String,
}

impl LocatedError {
    /// An error at no particular place of `file`.
    #[must_use]
    pub fn new(file: impl Into<PathBuf>, field: impl Into<String>, message: impl Into<String>) -> Self {
        Self { file: file.into(), line: 0, column: 0, field: field.into(), message: message.into() }
    }

    /// The same error at a 1-based line and column.
    #[must_use]
    pub fn at(mut self, line: usize, column: usize) -> Self {
        self.line = line;
        self.column = column;
        self
    }

    /// Whether the line and column are known.
    #[must_use]
    pub fn is_located(&self) -> bool {
        self.line > 0
    }
}

impl fmt::Display for LocatedError {
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        write!(f, "{}", self.file.display())?;
        if self.line > 0 {
            write!(f, ":{}:{}", self.line, self.column)?;
        }
        if self.field.is_empty() {
            write!(f, ": {}", self.message)
        } else {
            write!(f, ": {}: {}", self.field, self.message)
        }
    }
}

impl std::error::Error for LocatedError {}

/// Deeper nesting than this is not indexed (toml and serde_json refuse much
/// shallower documents than would hurt, but the walk must not depend on it).
const MAX_INDEX_DEPTH: usize = 128;

/// Maps field paths to places in a file's text, and places back to field
/// paths. Built once per file from TOML ([`FieldLocator::toml`]) or JSON
/// ([`FieldLocator::json`]) text; text that does not parse gives a locator
/// that knows line and column of byte offsets but no field.
#[derive(Clone, Debug, Default)]
pub struct FieldLocator {
    /// Byte offsets of the starts of lines.
    line_starts: Vec<usize>,
    text: String,
    /// Where each field path is written: a key's start, an array element's start.
    anchors: HashMap<String, usize>,
    /// Byte ranges covered by each field (its key and its value), for [`FieldLocator::field_at`].
    extents: Vec<(Range<usize>, String)>,
}

impl FieldLocator {
    fn with_text(text: &str) -> Self {
        let mut line_starts = vec![0];
        line_starts.extend(text.match_indices('\n').map(|(i, _)| i + 1));
        Self { line_starts, text: text.to_string(), anchors: HashMap::new(), extents: Vec::new() }
    }

    fn record(&mut self, path: &str, anchor: usize, extent: Range<usize>) {
        self.anchors.entry(path.to_string()).or_insert(anchor);
        if extent.start < extent.end {
            self.extents.push((extent, path.to_string()));
        }
    }

    /// A locator for TOML text.
    #[must_use]
    pub fn toml(text: &str) -> Self {
        use toml::de::{DeTable, DeValue};
        fn table(loc: &mut FieldLocator, t: &DeTable<'_>, prefix: &str, depth: usize) {
            for (k, v) in t.iter() {
                let path =
                    if prefix.is_empty() { k.get_ref().to_string() } else { format!("{prefix}.{}", k.get_ref()) };
                let (ks, vs) = (k.span(), v.span());
                // A key's anchor is the key; a table from a `[header]` has the header as its span.
                loc.record(&path, ks.start, ks.start.min(vs.start)..ks.end.max(vs.end));
                if vs.start < vs.end && (vs.end <= ks.start || vs.start >= ks.end) {
                    loc.extents.push((vs.clone(), path.clone()));
                }
                value(loc, v.get_ref(), &path, depth + 1);
            }
        }
        fn value(loc: &mut FieldLocator, v: &DeValue<'_>, path: &str, depth: usize) {
            if depth > MAX_INDEX_DEPTH {
                return;
            }
            match v {
                DeValue::Table(t) => table(loc, t, path, depth),
                DeValue::Array(a) => {
                    for (i, item) in a.iter().enumerate() {
                        let p = format!("{path}[{i}]");
                        let s = item.span();
                        loc.record(&p, s.start, s.clone());
                        value(loc, item.get_ref(), &p, depth + 1);
                    }
                }
                _ => {}
            }
        }
        let mut loc = Self::with_text(text);
        if let Ok(root) = DeTable::parse(text) {
            table(&mut loc, root.get_ref(), "", 0);
        }
        loc
    }

    /// A locator for JSON text.
    #[must_use]
    pub fn json(text: &str) -> Self {
        let mut loc = Self::with_text(text);
        let mut scan = JsonScan { s: text.as_bytes(), i: 0 };
        let mut found = Vec::new();
        if scan.value("", 0, &mut found).is_some() {
            for (path, anchor, extent) in found {
                loc.record(&path, anchor, extent);
            }
        }
        loc
    }

    /// The 1-based line and column (in characters) of a byte offset.
    #[must_use]
    pub fn line_col(&self, offset: usize) -> (usize, usize) {
        let offset = offset.min(self.text.len());
        let line = self.line_starts.partition_point(|&s| s <= offset);
        let start = self.line_starts[line - 1];
        let column = self.text.get(start..offset).map_or(offset - start, |s| s.chars().count()) + 1;
        (line, column)
    }

    /// The byte offset of a 1-based line and a 1-based byte column (as
    /// `serde_json` reports them).
    #[must_use]
    pub fn offset_of(&self, line: usize, byte_column: usize) -> usize {
        let start = self.line_starts.get(line.saturating_sub(1)).copied().unwrap_or(self.text.len());
        (start + byte_column.saturating_sub(1)).min(self.text.len())
    }

    /// The byte offset where `field` is written, or where its nearest written
    /// ancestor is (`finger[0]` for a missing `finger[0].mu`: the table it is
    /// missing from). `None` when not even the first key is written.
    #[must_use]
    pub fn offset(&self, field: &str) -> Option<usize> {
        let mut path = field;
        loop {
            if let Some(&o) = self.anchors.get(path) {
                return Some(o);
            }
            let cut = match path.rfind(['.', '[']) {
                Some(0) | None => return None,
                Some(i) => i,
            };
            path = &path[..cut];
        }
    }

    /// The 1-based line and column of `field` (or of its nearest written
    /// ancestor; see [`FieldLocator::offset`]).
    #[must_use]
    pub fn locate(&self, field: &str) -> Option<(usize, usize)> {
        self.offset(field).map(|o| self.line_col(o))
    }

    /// Every key's value as written in the file (its path and its source
    /// text: `("motion[0].angle_deg", "\"pi/2\"")`), in the order found.
    pub fn written_values(&self) -> impl Iterator<Item = (&str, &str)> {
        self.extents.iter().filter_map(|(r, path)| Some((path.as_str(), self.text.get(r.clone())?)))
    }

    /// The field path of the narrowest key or value that contains a byte
    /// offset (for a parser's error span); empty when none does.
    #[must_use]
    pub fn field_at(&self, offset: usize) -> String {
        // ties go to the deepest field (recorded after its ancestors)
        self.extents
            .iter()
            .rev()
            .filter(|(r, _)| r.start <= offset && offset < r.end.max(r.start + 1))
            .min_by_key(|(r, _)| r.end - r.start)
            .map(|(_, p)| p.clone())
            .unwrap_or_default()
    }

    /// An error at `field` in `file` (located at the field or its nearest
    /// written ancestor; unlocated when neither is written).
    #[must_use]
    pub fn error(&self, file: &Path, field: impl Into<String>, message: impl Into<String>) -> LocatedError {
        let field = field.into();
        let place = self.locate(&field);
        let e = LocatedError::new(file, field, message);
        match place {
            Some((line, column)) => e.at(line, column),
            None => e,
        }
    }

    /// A `toml` deserialisation error of this file as a located error: the
    /// field is the one the error's span falls in. A missing field is named
    /// with its full path (`finger[0].name`) and located at the table it is
    /// missing from.
    #[must_use]
    pub fn toml_error(&self, file: &Path, e: &toml::de::Error) -> LocatedError {
        let message = e.message().trim().to_string();
        let Some(span) = e.span() else { return LocatedError::new(file, "", message) };
        let (line, column) = self.line_col(span.start);
        let missing = message.strip_prefix("missing field `").and_then(|m| m.split('`').next()).map(str::to_string);
        // a field missing from the top level comes with an empty span at the
        // start (one missing from a table, with the table's header)
        let top_level = missing.is_some() && span.is_empty();
        let mut field = if top_level { String::new() } else { self.field_at(span.start) };
        let message = match missing {
            Some(name) => {
                let table = if field.is_empty() { "the top level".to_string() } else { format!("`{field}`") };
                field = if field.is_empty() { name.clone() } else { format!("{field}.{name}") };
                format!("is required and missing from {table} (which starts here)")
            }
            None => message,
        };
        LocatedError::new(file, field, message).at(line, column)
    }
}

/// Just enough of a JSON scanner to find where keys and array elements are
/// (the text has already been parsed by `serde_json`; `None` if it is not JSON).
struct JsonScan<'a> {
    s: &'a [u8],
    i: usize,
}

type Found = Vec<(String, usize, Range<usize>)>;

impl JsonScan<'_> {
    fn ws(&mut self) {
        while self.s.get(self.i).is_some_and(u8::is_ascii_whitespace) {
            self.i += 1;
        }
    }

    fn eat(&mut self, c: u8) -> Option<()> {
        self.ws();
        (self.s.get(self.i) == Some(&c)).then(|| self.i += 1)
    }

    /// A string starting at the current position; its decoded text.
    fn string(&mut self) -> Option<String> {
        self.ws();
        if self.s.get(self.i) != Some(&b'"') {
            return None;
        }
        let start = self.i + 1;
        self.i += 1;
        loop {
            match self.s.get(self.i)? {
                b'\\' => self.i += 2,
                b'"' => break,
                _ => self.i += 1,
            }
        }
        let raw = std::str::from_utf8(&self.s[start..self.i]).ok()?;
        self.i += 1;
        Some(serde_json::from_str::<String>(&format!("\"{raw}\"")).unwrap_or_else(|_| raw.to_string()))
    }

    fn value(&mut self, path: &str, depth: usize, found: &mut Found) -> Option<()> {
        if depth > MAX_INDEX_DEPTH {
            return None;
        }
        self.ws();
        match *self.s.get(self.i)? {
            b'{' => {
                self.i += 1;
                if self.eat(b'}').is_some() {
                    return Some(());
                }
                loop {
                    self.ws();
                    let key_start = self.i;
                    let key = self.string()?;
                    self.eat(b':')?;
                    let p = if path.is_empty() { key } else { format!("{path}.{key}") };
                    self.value(&p, depth + 1, found)?;
                    found.push((p, key_start, key_start..self.i));
                    if self.eat(b',').is_none() {
                        return self.eat(b'}');
                    }
                }
            }
            b'[' => {
                self.i += 1;
                if self.eat(b']').is_some() {
                    return Some(());
                }
                for k in 0.. {
                    self.ws();
                    let start = self.i;
                    let p = format!("{path}[{k}]");
                    self.value(&p, depth + 1, found)?;
                    found.push((p, start, start..self.i));
                    if self.eat(b',').is_none() {
                        return self.eat(b']');
                    }
                }
                None
            }
            b'"' => self.string().map(|_| ()),
            _ => {
                let start = self.i;
                while self.s.get(self.i).is_some_and(|c| !matches!(c, b',' | b']' | b'}') && !c.is_ascii_whitespace()) {
                    self.i += 1;
                }
                (self.i > start).then_some(())
            }
        }
    }
}

/// An array of exactly `N` entries. `serde` reads `[T; N]` from a longer TOML
/// array by dropping the extra entries; this refuses any other length, in
/// TOML as in JSON, with a message that names the expected length.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct Exact<T, const N: usize>(pub [T; N]);

impl<T: schemars::JsonSchema, const N: usize> schemars::JsonSchema for Exact<T, N> {
    fn inline_schema() -> bool {
        true
    }

    fn schema_name() -> std::borrow::Cow<'static, str> {
        format!("Array_of_{}_{}", N, T::schema_name()).into()
    }

    fn json_schema(generator: &mut schemars::SchemaGenerator) -> schemars::Schema {
        let item = generator.subschema_for::<T>();
        schemars::json_schema!({ "type": "array", "items": item, "minItems": N, "maxItems": N })
    }
}

impl<T, const N: usize> std::ops::Deref for Exact<T, N> {
    type Target = [T; N];
    fn deref(&self) -> &[T; N] {
        &self.0
    }
}

impl<T, const N: usize> From<[T; N]> for Exact<T, N> {
    fn from(a: [T; N]) -> Self {
        Exact(a)
    }
}

impl<'de, T: Deserialize<'de>, const N: usize> Deserialize<'de> for Exact<T, N> {
    fn deserialize<D: Deserializer<'de>>(d: D) -> Result<Self, D::Error> {
        struct V<T, const N: usize>(PhantomData<T>);
        impl<'de, T: Deserialize<'de>, const N: usize> Visitor<'de> for V<T, N> {
            type Value = Exact<T, N>;
            fn expecting(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
                write!(f, "an array of exactly {N} entries")
            }
            fn visit_seq<A: SeqAccess<'de>>(self, mut seq: A) -> Result<Self::Value, A::Error> {
                let mut items = Vec::with_capacity(N);
                while let Some(x) = seq.next_element::<T>()? {
                    items.push(x);
                    if items.len() > N {
                        // count the rest without keeping them
                        let mut n = items.len();
                        while seq.next_element::<serde::de::IgnoredAny>()?.is_some() {
                            n += 1;
                        }
                        return Err(A::Error::custom(format!("must have exactly {N} entries, got {n}")));
                    }
                }
                let n = items.len();
                items
                    .try_into()
                    .map(Exact)
                    .map_err(|_| A::Error::custom(format!("must have exactly {N} entries, got {n}")))
            }
        }
        d.deserialize_seq(V::<T, N>(PhantomData))
    }
}

impl<T: Serialize, const N: usize> Serialize for Exact<T, N> {
    fn serialize<S: Serializer>(&self, s: S) -> Result<S::Ok, S::Error> {
        self.0.as_slice().serialize(s)
    }
}

/// Why a vector is not a direction.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub enum DirectionError {
    /// A component is infinite or NaN.
    NotFinite,
    /// Every component is zero.
    Zero,
}

impl fmt::Display for DirectionError {
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        match self {
            DirectionError::NotFinite => write!(f, "must have finite components"),
            DirectionError::Zero => write!(f, "must be a non-zero direction"),
        }
    }
}

/// A direction normalised without overflow or underflow: scaled by its
/// largest absolute component first, so `[0, 0, 1e160]` and `[0, 0, 1e-200]`
/// give `+z` exactly as `[0, 0, 1]` does. Any non-zero finite vector is a
/// direction.
pub fn unit_direction(v: Vector3<f64>) -> Result<Unit<Vector3<f64>>, DirectionError> {
    if !v.iter().all(|x| x.is_finite()) {
        return Err(DirectionError::NotFinite);
    }
    let m = v.amax();
    if m == 0.0 {
        return Err(DirectionError::Zero);
    }
    let scaled = v / m;
    Ok(Unit::new_normalize(scaled))
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn toml_fields_are_located_and_found_back() {
        let text = "a = 1\n[[finger]]\nname = \"c1\"\nat = [1, 2, 3]\n\n[[finger]]\nmu = 0.2\n[t]\nx.y = { z = 1 }\n";
        let loc = FieldLocator::toml(text);
        assert_eq!(loc.locate("a"), Some((1, 1)));
        assert_eq!(loc.locate("finger[0]"), Some((2, 1)));
        assert_eq!(loc.locate("finger[0].at[1]"), Some((4, 10)));
        assert_eq!(loc.locate("finger[1].mu"), Some((7, 1)));
        // missing: the table it is missing from
        assert_eq!(loc.locate("finger[1].name"), Some((6, 1)));
        assert_eq!(loc.locate("t.x.y.z"), Some((9, 9)));
        assert_eq!(loc.locate("nothing"), None);
        assert_eq!(loc.field_at(text.find("2, 3").unwrap()), "finger[0].at[1]");
        assert_eq!(loc.field_at(text.find("0.2").unwrap()), "finger[1].mu");
    }

    #[test]
    fn a_field_missing_from_the_top_level_is_not_blamed_on_the_first_table() {
        #[derive(serde::Deserialize)]
        struct File {
            #[allow(dead_code)]
            task: toml::Table,
        }
        for text in ["[[finger]]\nname = \"c1\"\n", "finger = []\n"] {
            let e = toml::from_str::<File>(text).map(|_| ()).unwrap_err();
            let located = FieldLocator::toml(text).toml_error(Path::new("p.toml"), &e);
            assert_eq!(located.field, "task", "{text:?}: {located}");
            assert!(located.message.contains("missing from the top level"), "{located}");
        }
    }

    #[test]
    fn json_fields_are_located() {
        let text = "{\"task\": {\"direction\": [0, 0, -1]},\n \"finger\": [{\"name\": \"c\\\"1\", \"mu\": 0.2}]}";
        let loc = FieldLocator::json(text);
        assert_eq!(loc.locate("task.direction[2]"), Some((1, 31)));
        assert_eq!(loc.locate("finger[0].mu"), Some((2, 30)));
        assert_eq!(loc.locate("finger[0].e"), Some((2, 13)));
        assert_eq!(loc.field_at(text.find("0.2").unwrap()), "finger[0].mu");
    }

    #[test]
    fn display_leaves_out_what_is_unknown() {
        let e = LocatedError::new("a.toml", "object", "is required");
        assert_eq!(e.to_string(), "a.toml: object: is required");
        assert_eq!(e.clone().at(3, 4).to_string(), "a.toml:3:4: object: is required");
        assert_eq!(LocatedError::new("a.toml", "", "bad").at(1, 2).to_string(), "a.toml:1:2: bad");
    }

    #[test]
    fn huge_and_tiny_directions_normalise() {
        let z = Vector3::z();
        for s in [1.0, 1e160, 1e300, 1e-200, f64::MIN_POSITIVE / 4.0] {
            assert_eq!(unit_direction(Vector3::new(0.0, 0.0, s)).unwrap().into_inner(), z);
        }
        let d = unit_direction(Vector3::new(1e300, 1e300, 0.0)).unwrap();
        assert!((d.norm() - 1.0).abs() < 1e-15 && (d.x - d.y).abs() < 1e-15);
        assert_eq!(unit_direction(Vector3::zeros()), Err(DirectionError::Zero));
        assert_eq!(unit_direction(Vector3::new(f64::INFINITY, 0.0, 0.0)), Err(DirectionError::NotFinite));
    }
}
