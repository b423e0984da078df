//! Request bodies → validated core types. Every field is checked here, with
//! a message that names the field and what is allowed (openapi/glint.yaml §"Scene",
//! §"POST /v1/brdf"); nothing invalid reaches the model.

use std::sync::Arc;

use super::json::{Map, Value};

use super::coating::{self, parse_layers, parse_print, Coating};
use super::error::ApiError;
use super::json::{choice, in_range, kind, number, numbers, Obj};
use super::limits::Limits;
use crate::engine::{BrdfJob, Precision};
use crate::model::light::typical_evaluations;
use crate::model::{
    ExtendedMethod, ExtendedSource, Geometry, IndexSamples, Light, Model, PointSource, Roughness,
    SpectralTerms, Surface, Varnish, VarnishIndex, Weighting,
};
use crate::spectral::{
    arange, check_table, range_len, DataError, Database, MetalTable, Provenance,
};

/// Default relative tolerance of integrals.
pub const DEFAULT_TOLERANCE: f64 = 1e-4;
/// Allowed tolerances.
pub const TOLERANCE_RANGE: [f64; 2] = [1e-10, 0.1];
/// Allowed slope r.m.s. values m.
pub const ROUGHNESS_RANGE: [f64; 2] = [1e-6, 100.0];
/// Allowed varnish indices n_v.
pub const VARNISH_RANGE: [f64; 2] = [1.0, 3.0];
/// Allowed constant metal indices n and κ (upper bound).
pub const MAX_INDEX: f64 = 1000.0;
/// Allowed wavelengths, nm.
pub const WAVELENGTH_RANGE: [f64; 2] = [1.0, 1e6];

/// Where the metal's index comes from.
#[derive(Debug, Clone)]
pub enum Material {
    /// A table of the database.
    Metal(Arc<MetalTable>),
    /// One n + iκ at every wavelength.
    Constant {
        /// n > 0.
        n: f64,
        /// κ ≥ 0.
        kappa: f64,
    },
    /// A table sent in the request.
    Custom(MetalTable),
}

impl Material {
    /// The index sampled on `wavelengths_nm`; 422 `wavelength_out_of_range`
    /// naming the table's range when a wavelength lies outside it.
    pub fn sample(&self, wavelengths_nm: &[f64], field: &str) -> Result<IndexSamples, ApiError> {
        match self {
            Material::Metal(t) => t.sample(wavelengths_nm),
            Material::Custom(t) => t.sample(wavelengths_nm),
            Material::Constant { n, kappa } => IndexSamples::new(
                wavelengths_nm.to_vec(),
                vec![*n; wavelengths_nm.len()],
                vec![*kappa; wavelengths_nm.len()],
            )
            .map_err(DataError::from),
        }
        .map_err(|e| ApiError::from_data(e, field))
    }
}

/// The scene shared by every endpoint (openapi/glint.yaml §"Scene").
#[derive(Debug, Clone)]
pub struct Scene {
    /// The metal.
    pub material: Material,
    /// Roughness, varnish, model.
    pub surface: Surface,
    /// The light.
    pub light: Light,
    /// Relative tolerance of integrals.
    pub tolerance: f64,
    /// `exact` or `fast`.
    pub precision: Precision,
    /// Absorbing layers and print over the metal.
    pub coating: Coating,
}

impl Scene {
    /// The material, varnish, layers and print terms of the scene on
    /// `wavelengths_nm`.
    pub fn spectral_terms(&self, wavelengths_nm: &[f64]) -> Result<SpectralTerms, ApiError> {
        let index = self.material.sample(wavelengths_nm, "wavelengths_nm")?;
        let terms = SpectralTerms::new(&index, self.surface.varnish.as_ref());
        let overlay = self
            .coating
            .overlay(wavelengths_nm, &terms.varnish_indices())?;
        Ok(terms.with_overlay(overlay))
    }
}

/// Keys of the scene object.
pub const SCENE_KEYS: [&str; 8] = [
    "material",
    "roughness",
    "varnish",
    "print",
    "light",
    "model",
    "tolerance",
    "precision",
];

