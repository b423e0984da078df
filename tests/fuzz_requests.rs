//! Fuzzing the request parser and planner with proptest: arbitrary bytes,
//! arbitrary JSON, and JSON that is *almost* a valid request (valid requests
//! with one member replaced by an arbitrary value) go through every POST
//! endpoint's answer function, in JSON, CGATS and `.npy`. None may panic,
//! answer 5xx or hang, and every answer is read whole in its format: every
//! number finite, and every bound that openapi/glint.yaml and openapi/glint.yaml
//! document held (BRDF ≥ 0, R_s in [0, 1], radiance factor ≥ 0, ΔE ≥ 0,
//! flop index ≥ 0 or explained, sRGB in [0, 1], `in_gamut` consistent with
//! the linear components, L* ≥ 0, C* ≥ 0, h in [0, 360)).
//!
//! 10⁴ cases per property in CI; `PROPTEST_CASES=100000 cargo test --release
//! --test fuzz_requests` for a long run.

use std::sync::atomic::AtomicBool;

use glint::api::color::{color_response, multiangle_response, Format};
use glint::api::difference::difference_response;
use glint::api::fit::{fit_response, FitBody};
use glint::api::response::brdf_answer;
use glint::api::{ApiError, Limits};
use glint::engine::FitCache;
use glint::spectral::Database;
use proptest::prelude::*;
use serde_json::{json, Map, Value};

/// Small limits so that no generated request can take long.
fn limits() -> Limits {
    Limits {
        max_geometries: 200,
        max_wavelengths: 200,
        max_samples: 5_000,
        max_work: 2e5,
        ..Limits::default()
    }
}

fn db() -> &'static Database {
    static DB: std::sync::OnceLock<Database> = std::sync::OnceLock::new();
    DB.get_or_init(Database::embedded)
}

/// One fit cache for every case, as a server's state holds one.
fn fits() -> &'static FitCache {
    static FITS: std::sync::OnceLock<FitCache> = std::sync::OnceLock::new();
    FITS.get_or_init(FitCache::new)
}

/// What a body was sent as, and so how its answer is read.
#[derive(Clone, Copy, Debug, PartialEq)]
enum Kind {
    Brdf { npy: bool },
    Color { cgats: bool },
    Multiangle { cgats: bool },
    Difference,
    Fit,
}

/// An error of the answer checkers.
type Check = Result<(), String>;

fn ensure(ok: bool, what: impl FnOnce() -> String) -> Check {
    if ok {
        Ok(())
    } else {
        Err(what())
    }
}

/// Every number anywhere in `v` is finite, and no `null` stands anywhere
/// (serde_json writes a NaN or an infinity as `null`) except a
/// `flop_index` that its `flop_index_note` explains and a fit parameter's
/// `uncertainty` that its `uncertainty_note` explains.
fn walk_finite(v: &Value, path: &str) -> Check {
    match v {
        Value::Null => Err(format!("null at {path}")),
        Value::Number(x) => ensure(x.as_f64().is_some_and(f64::is_finite), || {
            format!("{path}: {x} is not finite")
        }),
        Value::Array(a) => a
            .iter()
            .enumerate()
            .try_for_each(|(i, x)| walk_finite(x, &format!("{path}[{i}]"))),
        Value::Object(m) => m.iter().try_for_each(|(k, x)| {
            if (k == "flop_index" || k == "uncertainty") && x.is_null() {
                ensure(
                    m.get(&format!("{k}_note")).is_some_and(Value::is_string),
                    || format!("{path}.{k} is null without a note"),
                )
            } else {
                walk_finite(x, &format!("{path}.{k}"))
            }
        }),
        Value::Bool(_) | Value::String(_) => Ok(()),
    }
}

/// The numbers of `v[key]`, which must be an array of `len` numbers (any
/// length if `len` is None).
fn numbers(v: &Value, key: &str, len: Option<usize>) -> Result<Vec<f64>, String> {
    let a = v[key]
        .as_array()
        .ok_or_else(|| format!("{key} is not an array in {v}"))?;
    if let Some(n) = len {
        ensure(a.len() == n, || {
            format!("{key} has {} values, not {n}", a.len())
        })?;
    }
    a.iter()
        .map(|x| {
            x.as_f64()
                .ok_or_else(|| format!("{key}: {x} is not a number"))
        })
        .collect()
}

