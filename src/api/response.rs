//! Response bodies. Shared by the HTTP handlers and `glint eval`, so both
//! answer with the same JSON.

use std::sync::atomic::AtomicBool;

use serde::Serialize;

use super::error::ApiError;
use super::json::parse_body;
use super::request::{parse_brdf, Limits};
use crate::engine::{Plan, Precision};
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
    brdf: Values<'a>,
    #[serde(skip_serializing_if = "Option::is_none")]
    varnish_specular: Option<&'a [f64]>,
}

/// BRDF values as JSON numbers: f64, or for `precision: "fast"` the shortest
/// f32 form (the values carry f32 precision; more digits would be noise).
struct Values<'a> {
    values: &'a [f64],
    single: bool,
}

impl Serialize for Values<'_> {
    fn serialize<S: serde::Serializer>(&self, serializer: S) -> Result<S::Ok, S::Error> {
        use serde::ser::SerializeSeq;
        let mut seq = serializer.serialize_seq(Some(self.values.len()))?;
        for &v in self.values {
            if self.single {
                seq.serialize_element(&(v as f32))?;
            } else {
                seq.serialize_element(&v)?;
            }
        }
        seq.end()
    }
}

/// A /v1/brdf answer in the format asked for.
#[derive(Debug, Clone, PartialEq)]
pub enum BrdfAnswer {
    /// The JSON body of API.md.
    Json(Vec<u8>),
    /// A NumPy `.npy` array of shape (geometries, wavelengths), float64 in
    /// request order, with the wavelengths and the plan for the headers.
    Npy {
        /// The .npy file.
        body: Vec<u8>,
        /// The wavelengths, nm.
        wavelengths_nm: Vec<f64>,
        /// The plan, as JSON.
        plan: String,
    },
}

/// Answers a /v1/brdf body with the JSON response bytes.
pub fn brdf_json(
    body: &[u8],
    db: &Database,
    limits: &Limits,
    cancel: &AtomicBool,
) -> Result<Vec<u8>, ApiError> {
    match brdf_answer(body, db, limits, false, cancel)? {
        BrdfAnswer::Json(bytes) => Ok(bytes),
        BrdfAnswer::Npy { .. } => unreachable!("JSON was asked for"),
    }
}

/// Answers a /v1/brdf body as JSON or, with `npy`, as a NumPy array.
pub fn brdf_answer(
    body: &[u8],
    db: &Database,
    limits: &Limits,
    npy: bool,
    cancel: &AtomicBool,
) -> Result<BrdfAnswer, ApiError> {
    let map = parse_body(body)?;
    let request = parse_brdf(&map, db, limits)?;
    let job = &request.job;
    let output = job
        .run(cancel)
        .map_err(|_| ApiError::timeout(limits.timeout_s))?;
    let serialise_error = |e: serde_json::Error| {
        tracing::error!(cause = %e, "serialising the BRDF response");
        ApiError::internal()
    };
    let nl = job.terms.len();
    if npy {
        return Ok(BrdfAnswer::Npy {
            body: npy_array(
                &output.values,
                [job.geometries.len(), nl],
                job.precision == Precision::Fast,
            ),
            wavelengths_nm: job.terms.wavelengths_nm.clone(),
            plan: serde_json::to_string(&output.plan).map_err(serialise_error)?,
        });
    }
    let results = job
        .geometries
        .iter()
        .enumerate()
        .map(|(i, g)| BrdfResult {
            incidence_deg: g.incidence_deg,
            observation_deg: g.observation_deg,
            azimuth_deg: g.azimuth_deg,
            brdf: Values {
                values: &output.values[i * nl..(i + 1) * nl],
                single: job.precision == Precision::Fast,
            },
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
    serde_json::to_vec(&response)
        .map(BrdfAnswer::Json)
        .map_err(serialise_error)
}

/// A C-order, little-endian array in NumPy's `.npy` format 1.0: the magic
/// string, the version, a header dictionary padded with spaces to a multiple
/// of 64 bytes and ended by a newline, then the data; float64, or float32
/// when `single` (API.md: float32 for `"fast"`).
pub fn npy_array(values: &[f64], shape: [usize; 2], single: bool) -> Vec<u8> {
    debug_assert_eq!(values.len(), shape[0] * shape[1]);
    let mut header = format!(
        "{{'descr': '{}', 'fortran_order': False, 'shape': ({}, {}), }}",
        if single { "<f4" } else { "<f8" },
        shape[0],
        shape[1]
    );
    while (10 + header.len() + 1) % 64 != 0 {
        header.push(' ');
    }
    header.push('\n');
    let width = if single { 4 } else { 8 };
    let mut out = Vec::with_capacity(10 + header.len() + width * values.len());
    out.extend_from_slice(b"\x93NUMPY\x01\x00");
    out.extend_from_slice(&(header.len() as u16).to_le_bytes());
    out.extend_from_slice(header.as_bytes());
    for v in values {
        if single {
            out.extend_from_slice(&(*v as f32).to_le_bytes());
        } else {
            out.extend_from_slice(&v.to_le_bytes());
        }
    }
    out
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

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn npy_layout_is_what_numpy_reads() {
        let bytes = npy_array(&[1.0, 2.0, 3.0, 4.0, 5.0, 6.0], [2, 3], false);
        assert_eq!(&bytes[..8], b"\x93NUMPY\x01\x00");
        let header_len = u16::from_le_bytes([bytes[8], bytes[9]]) as usize;
        assert_eq!((10 + header_len) % 64, 0);
        let header = std::str::from_utf8(&bytes[10..10 + header_len]).unwrap();
        assert!(header.starts_with("{'descr': '<f8', 'fortran_order': False, 'shape': (2, 3), }"));
        assert!(header.ends_with('\n'));
        let data = &bytes[10 + header_len..];
        assert_eq!(data.len(), 48);
        assert_eq!(f64::from_le_bytes(data[40..48].try_into().unwrap()), 6.0);
    }

    #[test]
    fn npy_of_fast_answers_is_float32() {
        let bytes = npy_array(&[1.0, 2.5, 3.0, 4.0, 5.0, 0.1], [3, 2], true);
        let header_len = u16::from_le_bytes([bytes[8], bytes[9]]) as usize;
        assert_eq!((10 + header_len) % 64, 0);
        let header = std::str::from_utf8(&bytes[10..10 + header_len]).unwrap();
        assert!(header.starts_with("{'descr': '<f4', 'fortran_order': False, 'shape': (3, 2), }"));
        let data = &bytes[10 + header_len..];
        assert_eq!(data.len(), 24);
        assert_eq!(f32::from_le_bytes(data[4..8].try_into().unwrap()), 2.5);
        assert_eq!(f32::from_le_bytes(data[20..24].try_into().unwrap()), 0.1f32);
    }
}