/// Parses the scene members of a request body.
pub fn parse_scene(body: &Obj, db: &Database) -> Result<Scene, ApiError> {
    let material = parse_material(&body.object("material", MATERIAL_FORMS)?, db)?;
    let roughness = parse_roughness(&body.object("roughness", ROUGHNESS_FORMS)?)?;
    let (varnish, layers) = match body.get("varnish") {
        Some(v) => {
            let (varnish, layers) = parse_varnish(v, "varnish")?;
            (Some(varnish), layers)
        }
        None => (None, None),
    };
    let print = body.get("print").map(parse_print).transpose()?;
    let light = match body.get("light") {
        None => Light::Collimated,
        Some(v) => parse_light(&Obj::new(v, "light")?)?,
    };
    let model = match body.opt_choice("model", &["physical", "paper"])? {
        Some("paper") => Model::Paper,
        _ => Model::Physical,
    };
    let tolerance =
        match body.opt_number("tolerance", "a relative tolerance between 1e-10 and 0.1")? {
            None => DEFAULT_TOLERANCE,
            Some(t) => in_range(
                t,
                TOLERANCE_RANGE[0],
                TOLERANCE_RANGE[1],
                "tolerance",
                "the relative tolerance must be between 1e-10 and 0.1 (default 1e-4)",
            )?,
        };
    let precision = match body.opt_choice("precision", &["exact", "fast"])? {
        Some("fast") => Precision::Fast,
        _ => Precision::Exact,
    };
    Ok(Scene {
        material,
        surface: Surface {
            roughness,
            varnish,
            model,
        },
        light,
        tolerance,
        precision,
        coating: Coating::new(layers, print),
    })
}

const MATERIAL_FORMS: &str =
    "one of {\"metal\": \"<id>\"}, {\"n\": <n>, \"k\": <k>} or {\"nk\": {\"wavelengths_nm\": [...], \"n\": [...], \"k\": [...]}}";

fn parse_material(obj: &Obj, db: &Database) -> Result<Material, ApiError> {
    obj.only(&["metal", "n", "k", "nk"])?;
    let forms = [
        obj.has("metal"),
        obj.has("n") || obj.has("k"),
        obj.has("nk"),
    ];
    if forms.iter().filter(|f| **f).count() != 1 {
        return Err(ApiError::invalid(
            obj.path(),
            format!("material must be exactly {MATERIAL_FORMS}"),
        ));
    }
    if let Some(v) = obj.get("metal") {
        let id = v.as_str().ok_or_else(|| {
            ApiError::invalid(
                "material.metal",
                format!("material.metal must be a string id, not {}", kind(v)),
            )
        })?;
        return db.get(id).cloned().map(Material::Metal).ok_or_else(|| ApiError {
            status: axum::http::StatusCode::UNPROCESSABLE_ENTITY,
            code: "unknown_metal",
            message: format!(
                "unknown metal '{id}'; known ids: {} (GET /v1/metals lists them), or send your own table as {{\"nk\": ...}}",
                db.ids().collect::<Vec<_>>().join(", ")
            ),
            field: Some("material.metal".into()),
        });
    }
    if obj.has("n") || obj.has("k") {
        let n = obj.number("n", "the real part n > 0")?;
        let kappa = obj.number("k", "the extinction coefficient κ ≥ 0")?;
        if !(n > 0.0 && n <= MAX_INDEX) {
            return Err(ApiError::invalid(
                "material.n",
                format!("material.n = {n}: n must be > 0 and ≤ {MAX_INDEX}"),
            ));
        }
        if !(0.0..=MAX_INDEX).contains(&kappa) {
            return Err(ApiError::invalid(
                "material.k",
                format!("material.k = {kappa}: κ must be ≥ 0 and ≤ {MAX_INDEX}"),
            ));
        }
        return Ok(Material::Constant { n, kappa });
    }
    let nk = obj.object(
        "nk",
        "a table {\"wavelengths_nm\": [...], \"n\": [...], \"k\": [...]}",
    )?;
    nk.only(&["wavelengths_nm", "n", "k"])?;
    let what = "a table column";
    let w = numbers(
        nk.required("wavelengths_nm", "ascending wavelengths in nm")?,
        "material.nk.wavelengths_nm",
        "wavelengths in nm",
    )?;
    let n = numbers(
        nk.required("n", "n at each wavelength")?,
        "material.nk.n",
        what,
    )?;
    let k = numbers(
        nk.required("k", "k at each wavelength")?,
        "material.nk.k",
        what,
    )?;
    check_table(&w, &n, &k).map_err(|fault| {
        let field = match fault.row {
            Some(r) if fault.message.starts_with("wavelength") => {
                format!("material.nk.wavelengths_nm[{r}]")
            }
            Some(r) if fault.message.starts_with("n ") => format!("material.nk.n[{r}]"),
            Some(r) => format!("material.nk.k[{r}]"),
            None => "material.nk".into(),
        };
        ApiError::invalid(field, format!("material.nk: {}", fault.message))
    })?;
    if n.iter().chain(&k).any(|v| *v > MAX_INDEX) {
        return Err(ApiError::invalid(
            "material.nk",
            format!("material.nk: n and k must be ≤ {MAX_INDEX}"),
        ));
    }
    Ok(Material::Custom(MetalTable {
        id: "custom".into(),
        name: "Custom table from the request".into(),
        provenance: Provenance {
            dataset: "request".into(),
            reference: String::new(),
            licence: String::new(),
            notes: String::new(),
        },
        wavelengths_nm: w,
        n,
        kappa: k,
    }))
}

