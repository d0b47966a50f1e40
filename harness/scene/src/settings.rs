//! Validation (simulation check) and output settings of a scenario. The
//! harness's simulation bridge reads `[validation]`: which poses to check,
//! the tolerances, and what each case (or some of its poses) is expected to
//! show, so that a known disagreement is documented rather than silent.

use std::collections::BTreeMap;

use crate::error::{field_err, FieldError};
use crate::file::{KnownFile, OutputFile, ValidationFile};
use crate::limits::{MAX_HORIZON_S, MIN_HORIZON_S};

/// What a case's simulation check is expected to conclude.
#[derive(Clone, Copy, Debug, PartialEq, Eq, serde::Serialize, schemars::JsonSchema)]
#[serde(rename_all = "snake_case")]
pub enum Expectation {
    /// The metric and the simulation agree (the default).
    Pass,
    /// A known disagreement between the metric's model and the physics,
    /// reported with figures by the check (e.g. a sliding contact the metric
    /// treats as a sticking cone).
    ModelDisagrees,
    /// A known failure of the check that the metric's model does not explain
    /// (e.g. geometry the scenario does not model blocks the motion).
    Fail,
    /// Not checked.
    Skip,
}

impl Expectation {
    fn parse(s: &str, path: &str) -> Result<Self, FieldError> {
        match s {
            "pass" => Ok(Expectation::Pass),
            "model_disagrees" => Ok(Expectation::ModelDisagrees),
            "fail" => Ok(Expectation::Fail),
            "skip" => Ok(Expectation::Skip),
            other => {
                field_err(path, format!("must be \"pass\", \"model_disagrees\", \"fail\" or \"skip\", got {other:?}"))
            }
        }
    }

    /// The file name: `pass`, `model_disagrees`, `fail`, `skip`.
    #[must_use]
    pub fn as_str(self) -> &'static str {
        match self {
            Expectation::Pass => "pass",
            Expectation::ModelDisagrees => "model_disagrees",
            Expectation::Fail => "fail",
            Expectation::Skip => "skip",
        }
    }
}

/// `[[validation.known]]`: a documented outcome for some poses of some cases.
#[derive(Clone, Debug, PartialEq)]
pub struct KnownOutcome {
    /// The case ids it applies to (`None`: every case).
    pub cases: Option<Vec<String>>,
    /// The pose indices it applies to (`None`: every pose).
    pub poses: Option<Vec<usize>>,
    /// What the check is expected to show there.
    pub expect: Expectation,
    /// Why (copied into the results).
    pub why: String,
}

impl KnownOutcome {
    fn applies(&self, case_id: &str, pose: usize) -> bool {
        self.cases.as_ref().is_none_or(|c| c.iter().any(|id| id == case_id))
            && self.poses.as_ref().is_none_or(|p| p.contains(&pose))
    }
}

/// `[validation]`: the simulation check.
#[derive(Clone, Debug, PartialEq)]
pub struct ValidationSettings {
    /// Run the simulation check at all (default true; `--no-sim` overrides).
    pub simulate: bool,
    /// Check every `stride`-th pose (default 1: every pose).
    pub stride: usize,
    /// Or exactly these poses (indices), overriding `stride`.
    pub poses: Option<Vec<usize>>,
    /// Simulated horizon per pose, s (default 0.05; from [`MIN_HORIZON_S`],
    /// one simulation step, to [`MAX_HORIZON_S`]).
    pub horizon_s: f64,
    /// Default expectation of every case (default pass).
    pub expect: Expectation,
    /// Per-case expectations by case id.
    pub expect_cases: BTreeMap<String, Expectation>,
    /// Run the whole-task rollout (default true).
    pub rollout: bool,
    /// Relative tolerance on the acceleration along the screw (default 0.05).
    pub acceleration_tolerance: f64,
    /// Largest slip or separation of sticking contacts, m (default 1e-3).
    pub slip_tolerance_m: f64,
    /// The bracket's `delta` (docs/simulation.md; default 0.02).
    pub bracket_delta: f64,
    /// Largest error of the bracket's acceleration as a fraction of `eta / I_eff` (default 0.015).
    pub bracket_tolerance: f64,
    /// Documented outcomes of particular poses (override the case's expectation; the first that applies wins).
    pub known: Vec<KnownOutcome>,
}

