//! `POST /v1/color` and `POST /v1/multiangle` (openapi/glint.yaml): the request parsed
//! into the colour domain ([`crate::color::viewing`]), the engine's job
//! built with the request's limits, and the answer as JSON (here),
//! CGATS.17 ([`crate::formats::cgats`]) or CxF3 ([`crate::formats::cxf`]).

use std::sync::atomic::AtomicBool;
use std::sync::{Arc, OnceLock};

use serde::ser::{SerializeStruct, Serializer};
use serde::Serialize;
use serde_json::value::RawValue;

use super::error::ApiError;
use super::json::{choice, kind, numbers, parse_body, Map, Obj, Value};
use super::limits::Limits;
use super::request::{
    build_job_with, estimated_work, parse_geometry, parse_scene, parse_wavelengths, Material,
    Scene, SCENE_KEYS,
};
use super::response::json_bytes;
use crate::color::cache::MetalKey;
use crate::color::cie::{Observer, StandardIlluminant};
use crate::color::multiangle::{
    flop_index, observation_of_aspecular, ASPECULAR_DEG, INCIDENCE_DEG,
};
use crate::color::tristimulus::{Illuminant, Method, TristimulusWeights, WeightsError};
use crate::color::viewing::{colors, default_color_grid, ColorResult, Needed, Rendering, Viewing};
use crate::color::ViewingCache;
use crate::engine::{FitCache, Plan};
use crate::formats::cgats::{color_table, iso8601_utc, multiangle_table};
use crate::formats::cxf::{self, cxf_grid, CXF_INCREMENTS_NM, MAX_OBJECTS};
use crate::model::Geometry;
use crate::spectral::{arange, check_table, Database};

/// Response format.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum Format {
    /// application/json.
    Json,
    /// application/x-cgats (CGATS.17 text).
    Cgats,
    /// application/xml (a CxF3 document; the spectrum is always evaluated).
    Cxf,
}

/// The colour routes' cache ([`crate::api::AppState`] owns one): the colour
/// domain's, with the JSON of each needed set kept beside it.
pub type ColorCache = ViewingCache<ViewingJson>;

/// The members of a JSON answer that depend only on the viewing and the
/// wavelengths it skips, serialised once with them: a cached viewing's
/// answer then formats only its own numbers.
pub struct ViewingJson {
    white_xyz: Box<RawValue>,
    wavelength_grid: Box<RawValue>,
    skipped_wavelengths_nm: Box<RawValue>,
}

impl Rendering for ViewingJson {
    fn render(w: &TristimulusWeights, skipped_nm: &[f64]) -> Self {
        let grid = &w.wavelengths_nm;
        ViewingJson {
            white_xyz: raw_json(&w.white),
            wavelength_grid: raw_json(&WavelengthGrid {
                start_nm: grid[0],
                stop_nm: grid[grid.len() - 1],
                count: grid.len(),
            }),
            skipped_wavelengths_nm: raw_json(&skipped_nm),
        }
    }
}

/// `value` as JSON text, to be written verbatim into answers.
fn raw_json(value: &impl Serialize) -> Box<RawValue> {
    serde_json::to_string(value)
        .and_then(RawValue::from_string)
        .expect("numbers and lists of numbers serialise")
}

