//! Three-vector arithmetic on `[f64; 3]` for the drawings.

pub(super) fn sub(a: [f64; 3], b: [f64; 3]) -> [f64; 3] {
    [a[0] - b[0], a[1] - b[1], a[2] - b[2]]
}

pub(super) fn add(a: [f64; 3], b: [f64; 3]) -> [f64; 3] {
    [a[0] + b[0], a[1] + b[1], a[2] + b[2]]
}

pub(super) fn scale(a: [f64; 3], k: f64) -> [f64; 3] {
    [a[0] * k, a[1] * k, a[2] * k]
}

pub(super) fn dot(a: [f64; 3], b: [f64; 3]) -> f64 {
    a[0] * b[0] + a[1] * b[1] + a[2] * b[2]
}

pub(super) fn cross(a: [f64; 3], b: [f64; 3]) -> [f64; 3] {
    [a[1] * b[2] - a[2] * b[1], a[2] * b[0] - a[0] * b[2], a[0] * b[1] - a[1] * b[0]]
}

pub(super) fn norm(a: [f64; 3]) -> f64 {
    dot(a, a).sqrt()
}

pub(super) fn unit(a: [f64; 3]) -> Option<[f64; 3]> {
    let n = norm(a);
    (n > 1e-12).then(|| scale(a, 1.0 / n))
}

/// A unit vector perpendicular to `l`: towards `toward` (projected), else the axis of `{b}`
/// least aligned with `l` (z, then x, then y on ties), projected.
pub(super) fn perpendicular(l: [f64; 3], toward: [f64; 3]) -> [f64; 3] {
    let project = |v: [f64; 3]| sub(v, scale(l, dot(v, l)));
    let p = project(toward);
    if norm(p) > 1e-6 {
        return scale(p, 1.0 / norm(p));
    }
    let axes = [[0.0, 0.0, 1.0], [1.0, 0.0, 0.0], [0.0, 1.0, 0.0]];
    let best = axes.into_iter().fold(axes[0], |b, a| if dot(a, l).abs() < dot(b, l).abs() - 1e-12 { a } else { b });
    unit(project(best)).unwrap_or([1.0, 0.0, 0.0])
}
