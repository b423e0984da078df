//! `POST /v1/render` (openapi/glint.yaml §"POST /v1/render"): the scene of
//! /v1/brdf on an object, seen by a camera under a list of lights, as a
//! tone-mapped PNG or linear XYZ `.npy`. Every field is validated here;
//! the picture itself is [`crate::render`]'s.

use std::sync::Arc;

use super::color::parse_illuminant;
use super::error::ApiError;
use super::json::{kind, number, parse_body, Obj, Value};
use super::limits::Limits;
use super::request::{parse_scene, Scene, SCENE_KEYS};
use crate::color::cie::Observer;
use crate::color::tristimulus::{integrate_weights, Illuminant, Method};
use crate::color::viewing::default_color_grid;
use crate::formats::npy::npy_array_of;
use crate::formats::png::png_rgba;
use crate::model::light::ambient::Hemisphere;
use crate::model::light::typical_evaluations;
use crate::model::{ExtendedMethod, ExtendedSource, Geometry, Light, Weighting};
use crate::render::camera::{Camera, Projection};
use crate::render::object::Object;
use crate::render::tone::{ColorSpace, Display, ToneMap};
use crate::render::vector::{normalize, V3};
use crate::render::{
    ambient::Ambient, Artwork, Cancelled, CoverageMap, LightKind, RenderJob, RenderLight,
    RenderPlan,
};
use crate::spectral::{arange, Database};

/// Largest width or height, pixels.
pub const MAX_SIDE: usize = 2048;
/// Most pixels of one picture.
pub const MAX_PIXELS: usize = 4 << 20;
/// Most samples per pixel.
pub const MAX_SAMPLES_PER_PIXEL: usize = 64;
/// Most lights.
pub const MAX_LIGHTS: usize = 8;
/// Largest side of a coverage map, texels.
pub const MAX_MAP_SIDE: usize = 4096;

/// Keys of a render request besides the scene's.
const RENDER_KEYS: [&str; 7] = [
    "object", "camera", "lights", "ambient", "observer", "output", "artwork",
];

/// What the answer is.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum Answer {
    /// The tone-mapped picture.
    Png,
    /// Linear XYZ, float32 (H, W, 3).
    Xyz,
    /// The first light's (ψ, θ, φ, σ) at each pixel centre, float32
    /// (H, W, 4).
    Geometry,
}

/// A validated render request.
pub struct RenderRequest {
    job: RenderJob,
    display: Display,
    bit_depth: u8,
    /// The white the display adapts from: the first light's illuminant.
    white: [f64; 3],
    answer: Answer,
    /// The work it needs: samples × lights × wavelengths × quadrature
    /// points, as if no geometry were shared.
    pub work: f64,
}

/// A finished render: the body, its content type and the plan.
pub struct Rendered {
    /// The bytes.
    pub body: Vec<u8>,
    /// `image/png` or `application/x-npy`.
    pub content_type: &'static str,
    /// What was done.
    pub plan: RenderPlan,
}

fn vector(v: Option<&Value>, path: &str, default: Option<V3>) -> Result<V3, ApiError> {
    let Some(v) = v else {
        return default.ok_or_else(|| {
            ApiError::invalid(path, format!("{path} is required: a vector [x, y, z]"))
        });
    };
    let items = v.as_array().filter(|a| a.len() == 3).ok_or_else(|| {
        ApiError::invalid(
            path,
            format!(
                "{path} must be a vector [x, y, z] of three numbers, not {}",
                kind(v)
            ),
        )
    })?;
    let mut out = [0.0; 3];
    for (i, x) in items.iter().enumerate() {
        out[i] = number(x, &format!("{path}[{i}]"), "a finite coordinate")?;
        if out[i].abs() > 1e9 {
            return Err(ApiError::invalid(
                format!("{path}[{i}]"),
                format!("{path}[{i}] = {}: coordinates must lie within ±1e9", out[i]),
            ));
        }
    }
    Ok(out)
}