/// The `illuminant` member (D50 when absent): a standard illuminant's name
/// or a custom SPD.
pub(super) fn parse_illuminant(v: Option<&Value>) -> Result<Illuminant, ApiError> {
    const NAMES: [&str; StandardIlluminant::ALL.len()] = {
        let mut names = [""; StandardIlluminant::ALL.len()];
        let mut i = 0;
        while i < names.len() {
            names[i] = StandardIlluminant::ALL[i].0;
            i += 1;
        }
        names
    };
    match v {
        None => Ok(Illuminant::Standard(StandardIlluminant::D50)),
        Some(v @ Value::Str(_)) => {
            let name = choice(v, "illuminant", &NAMES)?;
            Ok(Illuminant::Standard(StandardIlluminant::ALL.iter().find(|(n, _)| *n == name).unwrap().1))
        }
        Some(v @ Value::Object(_)) => {
            let o = Obj::new(v, "illuminant")?;
            o.only(&["wavelengths_nm", "values"])?;
            let w = numbers(o.required("wavelengths_nm", "ascending wavelengths in nm")?, "illuminant.wavelengths_nm", "nm")?;
            let s = numbers(o.required("values", "relative spectral power ≥ 0")?, "illuminant.values", "relative power")?;
            if w.len() != s.len() || w.len() < 2 {
                return Err(ApiError::invalid("illuminant", format!(
                    "illuminant.wavelengths_nm and illuminant.values must have equal lengths of at least 2 (got {} and {})",
                    w.len(),
                    s.len()
                )));
            }
            // Reuse the table check (ascending, finite) with the SPD as n > 0 stand-in.
            let ones = vec![1.0; w.len()];
            check_table(&w, &ones, &ones).map_err(|f| ApiError::invalid("illuminant.wavelengths_nm", format!("illuminant: {}", f.message)))?;
            if let Some(i) = s.iter().position(|&x| x < 0.0) {
                return Err(ApiError::invalid(format!("illuminant.values[{i}]"), "illuminant values must be ≥ 0"));
            }
            // Colour does not depend on the SPD's scale: divide by its peak
            // so that no sum can overflow or underflow.
            let peak = s.iter().cloned().fold(0.0, f64::max);
            if peak <= 0.0 {
                return Err(ApiError::invalid("illuminant.values", "the illuminant has no power: at least one value must be > 0"));
            }
            Ok(Illuminant::Custom {
                wavelengths_nm: w,
                values: s.iter().map(|v| v / peak).collect(),
            })
        }
        Some(other) => Err(ApiError::invalid(
            "illuminant",
            format!("illuminant must be one of {} or {{\"wavelengths_nm\": [...], \"values\": [...]}}, not {}", NAMES.join(", "), kind(other)),
        )),
    }
}

/// The grid of a CxF answer without `wavelengths_nm`: the JSON default's
/// range and, when its step is none CxF3 allows (the 4 nm of most
/// illuminants), the largest allowed step below it (2 nm, whose ΔE00 is
/// within the default's bound: BENCHMARKS.md, "Colour").
fn cxf_default_grid(illuminant: &Illuminant, method: Method) -> Vec<f64> {
    let (start, stop, step) = default_color_grid(illuminant, method);
    let step = CXF_INCREMENTS_NM
        .iter()
        .rev()
        .map(|&s| f64::from(s))
        .find(|&s| s <= step)
        .unwrap_or(1.0);
    arange(start, stop, step)
}

fn parse_viewing(
    obj: &Obj,
    limits: &Limits,
    cache: &ColorCache,
    format: Format,
) -> Result<Viewing, ApiError> {
    let illuminant = parse_illuminant(obj.get("illuminant"))?;
    let observer = obj
        .opt_choice("observer", &Observer::NAMES)?
        .and_then(Observer::from_name)
        .unwrap_or(Observer::Cie1931);
    let method = match obj.opt_choice("method", &["integrate", "astm-e308"])? {
        Some("astm-e308") => Method::AstmE308,
        _ => Method::Integrate,
    };
    let listed = match obj.get("wavelengths_nm") {
        Some(v) => Some(parse_wavelengths(v, limits.max_wavelengths)?),
        None if format == Format::Cxf => Some(cxf_default_grid(&illuminant, method)),
        None => None,
    };
    if format == Format::Cxf {
        // Written as they are: a grid CxF3 cannot hold is refused, never
        // resampled.
        if let Some(w) = &listed {
            cxf_grid(w)
                .map_err(|m| ApiError::invalid("wavelengths_nm", format!("format cxf: {m}")))?;
        }
    }
    Viewing::new(illuminant, observer, method, listed, cache).map_err(|e| {
        let field = match e {
            WeightsError::IlluminantRange(..) | WeightsError::Dark => "illuminant",
            _ => "wavelengths_nm",
        };
        ApiError::invalid(field, e.to_string())
    })
}

/// The colour of one geometry as a JSON result.
#[derive(Serialize)]
struct ColorRow<'a> {
    incidence_deg: f64,
    observation_deg: f64,
    azimuth_deg: f64,
    xyz: &'a [f64; 3],
    lab: &'a [f64; 3],
    lch: &'a [f64; 3],
    srgb: &'a [f64; 3],
    srgb_hex: &'a str,
    srgb_linear: &'a [f64; 3],
    in_gamut: bool,
    #[serde(skip_serializing_if = "Option::is_none")]
    radiance_factor: Option<&'a [f64]>,
}

/// The results of a /v1/color answer, each as a [`ColorRow`].
struct ColorRows<'a>(&'a [ColorResult]);

