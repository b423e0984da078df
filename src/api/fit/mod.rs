//! `POST /v1/fit` (openapi/glint.yaml, docs/fit.md): measurements in, the
//! scene that reproduces them out. The request names the free parameters;
//! everything else is the request's scene. Each measurement is predicted
//! by the colour pipeline of `/v1/color` (the same viewing, weights and
//! engine), and [`crate::fit::solve`] minimises
//!
//! * ΔE₀₀² summed over measurements (CIELAB or XYZ input), as the three
//!   components of [`delta_e_2000_components`], or
//! * the squared spectral difference, each spectrum's mean over its
//!   wavelengths (spectra: the spectral RMS),
//!
//! each measurement weighted, from three deterministic starts (and, with
//! `metal` free, for every candidate metal), keeping the best.

mod answer;
pub mod free;
pub mod measurements;

use std::collections::HashMap;
use std::sync::atomic::{AtomicBool, Ordering};
use std::sync::Arc;

use serde_json::{json, Value as Json};

use self::free::Free;
use self::measurements::{parse_measurements, DocumentViewing, Measurement};
use super::color::{parse_illuminant, ColorCache, ViewingJson};
use super::error::ApiError;
use super::json::{choice, parse_body, Obj, Value};
use super::limits::Limits;
use super::request::{
    build_job_with, check_light_geometry, estimated_work, parse_scene, parse_wavelengths, Material,
    Scene, SCENE_KEYS,
};
use crate::color::cie::{Observer, StandardIlluminant};
use crate::color::cielab::xyz_to_lab;
use crate::color::difference::delta_e_2000_components;
use crate::color::tristimulus::{Illuminant, Method, WeightsError};
use crate::color::viewing::{colors, ColorResult, Needed, Viewing};
use crate::engine::FitCache;
use crate::fit::{solve, Solution};
use crate::model::{Geometry, IndexSamples};
use crate::spectral::{Database, MetalTable};

/// Evaluations of the scene a fit may use by default, and at most.
pub const DEFAULT_EVALUATIONS: usize = 20_000;
/// The most a request may ask for.
pub const MAX_EVALUATIONS: usize = 200_000;
/// Starts per candidate metal: the free parameters' three
/// ([`free::Free::starts`]) and, with a slope free, the best point of a
/// scan of the slopes ([`free::Free::slope_scan`]).
const STARTS: usize = 4;
/// Aspecular angles of the predicted multi-angle values: the six of a
/// multi-angle instrument and the near-specular 5° and 10° it cannot
/// measure, at 45° incidence.
pub const PREDICTED_ASPECULAR_DEG: [f64; 8] = [-15.0, 5.0, 10.0, 15.0, 25.0, 45.0, 75.0, 110.0];

/// Members of a fit request.
const KEYS: [&str; 10] = [
    "scene",
    "free",
    "metals",
    "measurements",
    "illuminant",
    "observer",
    "method",
    "wavelengths_nm",
    "objective",
    "max_evaluations",
];

/// How the measurements are compared with the predictions.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
enum Objective {
    /// ΔE₀₀ per measurement.
    De2000,
    /// RMS of the radiance-factor difference per measurement.
    SpectralRms,
}

/// The body of a fit as it arrived: JSON, or a CGATS / CxF3 document with
/// the rest of the request in the `request` query parameter.
pub enum FitBody<'a> {
    /// `application/json`.
    Json(&'a [u8]),
    /// `application/x-cgats` (`cgats`) or `application/xml` (`cxf`), and
    /// the query string.
    Document {
        /// `"cgats"` or `"cxf"`.
        format: &'static str,
        /// The document.
        text: &'a [u8],
        /// The URI's query, if any.
        query: Option<&'a str>,
    },
}

