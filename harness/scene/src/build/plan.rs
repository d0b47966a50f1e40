//! `[plan]` (`harness plan`'s sampling, docs/plan.md), checked against the
//! fingers and the object's shape: a pair of opposed fingers and their
//! aperture, and per planned finger its region (a compound's part, a box's
//! face, a box in `{b}`) and how many placements (a count or a spacing).

use grasp_metric::Exact;

use crate::error::{field_err, FieldError};
use crate::file::{PlanFile, PlanFingerFile, ShapeFile, ShapeKind};
use crate::limits::{MAX_PLAN_SAMPLES, MIN_LENGTH_M};
use crate::model::{BoxFace, FingerModel, PlanFingerModel, PlanModel, SampleAmount};
use crate::resolve::Resolver;

/// The scenario's fingers by name, for the plan's references to them.
struct Fingers<'a> {
    fingers: &'a [FingerModel],
    names: Vec<&'a str>,
}

impl Fingers<'_> {
    /// The index of the finger `name` (field `at`); a finger on a manipulator cannot be moved.
    fn index_of(&self, name: &str, at: &str) -> Result<usize, FieldError> {
        let names = &self.names;
        let i = names.iter().position(|n| *n == name).ok_or_else(|| FieldError {
            field: at.into(),
            message: format!("no finger {name:?}; fingers are {names:?}"),
        })?;
        if self.fingers[i].manipulator.is_some() {
            return field_err(
                at,
                format!("finger {name:?} is held by a manipulator, whose chain is solved for its own contact: plan cannot move it"),
            );
        }
        Ok(i)
    }
}

/// `[plan]`, checked against the fingers and the object's shape.
pub(super) fn build_plan(
    r: &Resolver,
    p: &PlanFile,
    object_shape: &ShapeFile,
    fingers: &[FingerModel],
) -> Result<PlanModel, FieldError> {
    let known = Fingers { fingers, names: fingers.iter().map(|f| f.contact.name.as_str()).collect() };
    let pair = pair(p, &known)?;
    let aperture_m = match &p.aperture_m {
        Some(Exact([lo, hi])) => {
            if pair.is_none() {
                return field_err("plan.aperture_m", "is read with `pair` only");
            }
            let lo = r.non_negative(lo, "plan.aperture_m[0]")?;
            let hi = r.positive(hi, "plan.aperture_m[1]")?;
            if lo > hi {
                return field_err("plan.aperture_m", format!("must be [min, max] with min <= max, got [{lo}, {hi}]"));
            }
            Some([lo, hi])
        }
        None => None,
    };
    let mut planned = Vec::new();
    // file order of the fingers' tables is not kept by the map: use the fingers' order
    let mut entries: Vec<(&String, &PlanFingerFile)> = p.finger.iter().collect();
    entries.sort_by_key(|(n, _)| known.names.iter().position(|m| m == n));
    for (name, f) in entries {
        let at = format!("plan.finger.{name}");
        let finger = known.index_of(name, &at)?;
        planned.push(plan_finger(r, f, finger, object_shape, at)?);
    }
    if planned.is_empty() {
        return field_err("plan.finger", "names no finger: add [plan.finger.NAME] with a region and a count");
    }
    Ok(PlanModel { seed: p.seed.unwrap_or(0), pair, aperture_m, fingers: planned })
}

/// `pair`: two different fingers, the first with a region, the second without.
fn pair(p: &PlanFile, known: &Fingers) -> Result<Option<[usize; 2]>, FieldError> {
    let Some(Exact([a, b])) = &p.pair else { return Ok(None) };
    let (ia, ib) = (known.index_of(a, "plan.pair[0]")?, known.index_of(b, "plan.pair[1]")?);
    if ia == ib {
        return field_err("plan.pair", "a pair is two different fingers");
    }
    if !p.finger.contains_key(a) {
        return field_err("plan.pair[0]", format!("the pair's first finger needs its region: add [plan.finger.{a}]"));
    }
    if p.finger.contains_key(b) {
        return field_err(
            format!("plan.finger.{b}"),
            format!("{b:?} is the pair's second finger, placed opposite {a:?}: remove its region"),
        );
    }
    Ok(Some([ia, ib]))
}