fn direction(v: Option<&Value>, path: &str, default: Option<V3>) -> Result<V3, ApiError> {
    let d = vector(v, path, default)?;
    normalize(d)
        .ok_or_else(|| ApiError::invalid(path, format!("{path} must not be the zero vector")))
}

fn positive(obj: &Obj, key: &str, what: &str) -> Result<f64, ApiError> {
    obj.number_in(key, f64::MIN_POSITIVE, 1e9, what)
}

fn parse_object(obj: &Obj) -> Result<Object, ApiError> {
    let kind = obj
        .opt_choice("type", &["plate", "cylinder", "sphere"])?
        .ok_or_else(|| {
            ApiError::invalid(
                "object.type",
                "object.type is required: plate, cylinder or sphere",
            )
        })?;
    let center = vector(obj.get("center"), "object.center", Some([0.0; 3]))?;
    let object = match kind {
        "plate" => {
            obj.only(&["type", "width", "height", "center", "normal", "tangent"])?;
            Object::plate(
                center,
                direction(obj.get("normal"), "object.normal", Some([0.0, 0.0, 1.0]))?,
                direction(obj.get("tangent"), "object.tangent", Some([1.0, 0.0, 0.0]))?,
                positive(obj, "width", "the plate's width (along its tangent), > 0")?,
                positive(obj, "height", "the plate's height, > 0")?,
            )
        }
        "cylinder" => {
            obj.only(&["type", "radius", "height", "center", "axis"])?;
            Object::cylinder(
                center,
                direction(obj.get("axis"), "object.axis", Some([0.0, 0.0, 1.0]))?,
                positive(
                    obj,
                    "radius",
                    "the can's radius, > 0 (33 for a 330 ml can in mm)",
                )?,
                positive(
                    obj,
                    "height",
                    "the can's height, > 0 (115 for a 330 ml can in mm)",
                )?,
            )
        }
        _ => {
            obj.only(&["type", "radius", "center"])?;
            Object::sphere(center, positive(obj, "radius", "the sphere's radius, > 0")?)
        }
    };
    object.map_err(|e| {
        let field = match &e {
            crate::render::object::ObjectError::Size(f)
            | crate::render::object::ObjectError::Direction(f)
            | crate::render::object::ObjectError::Point(f) => f.to_string(),
            crate::render::object::ObjectError::TangentAlongNormal => "object.tangent".into(),
        };
        ApiError::invalid(field, e.to_string())
    })
}

