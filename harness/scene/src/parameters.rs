//! `[parameters]`: constants, swept parameters (one case per value) and
//! derived parameters (an expression over the others), read and checked;
//! each assignment of the swept values (a variant) with its derived values.

use std::collections::{BTreeMap, BTreeSet};

use grasp_metric::FieldLocator;

use crate::error::FieldError;
use crate::expr::{referenced_names, Num};
use crate::file::ParamValue;
use crate::limits::MAX_CASES;

/// A swept parameter: one curve per value.
#[derive(Clone, Debug)]
pub struct Parameter {
    /// Its name.
    pub name: String,
    /// Its values, in file order.
    pub values: Vec<f64>,
}

/// Formats a parameter value for case ids: the shortest decimal that reads back.
#[must_use]
pub fn format_value(v: f64) -> String {
    format!("{v}")
}

/// Parameter values by name.
type Values = BTreeMap<String, f64>;

/// The parameters of a scenario file.
pub(crate) struct Sweep {
    /// The constants, by name.
    constants: BTreeMap<String, f64>,
    /// The swept parameters in file order.
    pub parameters: Vec<Parameter>,
    /// The derived parameters' expressions, by name.
    derived: BTreeMap<String, Num>,
    /// The derived parameters in an order that evaluates each after those it reads.
    derived_order: Vec<String>,
}

impl Sweep {
    /// Reads `[parameters]`; `locator` gives the file order.
    pub(crate) fn read(file: &BTreeMap<String, ParamValue>, locator: &FieldLocator) -> Result<Self, FieldError> {
        let mut constants = BTreeMap::new();
        let mut parameters = Vec::new();
        let mut derived = BTreeMap::new();
        for (k, v) in file {
            let at = format!("parameters.{k}");
            let valid_name = k.chars().next().is_some_and(|c| c.is_ascii_alphabetic() || c == '_')
                && k.chars().all(|c| c.is_ascii_alphanumeric() || c == '_');
            if !valid_name {
                return Err(FieldError {
                    field: at,
                    message: "a parameter name is letters, digits and '_' (not starting with a digit)".into(),
                });
            }
            let values = match v {
                ParamValue::One(x) => vec![*x],
                ParamValue::Many(xs) => xs.clone(),
                ParamValue::Derived(e) => {
                    derived.insert(k.clone(), Num::Expr(e.clone()));
                    continue;
                }
            };
            check_values(v, &values, &at)?;
            match v {
                ParamValue::One(x) => {
                    constants.insert(k.clone(), *x);
                }
                ParamValue::Many(_) => parameters.push(Parameter { name: k.clone(), values }),
                ParamValue::Derived(_) => {}
            }
        }
        let derived_order = derived_order(file, &derived, locator)?;
        // file order of the swept parameters (BTreeMap sorted them): recover it from the text
        parameters.sort_by_key(|p| locator.offset(&format!("parameters.{}", p.name)));
        Ok(Self { constants, parameters, derived, derived_order })
    }

    /// How many assignments of the swept values there are (saturating).
    pub(crate) fn variants(&self) -> usize {
        self.parameters.iter().try_fold(1usize, |n, p| n.checked_mul(p.values.len())).unwrap_or(usize::MAX)
    }

    /// Assignment `v` (the last parameter varying fastest): the swept
    /// values, and every parameter's value (constants, swept, derived).
    /// An error's message ends with the swept values (` (with x=1, y=2)`).
    pub(crate) fn variant(&self, v: usize) -> Result<(Values, Values), FieldError> {
        let mut swept = BTreeMap::new();
        let mut rest = v;
        for p in self.parameters.iter().rev() {
            swept.insert(p.name.clone(), p.values[rest % p.values.len()]);
            rest /= p.values.len();
        }
        let mut all = self.constants.clone();
        all.extend(swept.clone());
        for k in &self.derived_order {
            let at = format!("parameters.{k}");
            let v = self.derived[k]
                .eval(&all)
                .map_err(|m| FieldError { field: at.clone(), message: m + &self.with(&swept) })?;
            if !v.is_finite() {
                return Err(FieldError {
                    field: at,
                    message: format!("must be a finite number, got {v}{}", self.with(&swept)),
                });
            }
            all.insert(k.clone(), v);
        }
        Ok((swept, all))
    }