/// The documented bounds of one colour result (openapi/glint.yaml,
/// ColorResult, Lab, Lch, and MultiangleResult): L* ≥ 0 (Y ≥ 0 as the BRDF
/// is), C* ≥ 0, h in [0, 360), the encoded sRGB in [0, 1], `in_gamut` true
/// exactly when every linear component lies in [0, 1] to 2e-4 (the documented slack), and the
/// radiance factor ≥ 0.
fn check_color_result(r: &Value, full: bool) -> Check {
    numbers(r, "xyz", Some(3))?;
    let lab = numbers(r, "lab", Some(3))?;
    ensure(lab[0] >= 0.0, || format!("L* < 0: {r}"))?;
    let lch = numbers(r, "lch", Some(3))?;
    ensure(lch[0] == lab[0], || format!("lch L* is not lab L*: {r}"))?;
    ensure(lch[1] >= 0.0, || format!("C* < 0: {r}"))?;
    ensure((0.0..360.0).contains(&lch[2]), || {
        format!("h outside [0, 360): {r}")
    })?;
    let hex = r["srgb_hex"].as_str().unwrap_or("");
    ensure(
        hex.len() == 7
            && hex.starts_with('#')
            && hex[1..]
                .chars()
                .all(|c| c.is_ascii_digit() || ('a'..='f').contains(&c)),
        || format!("srgb_hex {hex:?}"),
    )?;
    if !full {
        return Ok(());
    }
    let srgb = numbers(r, "srgb", Some(3))?;
    ensure(srgb.iter().all(|c| (0.0..=1.0).contains(c)), || {
        format!("srgb outside [0, 1]: {r}")
    })?;
    let linear = numbers(r, "srgb_linear", Some(3))?;
    let in_gamut = r["in_gamut"]
        .as_bool()
        .ok_or_else(|| format!("in_gamut missing: {r}"))?;
    let within = linear.iter().all(|c| (-2e-4..=1.0 + 2e-4).contains(c));
    ensure(in_gamut == within, || {
        format!("in_gamut {in_gamut} for {linear:?}")
    })?;
    if r.get("radiance_factor").is_some() {
        let beta = numbers(r, "radiance_factor", None)?;
        ensure(beta.iter().all(|b| *b >= 0.0), || {
            format!("radiance factor < 0: {r}")
        })?;
    }
    Ok(())
}

/// A JSON answer of `kind`: it parses, every number in it is finite, and
/// each documented bound holds.
fn check_json(bytes: &[u8], kind: Kind) -> Check {
    let v: Value = serde_json::from_slice(bytes)
        .map_err(|e| format!("not JSON ({e}): {}", String::from_utf8_lossy(bytes)))?;
    walk_finite(&v, "")?;
    if kind == Kind::Fit {
        return check_fit(&v);
    }
    let results = v["results"]
        .as_array()
        .ok_or_else(|| format!("no results in {v}"))?;
    match kind {
        Kind::Brdf { .. } => {
            let nl = numbers(&v, "wavelengths_nm", None)?.len();
            for r in results {
                let brdf = numbers(r, "brdf", Some(nl))?;
                ensure(brdf.iter().all(|b| *b >= 0.0), || format!("BRDF < 0: {r}"))?;
                if r.get("varnish_specular").is_some() {
                    let rs = numbers(r, "varnish_specular", Some(nl))?;
                    ensure(rs.iter().all(|x| (0.0..=1.0).contains(x)), || {
                        format!("varnish_specular outside [0, 1]: {r}")
                    })?;
                }
            }
        }
        Kind::Color { .. } => {
            numbers(&v, "white_xyz", Some(3))?;
            for r in results {
                check_color_result(r, true)?;
            }
        }
        Kind::Multiangle { .. } => {
            ensure(results.len() == 6, || format!("{} results", results.len()))?;
            if let Some(fi) = v["flop_index"].as_f64() {
                ensure(fi >= 0.0, || format!("flop index {fi} < 0"))?;
            } else {
                ensure(v["flop_index_note"].is_string(), || {
                    format!("flop_index neither a number nor explained: {v}")
                })?;
            }
            for r in results {
                check_color_result(r, false)?;
            }
        }
        Kind::Fit => unreachable!("a fit's answer is checked by check_fit"),
        Kind::Difference => {
            for r in results {
                for key in ["de2000", "de76"] {
                    let d = r[key]
                        .as_f64()
                        .ok_or_else(|| format!("{key} missing: {r}"))?;
                    ensure(d >= 0.0, || format!("{key} {d} < 0"))?;
                }
            }
        }
    }
    Ok(())
}