impl Serialize for ColorRows<'_> {
    fn serialize<S: Serializer>(&self, serializer: S) -> Result<S::Ok, S::Error> {
        serializer.collect_seq(self.0.iter().map(|r| ColorRow {
            incidence_deg: r.geometry.incidence_deg(),
            observation_deg: r.geometry.observation_deg(),
            azimuth_deg: r.geometry.azimuth_deg(),
            xyz: &r.xyz,
            lab: &r.lab,
            lch: &r.lch,
            srgb: &r.srgb.encoded,
            srgb_hex: r.srgb_hex.as_str(),
            srgb_linear: &r.srgb.linear,
            in_gamut: r.srgb.in_gamut,
            radiance_factor: r.radiance_factor.as_deref(),
        }))
    }
}

/// Colours of `geometries` under `viewing`, evaluating only the wavelengths
/// whose weights matter (all of them when the spectrum is asked for), with
/// the needed set and, for a database metal, its terms from `cache`, and
/// the fast path's fits of F from `fits`.
#[allow(clippy::too_many_arguments)]
fn evaluate(
    cache: &ColorCache,
    fits: &FitCache,
    scene: &Scene,
    geometries: Vec<Geometry>,
    viewing: &Viewing,
    include_spectrum: bool,
    limits: &Limits,
    cancel: &AtomicBool,
) -> Result<Colors, ApiError> {
    // The cache keeps a database metal's terms under a clear varnish; layers
    // and a print are the request's own.
    let metal = match &scene.material {
        Material::Metal(table) if scene.coating.is_empty() => Some(MetalKey {
            table,
            varnish: scene.surface.varnish.map(|v| v.index()),
        }),
        _ => None,
    };
    let evaluation = viewing.evaluation(cache, scene.tolerance, include_spectrum, metal, |w| {
        scene.spectral_terms(w)
    })?;
    let needed = evaluation.needed;
    let request = build_job_with(
        scene,
        geometries,
        &needed.evaluated,
        evaluation.terms,
        limits,
        false,
    )?;
    let (results, plan) = colors(&request.job, fits, &needed, include_spectrum, cancel)
        .map_err(|_| ApiError::timeout(limits.timeout_s))?;
    Ok(Colors {
        results,
        plan,
        needed,
    })
}

/// What [`evaluate`] gives: the colours, the engine's plan and the needed
/// set they were taken on.
struct Colors {
    results: Vec<ColorResult>,
    plan: Plan,
    needed: Arc<Needed<ViewingJson>>,
}

/// Why wavelengths were skipped, for the plan.
const SKIPPED_REASON: &str = "their illuminant × observer weights change X, Y and Z by less than a tenth of the tolerance, relative to the white";

/// The viewing part of a colour response. The grid is summarised by its
/// ends and count; the full list only comes with the spectrum it labels.
struct ViewingHeader<'a> {
    illuminant: &'static str,
    observer: &'static str,
    method: &'static str,
    json: &'a ViewingJson,
    wavelengths_nm: Option<&'a [f64]>,
}

impl<'a> ViewingHeader<'a> {
    fn new(v: &'a Viewing, needed: &'a Needed<ViewingJson>, with_wavelengths: bool) -> Self {
        ViewingHeader {
            illuminant: v.illuminant.name(),
            observer: v.observer.as_str(),
            method: method_name(v.method),
            json: &needed.rendering,
            wavelengths_nm: with_wavelengths.then_some(v.weights.wavelengths_nm.as_slice()),
        }
    }

    /// Members written by the bodies that carry the header (at their top
    /// level, first).
    const FIELDS: usize = 6;

    fn serialize_fields<S: SerializeStruct>(&self, s: &mut S) -> Result<(), S::Error> {
        s.serialize_field("illuminant", self.illuminant)?;
        s.serialize_field("observer", self.observer)?;
        s.serialize_field("method", self.method)?;
        s.serialize_field("white_xyz", &self.json.white_xyz)?;
        s.serialize_field("wavelength_grid", &self.json.wavelength_grid)?;
        match self.wavelengths_nm {
            Some(w) => s.serialize_field("wavelengths_nm", w),
            None => s.skip_field("wavelengths_nm"),
        }
    }
}

#[derive(Serialize)]
struct WavelengthGrid {
    start_nm: f64,
    stop_nm: f64,
    count: usize,
}

