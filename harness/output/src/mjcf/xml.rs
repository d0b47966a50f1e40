//! The few pieces of XML text the MJCF writer needs: an element with its
//! attributes, escaped; numbers in their shortest round-trip form; poses as
//! MuJoCo's `pos` and `quat` (`w x y z`).

use std::fmt::Write as _;

use nalgebra::{Isometry3, Vector3};

/// An XML element being written: its name, its attributes in order and its children's text.
pub(crate) struct Element {
    name: &'static str,
    attributes: Vec<(&'static str, String)>,
    children: Vec<Element>,
}

impl Element {
    /// An element with no attributes and no children.
    pub fn new(name: &'static str) -> Self {
        Self { name, attributes: Vec::new(), children: Vec::new() }
    }

    /// With an attribute (its value escaped when written).
    pub fn attr(mut self, key: &'static str, value: impl Into<String>) -> Self {
        self.attributes.push((key, value.into()));
        self
    }

    /// With the pose's `pos` and `quat` (omitted where they are the identity).
    pub fn pose(mut self, iso: &Isometry3<f64>) -> Self {
        let t = iso.translation.vector;
        if t != Vector3::zeros() {
            self = self.attr("pos", vec3(&t));
        }
        let q = iso.rotation.quaternion();
        if iso.rotation.angle() != 0.0 {
            self = self.attr("quat", numbers(&[q.w, q.i, q.j, q.k]));
        }
        self
    }

    /// With a child.
    pub fn child(mut self, child: Element) -> Self {
        self.children.push(child);
        self
    }

    /// Adds a child.
    pub fn push(&mut self, child: Element) {
        self.children.push(child);
    }

    /// Whether it has no children.
    pub fn is_empty(&self) -> bool {
        self.children.is_empty()
    }

    /// The element's text, indented by `depth` levels of two spaces.
    pub fn write(&self, depth: usize, out: &mut String) {
        let indent = "  ".repeat(depth);
        let _ = write!(out, "{indent}<{}", self.name);
        for (k, v) in &self.attributes {
            let _ = write!(out, " {k}=\"{}\"", escape(v));
        }
        if self.children.is_empty() {
            out.push_str("/>\n");
            return;
        }
        out.push_str(">\n");
        for c in &self.children {
            c.write(depth + 1, out);
        }
        let _ = writeln!(out, "{indent}</{}>", self.name);
    }
}

/// `s` with `& < > " '` escaped for an attribute value (newlines kept as character references).
pub(crate) fn escape(s: &str) -> String {
    let mut out = String::with_capacity(s.len());
    for ch in s.chars() {
        match ch {
            '&' => out.push_str("&amp;"),
            '<' => out.push_str("&lt;"),
            '>' => out.push_str("&gt;"),
            '"' => out.push_str("&quot;"),
            '\'' => out.push_str("&apos;"),
            '\n' => out.push_str("&#10;"),
            '\t' => out.push_str("&#9;"),
            _ => out.push(ch),
        }
    }
    out
}

/// A number in its shortest round-trip form (`0.3`, `1e-7`).
pub(crate) fn number(v: f64) -> String {
    let mut buf = ryu::Buffer::new();
    let s = buf.format(v);
    s.strip_suffix(".0").unwrap_or(s).to_string()
}

/// Numbers separated by spaces.
pub(crate) fn numbers(values: &[f64]) -> String {
    values.iter().map(|v| number(*v)).collect::<Vec<_>>().join(" ")
}

/// A vector as three numbers.
pub(crate) fn vec3(v: &Vector3<f64>) -> String {
    numbers(&[v.x, v.y, v.z])
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn attributes_are_escaped_and_numbers_round_trip() {
        let mut out = String::new();
        Element::new("site").attr("name", "a<&\"b").attr("size", numbers(&[0.1, 1e-7, 2.0])).write(0, &mut out);
        assert_eq!(out, "<site name=\"a&lt;&amp;&quot;b\" size=\"0.1 1e-7 2\"/>\n");
        for v in [0.1, 1.0 / 3.0, -2.5e-12, 123456.789] {
            assert_eq!(number(v).parse::<f64>().unwrap(), v);
        }
    }
}