const ROUGHNESS_FORMS: &str = "{\"m\": <slope rms>} or {\"m_parallel\": ..., \"m_perpendicular\": ..., \"stroke_azimuth_deg\": ...}";

fn slope(obj: &Obj, key: &str) -> Result<f64, ApiError> {
    let what = "an r.m.s. facet slope between 1e-6 and 100";
    let m = obj.number(key, what)?;
    if (ROUGHNESS_RANGE[0]..=ROUGHNESS_RANGE[1]).contains(&m) {
        return Ok(m);
    }
    in_range(
        m,
        ROUGHNESS_RANGE[0],
        ROUGHNESS_RANGE[1],
        &obj.field(key),
        "m must be > 0: between 1e-6 and 100 (typical 0.01–0.5)",
    )
}

fn parse_roughness(obj: &Obj) -> Result<Roughness, ApiError> {
    obj.only(&["m", "m_parallel", "m_perpendicular", "stroke_azimuth_deg"])?;
    let aniso =
        obj.has("m_parallel") || obj.has("m_perpendicular") || obj.has("stroke_azimuth_deg");
    match (obj.has("m"), aniso) {
        (true, false) => Ok(Roughness::isotropic(slope(obj, "m")?)?),
        (false, true) => {
            let m_par = slope(obj, "m_parallel")?;
            let m_perp = slope(obj, "m_perpendicular")?;
            let sigma = obj
                .opt_number(
                    "stroke_azimuth_deg",
                    "the stroke direction in degrees from +x towards +y",
                )?
                .unwrap_or(0.0);
            let sigma = in_range(
                sigma,
                -360.0,
                360.0,
                "roughness.stroke_azimuth_deg",
                "must be between -360 and 360 degrees",
            )?;
            Ok(Roughness::anisotropic(m_par, m_perp, sigma)?)
        }
        _ => Err(ApiError::invalid(
            "roughness",
            format!("roughness must be exactly one of {ROUGHNESS_FORMS}"),
        )),
    }
}

/// The varnish and, under it, its absorbing layers (`layers`, if given).
fn parse_varnish(
    v: &Value,
    path: &'static str,
) -> Result<(Varnish, Option<Vec<coating::Given>>), ApiError> {
    let obj = Obj::new(v, path)?;
    obj.only(&["index", "layers"])?;
    let layers = obj.get("layers").map(parse_layers).transpose()?;
    let index = obj.required(
        "index",
        "a number n_v ≥ 1 or {\"cauchy\": {\"a\": ..., \"b_um2\": ...}}",
    )?;
    let field = "varnish.index";
    let what = "1 ≤ n_v ≤ 3 (typical 1.5)";
    let index = match index {
        Value::Number(_) => {
            let n_v = number(index, field, what)?;
            VarnishIndex::Constant(in_range(
                n_v,
                VARNISH_RANGE[0],
                VARNISH_RANGE[1],
                field,
                what,
            )?)
        }
        Value::Object(_) => {
            let o = Obj::new(index, field)?;
            o.only(&["cauchy"])?;
            let c = o.object("cauchy", "{\"a\": ..., \"b_um2\": ...}")?;
            c.only(&["a", "b_um2"])?;
            let a = c.number("a", "Cauchy's a, n_v(λ) = a + b/λ²")?;
            let b = c.number("b_um2", "Cauchy's b in µm²")?;
            in_range(
                a,
                VARNISH_RANGE[0],
                VARNISH_RANGE[1],
                "varnish.index.cauchy.a",
                "a must be between 1 and 3",
            )?;
            in_range(
                b,
                0.0,
                1.0,
                "varnish.index.cauchy.b_um2",
                "b must be between 0 and 1 µm² (typical 0.003–0.01)",
            )?;
            VarnishIndex::Cauchy { a, b_um2: b }
        }
        other => {
            return Err(ApiError::invalid(
                field,
                format!(
                    "varnish.index must be a number ({what}) or {{\"cauchy\": {{...}}}}, not {}",
                    kind(other)
                ),
            ))
        }
    };
    Ok((Varnish::new(index)?, layers))
}

