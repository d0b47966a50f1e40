//! A [`GraspProblem`] written back as a problem file's serde form (TOML).

use nalgebra::{DVector, Vector3};

use crate::contact::{Component, Contact, ContactModel};
use crate::contact_mode::ContactMode;
use crate::located::Exact;
use crate::problem::GraspProblem;
use crate::screw::Pitch;

use super::types::{
    FileComponents, FileContact, FileExternal, FileInertial, FileManipulator, FileMode, FileModel, FilePitch,
    FileProblem, FileTask,
};

/// Writes a problem as a TOML problem file that [`super::parse_problem`] reads back
/// to the same problem.
#[must_use]
pub fn problem_to_toml(problem: &GraspProblem) -> String {
    let v3 = |v: Vector3<f64>| Exact([v.x, v.y, v.z]);
    let contact = |c: &Contact| {
        let r = c.body_from_contact.rotation;
        let (mut mu, mut e, mut fixed, mut bounds, mut sigma, mut helical_pitch) = (None, None, None, None, None, None);
        let model = match &c.model {
            ContactModel::Sfce(f) => {
                mu = Some(f.mu);
                e = Some(vec![f.e_t, f.e_o, f.e_n_m]);
                sigma = f.sigma_m;
                FileModel::Sfce
            }
            ContactModel::Pcwf(f) => {
                mu = Some(f.mu);
                e = Some(vec![f.e_t, f.e_o]);
                FileModel::Pcwf
            }
            ContactModel::Frictionless => FileModel::Frictionless,
            ContactModel::Fixed(comps) => {
                let mut values = [None; 6];
                let mut boxes = [None; 6];
                for (k, comp) in comps.iter().enumerate() {
                    match *comp {
                        Component::Free => {}
                        Component::Value(v) => values[k] = Some(v),
                        Component::Boxed { min, max } => boxes[k] = Some(Exact([min, max])),
                        Component::Helical { pitch_m_per_rad } => helical_pitch = Some(pitch_m_per_rad),
                    }
                }
                fixed = values.iter().any(Option::is_some).then(|| FileComponents::from_array(values));
                bounds = boxes.iter().any(Option::is_some).then(|| FileComponents::from_array(boxes));
                FileModel::Fixed
            }
        };
        FileContact {
            name: c.name.clone(),
            model,
            position: v3(c.position()),
            normal: Some(v3(r * Vector3::z())),
            tangent: Some(v3(r * Vector3::x())),
            mu,
            e,
            fn_max: c.fn_max_n,
            fn_min: c.fn_min_n,
            fixed,
            bounds,
            helical_pitch,
            sigma,
            mode: match c.mode {
                ContactMode::Sticking => None,
                ContactMode::Sliding { .. } => Some(FileMode::Sliding),
                ContactMode::Separating => Some(FileMode::Separating),
                ContactMode::Blocked => Some(FileMode::Blocked),
            },
            slip: match c.mode {
                ContactMode::Sliding { slip } => Some(slip.to_vec()),
                _ => None,
            },
        }
    };
    let finite_or_none = |v: &DVector<f64>| v.iter().all(|x| x.is_finite()).then(|| v.iter().copied().collect());
    let file = FileProblem {
        task: FileTask {
            direction: v3(problem.task.direction.into_inner()),
            point: Some(v3(problem.task.point_m)),
            pitch: match problem.task.pitch {
                Pitch::Finite(h) => FilePitch::Number(h),
                Pitch::Infinite => FilePitch::Text("inf".into()),
            },
            twist: None,
            modes: None,
            mode_tolerance: None,
        },
        finger: problem.fingers.iter().map(contact).collect(),
        environment: problem.environment.iter().map(contact).collect(),
        external: Some(FileExternal {
            force: Some(v3(problem.external.force_n)),
            point: Some(Exact([0.0; 3])),
            moment: Some(v3(problem.external.moment_nm)),
        }),
        inertial: (problem.inertial.to_vector().norm() > 0.0).then(|| FileInertial {
            force: Some(v3(problem.inertial.force_n)),
            moment: Some(v3(problem.inertial.moment_nm)),
        }),
        manipulator: problem
            .manipulators
            .iter()
            .map(|m| FileManipulator {
                finger: problem.fingers[m.finger].name.clone(),
                jacobian: (0..6).map(|r| m.jacobian.row(r).iter().copied().collect()).collect(),
                gravity_torque: Some(m.gravity_torque_nm.iter().copied().collect()),
                torque_min: finite_or_none(&m.torque_min_nm),
                torque_max: finite_or_none(&m.torque_max_nm),
            })
            .collect(),
    };
    toml::to_string(&file).expect("a problem always serialises to TOML")
}
