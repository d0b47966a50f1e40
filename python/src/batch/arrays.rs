//! The arrays of a list of problems of one structure: the inverse of
//! [`super::Batch::problem`] (what `batch_arrays` returns).

use grasp_metric::{Component, ContactModel, GraspProblem, Pitch, Screw, Wrench};
use nalgebra::{Isometry3, Vector3};

use super::{bad, BatchError, Field, FieldArray};

/// The problem with every number the arrays carry set to one value: two
/// problems of one structure have equal skeletons.
fn skeleton(p: &GraspProblem) -> GraspProblem {
    let mut s = p.clone();
    for c in s.fingers.iter_mut().chain(s.environment.iter_mut()) {
        c.body_from_contact = Isometry3::identity();
        (c.fn_min_n, c.fn_max_n) = (None, None);
        match &mut c.model {
            ContactModel::Sfce(fr) | ContactModel::Pcwf(fr) => (fr.mu, fr.e_t, fr.e_o, fr.e_n_m) = (1.0, 1.0, 1.0, 1.0),
            ContactModel::Fixed(comps) => {
                for comp in comps.iter_mut() {
                    if let Component::Value(v) = comp {
                        *v = 0.0;
                    }
                }
            }
            ContactModel::Frictionless => {}
        }
    }
    s.task = Screw::new(Vector3::z(), Vector3::zeros(), Pitch::Infinite).expect("+z is a direction");
    s.external = Wrench::zero();
    s
}

/// The arrays of a list of problems of one structure (the inverse of
/// [`super::Batch::problem`] with the first problem as the template): every array
/// with its batch dimension. Normals and tangents are the frames' `n` and `t`
/// columns (a frame rebuilt from them may differ from the original in the
/// last bit).
pub fn arrays_of(problems: &[GraspProblem]) -> Result<Vec<FieldArray>, BatchError> {
    let Some(first) = problems.first() else {
        return bad("problems", "give at least one problem");
    };
    let shape = skeleton(first);
    if let Some(k) = problems.iter().position(|p| skeleton(p) != shape) {
        return bad(
            format!("problems[{k}]"),
            "has another structure than problems[0] (its contacts, their names, models, modes and boxed \
             components, its manipulators or its inertial wrench differ): a batch holds problems of one structure",
        );
    }
    let b = problems.len();
    let c = first.fingers.len() + first.environment.len();
    let mut out: Vec<FieldArray> = Field::ALL
        .iter()
        .map(|f| {
            let mut s = vec![b];
            s.extend(f.shape(c));
            let n = s.iter().product();
            (*f, s, Vec::with_capacity(n))
        })
        .collect();
    for p in problems {
        for contact in p.fingers.iter().chain(&p.environment) {
            let r = contact.body_from_contact.rotation;
            out[Field::Positions as usize].2.extend(contact.position().iter());
            out[Field::Normals as usize].2.extend((r * Vector3::z()).iter());
            out[Field::Tangents as usize].2.extend((r * Vector3::x()).iter());
            let (mu, e) = match &contact.model {
                ContactModel::Sfce(fr) | ContactModel::Pcwf(fr) => (fr.mu, [fr.e_t, fr.e_o, fr.e_n_m]),
                _ => (f64::NAN, [f64::NAN; 3]),
            };
            out[Field::Mu as usize].2.push(mu);
            out[Field::E as usize].2.extend(e);
            out[Field::FnMin as usize].2.push(contact.fn_min_n.unwrap_or(f64::NEG_INFINITY));
            out[Field::FnMax as usize].2.push(contact.fn_max_n.unwrap_or(f64::INFINITY));
            let held: [f64; 6] = match &contact.model {
                ContactModel::Fixed(comps) => comps.map(|comp| match comp {
                    Component::Value(v) => v,
                    _ => f64::NAN,
                }),
                _ => [f64::NAN; 6],
            };
            out[Field::Fixed as usize].2.extend(held);
        }
        out[Field::TaskDirection as usize].2.extend(p.task.direction.iter());
        out[Field::TaskPoint as usize].2.extend(p.task.point_m.iter());
        out[Field::TaskPitch as usize].2.push(p.task.pitch.finite().unwrap_or(f64::INFINITY));
        out[Field::External as usize].2.extend(p.external.to_vector().iter());
    }
    Ok(out)
}