/// A fit's answer: a scene, every parameter within its bounds with an
/// uncertainty ≥ 0 or none, residuals ≥ 0 and eight predicted angles.
fn check_fit(v: &Value) -> Check {
    ensure(v["scene"].is_object(), || format!("no scene: {v}"))?;
    let parameters = v["parameters"]
        .as_object()
        .ok_or_else(|| format!("no parameters: {v}"))?;
    for (name, p) in parameters {
        if name == "metal" {
            ensure(p["value"].is_string(), || format!("metal: {p}"))?;
            continue;
        }
        let x = p["value"].as_f64().ok_or_else(|| format!("{name}: {p}"))?;
        let b = numbers(p, "bounds", Some(2))?;
        ensure(b[0] <= x && x <= b[1], || {
            format!("{name} = {x} outside {b:?}")
        })?;
        ensure(
            p["uncertainty"].is_null() || p["uncertainty"].as_f64().is_some_and(|u| u >= 0.0),
            || format!("{name}: uncertainty {}", p["uncertainty"]),
        )?;
    }
    for r in v["residuals"].as_array().ok_or("no residuals")? {
        for key in ["de2000", "spectral_rms"] {
            if let Some(d) = r.get(key) {
                ensure(d.as_f64().is_some_and(|d| d >= 0.0), || {
                    format!("{key}: {r}")
                })?;
            }
        }
        numbers(r, "predicted_lab", Some(3))?;
    }
    let predicted = v["predicted"]["results"]
        .as_array()
        .ok_or("no predictions")?;
    ensure(predicted.len() == 8, || {
        format!("{} predictions", predicted.len())
    })?;
    for r in predicted {
        check_color_result(r, false)?;
    }
    ensure(v["converged"].is_boolean(), || "converged".to_string())
}

/// Splits a CGATS line into tokens; a quoted string (which holds no quote)
/// is one token, without its quotes.
fn cgats_tokens(line: &str) -> Result<Vec<String>, String> {
    let mut out = Vec::new();
    let mut rest = line.trim_start();
    while !rest.is_empty() {
        if let Some(quoted) = rest.strip_prefix('"') {
            let end = quoted
                .find('"')
                .ok_or_else(|| format!("unclosed quote in {line:?}"))?;
            out.push(quoted[..end].to_string());
            rest = quoted[end + 1..].trim_start();
        } else {
            let end = rest.find(char::is_whitespace).unwrap_or(rest.len());
            out.push(rest[..end].to_string());
            rest = rest[end..].trim_start();
        }
    }
    Ok(out)
}

/// A CGATS.17 answer (openapi/glint.yaml "Print-workflow formats"): the identifier, the
/// header keywords ORIGINATOR, CREATED, DESCRIPTOR and the illuminant and
/// observer; NUMBER_OF_FIELDS and NUMBER_OF_SETS equal to the fields and the
/// data rows; the fields SAMPLE_ID, SAMPLE_NAME, XYZ_X/Y/Z, LAB_L/A/B; every
/// cell but SAMPLE_NAME a finite number; L* ≥ 0, spectral values ≥ 0 and a
/// FLOP_INDEX (multiangle) that is `undefined` or a finite number ≥ 0.
fn check_cgats(bytes: &[u8], kind: Kind) -> Check {
    let text = std::str::from_utf8(bytes).map_err(|e| format!("CGATS not UTF-8: {e}"))?;
    let mut lines = text.lines();
    ensure(lines.next() == Some("CGATS.17"), || {
        format!("no CGATS.17 identifier: {text}")
    })?;
    let mut keywords: Vec<(String, String)> = Vec::new();
    let (mut n_fields, mut n_sets) = (None, None);
    let mut fields: Vec<String> = Vec::new();
    let mut rows: Vec<Vec<String>> = Vec::new();
    let mut section = "header";
    for line in lines {
        let t = cgats_tokens(line)?;
        let first = t.first().map(String::as_str).unwrap_or("");
        match (section, first) {
            ("header", "BEGIN_DATA_FORMAT") => section = "format",
            ("header", "BEGIN_DATA") => section = "data",
            ("header", "NUMBER_OF_FIELDS") => {
                n_fields = t.get(1).and_then(|x| x.parse::<usize>().ok());
            }
            ("header", "NUMBER_OF_SETS") => {
                n_sets = t.get(1).and_then(|x| x.parse::<usize>().ok());
            }
            ("header", "KEYWORD") => {}
            ("header", "") => {}
            ("header", key) => {
                ensure(t.len() == 2, || format!("header line {line:?}"))?;
                keywords.push((key.to_string(), t[1].clone()));
            }
            ("format", "END_DATA_FORMAT") => section = "header",
            ("format", _) => fields.extend(t),
            ("data", "END_DATA") => section = "end",
            ("data", _) => rows.push(t),
            ("end", "") => {}
            _ => return Err(format!("unexpected line {line:?} in {section}")),
        }
    }
    ensure(section == "end", || format!("no END_DATA: {text}"))?;
    for key in [
        "ORIGINATOR",
        "CREATED",
        "DESCRIPTOR",
        "ILLUMINATION_NAME",
        "OBSERVER_ANGLE",
    ] {
        ensure(keywords.iter().any(|(k, _)| k == key), || {
            format!("keyword {key} missing: {text}")
        })?;
    }
    ensure(n_fields == Some(fields.len()), || {
        format!("NUMBER_OF_FIELDS {n_fields:?} for {} fields", fields.len())
    })?;
    ensure(n_sets == Some(rows.len()), || {
        format!("NUMBER_OF_SETS {n_sets:?} for {} rows", rows.len())
    })?;
    let at = |name: &str| fields.iter().position(|f| f == name);
    for name in [
        "SAMPLE_ID",
        "SAMPLE_NAME",
        "XYZ_X",
        "XYZ_Y",
        "XYZ_Z",
        "LAB_L",
        "LAB_A",
        "LAB_B",
    ] {
        ensure(at(name).is_some(), || {
            format!("field {name} missing: {fields:?}")
        })?;
    }
    let name_col = at("SAMPLE_NAME");
    let l_col = at("LAB_L");
    for row in &rows {
        ensure(row.len() == fields.len(), || {
            format!("{} cells for {} fields: {row:?}", row.len(), fields.len())
        })?;
        for (i, cell) in row.iter().enumerate() {
            if Some(i) == name_col {
                continue;
            }
            let x: f64 = cell
                .parse()
                .map_err(|_| format!("{}: {cell:?} is not a number", fields[i]))?;
            ensure(x.is_finite(), || {
                format!("{}: {cell} is not finite", fields[i])
            })?;
            if Some(i) == l_col {
                ensure(x >= 0.0, || format!("LAB_L {x} < 0"))?;
            }
            if fields[i].starts_with("SPECTRAL_") {
                ensure(x >= 0.0, || format!("{} {x} < 0", fields[i]))?;
            }
        }
    }
    if matches!(kind, Kind::Multiangle { .. }) {
        ensure(rows.len() == 6, || {
            format!("{} multi-angle rows", rows.len())
        })?;
        let fi = keywords
            .iter()
            .find(|(k, _)| k == "FLOP_INDEX")
            .map(|(_, v)| v.as_str())
            .ok_or("FLOP_INDEX missing")?;
        if fi != "undefined" {
            let x: f64 = fi.parse().map_err(|_| format!("FLOP_INDEX {fi:?}"))?;
            ensure(x.is_finite() && x >= 0.0, || format!("FLOP_INDEX {fi}"))?;
        }
    }
    Ok(())
}

