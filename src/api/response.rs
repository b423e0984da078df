//! Response bodies. Shared by the HTTP handlers and `glint eval`, so both
//! answer with the same JSON.

use std::sync::atomic::AtomicBool;

use serde::Serialize;

use super::error::ApiError;
use super::json::parse_body;
use super::request::{parse_brdf, Limits};
use crate::engine::Plan;
use crate::spectral::{Database, MetalTable};

#[derive(Serialize)]
struct BrdfResponse<'a> {
    wavelengths_nm: &'a [f64],
    units: &'static str,
    results: Vec<BrdfResult<'a>>,
    plan: &'a Plan,
}

#[derive(Serialize)]
struct BrdfResult<'a> {
    incidence_deg: f64,
    observation_deg: f64,
    azimuth_deg: f64,
    brdf: &'a [f64],
    #[serde(skip_serializing_if = "Option::is_none")]
    varnish_specular: Option<&'a [f64]>,
}

/// Answers a /v1/brdf body with the JSON response bytes.
pub fn brdf_json(
    body: &[u8],
    db: &Database,
    limits: &Limits,
    cancel: &AtomicBool,
) -> Result<Vec<u8>, ApiError> {
    let map = parse_body(body)?;
    let request = parse_brdf(&map, db, limits)?;
    let job = &request.job;
    let output = job
        .run(cancel)
        .map_err(|_| ApiError::timeout(limits.timeout_s))?;
    let nl = job.terms.len();
    let results = job
        .geometries
        .iter()
        .enumerate()
        .map(|(i, g)| BrdfResult {
            incidence_deg: g.incidence_deg,
            observation_deg: g.observation_deg,
            azimuth_deg: g.azimuth_deg,
            brdf: &output.values[i * nl..(i + 1) * nl],
            varnish_specular: request
                .varnish_specular
                .as_ref()
                .map(|rs| &rs[i * nl..(i + 1) * nl]),
        })
        .collect();
    let response = BrdfResponse {
        wavelengths_nm: &job.terms.wavelengths_nm,
        units: "1/sr",
        results,
        plan: &output.plan,
    };
    serde_json::to_vec(&response).map_err(|e| {
        tracing::error!(cause = %e, "serialising the BRDF response");
        ApiError::internal()
    })
}

/// The list entry of a metal (API.md §"GET /v1/metals").
pub fn metal_summary(t: &MetalTable) -> serde_json::Value {
    serde_json::json!({
        "id": t.id,
        "name": t.name,
        "wavelength_range_nm": t.range_nm(),
        "source": t.provenance.dataset,
        "reference": t.provenance.reference,
        "licence": t.provenance.licence,
        "notes": t.provenance.notes,
    })
}

/// One metal with its table, exactly as interpolated.
pub fn metal_detail(t: &MetalTable) -> serde_json::Value {
    let mut v = metal_summary(t);
    v["interpolation"] = "linear in wavelength; no extrapolation".into();
    v["wavelengths_nm"] = serde_json::json!(t.wavelengths_nm);
    v["n"] = serde_json::json!(t.n);
    v["k"] = serde_json::json!(t.kappa);
    v
}
