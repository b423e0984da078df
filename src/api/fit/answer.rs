//! The answer of a fit as JSON (openapi/glint.yaml, FitResponse): the
//! fitted scene, the parameters with their uncertainties, the residual per
//! measurement, the predicted multi-angle values and the effort.

use serde_json::{json, Value as Json};

use super::{Candidate, Effort, Objective, Prepared, PREDICTED_ASPECULAR_DEG};
use crate::color::difference::delta_e_2000;
use crate::color::multiangle::flop_index;
use crate::color::viewing::ColorResult;
use crate::fit::Solution;

#[allow(clippy::too_many_arguments)]
pub(super) fn answer(
    p: &Prepared,
    candidate: &Candidate,
    s: &Solution,
    targets: &[[f64; 3]],
    at_measurements: &[ColorResult],
    predicted: &[ColorResult],
    tried: Vec<Json>,
    effort: Effort,
) -> Json {
    let mut parameters = serde_json::Map::new();
    let exactly_determined = s.residuals.len() == p.free.slots.len();
    for (k, slot) in p.free.slots.iter().enumerate() {
        let start = p.free.starts[0][k];
        let mut entry = json!({
            "value": s.x[k],
            "uncertainty": s.uncertainty[k],
            "at_bound": s.at_bound[k],
            "bounds": [p.free.bounds[k].lo, p.free.bounds[k].hi],
            "start": start,
        });
        if s.uncertainty[k].is_none() {
            entry["uncertainty_note"] = json!(if s.at_bound[k] {
                "none: the fit ends at the parameter's bound"
            } else if exactly_determined {
                "none: there are as many parameters as measured values, so no residual variance"
            } else {
                "none: the data do not determine it (the Jacobian is singular there)"
            });
        }
        parameters.insert(slot.name(), entry);
    }
    if let Some(id) = &candidate.id {
        parameters.insert("metal".into(), json!({"value": id}));
    }
    let residuals: Vec<Json> = p
        .measurements
        .iter()
        .zip(targets)
        .zip(at_measurements)
        .map(|((m, target), got)| {
            let mut row = json!({
                "name": m.name,
                "incidence_deg": m.incidence_deg,
                "aspecular_deg": m.aspecular_deg,
                "azimuth_deg": m.azimuth_deg,
                "weight": m.weight,
                "predicted_lab": got.lab,
            });
            if m.lab.is_some() || m.xyz.is_some() {
                row["measured_lab"] = json!(target);
                row["de2000"] = json!(delta_e_2000(*target, got.lab));
            }
            if let (Some((_, values)), Some(beta)) = (&m.spectrum, &got.radiance_factor) {
                let sse: f64 = beta.iter().zip(values).map(|(b, v)| (b - v).powi(2)).sum();
                row["spectral_rms"] = json!((sse / values.len() as f64).sqrt());
            }
            row
        })
        .collect();
    let stat =
        |key: &str| -> Vec<f64> { residuals.iter().filter_map(|r| r[key].as_f64()).collect() };
    let summary = |values: Vec<f64>| {
        let n = values.len().max(1) as f64;
        json!({
            "rms": (values.iter().map(|v| v * v).sum::<f64>() / n).sqrt(),
            "mean": values.iter().sum::<f64>() / n,
            "max": values.iter().cloned().fold(0.0, f64::max),
        })
    };
    let l_at = |gamma: f64| {
        predicted[PREDICTED_ASPECULAR_DEG
            .iter()
            .position(|&g| g == gamma)
            .unwrap()]
        .lab[0]
    };
    let v = &p.viewing;
    let fi = flop_index(l_at(15.0), l_at(45.0), l_at(110.0));
    let fitted = p.free.fitted_scene(
        &p.scene_json,
        &s.x,
        &candidate.material,
        candidate.id.as_deref(),
    );
    let mut out = json!({
        "scene": fitted,
        "parameters": parameters,
        "objective": match p.objective { Objective::De2000 => "de2000", Objective::SpectralRms => "spectral_rms" },
        "illuminant": v.illuminant.name(),
        "observer": v.observer.as_str(),
        "residuals": residuals,
        "predicted": {
            "incidence_deg": 45.0,
            "azimuth_deg": 0.0,
            "flop_index": fi,
            "results": PREDICTED_ASPECULAR_DEG.iter().zip(predicted).map(|(g, r)| json!({
                "aspecular_deg": g,
                "observation_deg": r.geometry.observation_deg(),
                "azimuth_deg": r.geometry.azimuth_deg(),
                "lab": r.lab,
                "lch": r.lch,
                "xyz": r.xyz,
                "srgb_hex": r.srgb_hex.as_str(),
            })).collect::<Vec<_>>(),
        },
        "converged": s.termination.converged,
        "termination": s.termination.reason,
        "iterations": effort.iterations,
        "evaluations": effort.evaluations,
        "starts": effort.starts,
        "sum_of_squares": s.sum_of_squares,
    });
    match p.objective {
        Objective::De2000 => out["de2000"] = summary(stat("de2000")),
        Objective::SpectralRms => out["spectral_rms"] = summary(stat("spectral_rms")),
    }
    if !tried.is_empty() {
        out["metals_tried"] = json!(tried);
    }
    if fi.is_none() {
        out["predicted"]["flop_index_note"] =
            json!("undefined: L*15 is below L*110 (no flop) or L*45 is not positive");
    }
    out
}