/// A `.npy` answer (format 1.0): the magic string, a header dictionary with
/// `descr` '<f8' or '<f4', C order and a 2-D shape, exactly the data the
/// shape needs, and every value finite and ≥ 0.
fn check_npy(bytes: &[u8]) -> Check {
    ensure(bytes.len() >= 10 && &bytes[..6] == b"\x93NUMPY", || {
        "no .npy magic".into()
    })?;
    ensure(bytes[6] == 1 && bytes[7] == 0, || {
        format!("npy version {}.{}", bytes[6], bytes[7])
    })?;
    let header_len = u16::from_le_bytes([bytes[8], bytes[9]]) as usize;
    ensure(bytes.len() >= 10 + header_len, || {
        "npy header cut short".into()
    })?;
    ensure((10 + header_len).is_multiple_of(16), || {
        format!("npy data not aligned: {header_len}")
    })?;
    let header =
        std::str::from_utf8(&bytes[10..10 + header_len]).map_err(|e| format!("npy header: {e}"))?;
    ensure(header.ends_with('\n'), || format!("npy header {header:?}"))?;
    ensure(header.contains("'fortran_order': False"), || {
        format!("npy header {header:?}")
    })?;
    let size = if header.contains("'descr': '<f8'") {
        8
    } else if header.contains("'descr': '<f4'") {
        4
    } else {
        return Err(format!("npy descr in {header:?}"));
    };
    let shape = header
        .split("'shape': (")
        .nth(1)
        .and_then(|s| s.split(')').next())
        .ok_or_else(|| format!("npy shape in {header:?}"))?;
    let dims: Vec<usize> = shape
        .split(',')
        .map(str::trim)
        .filter(|d| !d.is_empty())
        .map(|d| d.parse().map_err(|_| format!("npy shape {shape:?}")))
        .collect::<Result<_, _>>()?;
    ensure(dims.len() == 2, || format!("npy shape {shape:?}"))?;
    let data = &bytes[10 + header_len..];
    ensure(data.len() == dims[0] * dims[1] * size, || {
        format!("{} data bytes for shape {dims:?} of {size}", data.len())
    })?;
    for (i, c) in data.chunks_exact(size).enumerate() {
        let x = if size == 8 {
            f64::from_le_bytes(c.try_into().unwrap())
        } else {
            f32::from_le_bytes(c.try_into().unwrap()) as f64
        };
        ensure(x.is_finite() && x >= 0.0, || format!("npy value {i}: {x}"))?;
    }
    Ok(())
}