    /// ` (with x=1, y=2)`: the swept values of a variant, for messages; empty without sweeps.
    pub(crate) fn with(&self, swept: &BTreeMap<String, f64>) -> String {
        let vals: Vec<String> =
            self.parameters.iter().map(|p| format!("{}={}", p.name, format_value(swept[&p.name]))).collect();
        if vals.is_empty() {
            String::new()
        } else {
            format!(" (with {})", vals.join(", "))
        }
    }
}

/// A constant's or a swept parameter's values: at least one, at most
/// [`MAX_CASES`], finite, no value twice.
fn check_values(v: &ParamValue, values: &[f64], at: &str) -> Result<(), FieldError> {
    if values.is_empty() {
        return Err(FieldError { field: at.into(), message: "an empty list of values: give at least one".into() });
    }
    if values.len() > MAX_CASES {
        return Err(FieldError {
            field: at.into(),
            message: format!(
                "{} values are more than the {MAX_CASES} cases a scenario may have: sweep fewer values, or split the sweep over several scenario files",
                values.len()
            ),
        });
    }
    for (i, x) in values.iter().enumerate() {
        let at_i = if matches!(v, ParamValue::Many(_)) { format!("{at}[{i}]") } else { at.to_string() };
        if !x.is_finite() {
            return Err(FieldError { field: at_i, message: format!("must be a finite number, got {x}") });
        }
        if let Some(j) = values[..i].iter().position(|y| y == x) {
            return Err(FieldError {
                field: at_i,
                message: format!("{x} is already value {j} of the list: each value gives one case, with one id"),
            });
        }
    }
    Ok(())
}

/// The derived parameters (`r_tip = "r + 0.002"`) in an order that evaluates
/// each after the parameters it reads; an unknown name or a cycle is an
/// error at the parameter.
fn derived_order(
    all: &BTreeMap<String, ParamValue>,
    derived: &BTreeMap<String, Num>,
    locator: &FieldLocator,
) -> Result<Vec<String>, FieldError> {
    let mut reads = BTreeMap::new();
    for (k, e) in derived {
        let Num::Expr(text) = e else { continue };
        let at = format!("parameters.{k}");
        let names = referenced_names(text).map_err(|m| FieldError { field: at.clone(), message: m })?;
        let mut deps = Vec::new();
        for n in names {
            if n == "pi" && !all.contains_key("pi") {
                continue;
            }
            if !all.contains_key(&n) {
                let known: Vec<&str> = all.keys().map(String::as_str).collect();
                return Err(FieldError {
                    field: at,
                    message: format!("unknown parameter {n:?}; parameters are {known:?} (and pi)"),
                });
            }
            if derived.contains_key(&n) {
                deps.push(n);
            }
        }
        reads.insert(k.as_str(), deps);
    }
    // depth-first, in file order, so that a cycle is reported from its first parameter in the file
    let mut names: Vec<&str> = derived.keys().map(String::as_str).collect();
    names.sort_by_key(|k| locator.offset(&format!("parameters.{k}")));
    let mut order = Vec::new();
    let mut done = BTreeSet::new();
    for start in names {
        let mut path: Vec<&str> = Vec::new();
        visit(start, &reads, &mut path, &mut done, &mut order)?;
    }
    return Ok(order);

    fn visit<'a>(
        k: &'a str,
        reads: &BTreeMap<&'a str, Vec<String>>,
        path: &mut Vec<&'a str>,
        done: &mut BTreeSet<&'a str>,
        order: &mut Vec<String>,
    ) -> Result<(), FieldError> {
        if done.contains(k) {
            return Ok(());
        }
        if let Some(i) = path.iter().position(|p| *p == k) {
            let mut cycle: Vec<&str> = path[i..].to_vec();
            cycle.push(k);
            return Err(FieldError {
                field: format!("parameters.{}", path[i]),
                message: format!(
                    "derived parameters read each other in a cycle: {} (give one of them a value)",
                    cycle.join(" -> ")
                ),
            });
        }
        path.push(k);
        let (key, deps) = reads.get_key_value(k).expect("every derived parameter is listed");
        for d in deps {
            let (d, _) = reads.get_key_value(d.as_str()).expect("a derived dependency is listed");
            visit(d, reads, path, done, order)?;
        }
        path.pop();
        done.insert(key);
        order.push((*key).to_string());
        Ok(())
    }
}