/// The JSON request of a document body: `?request=<JSON>` (URL-encoded)
/// with `measurements` set to the document; without `request`, the
/// scene's metal and isotropic m are free, among every database metal.
fn request_of_document(
    format: &str,
    text: &[u8],
    query: Option<&str>,
) -> Result<Vec<u8>, ApiError> {
    let text = std::str::from_utf8(text).map_err(|_| {
        ApiError::invalid(
            "measurements",
            format!("the {format} document is not UTF-8 text"),
        )
    })?;
    let params: HashMap<String, String> = match query {
        None => HashMap::new(),
        Some(q) => {
            let uri: axum::http::Uri = format!("/?{q}")
                .parse()
                .map_err(|_| ApiError::invalid("request", "the query string is malformed"))?;
            axum::extract::Query::<HashMap<String, String>>::try_from_uri(&uri)
                .map_err(|e| {
                    ApiError::invalid("request", format!("the query string is malformed: {e}"))
                })?
                .0
        }
    };
    let mut request: Json = match params.get("request") {
        Some(r) => serde_json::from_str(r).map_err(|e| {
            ApiError::invalid(
                "request",
                format!("the request query parameter is not valid JSON: {e}"),
            )
        })?,
        None => json!({
            "scene": {"material": {"metal": "au"}, "roughness": {"m": 0.1}},
            "free": ["metal", "m"],
        }),
    };
    let Some(obj) = request.as_object_mut() else {
        return Err(ApiError::invalid(
            "request",
            "the request query parameter must be a JSON object",
        ));
    };
    if obj.contains_key("measurements") {
        return Err(ApiError::invalid(
            "request.measurements",
            format!(
                "the measurements are the {format} body: the request parameter must not have them"
            ),
        ));
    }
    obj.insert("measurements".into(), json!({ format: text }));
    Ok(serde_json::to_vec(&request).unwrap_or_default())
}

/// What a request is, parsed and checked: nothing is evaluated yet.
struct Prepared {
    scene: Scene,
    scene_json: Json,
    free: Free,
    candidates: Vec<Candidate>,
    measurements: Vec<Measurement>,
    objective: Objective,
    viewing: Viewing,
    max_evaluations: usize,
}

/// A material the fit tries.
struct Candidate {
    material: Material,
    /// The database id, when `metal` is free.
    id: Option<String>,
}

/// Answers a fit with the state's caches, checking `cancel` between
/// evaluations.
pub fn fit_response(
    body: FitBody,
    db: &Database,
    limits: &Limits,
    cache: &ColorCache,
    fits: &FitCache,
    cancel: &AtomicBool,
) -> Result<Vec<u8>, ApiError> {
    let owned;
    let bytes = match body {
        FitBody::Json(b) => b,
        FitBody::Document {
            format,
            text,
            query,
        } => {
            owned = request_of_document(format, text, query)?;
            &owned
        }
    };
    let prepared = prepare(bytes, db, limits, cache)?;
    let answer = run(&prepared, limits, cache, fits, cancel)?;
    serde_json::to_vec(&answer).map_err(|_| ApiError::internal())
}