/// A successful answer of `kind`, read in its format.
fn check_bytes(bytes: &[u8], kind: Kind) -> Check {
    match kind {
        Kind::Brdf { npy: true } => check_npy(bytes),
        Kind::Color { cgats: true } | Kind::Multiangle { cgats: true } => check_cgats(bytes, kind),
        _ => check_json(bytes, kind),
    }
}

/// One answer: a success is read in its format and must pass every check;
/// an error must be a 4xx with a message.
fn check_answer(result: Result<Vec<u8>, ApiError>, kind: Kind) -> Result<(), TestCaseError> {
    match result {
        Ok(bytes) => {
            check_bytes(&bytes, kind).map_err(|e| TestCaseError::fail(format!("{kind:?}: {e}")))
        }
        Err(e) => {
            prop_assert!(
                e.status.is_client_error(),
                "{kind:?}: {} {}",
                e.status,
                e.message
            );
            prop_assert!(!e.message.is_empty());
            Ok(())
        }
    }
}

/// The answer of `kind` to `body`.
fn answer(body: &[u8], kind: Kind) -> Result<Vec<u8>, ApiError> {
    let (db, limits, cancel) = (db(), limits(), AtomicBool::new(false));
    let format = |cgats| if cgats { Format::Cgats } else { Format::Json };
    let colour = |r: Result<(Vec<u8>, Format), ApiError>, cgats| {
        r.map(|(bytes, f)| {
            assert_eq!(f, format(cgats), "the answer's format");
            bytes
        })
    };
    match kind {
        Kind::Brdf { npy } => {
            brdf_answer(fits(), body, db, &limits, npy, &cancel).map(|a| a.into_bytes())
        }
        Kind::Color { cgats } => colour(
            color_response(body, db, &limits, format(cgats), &cancel),
            cgats,
        ),
        Kind::Multiangle { cgats } => colour(
            multiangle_response(body, db, &limits, format(cgats), &cancel),
            cgats,
        ),
        Kind::Difference => difference_response(body),
        Kind::Fit => fit_response(
            FitBody::Json(body),
            db,
            &limits,
            &glint::api::color::ColorCache::new(),
            fits(),
            &cancel,
        ),
    }
}

/// `body` through every POST endpoint's answer function, each in the format
/// that `formats` picks (bit 0: `.npy` for /v1/brdf, bit 1: CGATS for
/// /v1/color, bit 2: CGATS for /v1/multiangle).
fn run_all(body: &[u8], formats: u8) -> Result<(), TestCaseError> {
    for kind in [
        Kind::Brdf {
            npy: formats & 1 != 0,
        },
        Kind::Color {
            cgats: formats & 2 != 0,
        },
        Kind::Multiangle {
            cgats: formats & 4 != 0,
        },
        Kind::Difference,
        Kind::Fit,
    ] {
        check_answer(answer(body, kind), kind)?;
    }
    Ok(())
}

fn arbitrary_json() -> impl Strategy<Value = Value> {
    let leaf = prop_oneof![
        Just(Value::Null),
        any::<bool>().prop_map(Value::Bool),
        any::<i64>().prop_map(|i| json!(i)),
        prop_oneof![
            any::<f64>().prop_filter("finite", |x| x.is_finite()),
            Just(0.0),
            Just(-0.0),
            Just(90.0),
            Just(1e-300),
            Just(1e300),
            -1.0..100.0f64
        ]
        .prop_map(|x| json!(x)),
        "[a-z_]{0,12}".prop_map(Value::String),
        prop_oneof![
            Just("fe"),
            Just("D50"),
            Just("extended"),
            Just("point"),
            Just("cauchy"),
            Just("exact"),
            Just("astm-e308")
        ]
        .prop_map(|s| json!(s)),
    ];
    leaf.prop_recursive(4, 48, 6, |inner| {
        prop_oneof![
            prop::collection::vec(inner.clone(), 0..6).prop_map(Value::Array),
            prop::collection::btree_map(
                prop_oneof![
                    Just("material".to_string()),
                    Just("roughness".to_string()),
                    Just("light".to_string()),
                    Just("geometry".to_string()),
                    Just("wavelengths_nm".to_string()),
                    Just("start".to_string()),
                    Just("stop".to_string()),
                    Just("step".to_string()),
                    Just("m".to_string()),
                    Just("type".to_string()),
                    "[a-z_]{1,10}",
                ],
                inner,
                0..6
            )
            .prop_map(|m| Value::Object(m.into_iter().collect::<Map<_, _>>())),
        ]
    })
}

