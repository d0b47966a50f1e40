//! Numbers in scenario files: a literal, or a small arithmetic expression over
//! the scenario's parameters (`"x_c"`, `"-0.5*H"`, `"L/2 + 0.01"`,
//! `"r*cos(deg(30))"`).
//!
//! Grammar:
//! ```text
//! expr   = term (('+' | '-') term)*
//! term   = factor (('*' | '/') factor)*
//! factor = ('+' | '-') factor | number | name | call | '(' expr ')'
//! call   = function '(' expr (',' expr)* ')'
//! ```
//! `name` is a parameter or `pi`; the functions are [`FUNCTIONS`]. Signs,
//! parentheses and calls nest at most [`MAX_EXPRESSION_DEPTH`] deep (the
//! parser is recursive: a deeper expression is an error, not a stack overflow).

use std::collections::BTreeMap;

use schemars::JsonSchema;
use serde::Deserialize;

use crate::limits::MAX_EXPRESSION_DEPTH;

/// The functions an expression may call, with their argument counts. Angles
/// are in radians; `deg(x)` is `x * pi / 180` (`sin(deg(30))` is 0.5), `ln`
/// the natural logarithm, `atan2(y, x)` the angle of the point `(x, y)`.
pub const FUNCTIONS: [(&str, usize); 14] = [
    ("sin", 1),
    ("cos", 1),
    ("tan", 1),
    ("asin", 1),
    ("acos", 1),
    ("atan", 1),
    ("atan2", 2),
    ("sqrt", 1),
    ("abs", 1),
    ("min", 2),
    ("max", 2),
    ("exp", 1),
    ("ln", 1),
    ("deg", 1),
];

fn function_list() -> String {
    FUNCTIONS.iter().map(|(f, _)| *f).collect::<Vec<_>>().join(", ")
}

fn apply(name: &str, a: &[f64]) -> f64 {
    match name {
        "sin" => a[0].sin(),
        "cos" => a[0].cos(),
        "tan" => a[0].tan(),
        "asin" => a[0].asin(),
        "acos" => a[0].acos(),
        "atan" => a[0].atan(),
        "atan2" => a[0].atan2(a[1]),
        "sqrt" => a[0].sqrt(),
        "abs" => a[0].abs(),
        "min" => a[0].min(a[1]),
        "max" => a[0].max(a[1]),
        "exp" => a[0].exp(),
        "ln" => a[0].ln(),
        "deg" => a[0] * std::f64::consts::PI / 180.0,
        _ => unreachable!("apply is called with a name of FUNCTIONS"),
    }
}

/// A number or an expression over parameters, as written in a file.
#[derive(Debug, Clone, Deserialize, PartialEq, JsonSchema)]
#[serde(untagged)]
pub enum Num {
    /// A literal.
    Value(f64),
    /// An expression over parameters: `"H/2"`, `"-0.5*L + x_c"`,
    /// `"r*cos(deg(30))"` (functions sin cos tan asin acos atan atan2 sqrt
    /// abs min max exp ln deg, and pi).
    Expr(String),
}

impl Num {
    /// The value under the given parameter values.
    pub fn eval(&self, params: &BTreeMap<String, f64>) -> Result<f64, String> {
        match self {
            Num::Value(v) => Ok(*v),
            Num::Expr(s) => eval_expr(s, params, None),
        }
    }
}

/// The names an expression reads as parameters (not functions), in order,
/// each once; `pi` included when written. A syntax error or an unknown
/// function is an error.
pub(crate) fn referenced_names(s: &str) -> Result<Vec<String>, String> {
    let mut names = Vec::new();
    eval_expr(s, &BTreeMap::new(), Some(&mut names))?;
    Ok(names)
}