fn parse_camera(obj: &Obj) -> Result<Camera, ApiError> {
    obj.only(&[
        "projection",
        "position",
        "look_at",
        "up",
        "fov_deg",
        "ortho_height",
        "width",
        "height",
        "samples_per_pixel",
    ])?;
    let projection = match obj.opt_choice("projection", &["perspective", "orthographic"])? {
        Some("orthographic") => Projection::Orthographic {
            ortho_height: match obj
                .opt_number("ortho_height", "the view's height in world units")?
            {
                Some(h) => super::json::in_range(
                    h,
                    f64::MIN_POSITIVE,
                    1e9,
                    "camera.ortho_height",
                    "the view's height, > 0",
                )?,
                None => 150.0,
            },
        },
        _ => Projection::Perspective {
            fov_deg: match obj.opt_number("fov_deg", "the vertical field of view in degrees")? {
                Some(f) => super::json::in_range(
                    f,
                    0.01,
                    179.0,
                    "camera.fov_deg",
                    "the vertical field of view, between 0.01 and 179 degrees",
                )?,
                None => 30.0,
            },
        },
    };
    let side = |key: &str, default: f64| -> Result<usize, ApiError> {
        let v = obj.opt_number(key, "pixels")?.unwrap_or(default);
        super::json::in_range(
            v,
            1.0,
            MAX_SIDE as f64,
            &obj.field(key),
            "between 1 and 2048 pixels",
        )?;
        if v.fract() != 0.0 {
            return Err(ApiError::invalid(
                obj.field(key),
                format!("camera.{key} = {v} must be a whole number of pixels"),
            ));
        }
        Ok(v as usize)
    };
    let (width, height) = (side("width", 512.0)?, side("height", 512.0)?);
    if width * height > MAX_PIXELS {
        return Err(ApiError::invalid(
            "camera",
            format!(
                "{width} × {height} = {} pixels; at most {MAX_PIXELS} (4 Mpx)",
                width * height
            ),
        ));
    }
    let spp = obj
        .opt_number("samples_per_pixel", "samples per pixel")?
        .unwrap_or(1.0);
    super::json::in_range(
        spp,
        1.0,
        MAX_SAMPLES_PER_PIXEL as f64,
        "camera.samples_per_pixel",
        "between 1 and 64",
    )?;
    if spp.fract() != 0.0 {
        return Err(ApiError::invalid(
            "camera.samples_per_pixel",
            "samples_per_pixel must be a whole number",
        ));
    }
    let position = vector(
        obj.get("position"),
        "camera.position",
        Some([0.0, -300.0, 0.0]),
    )?;
    let look_at = vector(obj.get("look_at"), "camera.look_at", Some([0.0; 3]))?;
    let up = vector(obj.get("up"), "camera.up", Some([0.0, 0.0, 1.0]))?;
    Camera::new(
        position,
        look_at,
        up,
        projection,
        (width, height),
        spp as usize,
    )
    .map_err(|e| ApiError::invalid("camera", e.to_string()))
}

/// `ambient`: `{"radiance": L_a ≥ 0, "illuminant": ...}`; `None` for no sky
/// (radiance 0).
fn parse_ambient(v: &Value) -> Result<Option<(f64, Illuminant)>, ApiError> {
    let a = Obj::new(v, "ambient")?;
    a.only(&["radiance", "illuminant"])?;
    const WHAT: &str = "the sky's uniform radiance, 0 to 1e9 (1/π lights a white Lambertian surface as a light of irradiance 1 facing it does)";
    let radiance = match a.opt_number("radiance", WHAT)? {
        Some(r) => super::json::in_range(r, 0.0, 1e9, &a.field("radiance"), WHAT)?,
        None => 0.0,
    };
    let illuminant = parse_illuminant(a.get("illuminant")).map_err(|mut e| {
        e.field = e.field.map(|f| format!("ambient.{f}"));
        e
    })?;
    Ok((radiance > 0.0).then_some((radiance, illuminant)))
}

fn parse_lights(v: &Value) -> Result<Vec<(LightKind, Illuminant)>, ApiError> {
    let list = v
        .as_array()
        .filter(|l| !l.is_empty() && l.len() <= MAX_LIGHTS)
        .ok_or_else(|| ApiError::invalid("lights", format!("lights must be a list of 1 to {MAX_LIGHTS} lights, each {{\"type\": \"directional\", ...}} or {{\"type\": \"point\", ...}}")))?;
    list.iter()
        .enumerate()
        .map(|(i, light)| {
            let path = format!("lights[{i}]");
            let obj = Obj::new(light, path.clone())?;
            let illuminant = parse_illuminant(obj.get("illuminant")).map_err(|mut e| {
                e.field = e.field.map(|f| format!("{path}.{f}"));
                e
            })?;
            let kind = match obj.opt_choice("type", &["directional", "point"])? {
                Some("point") => {
                    obj.only(&["type", "position", "intensity", "illuminant"])?;
                    LightKind::Point {
                        position: vector(obj.get("position"), &obj.field("position"), None)?,
                        intensity: obj.number_in(
                            "intensity",
                            0.0,
                            1e15,
                            "the intensity I ≥ 0: irradiance I/d² at distance d",
                        )?,
                    }
                }
                Some(_) => {
                    obj.only(&[
                        "type",
                        "direction",
                        "irradiance",
                        "angular_diameter_deg",
                        "illuminant",
                    ])?;
                    let angular = obj
                        .opt_number(
                            "angular_diameter_deg",
                            "the light's angular diameter in degrees",
                        )?
                        .unwrap_or(0.0);
                    LightKind::Directional {
                        direction: direction(obj.get("direction"), &obj.field("direction"), None)?,
                        irradiance: match obj
                            .opt_number("irradiance", "the irradiance facing the light, ≥ 0")?
                        {
                            Some(e) => super::json::in_range(
                                e,
                                0.0,
                                1e9,
                                &obj.field("irradiance"),
                                "the irradiance facing the light, ≥ 0",
                            )?,
                            None => 1.0,
                        },
                        angular_diameter_deg: super::json::in_range(
                            angular,
                            0.0,
                            90.0,
                            &obj.field("angular_diameter_deg"),
                            "between 0 (collimated) and 90 degrees",
                        )?,
                    }
                }
                None => {
                    return Err(ApiError::invalid(
                        obj.field("type"),
                        format!("{path}.type is required: directional or point"),
                    ))
                }
            };
            Ok((kind, illuminant))
        })
        .collect()
}