/// Valid requests of every kind.
fn seeds() -> Vec<Value> {
    vec![
        json!({"material": {"metal": "fe"}, "roughness": {"m": 0.1}, "geometry": [{"incidence_deg": 30, "observation_deg": 30}], "wavelengths_nm": [550]}),
        json!({"material": {"n": 2.29, "k": 3.37}, "roughness": {"m": 0.03}, "varnish": {"index": 1.5},
               "light": {"type": "extended", "incidence_range_deg": [14.2, 19.8], "azimuth_range_deg": [-1, 1], "method": "exact", "weighting": "cauchy"},
               "geometry": {"incidence_deg": 17, "observation_deg": {"start": 0, "stop": 40, "step": 10}}, "wavelengths_nm": [650]}),
        json!({"material": {"nk": {"wavelengths_nm": [380, 780], "n": [1.0, 2.0], "k": [3.0, 3.0]}}, "roughness": {"m_parallel": 0.1, "m_perpendicular": 0.3, "stroke_azimuth_deg": 45},
               "varnish": {"index": {"cauchy": {"a": 1.5, "b_um2": 0.004}}}, "light": {"type": "point", "distance": 100, "sample_radius": 1},
               "geometry": [{"incidence_deg": 45, "observation_deg": 40, "azimuth_deg": 10}], "wavelengths_nm": {"start": 400, "stop": 700, "step": 50},
               "illuminant": {"wavelengths_nm": [380, 780], "values": [1, 2]}, "observer": "CIE1964_10"}),
        json!({"pairs": [{"lab1": [50, 2, -3], "lab2": [40, 0, 0]}]}),
        // A colour request with its spectrum (radiance_factor and the
        // SPECTRAL_NM_xxx columns), by ASTM E308 weights.
        json!({"material": {"metal": "cu"}, "roughness": {"m": 0.2}, "varnish": {"index": 1.5},
               "geometry": {"incidence_deg": 45, "observation_deg": {"start": 0, "stop": 30, "step": 30}},
               "illuminant": "D65", "wavelengths_nm": {"start": 380, "stop": 780, "step": 20},
               "method": "astm-e308", "include_spectrum": true}),
        // A multi-angle request (no geometry: its six are fixed).
        json!({"material": {"metal": "al"}, "roughness": {"m": 0.15}, "varnish": {"index": 1.5},
               "illuminant": "D50", "wavelengths_nm": {"start": 400, "stop": 700, "step": 20}}),
        // `fast` precision: float32 values, '<f4' in `.npy`.
        json!({"material": {"metal": "au"}, "roughness": {"m": 0.1}, "precision": "fast",
               "geometry": {"incidence_deg": 30, "observation_deg": {"start": 0, "stop": 80, "step": 10}},
               "wavelengths_nm": {"start": 400, "stop": 700, "step": 50}}),
        // Absorbing layers of every form and a print of a transparent and an
        // opaque ink, under an extended source (A per ray).
        json!({"material": {"metal": "al"}, "roughness": {"m": 0.1}, "varnish": {"index": 1.5, "layers": [
                   {"optical_depth": {"wavelengths_nm": [380, 780], "values": [1.0, 0.1]}},
                   {"alpha_per_um": 0.05, "thickness_um": 4}, {"internal_transmittance": 0.9}]},
               "print": {"inks": [{"name": "white", "albedo": 0.85, "coverage": 0.3},
                                  {"name": "cyan", "optical_depth": 0.8, "coverage": 0.5}]},
               "light": {"type": "extended", "incidence_range_deg": [40, 50]},
               "geometry": {"incidence_deg": 45, "observation_deg": {"start": 0, "stop": 60, "step": 30}},
               "wavelengths_nm": {"start": 400, "stop": 700, "step": 100}}),
        // A fit (few evaluations, so that its mutations stay cheap).
        json!({"scene": {"material": {"metal": "au"}, "roughness": {"m": 0.2}, "varnish": {"index": 1.5}},
               "free": ["m", "varnish_index"], "max_evaluations": 200,
               "wavelengths_nm": {"start": 400, "stop": 700, "step": 50},
               "measurements": [{"aspecular_deg": 15, "lab": [120, 10, 40]}, {"aspecular_deg": 45, "lab": [40, 5, 20]},
                                {"aspecular_deg": 110, "xyz": [1, 1, 0.5], "weight": 2}]}),
    ]
}