impl ValidationSettings {
    pub(crate) fn from_file(f: Option<&ValidationFile>, n_poses: usize, case_ids: &[&str]) -> Result<Self, FieldError> {
        let mut s = ValidationSettings {
            simulate: true,
            stride: 1,
            poses: None,
            horizon_s: 0.05,
            expect: Expectation::Pass,
            expect_cases: BTreeMap::new(),
            rollout: true,
            acceleration_tolerance: 0.05,
            slip_tolerance_m: 1e-3,
            bracket_delta: 0.02,
            bracket_tolerance: 0.015,
            known: Vec::new(),
        };
        let Some(f) = f else { return Ok(s) };
        s.simulate = f.simulate.unwrap_or(true);
        s.rollout = f.rollout.unwrap_or(true);
        if let Some(st) = f.stride {
            if st == 0 {
                return field_err("validation.stride", "must be >= 1");
            }
            s.stride = st;
        }
        if let Some(p) = &f.poses {
            for (i, &k) in p.iter().enumerate() {
                if k >= n_poses {
                    return field_err(
                        format!("validation.poses[{i}]"),
                        format!(
                            "pose {k} does not exist (the motion has {n_poses} poses, 0..{})",
                            n_poses.saturating_sub(1)
                        ),
                    );
                }
            }
            s.poses = Some(p.clone());
        }
        for (name, v, target) in [
            ("horizon_s", f.horizon_s, &mut s.horizon_s),
            ("acceleration_tolerance", f.acceleration_tolerance, &mut s.acceleration_tolerance),
            ("slip_tolerance_m", f.slip_tolerance_m, &mut s.slip_tolerance_m),
            ("bracket_delta", f.bracket_delta, &mut s.bracket_delta),
            ("bracket_tolerance", f.bracket_tolerance, &mut s.bracket_tolerance),
        ] {
            if let Some(v) = v {
                if !(v.is_finite() && v > 0.0) {
                    return field_err(format!("validation.{name}"), format!("must be a finite number > 0, got {v}"));
                }
                *target = v;
            }
        }
        if s.bracket_delta > 0.5 {
            return field_err("validation.bracket_delta", format!("must be in (0, 0.5], got {}", s.bracket_delta));
        }
        if s.bracket_tolerance >= s.bracket_delta {
            return field_err(
                "validation.bracket_tolerance",
                format!(
                    "must be below bracket_delta ({}) so that the two runs of the bracket separate, got {}",
                    s.bracket_delta, s.bracket_tolerance
                ),
            );
        }
        if !(MIN_HORIZON_S..=MAX_HORIZON_S).contains(&s.horizon_s) {
            return field_err(
                "validation.horizon_s",
                format!(
                    "must be from {MIN_HORIZON_S} s (one simulation step) to {MAX_HORIZON_S} s, got {}",
                    s.horizon_s
                ),
            );
        }
        if let Some(e) = &f.expect {
            s.expect = Expectation::parse(e, "validation.expect")?;
        }
        for (id, e) in &f.expect_cases {
            let path = format!("validation.expect_cases.{id}");
            if !case_ids.contains(&id.as_str()) {
                return field_err(path, format!("no case {id:?}; cases are {case_ids:?}"));
            }
            s.expect_cases.insert(id.clone(), Expectation::parse(e, &path)?);
        }
        for (i, k) in f.known.iter().enumerate() {
            s.known.push(known_from_file(k, &format!("validation.known[{i}]"), n_poses, case_ids)?);
        }
        Ok(s)
    }

    /// The expectation at one pose of a case, with the documented reason when
    /// a `[[validation.known]]` entry sets it.
    #[must_use]
    pub fn expectation_at(&self, case_id: &str, pose: usize) -> (Expectation, Option<&str>) {
        match self.known.iter().find(|k| k.applies(case_id, pose)) {
            Some(k) => (k.expect, Some(k.why.as_str())),
            None => (self.expectation(case_id), None),
        }
    }

    /// The expectation of a case.
    #[must_use]
    pub fn expectation(&self, case_id: &str) -> Expectation {
        self.expect_cases.get(case_id).copied().unwrap_or(self.expect)
    }

    /// The pose indices to simulate, out of `n_poses`.
    #[must_use]
    pub fn poses_to_check(&self, n_poses: usize) -> Vec<usize> {
        match &self.poses {
            Some(p) => p.clone(),
            None => (0..n_poses).step_by(self.stride).collect(),
        }
    }
}

fn known_from_file(k: &KnownFile, path: &str, n_poses: usize, case_ids: &[&str]) -> Result<KnownOutcome, FieldError> {
    if k.why.trim().is_empty() {
        return field_err(format!("{path}.why"), "say why this outcome is expected (it goes into the results)");
    }
    if let Some(cases) = &k.cases {
        for (j, id) in cases.iter().enumerate() {
            if !case_ids.contains(&id.as_str()) {
                return field_err(format!("{path}.cases[{j}]"), format!("no case {id:?}; cases are {case_ids:?}"));
            }
        }
    }
    if let Some(poses) = &k.poses {
        for (j, &p) in poses.iter().enumerate() {
            if p >= n_poses {
                return field_err(
                    format!("{path}.poses[{j}]"),
                    format!(
                        "pose {p} does not exist (the motion has {n_poses} poses, 0..{})",
                        n_poses.saturating_sub(1)
                    ),
                );
            }
        }
    }
    Ok(KnownOutcome {
        cases: k.cases.clone(),
        poses: k.poses.clone(),
        expect: Expectation::parse(&k.expect, &format!("{path}.expect"))?,
        why: k.why.trim().to_string(),
    })
}

/// `[output]`: recorders and files.
#[derive(Clone, Debug, PartialEq, Eq)]
pub struct OutputSettings {
    /// Record logs at all (default true; `--no-log` overrides).
    pub record: bool,
    /// Write an MCAP file (default true).
    pub mcap: bool,
    /// Write a Rerun recording (default true; needs the binary's `rerun` feature).
    pub rerun: bool,
    /// Draw plots (default true).
    pub plots: bool,
    /// Write each pose's problem file (default false; `--dump-problems` forces it).
    pub dump_problems: bool,
}

impl OutputSettings {
    pub(crate) fn from_file(f: Option<&OutputFile>) -> Self {
        let d = OutputSettings { record: true, mcap: true, rerun: true, plots: true, dump_problems: false };
        let Some(f) = f else { return d };
        OutputSettings {
            record: f.record.unwrap_or(d.record),
            mcap: f.mcap.unwrap_or(d.mcap),
            rerun: f.rerun.unwrap_or(d.rerun),
            plots: f.plots.unwrap_or(d.plots),
            dump_problems: f.dump_problems.unwrap_or(d.dump_problems),
        }
    }
}