fn parse_output(v: Option<&Value>) -> Result<(Display, u8), ApiError> {
    let mut display = Display {
        color_space: ColorSpace::Srgb,
        exposure_stops: 0.0,
        tone_map: ToneMap::Clip,
    };
    let Some(v) = v else {
        return Ok((display, 8));
    };
    let obj = Obj::new(v, "output")?;
    obj.only(&["color_space", "bit_depth", "exposure", "tone_map"])?;
    if let Some("display-p3") = obj.opt_choice("color_space", &["srgb", "display-p3"])? {
        display.color_space = ColorSpace::DisplayP3;
    }
    if let Some("hue-preserving") = obj.opt_choice("tone_map", &["clip", "hue-preserving"])? {
        display.tone_map = ToneMap::HuePreserving;
    }
    if let Some(e) = obj.opt_number("exposure", "the exposure in stops")? {
        display.exposure_stops = super::json::in_range(
            e,
            -30.0,
            30.0,
            "output.exposure",
            "between -30 and 30 stops",
        )?;
    }
    let bits = match obj.opt_number("bit_depth", "8 or 16")? {
        None => 8,
        Some(b) if b == 8.0 || b == 16.0 => b as u8,
        Some(b) => {
            return Err(ApiError::invalid(
                "output.bit_depth",
                format!("output.bit_depth = {b}: 8 or 16 bits a channel"),
            ))
        }
    };
    Ok((display, bits))
}

/// `artwork`: `{"<ink name>": "<base64 PNG>"}`, each a greyscale PNG (8 or
/// 16 bits; a `data:image/png;base64,` prefix is allowed) of an ink of the
/// print, `ink_names` in printing order.
fn parse_artwork(v: &Value, ink_names: &[&str]) -> Result<Artwork, ApiError> {
    use base64::Engine as _;
    let obj = Obj::new(v, "artwork")?;
    let members = v
        .as_object()
        .map(|m| m.iter().collect::<Vec<_>>())
        .unwrap_or_default();
    if ink_names.is_empty() {
        return Err(ApiError::invalid(
            "artwork",
            "an artwork maps the coverages of the print's inks: give print.inks first",
        ));
    }
    let mut maps = Vec::new();
    for (name, value) in members {
        let field = obj.field(name);
        let Some(ink) = ink_names.iter().position(|n| *n == name) else {
            return Err(ApiError::invalid(
                &field,
                format!(
                    "{field}: no ink of the print is named \"{name}\"; its inks are {}",
                    ink_names.join(", ")
                ),
            ));
        };
        let text = value.as_str().ok_or_else(|| {
            ApiError::invalid(
                &field,
                format!("{field} must be a base64 PNG string, not {}", kind(value)),
            )
        })?;
        let text = text.strip_prefix("data:image/png;base64,").unwrap_or(text);
        let bytes = base64::engine::general_purpose::STANDARD
            .decode(text.trim())
            .map_err(|e| ApiError::invalid(&field, format!("{field} is not base64: {e}")))?;
        maps.push((
            ink,
            decode_map(&bytes).map_err(|m| ApiError::invalid(&field, format!("{field}: {m}")))?,
        ));
    }
    Ok(Artwork { maps })
}

