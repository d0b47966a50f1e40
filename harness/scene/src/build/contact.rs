//! A contact's friction model and normal-force bounds, shared by fingers and
//! ground and static supports (`model`, `mu`, `e`, `sigma`, `fn_min`, `fn_max`).

use grasp_metric::{ContactModel, Friction};

use crate::error::{field_err, FieldError};
use crate::expr::Num;
use crate::file::ModelFile;
use crate::resolve::Resolver;

/// The contact model `model` with its friction parameters, checked.
pub(super) fn friction_model(
    r: &Resolver,
    model: ModelFile,
    mu: &Option<Num>,
    e: &Option<Vec<Num>>,
    sigma: &Option<Num>,
    at: &str,
) -> Result<ContactModel, FieldError> {
    if sigma.is_some() && model != ModelFile::Sfce {
        return field_err(format!("{at}.sigma"), "the torsion cap is read by sfce only; remove it");
    }
    if model == ModelFile::Frictionless {
        if mu.is_some() {
            return field_err(format!("{at}.mu"), "is not read by the frictionless model; remove it");
        }
        if e.is_some() {
            return field_err(format!("{at}.e"), "is not read by the frictionless model; remove it");
        }
        return Ok(ContactModel::Frictionless);
    }
    let Some(mu) = mu else {
        return field_err(format!("{at}.mu"), "is required for a frictional model (a number > 0)");
    };
    let mu = r.positive(mu, &format!("{at}.mu"))?;
    let sfce = model == ModelFile::Sfce;
    let e: Vec<f64> = match e {
        Some(e) => {
            e.iter().enumerate().map(|(k, x)| r.positive(x, &format!("{at}.e[{k}]"))).collect::<Result<_, _>>()?
        }
        None if sfce => {
            return field_err(format!("{at}.e"), "is required for sfce: [e_t, e_o, e_n] with e_n a length in m")
        }
        None => vec![1.0, 1.0],
    };
    let ok = if sfce { e.len() == 3 } else { e.len() == 2 || e.len() == 3 };
    if !ok {
        let what = if sfce { "[e_t, e_o, e_n]" } else { "[e_t, e_o]" };
        return field_err(format!("{at}.e"), format!("must be {what}, got {} entries", e.len()));
    }
    let sigma_m = sigma.as_ref().map(|v| r.non_negative(v, &format!("{at}.sigma"))).transpose()?;
    let fr = Friction { mu, e_t: e[0], e_o: e[1], e_n_m: if sfce { e[2] } else { 1.0 }, sigma_m };
    Ok(if sfce { ContactModel::Sfce(fr) } else { ContactModel::Pcwf(fr) })
}

/// `fn_min` and `fn_max`, each >= 0, `fn_min <= fn_max`.
pub(super) fn bounds(
    r: &Resolver,
    fn_min: &Option<Num>,
    fn_max: &Option<Num>,
    at: &str,
) -> Result<(Option<f64>, Option<f64>), FieldError> {
    let lo = fn_min.as_ref().map(|v| r.non_negative(v, &format!("{at}.fn_min"))).transpose()?;
    let hi = fn_max.as_ref().map(|v| r.non_negative(v, &format!("{at}.fn_max"))).transpose()?;
    if let (Some(lo), Some(hi)) = (lo, hi) {
        if lo > hi {
            return field_err(format!("{at}.fn_min"), format!("fn_min ({lo}) must not exceed fn_max ({hi})"));
        }
    }
    Ok((lo, hi))
}
