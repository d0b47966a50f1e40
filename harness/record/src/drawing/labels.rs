//! Labels: numbers with three significant digits, and where the labels of
//! arrows go so that they do not overlap (in space, or on the screen of a view).

use super::vector::{add, cross, dot, norm, perpendicular, scale, sub, unit};
use crate::model::TransformRecord;

/// A number with three significant digits (no exponent for the harness's ranges).
#[must_use]
pub fn fmt3(x: f64) -> String {
    let a = x.abs();
    let s = if a >= 100.0 {
        format!("{x:.0}")
    } else if a >= 10.0 {
        format!("{x:.1}")
    } else if a >= 1.0 {
        format!("{x:.2}")
    } else {
        format!("{x:.3}")
    };
    if s.trim_start_matches('-').chars().all(|c| c == '0' || c == '.') {
        s.trim_start_matches('-').to_string()
    } else {
        s
    }
}

/// Without a view, labels closer than this many object sizes are moved apart ([`place_labels`]).
pub const LABEL_GAP_FRACTION: f64 = 0.16;
/// Characters a task's label is taken to have when other labels keep clear of it.
pub const TASK_LABEL_CHARS: usize = 24;

/// How a camera sees labels, in the labels' frame: the line of sight and the screen's up, and
/// the size of a label's character and line at the distance of what it looks at.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct LabelView {
    /// From the scene towards the eye, unit.
    pub toward_eye: [f64; 3],
    /// The screen's up, unit, perpendicular to `toward_eye`.
    pub up: [f64; 3],
    /// The width of one character of a label, m.
    pub char_m: f64,
    /// The height of a label's line (its box included), m.
    pub line_m: f64,
    /// The camera's eye and the distance at which `char_m` and `line_m` hold (its target's),
    /// for a perspective projection; `None`: orthographic.
    pub eye: Option<([f64; 3], f64)>,
}

impl LabelView {
    /// A view looking along `-toward_eye` with `up_hint` up (made perpendicular); `None` when the
    /// two are parallel or zero.
    #[must_use]
    pub fn new(toward_eye: [f64; 3], up_hint: [f64; 3], char_m: f64, line_m: f64) -> Option<LabelView> {
        let t = unit(toward_eye)?;
        let up = unit(sub(up_hint, scale(t, dot(up_hint, t))))?;
        Some(LabelView { toward_eye: t, up, char_m, line_m, eye: None })
    }

    /// The same view seen in perspective from `eye_m`, sizes holding at `distance_m`.
    #[must_use]
    pub fn with_eye(self, eye_m: [f64; 3], distance_m: f64) -> LabelView {
        LabelView { eye: Some((eye_m, distance_m)), ..self }
    }

    /// The same view in another frame: `b_from_a` maps the view's frame `a` to `b`.
    #[must_use]
    pub fn turned(&self, b_from_a: &TransformRecord) -> LabelView {
        LabelView {
            toward_eye: b_from_a.transform_vector(self.toward_eye),
            up: b_from_a.transform_vector(self.up),
            eye: self.eye.map(|(e, d)| (b_from_a.transform_point(e), d)),
            ..*self
        }
    }

    /// A point's screen coordinates (right, up), m.
    fn screen(&self, p: [f64; 3]) -> (f64, f64) {
        let right = cross(self.up, self.toward_eye);
        match self.eye {
            // projected onto the plane at the target's distance: nearer labels spread, farther gather
            Some((eye, distance)) => {
                let v = sub(p, eye);
                let depth = (-dot(v, self.toward_eye)).max(1e-3 * distance);
                let k = distance / depth;
                (k * dot(v, right), k * dot(v, self.up))
            }
            None => (dot(p, right), dot(p, self.up)),
        }
    }
}

/// One label to place: its arrow (tail and vector, m), a direction to move along when the
/// arrow has no length, and its length in characters.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct LabelItem {
    /// The arrow's tail, m.
    pub tail_m: [f64; 3],
    /// The arrow, m.
    pub vector_m: [f64; 3],
    /// Where to move a zero arrow's label (the contact seen from the object's centre).
    pub fallback: [f64; 3],
    /// The label's length in characters.
    pub chars: usize,
}

/// Where the labels of arrows go, in the arrows' frame: a little beyond each tail, away from
/// the arrow's head, then moved until clear of every label placed before it and of the labels
/// already at `occupied` (point, characters). Seen through `view`, two labels are clear when
/// their boxes (characters times `char_m` wide, `line_m` high, centred on the point) do not
/// overlap on the screen, and a label moves up or down the screen a line at a time, then on
/// along its arrow; without a view, when [`LABEL_GAP_FRACTION`] of the object's size `size_m`
/// apart, moving along the arrow and to either side. Arrows drawn from opposite sides of a thin
/// object end at nearby contacts, so labels at their heads (or midpoints) collide; their tails
/// are apart.
#[must_use]
pub fn place_labels(
    items: &[LabelItem],
    size_m: f64,
    view: Option<&LabelView>,
    occupied: &[([f64; 3], usize)],
) -> Vec<[f64; 3]> {
    let gap = LABEL_GAP_FRACTION * size_m;
    let mut placed: Vec<([f64; 3], usize)> = occupied.to_vec();
    for item in items {
        let back = unit(scale(item.vector_m, -1.0)).or_else(|| unit(item.fallback)).unwrap_or([0.0, 0.0, 1.0]);
        let start = add(item.tail_m, scale(back, 0.05 * size_m));
        let clear = |p: [f64; 3]| match view {
            Some(v) => placed.iter().all(|(q, n)| {
                let ((x0, y0), (x1, y1)) = (v.screen(p), v.screen(*q));
                let half_width = 0.5 * v.char_m * (item.chars + n + 2) as f64;
                (x0 - x1).abs() >= half_width || (y0 - y1).abs() >= 1.1 * v.line_m
            }),
            None => placed.iter().all(|(q, _)| norm(sub(p, *q)) >= gap),
        };
        let candidates: Vec<[f64; 3]> = match view {
            Some(v) => (0..24usize)
                .map(|k| {
                    // up and down the screen a line at a time, then further along the arrow
                    let m = k % 8;
                    let lines = m.div_ceil(2) as f64;
                    let sign = if m % 2 == 1 { 1.0 } else { -1.0 };
                    let along = scale(back, 0.5 * gap * (k / 8) as f64);
                    add(start, add(along, scale(v.up, sign * 1.1 * v.line_m * lines)))
                })
                .collect(),
            None => {
                let side = perpendicular(back, [0.0, 0.0, 1.0]);
                (0..12)
                    .map(|k| {
                        let along = scale(back, 0.5 * gap * (k / 3) as f64);
                        let across = match k % 3 {
                            0 => [0.0; 3],
                            1 => scale(side, gap),
                            _ => scale(side, -gap),
                        };
                        add(start, add(along, across))
                    })
                    .collect()
            }
        };
        let at = candidates.into_iter().find(|p| clear(*p)).unwrap_or(start);
        placed.push((at, item.chars));
    }
    placed.split_off(occupied.len()).into_iter().map(|(p, _)| p).collect()
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn numbers_have_three_significant_digits_and_no_negative_zero() {
        assert_eq!(fmt3(20.0), "20.0");
        assert_eq!(fmt3(123.4), "123");
        assert_eq!(fmt3(1.2345), "1.23");
        assert_eq!(fmt3(0.16), "0.160");
        assert_eq!(fmt3(-0.0001), "0.000");
        assert_eq!(fmt3(-0.4683), "-0.468");
    }
}