/// A greyscale PNG's levels.
fn decode_map(bytes: &[u8]) -> Result<CoverageMap, String> {
    let decoder = png::Decoder::new(std::io::Cursor::new(bytes));
    let mut reader = decoder
        .read_info()
        .map_err(|e| format!("not a PNG ({e})"))?;
    let (width, height) = {
        let info = reader.info();
        (info.width as usize, info.height as usize)
    };
    if width == 0 || height == 0 || width > MAX_MAP_SIDE || height > MAX_MAP_SIDE {
        return Err(format!(
            "{width} × {height} texels; each side 1 to {MAX_MAP_SIDE}"
        ));
    }
    let mut buf = vec![0; reader.output_buffer_size().ok_or("too large")?];
    let frame = reader
        .next_frame(&mut buf)
        .map_err(|e| format!("a broken PNG ({e})"))?;
    let channels = match frame.color_type {
        png::ColorType::Grayscale => 1,
        png::ColorType::GrayscaleAlpha => 2,
        other => {
            return Err(format!(
                "a coverage map is greyscale (8 or 16 bits), not {other:?}"
            ))
        }
    };
    let (levels, max) = match frame.bit_depth {
        png::BitDepth::Eight => (
            buf[..frame.buffer_size()]
                .iter()
                .step_by(channels)
                .map(|&b| b as u16)
                .collect(),
            255,
        ),
        png::BitDepth::Sixteen => (
            buf[..frame.buffer_size()]
                .chunks_exact(2)
                .step_by(channels)
                .map(|b| u16::from_be_bytes([b[0], b[1]]))
                .collect(),
            65535,
        ),
        other => {
            return Err(format!(
                "a coverage map has 8 or 16 bits a texel, not {other:?}"
            ))
        }
    };
    Ok(CoverageMap {
        width,
        height,
        levels,
        max,
    })
}