fn pair(v: &Value, path: &str, what: &str) -> Result<[f64; 2], ApiError> {
    let xs = numbers(v, path, what)?;
    match xs.as_slice() {
        [a, b] if a <= b => Ok([*a, *b]),
        [a, b] => Err(ApiError::invalid(
            path,
            format!("{path} = [{a}, {b}] must be ordered: [low, high]"),
        )),
        _ => Err(ApiError::invalid(
            path,
            format!("{path} must have exactly two numbers [low, high]"),
        )),
    }
}

fn parse_light(obj: &Obj) -> Result<Light, ApiError> {
    let kind = obj.required("type", "one of \"collimated\", \"extended\", \"point\"")?;
    match choice(kind, "light.type", &["collimated", "extended", "point"])? {
        "collimated" => {
            obj.only(&["type"])?;
            Ok(Light::Collimated)
        }
        "extended" => {
            obj.only(&[
                "type",
                "incidence_range_deg",
                "azimuth_range_deg",
                "weighting",
                "method",
            ])?;
            let range = pair(
                obj.required(
                    "incidence_range_deg",
                    "[ψ1, ψ2] in degrees, containing each geometry's incidence",
                )?,
                "light.incidence_range_deg",
                "degrees",
            )?;
            for x in range {
                in_range(
                    x,
                    0.0,
                    90.0,
                    "light.incidence_range_deg",
                    "incidence angles lie in [0, 90] degrees",
                )?;
            }
            let azimuth = match obj.get("azimuth_range_deg") {
                None => [0.0, 0.0],
                Some(v) => pair(v, "light.azimuth_range_deg", "degrees")?,
            };
            if !(azimuth[0] >= -180.0
                && azimuth[0] <= 0.0
                && azimuth[1] >= 0.0
                && azimuth[1] <= 180.0)
            {
                return Err(ApiError::invalid(
                    "light.azimuth_range_deg",
                    "light.azimuth_range_deg = [Φ1, Φ2] must satisfy -180 ≤ Φ1 ≤ 0 ≤ Φ2 ≤ 180 (the central ray has Φ = 0)",
                ));
            }
            let weighting = match obj.opt_choice("weighting", &["uniform", "cauchy"])? {
                Some("cauchy") => Weighting::Cauchy,
                _ => Weighting::Uniform,
            };
            let method = match obj.opt_choice("method", &["shift", "exact"])? {
                Some("exact") => ExtendedMethod::Exact,
                _ => ExtendedMethod::Shift,
            };
            Ok(Light::Extended(ExtendedSource::new(
                range, azimuth, weighting, method,
            )?))
        }
        _ => {
            obj.only(&["type", "distance", "sample_radius"])?;
            let d = obj.number(
                "distance",
                "the source's distance from the sample centre, > 0",
            )?;
            let r = obj.number(
                "sample_radius",
                "the disc sample's radius, ≥ 0 and < distance",
            )?;
            if !(d > 0.0 && d <= 1e12) {
                return Err(ApiError::invalid(
                    "light.distance",
                    format!("light.distance = {d} must be > 0 (and ≤ 1e12)"),
                ));
            }
            if !(r >= 0.0 && r < d) {
                return Err(ApiError::invalid(
                    "light.sample_radius",
                    format!("light.sample_radius = {r} must be ≥ 0 and smaller than light.distance = {d}"),
                ));
            }
            Ok(Light::Point(PointSource::new(d, r)?))
        }
    }
}