/// A JSON pointer to every member of `v`.
fn pointers(v: &Value, prefix: String, out: &mut Vec<String>) {
    match v {
        Value::Object(m) => {
            for (k, child) in m {
                let p = format!("{prefix}/{k}");
                out.push(p.clone());
                pointers(child, p, out);
            }
        }
        Value::Array(a) => {
            for (i, child) in a.iter().enumerate() {
                let p = format!("{prefix}/{i}");
                out.push(p.clone());
                pointers(child, p, out);
            }
        }
        _ => {}
    }
}

fn config() -> ProptestConfig {
    let cases = std::env::var("PROPTEST_CASES")
        .ok()
        .and_then(|c| c.parse().ok())
        .unwrap_or(10_000);
    ProptestConfig {
        cases,
        failure_persistence: None,
        ..ProptestConfig::default()
    }
}

proptest! {
    #![proptest_config(config())]

    #[test]
    fn arbitrary_bytes_are_refused_cleanly(bytes in prop::collection::vec(any::<u8>(), 0..200), formats in 0..8u8) {
        run_all(&bytes, formats)?;
    }

    #[test]
    fn arbitrary_json_is_refused_or_answered(v in arbitrary_json(), formats in 0..8u8) {
        run_all(v.to_string().as_bytes(), formats)?;
    }

    #[test]
    fn nearly_valid_requests_are_refused_or_answered(seed in 0..SEEDS, pick in any::<prop::sample::Index>(), value in arbitrary_json(), formats in 0..8u8) {
        let mut body = seeds()[seed].clone();
        let mut ptrs = Vec::new();
        pointers(&body, String::new(), &mut ptrs);
        let p = pick.get(&ptrs);
        *body.pointer_mut(p).unwrap() = value;
        run_all(body.to_string().as_bytes(), formats)?;
    }
}

/// The number of seeds.
const SEEDS: usize = 9;

/// Every seed is answered by the endpoint it is written for, in every
/// format, and each answer passes its checks (so the checks read real
/// answers, not only refusals).
#[test]
fn the_seeds_are_valid_requests_and_their_answers_pass_the_checks() {
    let seeds = seeds();
    assert_eq!(seeds.len(), SEEDS);
    let kinds: [&[Kind]; SEEDS] = [
        &[Kind::Brdf { npy: false }, Kind::Brdf { npy: true }],
        &[Kind::Brdf { npy: false }, Kind::Brdf { npy: true }],
        &[Kind::Color { cgats: false }, Kind::Color { cgats: true }],
        &[Kind::Difference],
        &[Kind::Color { cgats: false }, Kind::Color { cgats: true }],
        &[
            Kind::Multiangle { cgats: false },
            Kind::Multiangle { cgats: true },
        ],
        &[Kind::Brdf { npy: false }, Kind::Brdf { npy: true }],
        &[
            Kind::Brdf { npy: false },
            Kind::Brdf { npy: true },
            Kind::Color { cgats: false },
            Kind::Color { cgats: true },
        ],
        &[Kind::Fit],
    ];
    for (seed, kinds) in seeds.iter().zip(kinds) {
        let body = seed.to_string();
        for &kind in kinds {
            let bytes = answer(body.as_bytes(), kind)
                .unwrap_or_else(|e| panic!("{kind:?} refused {body}: {}", e.message));
            check_bytes(&bytes, kind).unwrap_or_else(|e| panic!("{kind:?} of {body}: {e}"));
        }
    }
    // The answers of the spectral, fast and multi-angle seeds carry what
    // their checks are for.
    let text = String::from_utf8(
        answer(seeds[4].to_string().as_bytes(), Kind::Color { cgats: true }).unwrap(),
    )
    .unwrap();
    assert!(text.contains("SPECTRAL_NM_"), "{text}");
    let json: Value = serde_json::from_slice(
        &answer(
            seeds[4].to_string().as_bytes(),
            Kind::Color { cgats: false },
        )
        .unwrap(),
    )
    .unwrap();
    assert!(json["results"][0]["radiance_factor"].is_array());
    let npy = answer(seeds[6].to_string().as_bytes(), Kind::Brdf { npy: true }).unwrap();
    assert!(String::from_utf8_lossy(&npy[..128]).contains("'<f4'"));
    let json: Value = serde_json::from_slice(
        &answer(seeds[1].to_string().as_bytes(), Kind::Brdf { npy: false }).unwrap(),
    )
    .unwrap();
    assert!(json["results"][0]["varnish_specular"].is_array());
}