/// Parses and validates a /v1/render body.
pub fn parse_render(
    bytes: &[u8],
    db: &Database,
    limits: &Limits,
    answer: Answer,
    cancel: &std::sync::atomic::AtomicBool,
) -> Result<RenderRequest, ApiError> {
    let body = parse_body(bytes)?;
    let obj = Obj::root(&body);
    obj.only_among(&[&SCENE_KEYS, &RENDER_KEYS])?;
    let scene: Scene = parse_scene(&obj, db)?;
    if !matches!(scene.light, Light::Collimated) {
        return Err(ApiError::invalid(
            "light",
            "a render's lights are `lights` (directional, with an angular size, or point); the scene's `light` is for /v1/brdf and /v1/color",
        ));
    }
    let sky = match obj.get("ambient") {
        Some(v) => parse_ambient(v)?,
        None => None,
    };
    let object =
        parse_object(&obj.object("object", "the object: a plate, a cylinder or a sphere")?)?;
    let camera = parse_camera(&obj.object(
        "camera",
        "the camera: position, look_at, up, projection, width, height",
    )?)?;
    let lights = parse_lights(obj.required("lights", "a list of lights")?)?;
    let observer = obj
        .opt_choice("observer", &Observer::NAMES)?
        .and_then(Observer::from_name)
        .unwrap_or(Observer::Cie1931);
    let (display, bit_depth) = parse_output(obj.get("output"))?;
    // One grid for every light: the finest of their default colour grids.
    let step = lights
        .iter()
        .map(|(_, i)| i)
        .chain(sky.as_ref().map(|(_, i)| i))
        .map(|i| default_color_grid(i, Method::Integrate).2)
        .fold(f64::INFINITY, f64::min);
    let wavelengths = arange(380.0, 780.0, step);
    let stroke_azimuth_deg = scene.surface.roughness.stroke_azimuth_deg();
    // Each light's typical quadrature points per geometry.
    let points: Vec<f64> = lights
        .iter()
        .map(|(kind, _)| match kind {
            LightKind::Directional {
                angular_diameter_deg,
                ..
            } if *angular_diameter_deg > 0.0 => {
                let r = angular_diameter_deg / 2.0;
                let source = ExtendedSource::new(
                    [(45.0 - r).max(0.0), (45.0 + r).min(90.0)],
                    [-r.min(180.0), r.min(180.0)],
                    Weighting::Uniform,
                    ExtendedMethod::Exact,
                );
                let g = Geometry::new(45.0, 45.0, 0.0).expect("valid");
                source.map_or(1.0, |s| {
                    typical_evaluations(
                        &Light::Extended(s),
                        &g,
                        &scene.surface.roughness,
                        &limits.quadrature,
                    ) as f64
                })
            }
            _ => 1.0,
        })
        .collect();
    let samples = (camera.width * camera.height * camera.samples_per_pixel) as f64;
    let nl = wavelengths.len() as f64;
    let terms = Arc::new(scene.spectral_terms(&wavelengths)?);
    let mut render_lights = Vec::with_capacity(lights.len());
    let mut white = None;
    for (i, (kind, illuminant)) in lights.into_iter().enumerate() {
        let weights = integrate_weights(&wavelengths, &illuminant, observer)
            .map_err(|e| ApiError::invalid(format!("lights[{i}].illuminant"), e.to_string()))?;
        white.get_or_insert(weights.white);
        render_lights.push(RenderLight {
            kind,
            weights: Arc::new(weights),
        });
    }
    let artwork = obj
        .get("artwork")
        .map(|v| parse_artwork(v, &scene.coating.ink_names()))
        .transpose()?;
    let ambient = match sky {
        Some((radiance, illuminant)) => Some(Ambient {
            radiance,
            weights: Arc::new(
                integrate_weights(&wavelengths, &illuminant, observer)
                    .map_err(|e| ApiError::invalid("ambient.illuminant", e.to_string()))?,
            ),
        }),
        None => None,
    };
    let job = RenderJob {
        precision: scene.precision,
        artwork,
        object,
        camera,
        surface: scene.surface,
        stroke_azimuth_deg,
        terms,
        lights: render_lights,
        ambient,
        tolerance: scene.tolerance,
        limits: limits.quadrature,
        geometry_aov: answer == Answer::Geometry,
    };
    // Work: at most every (sample, light) a geometry of its own at its
    // light's quadrature points; when that is over the limit, the distinct
    // geometries are counted (the samples keyed, nothing evaluated), which
    // is what the render will evaluate.
    // Every (sample, light) is keyed (a ray, a hit, a frame, a lookup),
    // whatever is shared.
    let keying = samples * points.len() as f64 * KEY_WORK;
    let work_of = |geometries: &[f64]| -> f64 {
        keying
            + geometries
                .iter()
                .zip(&points)
                .map(|(g, p)| g * p * nl)
                .sum::<f64>()
    };
    // A sky: its table (about the same whatever the picture), and a lookup
    // for each sample.
    let sky_work = job.ambient.as_ref().map_or(0.0, |_| {
        use crate::render::ambient::{integral_tolerance, typical_evaluations, MOMENTS_WORK};
        let tol = integral_tolerance(job.tolerance);
        let per_evaluation = if Hemisphere::new(&job.terms, tol, &job.limits).takes_moments() {
            MOMENTS_WORK
        } else {
            nl + 1.0
        };
        // With an artwork, a table per overprint of its mapped inks.
        let tables = job
            .artwork
            .as_ref()
            .map_or(1.0, |a| (1u64 << a.maps.len()) as f64);
        tables * typical_evaluations(&job.surface.roughness) * per_evaluation + samples * KEY_WORK
    });
    let work_of = |geometries: &[f64]| work_of(geometries) + sky_work;
    let mut work = work_of(&vec![samples; points.len()]);
    if work > limits.max_work
        && keying <= limits.max_work / 2.0
        && samples * points.len() as f64 <= MAX_COUNTED_SAMPLES
    {
        let distinct = job
            .distinct_geometries(cancel)
            .map_err(|Cancelled| ApiError::timeout(limits.timeout_s))?;
        work = work_of(&distinct.iter().map(|&d| d as f64).collect::<Vec<_>>());
    }
    if work > limits.max_work {
        return Err(ApiError::too_large(format!(
            "the render needs about {work:.3e} evaluations (samples × lights to key, plus distinct geometries × wavelengths × quadrature points, plus a sky's table: {sky_work:.1e}); the limit is {:.1e} — render fewer pixels or samples, narrow the lights or roughen the surface, or make the sky's brushing less anisotropic",
            limits.max_work
        )));
    }
    Ok(RenderRequest {
        job,
        display,
        bit_depth,
        white: white.unwrap_or([100.0; 3]),
        answer,
        work,
    })
}

