//! Turning file values into checked numbers under one assignment of the
//! parameters: every number finite, coordinates and lengths within the
//! limits of [`crate::limits`], directions normalised without overflow;
//! every field error named by its path.

use std::collections::BTreeMap;
use std::path::PathBuf;

use nalgebra::{Isometry3, Translation3, Unit, UnitQuaternion, Vector3};

use grasp_metric::{unit_direction, DirectionError};

use crate::error::{field_err, FieldError};
use crate::expr::Num;
use crate::file::{RotationFile, Vec3};
use crate::limits::{MAX_COORDINATE_M, MAX_LENGTH_M, MIN_LENGTH_M};

/// The parameter values of one case and where relative asset paths start.
pub(crate) struct Resolver<'a> {
    pub params: &'a BTreeMap<String, f64>,
    /// Directories searched for assets, in order.
    pub asset_dirs: &'a [PathBuf],
}

impl Resolver<'_> {
    /// A finite number.
    pub fn num(&self, n: &Num, path: &str) -> Result<f64, FieldError> {
        let v = n.eval(self.params).map_err(|m| FieldError { field: path.into(), message: m })?;
        if v.is_finite() {
            Ok(v)
        } else {
            field_err(path, format!("must be a finite number, got {}", show(v)))
        }
    }

    /// A finite number that is `> 0`.
    pub fn positive(&self, n: &Num, path: &str) -> Result<f64, FieldError> {
        let v = self.num(n, path)?;
        if v > 0.0 {
            Ok(v)
        } else {
            field_err(path, format!("must be > 0, got {v}"))
        }
    }

    /// A finite number that is `>= 0`.
    pub fn non_negative(&self, n: &Num, path: &str) -> Result<f64, FieldError> {
        let v = self.num(n, path)?;
        if v >= 0.0 {
            Ok(v)
        } else {
            field_err(path, format!("must be >= 0, got {v}"))
        }
    }

    /// An optional number.
    pub fn opt(&self, n: &Option<Num>, path: &str) -> Result<Option<f64>, FieldError> {
        n.as_ref().map(|n| self.num(n, path)).transpose()
    }

    /// A finite 3-vector.
    pub fn vec3(&self, v: &Vec3, path: &str) -> Result<Vector3<f64>, FieldError> {
        Ok(Vector3::new(
            self.num(&v[0], &format!("{path}[0]"))?,
            self.num(&v[1], &format!("{path}[1]"))?,
            self.num(&v[2], &format!("{path}[2]"))?,
        ))
    }

    /// A finite 3-vector, or the default.
    pub fn vec3_or(&self, v: &Option<Vec3>, path: &str, default: Vector3<f64>) -> Result<Vector3<f64>, FieldError> {
        v.as_ref().map_or(Ok(default), |v| self.vec3(v, path))
    }

    /// A point (or offset): a 3-vector whose coordinates are at most
    /// [`MAX_COORDINATE_M`] in magnitude.
    pub fn point(&self, v: &Vec3, path: &str) -> Result<Vector3<f64>, FieldError> {
        let p = self.vec3(v, path)?;
        for k in 0..3 {
            if p[k].abs() > MAX_COORDINATE_M {
                return field_err(
                    format!("{path}[{k}]"),
                    format!("must be within ±{MAX_COORDINATE_M} m, got {}", show(p[k])),
                );
            }
        }
        Ok(p)
    }

    /// A point, or the default.
    pub fn point_or(&self, v: &Option<Vec3>, path: &str, default: Vector3<f64>) -> Result<Vector3<f64>, FieldError> {
        v.as_ref().map_or(Ok(default), |v| self.point(v, path))
    }

    /// A length in m: within [`MIN_LENGTH_M`]..=[`MAX_LENGTH_M`].
    pub fn length(&self, n: &Num, path: &str) -> Result<f64, FieldError> {
        let v = self.positive(n, path)?;
        check_length(v, path)
    }

    /// A non-zero direction with finite components, normalised without
    /// overflow (`[0, 0, 1e160]` is `+z`).
    pub fn direction(&self, v: &Vec3, path: &str) -> Result<Unit<Vector3<f64>>, FieldError> {
        let d = self.vec3(v, path)?;
        unit_direction(d).or_else(|e| match e {
            DirectionError::Zero => field_err(path, "must be a non-zero direction"),
            DirectionError::NotFinite => field_err(path, e.to_string()),
        })
    }

    /// A rotation (identity when absent).
    pub fn rotation(&self, r: &Option<RotationFile>, path: &str) -> Result<UnitQuaternion<f64>, FieldError> {
        let Some(r) = r else {
            return Ok(UnitQuaternion::identity());
        };
        let axis = self.direction(&r.axis, &format!("{path}.axis"))?;
        let angle = match (&r.angle, &r.angle_deg) {
            (Some(a), None) => self.num(a, &format!("{path}.angle"))?,
            (None, Some(a)) => self.num(a, &format!("{path}.angle_deg"))?.to_radians(),
            (None, None) => return field_err(path, "needs `angle` (rad) or `angle_deg`"),
            (Some(_), Some(_)) => {
                return field_err(format!("{path}.angle_deg"), "give `angle` (rad) or `angle_deg`, not both")
            }
        };
        Ok(UnitQuaternion::from_axis_angle(&axis, angle))
    }

    /// A pose from an optional position and rotation.
    pub fn pose(
        &self,
        position: &Option<Vec3>,
        rotation: &Option<RotationFile>,
        path: &str,
    ) -> Result<Isometry3<f64>, FieldError> {
        let p = self.point_or(position, &format!("{path}.position"), Vector3::zeros())?;
        let r = self.rotation(rotation, &format!("{path}.rotation"))?;
        Ok(Isometry3::from_parts(Translation3::from(p), r))
    }

    /// A pitch: a finite number, or "inf" (also TOML's `inf`). `None` for infinite.
    pub fn pitch(&self, n: &Num, path: &str) -> Result<Option<f64>, FieldError> {
        match n {
            Num::Expr(s) if matches!(s.trim().to_ascii_lowercase().as_str(), "inf" | "+inf" | "infinity") => Ok(None),
            Num::Value(v) if *v == f64::INFINITY => Ok(None),
            n => self.num(n, path).map(Some),
        }
    }
}

/// A length in m within [`MIN_LENGTH_M`]..=[`MAX_LENGTH_M`] (the range where
/// parry's queries are reliable).
pub(crate) fn check_length(v: f64, path: &str) -> Result<f64, FieldError> {
    if (MIN_LENGTH_M..=MAX_LENGTH_M).contains(&v) {
        Ok(v)
    } else {
        field_err(path, format!("must be a length from {MIN_LENGTH_M:e} m to {MAX_LENGTH_M} m, got {}", show(v)))
    }
}

/// A number for a message: plain when of ordinary size, in exponent form
/// otherwise (`1e300`, not three hundred digits).
pub(crate) fn show(v: f64) -> String {
    let a = v.abs();
    if a == 0.0 || (1e-4..1e7).contains(&a) || !a.is_finite() {
        format!("{v}")
    } else {
        format!("{v:e}")
    }
}
