//! Numbers in scenario files: a literal, or a small arithmetic expression over
//! the scenario's parameters (`"x_c"`, `"-0.5*H"`, `"L/2 + 0.01"`).
//!
//! Grammar: `expr = term (('+'|'-') term)*`, `term = factor (('*'|'/') factor)*`,
//! `factor = ('+'|'-') factor | number | name | '(' expr ')'`. Signs and
//! parentheses nest at most [`MAX_EXPRESSION_DEPTH`] deep (the parser is
//! recursive: a deeper expression is an error, not a stack overflow).

use std::collections::BTreeMap;

use serde::Deserialize;

use crate::limits::MAX_EXPRESSION_DEPTH;

/// A number or an expression over parameters, as written in a file.
#[derive(Debug, Clone, Deserialize, PartialEq)]
#[serde(untagged)]
pub enum Num {
    /// A literal.
    Value(f64),
    /// An expression over parameter names.
    Expr(String),
}

impl Num {
    /// The value under the given parameter values.
    pub fn eval(&self, params: &BTreeMap<String, f64>) -> Result<f64, String> {
        match self {
            Num::Value(v) => Ok(*v),
            Num::Expr(s) => {
                let mut p = Parser { s: s.as_bytes(), i: 0, depth: 0, params };
                let v = p.expr()?;
                p.ws();
                if p.i != p.s.len() {
                    return Err(format!(
                        "cannot read {s:?} past column {} (a number, a parameter name, + - * / and parentheses)",
                        p.i + 1
                    ));
                }
                Ok(v)
            }
        }
    }
}

struct Parser<'a> {
    s: &'a [u8],
    i: usize,
    /// Signs and parentheses open around the current position.
    depth: usize,
    params: &'a BTreeMap<String, f64>,
}

impl Parser<'_> {
    fn ws(&mut self) {
        while self.i < self.s.len() && self.s[self.i].is_ascii_whitespace() {
            self.i += 1;
        }
    }

    fn peek(&mut self) -> Option<u8> {
        self.ws();
        self.s.get(self.i).copied()
    }

    fn expr(&mut self) -> Result<f64, String> {
        let mut v = self.term()?;
        while let Some(c @ (b'+' | b'-')) = self.peek() {
            self.i += 1;
            let r = self.term()?;
            v = if c == b'+' { v + r } else { v - r };
        }
        Ok(v)
    }

    fn term(&mut self) -> Result<f64, String> {
        let mut v = self.factor()?;
        while let Some(c @ (b'*' | b'/')) = self.peek() {
            self.i += 1;
            let r = self.factor()?;
            v = if c == b'*' { v * r } else { v / r };
        }
        Ok(v)
    }

    fn factor(&mut self) -> Result<f64, String> {
        if matches!(self.peek(), Some(b'-' | b'+' | b'(')) {
            self.depth += 1;
            if self.depth > MAX_EXPRESSION_DEPTH {
                return Err(format!(
                    "nests signs and parentheses more than {MAX_EXPRESSION_DEPTH} deep (at column {})",
                    self.i + 1
                ));
            }
            let v = self.nested();
            self.depth -= 1;
            return v;
        }
        self.atom()
    }

    /// A signed factor or a parenthesised expression.
    fn nested(&mut self) -> Result<f64, String> {
        match self.peek() {
            Some(b'-') => {
                self.i += 1;
                Ok(-self.factor()?)
            }
            Some(b'+') => {
                self.i += 1;
                self.factor()
            }
            Some(b'(') => {
                self.i += 1;
                let v = self.expr()?;
                if self.peek() != Some(b')') {
                    return Err("missing ')'".into());
                }
                self.i += 1;
                Ok(v)
            }
            _ => self.atom(),
        }
    }

    /// A number or a parameter name.
    fn atom(&mut self) -> Result<f64, String> {
        match self.peek() {
            Some(c) if c.is_ascii_digit() || c == b'.' => {
                let start = self.i;
                while self.i < self.s.len()
                    && (self.s[self.i].is_ascii_digit()
                        || self.s[self.i] == b'.'
                        || matches!(self.s[self.i], b'e' | b'E')
                        || (matches!(self.s[self.i], b'+' | b'-') && matches!(self.s[self.i - 1], b'e' | b'E')))
                {
                    self.i += 1;
                }
                let text = std::str::from_utf8(&self.s[start..self.i]).unwrap_or("");
                text.parse().map_err(|_| format!("{text:?} is not a number"))
            }
            Some(c) if c.is_ascii_alphabetic() || c == b'_' => {
                let start = self.i;
                while self.i < self.s.len() && (self.s[self.i].is_ascii_alphanumeric() || self.s[self.i] == b'_') {
                    self.i += 1;
                }
                let name = std::str::from_utf8(&self.s[start..self.i]).unwrap_or("");
                match name {
                    "pi" if !self.params.contains_key("pi") => Ok(std::f64::consts::PI),
                    _ => self.params.get(name).copied().ok_or_else(|| {
                        let known: Vec<&str> = self.params.keys().map(String::as_str).collect();
                        format!("unknown parameter {name:?}; parameters are {known:?} (and pi)")
                    }),
                }
            }
            Some(c) => Err(format!("unexpected {:?}", c as char)),
            None => Err("unexpected end of expression".into()),
        }
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn expressions_follow_precedence() {
        let mut p = BTreeMap::new();
        p.insert("L".to_string(), 0.3);
        p.insert("x_c".to_string(), 0.05);
        let e = |s: &str| Num::Expr(s.into()).eval(&p);
        assert!((e("-L/2").unwrap() + 0.15).abs() < 1e-15);
        assert!((e("0.4*L + x_c").unwrap() - 0.17).abs() < 1e-15);
        assert!((e("(L - x_c) * 2").unwrap() - 0.5).abs() < 1e-15);
        assert!((e("1e-3*2").unwrap() - 0.002).abs() < 1e-15);
        assert!(e("y").unwrap_err().contains("unknown parameter"));
        assert!(e("L +").is_err());
        assert!(e("L L").is_err());
    }

    #[test]
    fn deep_nesting_is_an_error_not_a_stack_overflow() {
        let p = BTreeMap::new();
        let e = |s: String| Num::Expr(s).eval(&p);
        assert_eq!(e(format!("{}1", "-".repeat(MAX_EXPRESSION_DEPTH))).unwrap(), 1.0);
        assert_eq!(
            e(format!("{}1{}", "(".repeat(MAX_EXPRESSION_DEPTH), ")".repeat(MAX_EXPRESSION_DEPTH))).unwrap(),
            1.0
        );
        let m = e(format!("{}1", "-".repeat(40_000))).unwrap_err();
        assert!(m.contains("64 deep"), "{m}");
        assert!(e(format!("{}1{}", "(".repeat(50_000), ")".repeat(50_000))).unwrap_err().contains("deep"));
        assert!(e(format!("{}1", "+(-".repeat(30_000))).unwrap_err().contains("deep"));
    }
}