fn prepare(
    bytes: &[u8],
    db: &Database,
    limits: &Limits,
    cache: &ColorCache,
) -> Result<Prepared, ApiError> {
    let map = parse_body(bytes)?;
    let obj = Obj::root(&map);
    obj.only(&KEYS)?;
    let scene_obj = Obj::new(
        obj.required("scene", "the scene with starting values, as for /v1/color")?,
        "scene",
    )?;
    scene_obj.only(&SCENE_KEYS)?;
    let scene = parse_scene(&scene_obj, db).map_err(in_scene)?;
    let scene_json: Json = serde_json::from_slice::<Json>(bytes)
        .ok()
        .and_then(|mut v| v.get_mut("scene").map(Json::take))
        .unwrap_or(Json::Null);
    let free = Free::parse(
        obj.required("free", "the names of the parameters to fit")?,
        &scene,
    )?;
    let candidates = candidates(&obj, &free, &scene, db)?;
    let (measurements, document) =
        parse_measurements(obj.required("measurements", "the measurements to fit")?)?;
    let objective = objective(&obj, &measurements)?;
    let viewing = viewing(&obj, &document, &measurements, objective, limits, cache)?;
    let max_evaluations = match obj.opt_number("max_evaluations", "a number of evaluations")? {
        None => DEFAULT_EVALUATIONS,
        Some(n) if (100.0..=MAX_EVALUATIONS as f64).contains(&n) && n.fract() == 0.0 => n as usize,
        Some(n) => {
            return Err(ApiError::invalid(
                "max_evaluations",
                format!(
                "max_evaluations = {n} must be a whole number between 100 and {MAX_EVALUATIONS}"
            ),
            ))
        }
    };
    check_data(&measurements, &free, objective, &viewing)?;
    // The light against each measurement's incidence (an extended source's
    // range), named as the measurement.
    let geometries = planes_of(&measurements)?;
    let mut all = vec![Geometry::new_unchecked(0.0, 0.0, 0.0); measurements.len()];
    for plane in &geometries {
        for (&i, g) in plane.indices.iter().zip(&plane.geometries) {
            all[i] = *g;
        }
    }
    check_light_geometry(&scene.light, &all).map_err(|mut e| {
        e.field = e.field.map(|f| f.replacen("geometry", "measurements", 1));
        e
    })?;
    Ok(Prepared {
        scene,
        scene_json,
        free,
        candidates,
        measurements,
        objective,
        viewing,
        max_evaluations,
    })
}

/// An error of the scene's own fields, named under `scene` as the request
/// has them (the scene's parser names some from the scene's root).
fn in_scene(mut e: ApiError) -> ApiError {
    if let Some(f) = &e.field {
        if !f.starts_with("scene") {
            e.field = Some(format!("scene.{f}"));
        }
    }
    e
}

/// The materials to try: every listed (or database) metal with `metal`
/// free, the scene's own otherwise.
fn candidates(
    obj: &Obj,
    free: &Free,
    scene: &Scene,
    db: &Database,
) -> Result<Vec<Candidate>, ApiError> {
    if !free.metal {
        if obj.has("metals") {
            return Err(ApiError::invalid(
                "metals",
                "metals lists the candidates of a free metal: add \"metal\" to free",
            ));
        }
        return Ok(vec![Candidate {
            material: scene.material.clone(),
            id: None,
        }]);
    }
    let tables: Vec<Arc<MetalTable>> = match obj.get("metals") {
        None => db.iter().cloned().collect(),
        Some(Value::Array(ids)) if !ids.is_empty() => ids
            .iter()
            .enumerate()
            .map(|(i, v)| {
                let path = format!("metals[{i}]");
                let id = v.as_str().ok_or_else(|| {
                    ApiError::invalid(&path, "each metal is a database id (GET /v1/metals)")
                })?;
                db.get(id).cloned().ok_or_else(|| {
                    ApiError::invalid(
                        &path,
                        format!(
                            "unknown metal '{id}'; known ids: {}",
                            db.ids().collect::<Vec<_>>().join(", ")
                        ),
                    )
                })
            })
            .collect::<Result<_, _>>()?,
        Some(_) => {
            return Err(ApiError::invalid(
                "metals",
                "metals must be a non-empty list of database ids",
            ))
        }
    };
    Ok(tables
        .into_iter()
        .map(|t| Candidate {
            id: Some(t.id.clone()),
            material: Material::Metal(t),
        })
        .collect())
}

fn objective(obj: &Obj, measurements: &[Measurement]) -> Result<Objective, ApiError> {
    let colorimetric = measurements
        .iter()
        .all(|m| m.lab.is_some() || m.xyz.is_some());
    let spectral = measurements.iter().all(|m| m.spectrum.is_some());
    match obj.opt_choice("objective", &["de2000", "spectral_rms"])? {
        Some("de2000") if !colorimetric => Err(ApiError::invalid(
            "objective",
            "de2000 needs lab or xyz in every measurement",
        )),
        Some("spectral_rms") if !spectral => Err(ApiError::invalid(
            "objective",
            "spectral_rms needs a spectrum in every measurement",
        )),
        Some("spectral_rms") => Ok(Objective::SpectralRms),
        Some(_) => Ok(Objective::De2000),
        None if colorimetric => Ok(Objective::De2000),
        None if spectral => Ok(Objective::SpectralRms),
        None => Err(ApiError::invalid(
            "measurements",
            "the measurements mix colorimetric (lab, xyz) and spectral ones: every measurement needs lab or xyz, or every one a spectrum",
        )),
    }
}