/// The checks fail on answers that break what they check: each broken copy
/// of a real answer is refused.
#[test]
fn the_checks_refuse_broken_answers() {
    let seeds = seeds();
    let body = |i: usize| seeds[i].to_string();
    // JSON: a null (a NaN once serialised), a negative BRDF, R_s > 1.
    let brdf =
        String::from_utf8(answer(body(1).as_bytes(), Kind::Brdf { npy: false }).unwrap()).unwrap();
    let v: Value = serde_json::from_str(&brdf).unwrap();
    let mut broken = v.clone();
    broken["plan"]["compute_ms"] = Value::Null;
    assert!(check_json(broken.to_string().as_bytes(), Kind::Brdf { npy: false }).is_err());
    let mut broken = v.clone();
    broken["results"][0]["brdf"][0] = json!(-1e-300);
    assert!(check_json(broken.to_string().as_bytes(), Kind::Brdf { npy: false }).is_err());
    let mut broken = v.clone();
    broken["results"][0]["varnish_specular"][0] = json!(1.5);
    assert!(check_json(broken.to_string().as_bytes(), Kind::Brdf { npy: false }).is_err());
    // Colour JSON: sRGB out of [0, 1], in_gamut inconsistent, L* < 0, β < 0.
    let color: Value =
        serde_json::from_slice(&answer(body(4).as_bytes(), Kind::Color { cgats: false }).unwrap())
            .unwrap();
    for (ptr, bad) in [
        ("/results/0/srgb/1", json!(1.01)),
        (
            "/results/0/in_gamut",
            json!(!color["results"][0]["in_gamut"].as_bool().unwrap()),
        ),
        ("/results/0/lab/0", json!(-0.5)),
        ("/results/0/radiance_factor/3", json!(-0.1)),
        ("/results/0/lch/2", json!(360.0)),
    ] {
        let mut broken = color.clone();
        *broken.pointer_mut(ptr).unwrap() = bad;
        assert!(
            check_json(broken.to_string().as_bytes(), Kind::Color { cgats: false }).is_err(),
            "{ptr}"
        );
    }
    // Multi-angle: an unexplained null flop index; difference: ΔE < 0.
    let multi: Value = serde_json::from_slice(
        &answer(body(5).as_bytes(), Kind::Multiangle { cgats: false }).unwrap(),
    )
    .unwrap();
    let mut broken = multi.clone();
    broken["flop_index"] = Value::Null;
    assert!(check_json(
        broken.to_string().as_bytes(),
        Kind::Multiangle { cgats: false }
    )
    .is_err());
    broken["flop_index"] = json!(-1.0);
    assert!(check_json(
        broken.to_string().as_bytes(),
        Kind::Multiangle { cgats: false }
    )
    .is_err());
    let diff = json!({"results": [{"de2000": -0.1, "de76": 1.0}]});
    assert!(check_json(diff.to_string().as_bytes(), Kind::Difference).is_err());
    // CGATS: a NaN, an infinity, a wrong NUMBER_OF_SETS, a missing keyword.
    let cgats = String::from_utf8(answer(body(4).as_bytes(), Kind::Color { cgats: true }).unwrap())
        .unwrap();
    let kind = Kind::Color { cgats: true };
    let data_line = cgats
        .lines()
        .skip_while(|l| *l != "BEGIN_DATA")
        .nth(1)
        .unwrap();
    let last_cell = data_line.rsplit(' ').next().unwrap();
    let with_last = |x: &str| {
        cgats.replacen(
            data_line,
            &format!(
                "{} {x}",
                &data_line[..data_line.len() - last_cell.len() - 1]
            ),
            1,
        )
    };
    assert!(check_cgats(with_last("NaN").as_bytes(), kind).is_err());
    assert!(check_cgats(with_last("inf").as_bytes(), kind).is_err());
    assert!(
        check_cgats(with_last("-0.5").as_bytes(), kind).is_err(),
        "a negative spectral value"
    );
    let sets = cgats
        .lines()
        .find(|l| l.starts_with("NUMBER_OF_SETS"))
        .unwrap();
    assert!(check_cgats(cgats.replace(sets, "NUMBER_OF_SETS 9").as_bytes(), kind).is_err());
    assert!(check_cgats(cgats.replace("CREATED", "CREATE").as_bytes(), kind).is_err());
    // .npy: a NaN and a negative value in the data, a cut-short array.
    for npy_seed in [1, 6] {
        let npy = answer(body(npy_seed).as_bytes(), Kind::Brdf { npy: true }).unwrap();
        let size = if String::from_utf8_lossy(&npy[..128]).contains("'<f4'") {
            4
        } else {
            8
        };
        let last = npy.len() - size;
        for bad in [f64::NAN, -1.0, f64::INFINITY] {
            let mut broken = npy.clone();
            if size == 8 {
                broken[last..].copy_from_slice(&bad.to_le_bytes());
            } else {
                broken[last..].copy_from_slice(&(bad as f32).to_le_bytes());
            }
            assert!(check_npy(&broken).is_err(), "{bad}");
        }
        assert!(check_npy(&npy[..npy.len() - 1]).is_err());
    }
}