/// [`SKIPPED_REASON`] as a JSON string, escaped once.
fn skipped_reason() -> &'static RawValue {
    static REASON: OnceLock<Box<RawValue>> = OnceLock::new();
    REASON.get_or_init(|| raw_json(&SKIPPED_REASON))
}

/// The engine's plan plus the wavelengths colour skipped.
#[derive(Serialize)]
struct ColorPlan<'a> {
    #[serde(flatten)]
    plan: &'a Plan,
    skipped_wavelengths_nm: &'a RawValue,
    skipped_wavelengths_reason: &'static RawValue,
}

impl<'a> ColorPlan<'a> {
    fn new(plan: &'a Plan, needed: &'a Needed<ViewingJson>) -> Self {
        ColorPlan {
            plan,
            skipped_wavelengths_nm: &needed.rendering.skipped_wavelengths_nm,
            skipped_wavelengths_reason: skipped_reason(),
        }
    }
}

/// The /v1/color JSON body: the viewing header, then the results and plan.
struct ColorBody<'a> {
    viewing: ViewingHeader<'a>,
    results: ColorRows<'a>,
    plan: ColorPlan<'a>,
}

impl Serialize for ColorBody<'_> {
    fn serialize<S: Serializer>(&self, serializer: S) -> Result<S::Ok, S::Error> {
        let mut s = serializer.serialize_struct("ColorBody", ViewingHeader::FIELDS + 2)?;
        self.viewing.serialize_fields(&mut s)?;
        s.serialize_field("results", &self.results)?;
        s.serialize_field("plan", &self.plan)?;
        s.end()
    }
}

/// One aspecular angle of the /v1/multiangle JSON body.
#[derive(Serialize)]
struct MultiangleRow<'a> {
    aspecular_deg: f64,
    observation_deg: f64,
    azimuth_deg: f64,
    lab: [f64; 3],
    lch: [f64; 3],
    xyz: [f64; 3],
    srgb_hex: &'a str,
}

/// The /v1/multiangle JSON body: the viewing header, then the rest.
struct MultiangleBody<'a> {
    viewing: ViewingHeader<'a>,
    incidence_deg: f64,
    flop_index: Option<f64>,
    flop_index_note: Option<&'static str>,
    results: Vec<MultiangleRow<'a>>,
    plan: ColorPlan<'a>,
}

impl Serialize for MultiangleBody<'_> {
    fn serialize<S: Serializer>(&self, serializer: S) -> Result<S::Ok, S::Error> {
        let mut s = serializer.serialize_struct("MultiangleBody", ViewingHeader::FIELDS + 5)?;
        self.viewing.serialize_fields(&mut s)?;
        s.serialize_field("incidence_deg", &self.incidence_deg)?;
        s.serialize_field("flop_index", &self.flop_index)?;
        match self.flop_index_note {
            Some(note) => s.serialize_field("flop_index_note", note)?,
            None => s.skip_field("flop_index_note")?,
        }
        s.serialize_field("results", &self.results)?;
        s.serialize_field("plan", &self.plan)?;
        s.end()
    }
}

fn method_name(method: Method) -> &'static str {
    match method {
        Method::Integrate => "integrate",
        Method::AstmE308 => "astm-e308",
    }
}

fn include_spectrum(map: &Map) -> Result<bool, ApiError> {
    match map.get("include_spectrum") {
        None | Some(Value::Null) => Ok(false),
        Some(Value::Bool(b)) => Ok(*b),
        Some(other) => Err(ApiError::invalid(
            "include_spectrum",
            format!(
                "include_spectrum must be true or false, not {}",
                kind(other)
            ),
        )),
    }
}

/// Parses and validates a /v1/color body (cheap: no BRDF is evaluated); the
/// weights of a standard viewing come from `cache`.
pub fn prepare_color(
    body: &[u8],
    db: &Database,
    limits: &Limits,
    format: Format,
    cache: &ColorCache,
) -> Result<PreparedColor, ApiError> {
    let map = parse_body(body)?;
    let obj = Obj::root(&map);
    obj.only_among(&[
        &SCENE_KEYS,
        &[
            "geometry",
            "wavelengths_nm",
            "illuminant",
            "observer",
            "method",
            "include_spectrum",
        ],
    ])?;
    let scene = parse_scene(&obj, db)?;
    let geometries = parse_geometry(
        obj.required("geometry", "a list of geometries or a scan")?,
        limits.max_geometries,
    )?;
    let viewing = parse_viewing(&obj, limits, cache, format)?;
    // A CxF3 document always carries the spectrum.
    let include_spectrum = include_spectrum(&map)? || format == Format::Cxf;
    check_cxf_size(format, &viewing, geometries.len(), limits)?;
    Ok(PreparedColor {
        kind: ColorKind::Color,
        scene,
        geometries,
        viewing,
        include_spectrum,
        format,
    })
}