/// The viewing: the request's illuminant and observer, else the
/// document's, else D50 and 2°; the spectra's own wavelengths for a
/// spectral fit.
fn viewing(
    obj: &Obj,
    document: &DocumentViewing,
    measurements: &[Measurement],
    objective: Objective,
    limits: &Limits,
    cache: &ColorCache,
) -> Result<Viewing, ApiError> {
    let illuminant = match (obj.get("illuminant"), &document.illuminant) {
        (Some(v), _) => parse_illuminant(Some(v))?,
        (None, Some(name)) => {
            let found = StandardIlluminant::ALL
                .iter()
                .find(|(n, _)| n.eq_ignore_ascii_case(name));
            match found {
                Some((_, s)) => Illuminant::Standard(*s),
                None => {
                    return Err(ApiError::invalid(
                        "illuminant",
                        format!("the document's illuminant '{name}' is not one Glint has; give \"illuminant\" in the request"),
                    ))
                }
            }
        }
        (None, None) => Illuminant::Standard(StandardIlluminant::D50),
    };
    let observer_name = match obj.get("observer") {
        Some(v) => Some(choice(v, "observer", &Observer::NAMES)?.to_string()),
        None => document.observer.clone(),
    };
    let observer = match observer_name.as_deref() {
        None => Observer::Cie1931,
        Some(name) => match Observer::from_name(name) {
            Some(observer) => observer,
            None => {
                return Err(ApiError::invalid(
                    "observer",
                    format!("the document's observer '{name}' is neither 2° nor 10°; give \"observer\" in the request"),
                ))
            }
        },
    };
    let method = match obj.opt_choice("method", &["integrate", "astm-e308"])? {
        Some("astm-e308") => Method::AstmE308,
        _ => Method::Integrate,
    };
    let listed = match objective {
        Objective::SpectralRms => {
            if obj.has("wavelengths_nm") {
                return Err(ApiError::invalid("wavelengths_nm", "a spectral fit is evaluated at the spectra's own wavelengths: leave wavelengths_nm out"));
            }
            let grid = &measurements[0]
                .spectrum
                .as_ref()
                .expect("spectral objective")
                .0;
            if let Some(m) = measurements
                .iter()
                .find(|m| &m.spectrum.as_ref().unwrap().0 != grid)
            {
                return Err(ApiError::invalid(
                    format!("{}.spectrum.wavelengths_nm", m.field),
                    "every spectrum of a fit must be on the same wavelengths (those of the first)",
                ));
            }
            if grid.len() > limits.max_wavelengths {
                return Err(ApiError::too_large(format!(
                    "the spectra have {} wavelengths; at most {}",
                    grid.len(),
                    limits.max_wavelengths
                )));
            }
            Some(grid.clone())
        }
        Objective::De2000 => match obj.get("wavelengths_nm") {
            Some(v) => Some(parse_wavelengths(v, limits.max_wavelengths)?),
            None => None,
        },
    };
    Viewing::new(illuminant, observer, method, listed, cache).map_err(|e| {
        let field = match e {
            WeightsError::IlluminantRange(..) | WeightsError::Dark => "illuminant",
            _ if objective == Objective::SpectralRms => "measurements",
            _ => "wavelengths_nm",
        };
        ApiError::invalid(field, e.to_string())
    })
}