/// A number or a {start, stop, step} range, for angles and wavelengths.
fn axis(
    v: &Value,
    path: &'static str,
    lo: f64,
    hi: f64,
    what: &str,
) -> Result<(f64, f64, f64), ApiError> {
    match v {
        Value::Number(_) => {
            let x = in_range(number(v, path, what)?, lo, hi, path, what)?;
            Ok((x, x, 1.0))
        }
        Value::Object(_) => {
            let o = Obj::new(v, path)?;
            o.only(&["start", "stop", "step"])?;
            let start = o.number_in("start", lo, hi, what)?;
            let stop = o.number_in("stop", lo, hi, what)?;
            let step = o.number("step", "a step > 0")?;
            if start > stop {
                return Err(ApiError::invalid(
                    path,
                    format!("{path}: start = {start} must not exceed stop = {stop}"),
                ));
            }
            if step <= 0.0 {
                return Err(ApiError::invalid(
                    o.field("step"),
                    format!("{path}.step = {step} must be > 0"),
                ));
            }
            Ok((start, stop, step))
        }
        other => Err(ApiError::invalid(
            path,
            format!(
                "{path} must be a number or {{\"start\", \"stop\", \"step\"}}, not {}",
                kind(other)
            ),
        )),
    }
}

const INCIDENCE: &str = "incidence ψ in [0, 90] degrees";
const OBSERVATION: &str = "observation θ in [0, 90] degrees";
const AZIMUTH: &str = "azimuth φ in [-180, 180] degrees (0 = specular half-plane)";

/// Parses `geometry`: a list of points or one scan (Cartesian product,
/// incidence outermost, azimuth innermost). Refuses more than `max` before
/// expanding anything.
pub fn parse_geometry(v: &Value, max: usize) -> Result<Vec<Geometry>, ApiError> {
    let path = "geometry";
    let too_many = |count: usize| {
        ApiError::too_large(format!(
            "geometry has {count} points; at most {max} are allowed per request — split the scan"
        ))
    };
    match v {
        Value::Array(items) => {
            if items.is_empty() {
                return Err(ApiError::invalid(
                    path,
                    "geometry must list at least one point",
                ));
            }
            if items.len() > max {
                return Err(too_many(items.len()));
            }
            items
                .iter()
                .enumerate()
                .map(|(i, item)| {
                    let o = Obj::item(item, path, i)?;
                    o.only(&["incidence_deg", "observation_deg", "azimuth_deg"])?;
                    let psi = o.number_in("incidence_deg", 0.0, 90.0, INCIDENCE)?;
                    let theta = o.number_in("observation_deg", 0.0, 90.0, OBSERVATION)?;
                    let phi = match o.opt_number("azimuth_deg", AZIMUTH)? {
                        None => 0.0,
                        Some(a) if (-180.0..=180.0).contains(&a) => a,
                        Some(a) => in_range(a, -180.0, 180.0, &o.field("azimuth_deg"), AZIMUTH)?,
                    };
                    Geometry::new(psi, theta, phi)
                        .map_err(|e| ApiError::from_model_at(e, &o.path()))
                })
                .collect()
        }
        Value::Object(_) => {
            let o = Obj::new(v, path)?;
            o.only(&["incidence_deg", "observation_deg", "azimuth_deg"])?;
            let inc = axis(
                o.required("incidence_deg", INCIDENCE)?,
                "geometry.incidence_deg",
                0.0,
                90.0,
                INCIDENCE,
            )?;
            let obs = axis(
                o.required("observation_deg", OBSERVATION)?,
                "geometry.observation_deg",
                0.0,
                90.0,
                OBSERVATION,
            )?;
            let azi = match o.get("azimuth_deg") {
                None => (0.0, 0.0, 1.0),
                Some(a) => axis(a, "geometry.azimuth_deg", -180.0, 180.0, AZIMUTH)?,
            };
            let count = [inc, obs, azi]
                .iter()
                .map(|&(a, b, s)| range_len(a, b, s))
                .fold(1usize, |acc, n| acc.saturating_mul(n));
            if count > max {
                return Err(too_many(count));
            }
            let mut out = Vec::with_capacity(count);
            // Each axis' points lie between its ends (`arange`), which
            // `axis` checked against the geometry's ranges: every point of
            // the product is valid by construction.
            for &psi in &arange(inc.0, inc.1, inc.2) {
                for &theta in &arange(obs.0, obs.1, obs.2) {
                    for &phi in &arange(azi.0, azi.1, azi.2) {
                        out.push(Geometry::new_unchecked(psi, theta, phi));
                    }
                }
            }
            Ok(out)
        }
        other => Err(ApiError::invalid(
            path,
            format!(
                "geometry must be a list of points or a scan object, not {}",
                kind(other)
            ),
        )),
    }
}