/// Parses and validates a /v1/multiangle body, as [`prepare_color`].
pub fn prepare_multiangle(
    body: &[u8],
    db: &Database,
    limits: &Limits,
    format: Format,
    cache: &ColorCache,
) -> Result<PreparedColor, ApiError> {
    let map = parse_body(body)?;
    let obj = Obj::root(&map);
    obj.only_among(&[
        &SCENE_KEYS,
        &["wavelengths_nm", "illuminant", "observer", "method"],
    ])?;
    let scene = parse_scene(&obj, db)?;
    let viewing = parse_viewing(&obj, limits, cache, format)?;
    check_cxf_size(format, &viewing, ASPECULAR_DEG.len(), limits)?;
    let geometries: Vec<Geometry> = ASPECULAR_DEG
        .iter()
        .map(|&g| {
            let (theta, phi) = observation_of_aspecular(g);
            // Valid by construction: 45° incidence, θ = |45° − γ| < 90° for
            // every listed γ and φ ∈ {0°, 180°} (color::multiangle's tests).
            Geometry::new_unchecked(INCIDENCE_DEG, theta, phi)
        })
        .collect();
    Ok(PreparedColor {
        kind: ColorKind::Multiangle,
        scene,
        geometries,
        viewing,
        include_spectrum: format == Format::Cxf,
        format,
    })
}

/// Refuses (413, before any work) a CxF answer larger than its bounds: at
/// most [`MAX_OBJECTS`] geometries (what [`cxf::read_measurements`] reads
/// back), and a custom SPD, which every ColorSpecification repeats, of at
/// most `limits.max_samples` points over all of them.
fn check_cxf_size(
    format: Format,
    viewing: &Viewing,
    objects: usize,
    limits: &Limits,
) -> Result<(), ApiError> {
    if format != Format::Cxf {
        return Ok(());
    }
    if objects > MAX_OBJECTS {
        return Err(ApiError::too_large(format!(
            "format cxf: the request has {objects} geometries; a CxF3 answer holds at most {MAX_OBJECTS} (one Object each); ask for JSON for more"
        )));
    }
    if let Illuminant::Custom { wavelengths_nm, .. } = &viewing.illuminant {
        let points = objects.saturating_mul(wavelengths_nm.len());
        if points > limits.max_samples {
            return Err(ApiError::too_large(format!(
                "format cxf: the custom illuminant's {} points are written in each of the {objects} ColorSpecifications ({points} in all); at most {} are allowed: fewer geometries or fewer SPD points",
                wavelengths_nm.len(),
                limits.max_samples
            )));
        }
    }
    Ok(())
}

/// Which colour endpoint a prepared request answers.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
enum ColorKind {
    Color,
    Multiangle,
}

/// A validated colour request, ready to be evaluated.
pub struct PreparedColor {
    kind: ColorKind,
    scene: Scene,
    geometries: Vec<Geometry>,
    viewing: Viewing,
    include_spectrum: bool,
    format: Format,
}

impl PreparedColor {
    /// Integrand evaluations × wavelengths the request will cost, before
    /// skipping negligible wavelengths (an upper bound of the usual case).
    pub fn work(&self, limits: &Limits) -> f64 {
        estimated_work(
            &self.scene,
            &self.geometries,
            self.viewing.weights.wavelengths_nm.len(),
            limits,
        )
    }