/// Refuses data that cannot determine the free parameters: one geometry,
/// or fewer values than parameters.
fn check_data(
    measurements: &[Measurement],
    free: &Free,
    objective: Objective,
    viewing: &Viewing,
) -> Result<(), ApiError> {
    let mut geometries: Vec<[f64; 4]> = measurements
        .iter()
        .map(|m| {
            let (theta, phi) = m.observation();
            [m.incidence_deg, theta, phi, m.azimuth_deg.rem_euclid(360.0)]
        })
        .collect();
    geometries.sort_by(|a, b| a.partial_cmp(b).unwrap_or(std::cmp::Ordering::Equal));
    geometries.dedup();
    if geometries.len() < 2 {
        return Err(ApiError::invalid(
            "measurements",
            format!(
                "all {} measurements are at one geometry (incidence {}°, aspecular {}°): a fit needs at least two geometries to tell the parameters apart",
                measurements.len(),
                measurements[0].incidence_deg,
                measurements[0].aspecular_deg
            ),
        ));
    }
    let per = match objective {
        Objective::De2000 => 3,
        Objective::SpectralRms => viewing.weights.wavelengths_nm.len(),
    };
    let data = measurements.len() * per;
    let p = free.slots.len();
    if p > data {
        return Err(ApiError::invalid(
            "free",
            format!("{p} free parameters but only {data} measured values: free fewer parameters or add measurements"),
        ));
    }
    Ok(())
}

/// The scene of one candidate, its index on the evaluated wavelengths and
/// the measurements' geometries grouped by plane azimuth.
struct Context<'a> {
    scene: Scene,
    index: IndexSamples,
    free: &'a Free,
    needed: Arc<Needed<ViewingJson>>,
    include_spectrum: bool,
    limits: &'a Limits,
    fits: &'a FitCache,
    cancel: &'a AtomicBool,
}

impl Context<'_> {
    /// The colours at `geometries`, all seen in a plane of incidence at
    /// `azimuth_deg` on the sample, at parameters `x`.
    fn colors_at(
        &self,
        x: &[f64],
        planes: &[Plane],
        count: usize,
    ) -> Result<Vec<ColorResult>, ApiError> {
        if self.cancel.load(Ordering::Relaxed) {
            return Err(ApiError::timeout(self.limits.timeout_s));
        }
        let terms = Arc::new(self.free.terms(&self.index, &self.scene, x)?);
        let roughness = self.free.roughness(&self.scene.surface.roughness, x)?;
        let mut scene = self.scene.clone();
        scene.surface.varnish = self.free.varnish(self.scene.surface.varnish, x)?;
        let mut out: Vec<Option<ColorResult>> = vec![None; count];
        for plane in planes {
            // The instrument's plane at α on the sample: in its frame the
            // strokes lie at σ − α.
            scene.surface.roughness = roughness.rotated_by(-plane.azimuth_deg);
            let request = build_job_with(
                &scene,
                plane.geometries.clone(),
                &self.needed.evaluated,
                Some(terms.clone()),
                self.limits,
                false,
            )
            .map_err(in_scene)?;
            let (results, _) = colors(
                &request.job,
                self.fits,
                &self.needed,
                self.include_spectrum,
                self.cancel,
            )
            .map_err(|_| ApiError::timeout(self.limits.timeout_s))?;
            for (&i, r) in plane.indices.iter().zip(results) {
                out[i] = Some(r);
            }
        }
        Ok(out
            .into_iter()
            .map(|r| r.expect("every index is in one group"))
            .collect())
    }
}

/// The geometries seen in one plane of incidence on the sample.
struct Plane {
    /// The plane's azimuth α on the sample, degrees in [0, 360).
    azimuth_deg: f64,
    /// Which measurements (or predictions) they are.
    indices: Vec<usize>,
    /// Their geometries in the plane's frame.
    geometries: Vec<Geometry>,
}