/// What keying one (sample, light) costs, in the work limit's units (one
/// wavelength of one evaluation on the slowest path): a ray's intersection,
/// the frame's three atan2 and the table lookup take about as long as eight.
const KEY_WORK: f64 = 8.0;

/// Most (sample, light) pairs whose distinct geometries are counted before
/// a render is refused for its work.
const MAX_COUNTED_SAMPLES: f64 = 16.0 * 1024.0 * 1024.0;

impl RenderRequest {
    /// The render the request describes.
    pub fn job(&self) -> &RenderJob {
        &self.job
    }

    /// Renders and encodes the answer.
    pub fn answer(
        &self,
        fits: &crate::engine::FitCache,
        cancel: &std::sync::atomic::AtomicBool,
        limit_s: f64,
    ) -> Result<Rendered, ApiError> {
        let out = self
            .job
            .run(fits, cancel)
            .map_err(|Cancelled| ApiError::timeout(limit_s))?;
        let (w, h) = (self.job.camera.width, self.job.camera.height);
        let (body, content_type) = match self.answer {
            Answer::Xyz => {
                // float32, unless a value is beyond its range (a point light
                // very close to the object): then float64, never ∞.
                let single = out.xyz.iter().all(|&v| v <= f32::MAX as f64);
                (
                    npy_array_of(&out.xyz, &[h, w, 3], single),
                    "application/x-npy",
                )
            }
            Answer::Geometry => (
                npy_array_of(out.geometry.as_deref().unwrap_or(&[]), &[h, w, 4], true),
                "application/x-npy",
            ),
            Answer::Png => {
                let mut rgba = Vec::with_capacity(w * h * 4);
                for (p, xyz) in out.xyz.chunks_exact(3).enumerate() {
                    // PNG's alpha is straight, not premultiplied: a pixel
                    // the object half covers has the object's colour at
                    // alpha 1/2.
                    let c = out.coverage[p];
                    let unit = if c > 0.0 { 1.0 / c } else { 0.0 };
                    let rgb = self
                        .display
                        .encode([xyz[0] * unit, xyz[1] * unit, xyz[2] * unit], self.white);
                    rgba.extend_from_slice(&rgb);
                    rgba.push(out.coverage[p]);
                }
                let png = png_rgba(&rgba, (w, h), self.bit_depth, self.display.color_space)
                    .map_err(|e| {
                        tracing::error!(error = %e, "PNG encoding failed");
                        ApiError::internal()
                    })?;
                (png, "image/png")
            }
        };
        Ok(Rendered {
            body,
            content_type,
            plan: out.plan,
        })
    }
}