const WAVELENGTH: &str = "vacuum wavelengths in nm, between 1 and 1e6";

/// Parses `wavelengths_nm`: a non-empty list or {start, stop, step}.
pub fn parse_wavelengths(v: &Value, max: usize) -> Result<Vec<f64>, ApiError> {
    let path = "wavelengths_nm";
    let too_many = |count: usize| {
        ApiError::too_large(format!(
            "wavelengths_nm has {count} wavelengths; at most {max} are allowed"
        ))
    };
    match v {
        Value::Array(items) => {
            if items.is_empty() {
                return Err(ApiError::invalid(path, "wavelengths_nm must list at least one wavelength"));
            }
            if items.len() > max {
                return Err(too_many(items.len()));
            }
            let w = numbers(v, path, WAVELENGTH)?;
            let [lo, hi] = WAVELENGTH_RANGE;
            if let Some(i) = w.iter().position(|l| !(lo..=hi).contains(l)) {
                in_range(w[i], lo, hi, &format!("{path}[{i}]"), WAVELENGTH)?;
            }
            Ok(w)
        }
        Value::Object(_) => {
            let (a, b, s) = axis(v, path, WAVELENGTH_RANGE[0], WAVELENGTH_RANGE[1], WAVELENGTH)?;
            let count = range_len(a, b, s);
            if count > max {
                return Err(too_many(count));
            }
            Ok(arange(a, b, s))
        }
        other => Err(ApiError::invalid(
            path,
            format!("wavelengths_nm must be a list like [650] or {{\"start\": 380, \"stop\": 780, \"step\": 10}}, not {}", kind(other)),
        )),
    }
}

/// Checks the light against the geometries: each incidence within an
/// extended source's range, below 90° for a point source.
pub(crate) fn check_light_geometry(light: &Light, geometries: &[Geometry]) -> Result<(), ApiError> {
    for (i, g) in geometries.iter().enumerate() {
        match *light {
            Light::Extended(source) if !source.contains_incidence(g.incidence_deg()) => {
                let [a, b] = source.incidence_range_deg();
                return Err(ApiError::invalid(
                    format!("geometry[{i}].incidence_deg"),
                    format!(
                        "incidence {}° is the central ray of the extended source and must lie within light.incidence_range_deg = [{a}, {b}]",
                        g.incidence_deg()
                    ),
                ));
            }
            Light::Point(_) if g.incidence_deg() >= 90.0 => {
                return Err(ApiError::invalid(
                    format!("geometry[{i}].incidence_deg"),
                    "a point source must be above the sample plane: incidence < 90°",
                ));
            }
            _ => {}
        }
    }
    Ok(())
}

/// A validated /v1/brdf request.
#[derive(Debug, Clone)]
pub struct BrdfRequest {
    /// The job for the engine.
    pub job: BrdfJob,
    /// R_s(ψ_c, λ) per geometry and wavelength, with a varnish.
    pub varnish_specular: Option<Vec<f64>>,
    /// The work it needs ([`estimated_work`]).
    pub work: f64,
}

/// Parses and validates a /v1/brdf body, refusing oversized work up front.
/// Parses a /v1/brdf body into its job; `varnish_specular` asks for R_s as
/// well (the JSON answer carries it, `.npy` does not).
pub fn parse_brdf(
    body: &Map,
    db: &Database,
    limits: &Limits,
    varnish_specular: bool,
) -> Result<BrdfRequest, ApiError> {
    let obj = Obj::root(body);
    obj.only_among(&[&SCENE_KEYS, &["geometry", "wavelengths_nm"]])?;
    let scene = parse_scene(&obj, db)?;
    let geometries = parse_geometry(
        obj.required(
            "geometry",
            "a list of {incidence_deg, observation_deg, azimuth_deg} or a scan",
        )?,
        limits.max_geometries,
    )?;
    let wavelengths = parse_wavelengths(
        obj.required(
            "wavelengths_nm",
            "a list like [650] or {\"start\": 380, \"stop\": 780, \"step\": 10}",
        )?,
        limits.max_wavelengths,
    )?;
    build_job(&scene, geometries, &wavelengths, limits, varnish_specular)
}