/// The measurements' geometries grouped by plane azimuth.
fn planes_of(measurements: &[Measurement]) -> Result<Vec<Plane>, ApiError> {
    let mut planes: Vec<Plane> = Vec::new();
    for (i, m) in measurements.iter().enumerate() {
        let (theta, phi) = m.observation();
        let g = Geometry::new(m.incidence_deg, theta, phi)
            .map_err(|e| ApiError::from_model_at(e, &m.field))?;
        let alpha = m.azimuth_deg.rem_euclid(360.0);
        match planes.iter_mut().find(|p| p.azimuth_deg == alpha) {
            Some(p) => {
                p.indices.push(i);
                p.geometries.push(g);
            }
            None => planes.push(Plane {
                azimuth_deg: alpha,
                indices: vec![i],
                geometries: vec![g],
            }),
        }
    }
    Ok(planes)
}

/// What a fit spent, over every start and candidate.
#[derive(Debug, Default)]
struct Effort {
    /// Evaluations of the scene (each predicts every measurement).
    evaluations: usize,
    /// Jacobians of the minimiser.
    iterations: usize,
    /// Starts run.
    starts: usize,
}

/// The best fit of one candidate, by its index.
struct CandidateFit {
    candidate: usize,
    solution: Solution,
}

fn run(
    p: &Prepared,
    limits: &Limits,
    cache: &ColorCache,
    fits: &FitCache,
    cancel: &AtomicBool,
) -> Result<Json, ApiError> {
    let include_spectrum = p.objective == Objective::SpectralRms;
    let needed = p
        .viewing
        .evaluation(cache, p.scene.tolerance, include_spectrum, None, |_| {
            Err::<crate::model::SpectralTerms, ApiError>(ApiError::internal())
        })?
        .needed;
    let planes = planes_of(&p.measurements)?;
    let all: Vec<Geometry> = planes
        .iter()
        .flat_map(|p| p.geometries.iter().copied())
        .collect();
    // The fit's whole cost, known before any of it is spent.
    let per_evaluation = estimated_work(&p.scene, &all, needed.evaluated.len(), limits);
    let work = per_evaluation * p.max_evaluations as f64;
    if work > limits.max_work {
        return Err(ApiError::too_large(format!(
            "the fit may need {} evaluations of {per_evaluation:.3e} each, {work:.3e} in all; the limit is {:.1e} — lower max_evaluations, list fewer metals, or fit with a narrower source",
            p.max_evaluations, limits.max_work
        )));
    }
    let runs = p.candidates.len() * STARTS;
    let budget = (p.max_evaluations / runs).max(1);
    let targets: Vec<[f64; 3]> = p
        .measurements
        .iter()
        .map(|m| {
            m.lab
                .or_else(|| m.xyz.map(|xyz| xyz_to_lab(xyz, needed.weights.white)))
                .unwrap_or([0.0; 3])
        })
        .collect();
    let per = match p.objective {
        Objective::De2000 => 3,
        Objective::SpectralRms => needed.evaluated.len(),
    };
    let m = p.measurements.len() * per;
    // The context of one candidate: the request's scene with its material,
    // and the material's index on the evaluated wavelengths.
    let context_of = |material: &Material, index: IndexSamples| {
        let mut scene = p.scene.clone();
        scene.material = material.clone();
        Context {
            scene,
            index,
            free: &p.free,
            needed: needed.clone(),
            include_spectrum,
            limits,
            fits,
            cancel,
        }
    };
    let mut best: Option<CandidateFit> = None;
    let mut tried: Vec<Json> = Vec::new();
    let mut effort = Effort::default();
    for (c, candidate) in p.candidates.iter().enumerate() {
        let index = match candidate
            .material
            .sample(&needed.evaluated, "scene.material")
        {
            Ok(index) => index,
            // A candidate metal whose table misses the wavelengths is
            // skipped (never extrapolated); the scene's own is an error.
            Err(e) if candidate.id.is_some() => {
                tried.push(json!({"metal": candidate.id, "skipped": e.message}));
                continue;
            }
            Err(e) => return Err(e),
        };
        let context = context_of(&candidate.material, index);
        let residuals = |x: &[f64]| -> Result<Vec<f64>, ApiError> {
            let predicted = context.colors_at(x, &planes, p.measurements.len())?;
            let mut r = Vec::with_capacity(m);
            for ((meas, target), got) in p.measurements.iter().zip(&targets).zip(&predicted) {
                let w = meas.weight.sqrt();
                match p.objective {
                    Objective::De2000 => {
                        r.extend(delta_e_2000_components(*target, got.lab).map(|v| v * w));
                    }
                    Objective::SpectralRms => {
                        let values = &meas.spectrum.as_ref().expect("spectral objective").1;
                        let beta = got
                            .radiance_factor
                            .as_ref()
                            .expect("the spectrum is evaluated");
                        let scale = w / (values.len() as f64).sqrt();
                        r.extend(beta.iter().zip(values).map(|(b, v)| (b - v) * scale));
                    }
                }
            }
            Ok(r)
        };
        let mut candidate_best: Option<Solution> = None;
        // The lobe's width makes the objective multimodal in the slopes (a
        // narrow lobe can trade the near-specular angles against the far
        // ones): a coarse scan of them picks a fourth start in the right
        // valley, for the cost of a dozen evaluations.
        let mut starts = p.free.starts.clone();
        let scan = p.free.slope_scan();
        if !scan.is_empty() {
            let mut best_scan: Option<(f64, Vec<f64>)> = None;
            for x in scan {
                let r = residuals(&x)?;
                effort.evaluations += 1;
                let cost: f64 = r.iter().map(|v| v * v).sum();
                if best_scan.as_ref().is_none_or(|b| cost < b.0) {
                    best_scan = Some((cost, x));
                }
            }
            starts.extend(best_scan.map(|b| b.1));
        }
        effort.starts += starts.len();
        for start in &starts {
            let s = solve(&p.free.bounds, start, m, &residuals, budget)?;
            effort.evaluations += s.evaluations;
            effort.iterations += s.iterations;
            if candidate_best
                .as_ref()
                .is_none_or(|b| s.sum_of_squares < b.sum_of_squares)
            {
                candidate_best = Some(s);
            }
        }
        let s = candidate_best.expect("three starts");
        if candidate.id.is_some() {
            tried.push(json!({
                "metal": candidate.id,
                "rms": (s.sum_of_squares / p.measurements.len() as f64).sqrt(),
                "converged": s.termination.converged,
            }));
        }
        if best
            .as_ref()
            .is_none_or(|b| s.sum_of_squares < b.solution.sum_of_squares)
        {
            best = Some(CandidateFit {
                candidate: c,
                solution: s,
            });
        }
    }
    let Some(best) = best else {
        return Err(ApiError::invalid(
            "metals",
            format!(
                "no candidate metal's table covers the wavelengths {}–{} nm",
                needed.evaluated[0],
                needed.evaluated[needed.evaluated.len() - 1]
            ),
        ));
    };
    let candidate = &p.candidates[best.candidate];
    let s = &best.solution;
    let index = candidate
        .material
        .sample(&needed.evaluated, "scene.material")?;
    let context = context_of(&candidate.material, index);
    let predicted_at_measurements = context.colors_at(&s.x, &planes, p.measurements.len())?;
    let standard: Vec<Geometry> = PREDICTED_ASPECULAR_DEG
        .iter()
        .map(|&g| {
            let signed = 45.0 - g;
            Geometry::new_unchecked(45.0, signed.abs(), if signed >= 0.0 { 0.0 } else { 180.0 })
        })
        .collect();
    let standard_plane = [Plane {
        azimuth_deg: 0.0,
        indices: (0..standard.len()).collect(),
        geometries: standard,
    }];
    let predicted = context.colors_at(&s.x, &standard_plane, PREDICTED_ASPECULAR_DEG.len())?;
    Ok(answer::answer(
        p,
        candidate,
        s,
        &targets,
        &predicted_at_measurements,
        &predicted,
        tried,
        effort,
    ))
}