/// One planned finger's region and amount (`[plan.finger.NAME]`, field `at`).
fn plan_finger(
    r: &Resolver,
    f: &PlanFingerFile,
    finger: usize,
    object_shape: &ShapeFile,
    at: String,
) -> Result<PlanFingerModel, FieldError> {
    let part_shape = match f.part {
        Some(k) => {
            let parts = match (&object_shape.kind, &object_shape.parts) {
                (ShapeKind::Compound, Some(parts)) => parts,
                _ => return field_err(format!("{at}.part"), "the object is not a compound: remove `part`"),
            };
            if k >= parts.len() {
                return field_err(
                    format!("{at}.part"),
                    format!("the compound has {} parts (0 to {}), got {k}", parts.len(), parts.len() - 1),
                );
            }
            &parts[k]
        }
        None => object_shape,
    };
    let face = match f.face.as_deref() {
        Some(text) => {
            if part_shape.kind != ShapeKind::Box {
                let what = if f.part.is_some() { "the part" } else { "the object" };
                return field_err(
                    format!("{at}.face"),
                    format!("{what} is not a box: a face needs a box (or give `part`)"),
                );
            }
            Some(box_face(text, &at)?)
        }
        None => None,
    };
    let within_m = match &f.within {
        Some(b) => {
            let lo = r.point(&b.min, &format!("{at}.within.min"))?;
            let hi = r.point(&b.max, &format!("{at}.within.max"))?;
            if let Some(k) = (0..3).find(|&k| lo[k] > hi[k]) {
                return field_err(
                    format!("{at}.within"),
                    format!("min[{k}] = {} is above max[{k}] = {}", lo[k], hi[k]),
                );
            }
            Some([lo, hi])
        }
        None => None,
    };
    let amount = amount(r, f, &at)?;
    Ok(PlanFingerModel { finger, field: at, part: f.part, face, within_m, amount })
}

/// A box face written `+x` .. `-z`.
fn box_face(text: &str, at: &str) -> Result<BoxFace, FieldError> {
    Ok(match text {
        "+x" => BoxFace { axis: 0, sign: 1.0 },
        "-x" => BoxFace { axis: 0, sign: -1.0 },
        "+y" => BoxFace { axis: 1, sign: 1.0 },
        "-y" => BoxFace { axis: 1, sign: -1.0 },
        "+z" => BoxFace { axis: 2, sign: 1.0 },
        "-z" => BoxFace { axis: 2, sign: -1.0 },
        other => {
            return field_err(
                format!("{at}.face"),
                format!("must be \"+x\", \"-x\", \"+y\", \"-y\", \"+z\" or \"-z\", got {other:?}"),
            )
        }
    })
}

/// `count` or `spacing_m`, one of them.
fn amount(r: &Resolver, f: &PlanFingerFile, at: &str) -> Result<SampleAmount, FieldError> {
    match (f.count, &f.spacing_m) {
        (Some(_), Some(_)) => field_err(format!("{at}.spacing_m"), "give `count` or `spacing_m`, not both"),
        (None, None) => field_err(at, "needs `count` (placements) or `spacing_m` (m)"),
        (Some(n), None) => {
            if n == 0 || n > MAX_PLAN_SAMPLES {
                return field_err(format!("{at}.count"), format!("must be 1 to {MAX_PLAN_SAMPLES}, got {n}"));
            }
            Ok(SampleAmount::Count(n))
        }
        (None, Some(s)) => {
            let s = r.positive(s, &format!("{at}.spacing_m"))?;
            if s < MIN_LENGTH_M {
                return field_err(format!("{at}.spacing_m"), format!("must be at least {MIN_LENGTH_M} m, got {s}"));
            }
            Ok(SampleAmount::Spacing(s))
        }
    }
}