/// Geometries × wavelengths × typical quadrature points per geometry: the
/// work a request asks for, known before any of it is done.
pub fn estimated_work(
    scene: &Scene,
    geometries: &[Geometry],
    wavelengths: usize,
    limits: &Limits,
) -> f64 {
    if matches!(scene.light, Light::Collimated) {
        // One evaluation per geometry and wavelength.
        return geometries.len() as f64 * wavelengths as f64;
    }
    geometries
        .iter()
        .map(|g| {
            typical_evaluations(
                &scene.light,
                g,
                &scene.surface.roughness,
                &limits.quadrature,
            ) as f64
        })
        .sum::<f64>()
        * wavelengths as f64
}

/// The engine job of `scene` at `geometries` × `wavelengths`, after the
/// checks that need all three (source range against incidences, Cauchy
/// varnish range, size and work limits) and the one interpolation of the
/// metal's table onto the wavelengths. `varnish_specular` asks for R_s per
/// geometry and wavelength as well (only /v1/brdf reports it).
pub fn build_job(
    scene: &Scene,
    geometries: Vec<Geometry>,
    wavelengths: &[f64],
    limits: &Limits,
    varnish_specular: bool,
) -> Result<BrdfRequest, ApiError> {
    build_job_with(
        scene,
        geometries,
        wavelengths,
        None,
        limits,
        varnish_specular,
    )
}

/// [`build_job`] with the spectral terms of `scene` on `wavelengths` already
/// made (`terms`, e.g. from a cache), or making them when `None`.
pub fn build_job_with(
    scene: &Scene,
    geometries: Vec<Geometry>,
    wavelengths: &[f64],
    terms: Option<Arc<SpectralTerms>>,
    limits: &Limits,
    varnish_specular: bool,
) -> Result<BrdfRequest, ApiError> {
    check_light_geometry(&scene.light, &geometries)?;
    if let Some(v) = &scene.surface.varnish {
        if let Some(&l) = wavelengths
            .iter()
            .find(|&&l| v.index_at(l) > VARNISH_RANGE[1])
        {
            return Err(ApiError::invalid(
                "varnish.index.cauchy",
                format!("the Cauchy varnish index reaches {:.4} at {l} nm; n_v must stay ≤ 3 at every requested wavelength", v.index_at(l)),
            ));
        }
    }
    let samples = geometries.len().saturating_mul(wavelengths.len());
    if samples > limits.max_samples {
        return Err(ApiError::too_large(format!(
            "{} geometries × {} wavelengths = {samples} values; at most {} per request",
            geometries.len(),
            wavelengths.len(),
            limits.max_samples
        )));
    }
    let work = estimated_work(scene, &geometries, wavelengths.len(), limits);
    if work > limits.max_work {
        return Err(ApiError::too_large(format!(
            "the request needs about {work:.3e} evaluations (geometries × wavelengths × quadrature points); the limit is {:.1e}, what this server computes within its {} s time limit — use fewer geometries or wavelengths, a narrower source or a rougher surface, or send the request with `Prefer: respond-async` to run it as a job with a longer limit",
            limits.max_work, limits.timeout_s
        )));
    }
    let terms = match terms {
        Some(terms) => {
            debug_assert_eq!(terms.wavelengths_nm, wavelengths);
            terms
        }
        None => Arc::new(scene.spectral_terms(wavelengths)?),
    };
    let varnish_specular = scene.surface.varnish.filter(|_| varnish_specular).map(|v| {
        // R_s depends on the incidence only: a scan's geometries repeat it
        // (incidence outermost), so a row is copied until it changes.
        let nl = wavelengths.len();
        let mut rs: Vec<f64> = Vec::with_capacity(samples);
        let mut previous: Option<f64> = None;
        for g in &geometries {
            if previous == Some(g.incidence_deg()) {
                rs.extend_from_within(rs.len() - nl..);
                continue;
            }
            let cos_psi = crate::model::geometry::sin_cos_polar_deg(g.incidence_deg()).1;
            rs.extend(
                wavelengths
                    .iter()
                    .map(|&l| v.specular_reflectance(cos_psi, l)),
            );
            previous = Some(g.incidence_deg());
        }
        rs
    });
    Ok(BrdfRequest {
        job: BrdfJob {
            surface: scene.surface,
            light: scene.light,
            tolerance: scene.tolerance,
            limits: limits.quadrature,
            terms,
            geometries,
            precision: scene.precision,
        },
        varnish_specular,
        work,
    })
}