    /// Evaluates the request (with what `cache` holds for its viewing and
    /// `fits` for the fast path) and formats the answer.
    pub fn answer(
        self,
        cache: &ColorCache,
        fits: &FitCache,
        limits: &Limits,
        cancel: &AtomicBool,
    ) -> Result<(Vec<u8>, Format), ApiError> {
        let PreparedColor {
            kind,
            scene,
            geometries,
            viewing,
            include_spectrum,
            format,
        } = self;
        let Colors {
            results,
            plan,
            needed,
        } = evaluate(
            cache,
            fits,
            &scene,
            geometries,
            &viewing,
            include_spectrum,
            limits,
            cancel,
        )?;
        let bytes = match (kind, format) {
            (ColorKind::Color, Format::Json) => json_bytes(&ColorBody {
                viewing: ViewingHeader::new(&viewing, &needed, include_spectrum),
                results: ColorRows(&results),
                plan: ColorPlan::new(&plan, &needed),
            })?,
            (ColorKind::Color, Format::Cgats) => color_table(&viewing, &results, include_spectrum)
                .to_text()
                .into_bytes(),
            (ColorKind::Color, Format::Cxf) => {
                cxf_bytes(cxf::color_document(&viewing, &results, &now_utc()))?
            }
            (ColorKind::Multiangle, _) => {
                let l_at = |gamma: f64| {
                    results[ASPECULAR_DEG.iter().position(|&g| g == gamma).unwrap()].lab[0]
                };
                let fi = flop_index(l_at(15.0), l_at(45.0), l_at(110.0));
                match format {
                    Format::Json => json_bytes(&MultiangleBody {
                        viewing: ViewingHeader::new(&viewing, &needed, false),
                        incidence_deg: INCIDENCE_DEG,
                        flop_index: fi,
                        flop_index_note: fi.is_none().then_some(
                            "undefined: L*15 is below L*110 (no flop) or L*45 is not positive",
                        ),
                        results: results
                            .iter()
                            .zip(ASPECULAR_DEG)
                            .map(|(r, g)| MultiangleRow {
                                aspecular_deg: g,
                                observation_deg: r.geometry.observation_deg(),
                                azimuth_deg: r.geometry.azimuth_deg(),
                                lab: r.lab,
                                lch: r.lch,
                                xyz: r.xyz,
                                srgb_hex: r.srgb_hex.as_str(),
                            })
                            .collect(),
                        plan: ColorPlan::new(&plan, &needed),
                    })?,
                    Format::Cgats => multiangle_table(&viewing, &results, fi)
                        .to_text()
                        .into_bytes(),
                    Format::Cxf => {
                        cxf_bytes(cxf::multiangle_document(&viewing, &results, fi, &now_utc()))?
                    }
                }
            }
        };
        Ok((bytes, format))
    }
}

/// The current time as xs:dateTime, UTC (the CreationDate of a CxF answer).
fn now_utc() -> String {
    let now = std::time::SystemTime::now()
        .duration_since(std::time::UNIX_EPOCH)
        .map_or(0, |d| d.as_secs());
    iso8601_utc(now)
}

/// A CxF document's bytes; the writer's refusal (a number that is not
/// finite: a defect, never the request's) is logged and answered 500.
fn cxf_bytes(document: Result<String, String>) -> Result<Vec<u8>, ApiError> {
    document.map(String::into_bytes).map_err(|cause| {
        tracing::error!(%cause, "CxF document refused by its writer");
        ApiError::internal()
    })
}

/// Answers a /v1/color body with caches of its own (one-off answers:
/// `glint eval`, tests); a server answers with its state's
/// ([`color_response_cached`]).
pub fn color_response(
    body: &[u8],
    db: &Database,
    limits: &Limits,
    format: Format,
    cancel: &AtomicBool,
) -> Result<(Vec<u8>, Format), ApiError> {
    let (cache, fits) = (ColorCache::new(), FitCache::new());
    color_response_cached(&cache, &fits, body, db, limits, format, cancel)
}

/// Answers a /v1/color body with what `cache` and `fits` hold.
pub fn color_response_cached(
    cache: &ColorCache,
    fits: &FitCache,
    body: &[u8],
    db: &Database,
    limits: &Limits,
    format: Format,
    cancel: &AtomicBool,
) -> Result<(Vec<u8>, Format), ApiError> {
    prepare_color(body, db, limits, format, cache)?.answer(cache, fits, limits, cancel)
}

/// Answers a /v1/multiangle body with caches of its own, as
/// [`color_response`].
pub fn multiangle_response(
    body: &[u8],
    db: &Database,
    limits: &Limits,
    format: Format,
    cancel: &AtomicBool,
) -> Result<(Vec<u8>, Format), ApiError> {
    let (cache, fits) = (ColorCache::new(), FitCache::new());
    prepare_multiangle(body, db, limits, format, &cache)?.answer(&cache, &fits, limits, cancel)
}