/// Evaluates `s`; with `collect`, every name reads as 1 and is recorded.
fn eval_expr(s: &str, params: &BTreeMap<String, f64>, collect: Option<&mut Vec<String>>) -> Result<f64, String> {
    let mut p = Parser { s: s.as_bytes(), i: 0, depth: 0, params, collect };
    let v = p.expr()?;
    p.ws();
    if p.i != p.s.len() {
        return Err(format!(
            "cannot read {s:?} past column {} (a number, a parameter name, a function call, + - * / and parentheses)",
            p.i + 1
        ));
    }
    Ok(v)
}

struct Parser<'a, 'c> {
    s: &'a [u8],
    i: usize,
    /// Signs, parentheses and calls open around the current position.
    depth: usize,
    params: &'a BTreeMap<String, f64>,
    collect: Option<&'c mut Vec<String>>,
}

impl Parser<'_, '_> {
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
            self.enter()?;
            let v = self.nested();
            self.depth -= 1;
            return v;
        }
        self.atom()
    }

    /// One more level of nesting, within [`MAX_EXPRESSION_DEPTH`].
    fn enter(&mut self) -> Result<(), String> {
        self.depth += 1;
        if self.depth > MAX_EXPRESSION_DEPTH {
            return Err(format!(
                "nests signs, parentheses and calls more than {MAX_EXPRESSION_DEPTH} deep (at column {})",
                self.i + 1
            ));
        }
        Ok(())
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

    /// A call of the function `name` (written from `column`), at its `(`.
    fn call(&mut self, name: &str, column: usize) -> Result<f64, String> {
        let Some(&(_, arity)) = FUNCTIONS.iter().find(|(f, _)| *f == name) else {
            return Err(format!("unknown function {name:?}; functions are {}", function_list()));
        };
        self.enter()?;
        self.i += 1;
        let mut args = vec![self.expr()?];
        while self.peek() == Some(b',') {
            self.i += 1;
            args.push(self.expr()?);
        }
        if self.peek() != Some(b')') {
            return Err(format!("missing ')' closing {name}( (at column {column})"));
        }
        self.i += 1;
        self.depth -= 1;
        if args.len() != arity {
            let s = if arity == 1 { "" } else { "s" };
            return Err(format!("{name} takes {arity} argument{s}, got {} (at column {column})", args.len()));
        }
        Ok(apply(name, &args))
    }

    /// A number, a parameter name or a call.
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
                let s = self.s;
                let name = std::str::from_utf8(&s[start..self.i]).unwrap_or("");
                if self.peek() == Some(b'(') {
                    return self.call(name, start + 1);
                }
                if let Some(names) = self.collect.as_deref_mut() {
                    if !names.iter().any(|n| n == name) {
                        names.push(name.to_string());
                    }
                    return Ok(1.0);
                }
                match name {
                    "pi" if !self.params.contains_key("pi") => Ok(std::f64::consts::PI),
                    _ => self.params.get(name).copied().ok_or_else(|| {
                        let known: Vec<&str> = self.params.keys().map(String::as_str).collect();
                        let hint = if FUNCTIONS.iter().any(|(f, _)| *f == name) {
                            format!(" ({name} is a function: write {name}(...))")
                        } else {
                            String::new()
                        };
                        format!("unknown parameter {name:?}; parameters are {known:?} (and pi){hint}")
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
        // calls nest like parentheses
        assert_eq!(
            e(format!("{}1{}", "abs(".repeat(MAX_EXPRESSION_DEPTH), ")".repeat(MAX_EXPRESSION_DEPTH))).unwrap(),
            1.0
        );
        let m = e(format!("{}1{}", "abs(".repeat(MAX_EXPRESSION_DEPTH + 1), ")".repeat(MAX_EXPRESSION_DEPTH + 1)))
            .unwrap_err();
        assert!(m.contains("64 deep"), "{m}");
        assert!(e(format!("{}1{}", "sin(".repeat(50_000), ")".repeat(50_000))).unwrap_err().contains("deep"));
        assert!(e(format!("{}1", "max(1,-".repeat(30_000))).unwrap_err().contains("deep"));
    }

    fn eval(s: &str) -> Result<f64, String> {
        let mut p = BTreeMap::new();
        p.insert("x".to_string(), 0.3);
        p.insert("y".to_string(), -0.7);
        Num::Expr(s.into()).eval(&p)
    }

    /// `f` written in an expression against `std` (to the last bit).
    fn same(s: &str, expected: f64) {
        let v = eval(s).unwrap_or_else(|m| panic!("{s}: {m}"));
        assert!(v.to_bits() == expected.to_bits() || (v.is_nan() && expected.is_nan()), "{s} = {v}, std {expected}");
    }

    #[test]
    fn every_function_gives_the_value_of_std() {
        let (x, y) = (0.3f64, -0.7f64);
        same("sin(x)", x.sin());
        same("cos(x)", x.cos());
        same("tan(x)", x.tan());
        same("asin(x)", x.asin());
        same("acos(y)", y.acos());
        same("atan(y)", y.atan());
        same("atan2(y, x)", y.atan2(x));
        same("atan2(x, y)", x.atan2(y));
        same("sqrt(x)", x.sqrt());
        same("abs(y)", y.abs());
        same("min(x, y)", x.min(y));
        same("max(x, y)", x.max(y));
        same("exp(y)", y.exp());
        same("ln(x)", x.ln());
        same("deg(30)", 30.0 * std::f64::consts::PI / 180.0);
        same("deg(x)", x * std::f64::consts::PI / 180.0);
        assert!((eval("sin(deg(30))").unwrap() - 0.5).abs() < 1e-15);
        assert_eq!(FUNCTIONS.len(), 14);
    }

    #[test]
    fn calls_take_expressions_and_bind_like_atoms() {
        same("2*sin(x + y)/3", 2.0 * (0.3f64 + -0.7).sin() / 3.0);
        same("-sqrt ( x ) ", -(0.3f64.sqrt()));
        same("max(min(x, y), -1)", -0.7);
        same("atan2(y*2, (x))", (-1.4f64).atan2(0.3));
        // a domain error is a value, not an error here: the field's finiteness check reports it
        assert!(eval("sqrt(y)").unwrap().is_nan());
        assert!(eval("ln(0)").unwrap().is_infinite());
    }

    #[test]
    fn an_unknown_function_is_named_as_a_function() {
        let m = eval("2*coz(x)").unwrap_err();
        assert_eq!(
            m,
            "unknown function \"coz\"; functions are sin, cos, tan, asin, acos, atan, atan2, sqrt, abs, min, max, exp, ln, deg"
        );
        assert!(!m.contains("parameter"), "{m}");
        // an unknown name without parentheses stays an unknown parameter
        assert!(eval("coz").unwrap_err().starts_with("unknown parameter \"coz\""));
        // a function written without its call says so
        let m = eval("sin * 2").unwrap_err();
        assert!(m.contains("sin is a function: write sin(...)"), "{m}");
    }

    #[test]
    fn a_call_with_the_wrong_number_of_arguments_is_its_own_error() {
        assert_eq!(eval("sin(x, y)").unwrap_err(), "sin takes 1 argument, got 2 (at column 1)");
        assert_eq!(eval("1 + atan2(x)").unwrap_err(), "atan2 takes 2 arguments, got 1 (at column 5)");
        assert_eq!(eval("max(1, 2, 3)").unwrap_err(), "max takes 2 arguments, got 3 (at column 1)");
        assert!(eval("sin()").unwrap_err().contains("unexpected ')'"));
        assert!(eval("sin(x").unwrap_err().contains("missing ')' closing sin("));
        assert!(eval("sin(x,)").is_err());
    }

    #[test]
    fn referenced_names_lists_parameters_not_functions() {
        assert_eq!(referenced_names("r + 2*sin(deg(a)) - r*pi").unwrap(), ["r", "a", "pi"]);
        assert!(referenced_names("coz(r)").unwrap_err().contains("unknown function"));
        assert!(referenced_names("r +").is_err());
    }
}
