//! The measurements of a `POST /v1/fit` body (openapi/glint.yaml
//! §"POST /v1/fit"): a JSON list, or a multi-angle instrument's CGATS or
//! CxF3 document, each read into [`Measurement`]s validated field by field.

use super::super::error::ApiError;
use super::super::json::{kind, numbers, Obj, Value};
use crate::formats::{cgats, cxf};

/// Most measurements in one fit.
pub const MAX_MEASUREMENTS: usize = 500;
/// Largest weight of one measurement.
const MAX_WEIGHT: f64 = 1e6;
/// Largest measured radiance factor: well above a mirror's near the
/// specular direction of a multi-angle instrument.
const MAX_FACTOR: f64 = 1e4;

/// One measurement: where it was taken and what was measured.
#[derive(Debug, Clone, PartialEq)]
pub struct Measurement {
    /// Its name (the sample and angle of a file, or as given).
    pub name: String,
    /// Incidence ψ, degrees.
    pub incidence_deg: f64,
    /// Aspecular angle γ, degrees, in the plane of incidence from the
    /// mirror direction towards the light.
    pub aspecular_deg: f64,
    /// Azimuth of the plane of incidence on the sample, degrees, from the
    /// same reference as `roughness.stroke_azimuth_deg`.
    pub azimuth_deg: f64,
    /// Azimuth of an out-of-plane observation about the normal, from the
    /// plane of incidence (a CxF3 BRDFAngle's `Azimuth`, as Glint's own
    /// documents write it; 0 in the plane).
    pub view_azimuth_deg: f64,
    /// CIELAB.
    pub lab: Option<[f64; 3]>,
    /// XYZ, Y = 100 for the perfect diffuser.
    pub xyz: Option<[f64; 3]>,
    /// Radiance factors at wavelengths, 1.0 = the perfect diffuser.
    pub spectrum: Option<(Vec<f64>, Vec<f64>)>,
    /// Relative weight > 0 in the objective.
    pub weight: f64,
    /// The request field it came from, for messages.
    pub field: String,
}

impl Measurement {
    /// The observation (θ, φ) of the aspecular angle: θ = |ψ − γ|, φ = 0 on
    /// the far side of the normal from the light and 180° on its side, both
    /// turned by the out-of-plane azimuth
    /// ([`cxf::observation_of_brdf_angle`], the one definition).
    pub fn observation(&self) -> (f64, f64) {
        cxf::observation_of_brdf_angle(
            self.incidence_deg,
            self.aspecular_deg,
            Some(self.view_azimuth_deg),
        )
    }

    /// Checks the geometry and the values, naming the field at fault.
    fn checked(self) -> Result<Self, ApiError> {
        let f = &self.field;
        let bad =
            |key: &str, message: String| Err(ApiError::invalid(format!("{f}.{key}"), message));
        if !(0.0..90.0).contains(&self.incidence_deg) {
            return bad(
                "incidence_deg",
                format!("incidence {}° must be in [0, 90)", self.incidence_deg),
            );
        }
        if !(-180.0..=180.0).contains(&self.aspecular_deg) || self.observation().0 >= 90.0 {
            return bad(
                "aspecular_deg",
                format!(
                    "aspecular {}° at incidence {}° puts the observer at {}° from the normal; it must be within 90° (|incidence − aspecular| < 90)",
                    self.aspecular_deg,
                    self.incidence_deg,
                    self.observation().0
                ),
            );
        }
        if !(-360.0..=360.0).contains(&self.azimuth_deg) {
            return bad(
                "azimuth_deg",
                format!("azimuth {}° must be between -360 and 360", self.azimuth_deg),
            );
        }
        if !(self.weight > 0.0 && self.weight <= MAX_WEIGHT) {
            return bad(
                "weight",
                format!("weight {} must be > 0 and ≤ {MAX_WEIGHT:e}", self.weight),
            );
        }
        if let Some(lab) = self.lab {
            if !(0.0..=1000.0).contains(&lab[0]) || lab[1].abs() > 1000.0 || lab[2].abs() > 1000.0 {
                return bad(
                    "lab",
                    format!("L*a*b* {lab:?} must have 0 ≤ L* ≤ 1000 and |a*|, |b*| ≤ 1000"),
                );
            }
        }
        if let Some(xyz) = self.xyz {
            if xyz.iter().any(|v| !(0.0..=1e5).contains(v)) || xyz[1] <= 0.0 {
                return bad("xyz", format!("XYZ {xyz:?} must be ≥ 0 and ≤ 1e5 (Y = 100 for the perfect diffuser), with Y > 0"));
            }
        }
        if let Some((w, v)) = &self.spectrum {
            if w.len() != v.len() || w.len() < 2 {
                return bad("spectrum", format!("a spectrum needs at least 2 wavelengths and a value at each (got {} and {})", w.len(), v.len()));
            }
            if let Some(i) = (0..w.len()).find(|&i| !(w[i] > 0.0 && (i == 0 || w[i] > w[i - 1]))) {
                return bad(
                    "spectrum.wavelengths_nm",
                    format!(
                        "wavelength {} (item {i}) must be > 0 nm and strictly ascending",
                        w[i]
                    ),
                );
            }
            if let Some(i) = v.iter().position(|x| !(-0.1..=MAX_FACTOR).contains(x)) {
                return bad("spectrum.values", format!("radiance factor {} (item {i}) must be between -0.1 and {MAX_FACTOR:e} (1.0 = the perfect diffuser)", v[i]));
            }
        }
        if self.lab.is_none() && self.xyz.is_none() && self.spectrum.is_none() {
            return Err(ApiError::invalid(
                f.clone(),
                "a measurement needs lab, xyz or spectrum",
            ));
        }
        Ok(self)
    }
}

/// The illuminant and observer a document names, as the request would
/// (`"D65"`, `"CIE1964_10"`), when it names them.
#[derive(Debug, Clone, Default, PartialEq)]
pub struct DocumentViewing {
    /// A standard illuminant's name.
    pub illuminant: Option<String>,
    /// `CIE1931_2` or `CIE1964_10`.
    pub observer: Option<String>,
}

/// The `measurements` member: a list of objects, or `{"cgats": text}` or
/// `{"cxf": text}`.
pub fn parse_measurements(v: &Value) -> Result<(Vec<Measurement>, DocumentViewing), ApiError> {
    const FORMS: &str = "a list of {incidence_deg, aspecular_deg, azimuth_deg, lab | xyz | spectrum, weight}, {\"cgats\": \"<CGATS.17 text>\"} or {\"cxf\": \"<CxF3 document>\"}";
    let list = match v {
        Value::Array(items) => items,
        Value::Object(_) => {
            let o = Obj::new(v, "measurements")?;
            o.only(&["cgats", "cxf"])?;
            let text = |key: &str| -> Result<Option<&str>, ApiError> {
                match o.get(key) {
                    None => Ok(None),
                    Some(Value::Str(s)) => Ok(Some(s.as_ref())),
                    Some(other) => Err(ApiError::invalid(
                        o.field(key),
                        format!(
                            "measurements.{key} must be the document as a string, not {}",
                            kind(other)
                        ),
                    )),
                }
            };
            return match (text("cgats")?, text("cxf")?) {
                (Some(t), None) => from_cgats(t),
                (None, Some(t)) => from_cxf(t),
                _ => Err(ApiError::invalid(
                    "measurements",
                    format!("measurements must be exactly one of {FORMS}"),
                )),
            };
        }
        other => {
            return Err(ApiError::invalid(
                "measurements",
                format!("measurements must be {FORMS}, not {}", kind(other)),
            ))
        }
    };
    check_count(list.len())?;
    let measurements = list
        .iter()
        .enumerate()
        .map(|(i, item)| {
            let o = Obj::item(item, "measurements", i)?;
            o.only(&["name", "incidence_deg", "aspecular_deg", "azimuth_deg", "lab", "xyz", "spectrum", "weight"])?;
            let name = match o.get("name") {
                None => format!("{}", i + 1),
                Some(Value::Str(s)) if s.chars().count() <= 128 => s.to_string(),
                Some(_) => return Err(ApiError::invalid(o.field("name"), "name must be a string of at most 128 characters")),
            };
            let triple = |key: &str| -> Result<Option<[f64; 3]>, ApiError> {
                let Some(v) = o.get(key) else { return Ok(None) };
                let x = numbers(v, &o.field(key), "three numbers")?;
                <[f64; 3]>::try_from(x.as_slice())
                    .map(Some)
                    .map_err(|_| ApiError::invalid(o.field(key), format!("{key} must be three numbers, not {}", x.len())))
            };
            let (lab, xyz) = (triple("lab")?, triple("xyz")?);
            if lab.is_some() && xyz.is_some() {
                return Err(ApiError::invalid(o.path().into_owned(), "give lab or xyz, not both"));
            }
            let spectrum = match o.get("spectrum") {
                None => None,
                Some(v) => {
                    let s = Obj::new(v, o.field("spectrum"))?;
                    s.only(&["wavelengths_nm", "values"])?;
                    let w = numbers(s.required("wavelengths_nm", "ascending wavelengths in nm")?, &s.field("wavelengths_nm"), "nm")?;
                    let values = numbers(s.required("values", "radiance factors, 1.0 = the perfect diffuser")?, &s.field("values"), "radiance factors")?;
                    Some((w, values))
                }
            };
            Measurement {
                name,
                incidence_deg: o.opt_number("incidence_deg", "the incidence in degrees")?.unwrap_or(45.0),
                aspecular_deg: o.number("aspecular_deg", "the aspecular angle in degrees (15 = 15° from the mirror direction towards the light)")?,
                azimuth_deg: o.opt_number("azimuth_deg", "the azimuth of the plane of incidence in degrees")?.unwrap_or(0.0),
                view_azimuth_deg: 0.0,
                lab,
                xyz,
                spectrum,
                weight: o.opt_number("weight", "a weight > 0")?.unwrap_or(1.0),
                field: o.path().into_owned(),
            }
            .checked()
        })
        .collect::<Result<Vec<_>, _>>()?;
    Ok((measurements, DocumentViewing::default()))
}

fn check_count(n: usize) -> Result<(), ApiError> {
    if n == 0 {
        return Err(ApiError::invalid(
            "measurements",
            "there are no measurements",
        ));
    }
    if n > MAX_MEASUREMENTS {
        return Err(ApiError::too_large(format!(
            "{n} measurements; at most {MAX_MEASUREMENTS} per fit"
        )));
    }
    Ok(())
}

/// A multi-angle instrument's CGATS export ([`cgats::read_measurements`]).
pub fn from_cgats(text: &str) -> Result<(Vec<Measurement>, DocumentViewing), ApiError> {
    let field = "measurements.cgats";
    let (read, viewing) = cgats::read_measurements(text).map_err(|e| {
        ApiError::invalid(field, format!("the CGATS measurements cannot be read: {e}"))
    })?;
    check_count(read.len())?;
    let measurements = read
        .into_iter()
        .enumerate()
        .map(|(i, m)| {
            Measurement {
                name: m.name,
                incidence_deg: m.incidence_deg,
                aspecular_deg: m.aspecular_deg,
                azimuth_deg: 0.0,
                view_azimuth_deg: 0.0,
                // The instrument's own L*a*b* when it gives both.
                xyz: m.xyz.filter(|_| m.lab.is_none()),
                lab: m.lab,
                spectrum: m.spectrum,
                weight: 1.0,
                field: format!("{field}[{i}]"),
            }
            .checked()
        })
        .collect::<Result<Vec<_>, _>>()?;
    let observer = viewing
        .observer
        .as_deref()
        .map(|o| match o.trim_end_matches("_Degree") {
            "10" => "CIE1964_10".to_string(),
            "2" => "CIE1931_2".to_string(),
            other => other.to_string(),
        });
    Ok((
        measurements,
        DocumentViewing {
            illuminant: viewing.illuminant,
            observer,
        },
    ))
}

/// A CxF3 document with MultiAngle geometry ([`cxf::read_measurements`]):
/// a BRDFAngle's `Azimuth` is an out-of-plane observation's, as Glint's
/// documents write it (docs/cxf.md); the sample lies at azimuth 0. Every
/// object must share one illuminant and one observer.
pub fn from_cxf(text: &str) -> Result<(Vec<Measurement>, DocumentViewing), ApiError> {
    let field = "measurements.cxf";
    let read = cxf::read_measurements(text.as_bytes()).map_err(|e| {
        let at = if e.path.is_empty() {
            String::new()
        } else {
            format!(" (at {})", e.path)
        };
        ApiError::invalid(
            field,
            format!("the CxF3 measurements cannot be read: {}{at}", e.message),
        )
    })?;
    check_count(read.len())?;
    let first = (read[0].illuminant.clone(), read[0].observer.clone());
    if let Some(m) = read
        .iter()
        .find(|m| (m.illuminant.clone(), m.observer.clone()) != first)
    {
        return Err(ApiError::invalid(
            field,
            format!(
                "the objects were measured under different viewings ({:?}/{:?} and, for '{}', {:?}/{:?}): fit one viewing at a time",
                first.0, first.1, m.name, m.illuminant, m.observer
            ),
        ));
    }
    let measurements = read
        .into_iter()
        .enumerate()
        .map(|(i, m)| {
            let spectrum = m.spectrum.map(|(start, step, values)| {
                let wavelengths = (0..values.len()).map(|k| start + step * k as f64).collect();
                (wavelengths, values)
            });
            Measurement {
                name: m.name,
                incidence_deg: m.incidence_deg,
                aspecular_deg: m.aspecular_deg,
                azimuth_deg: 0.0,
                view_azimuth_deg: m.azimuth_deg.unwrap_or(0.0),
                xyz: m.xyz.filter(|_| m.lab.is_none()),
                lab: m.lab,
                spectrum,
                weight: 1.0,
                field: format!("{field}[{i}]"),
            }
            .checked()
        })
        .collect::<Result<Vec<_>, _>>()?;
    let observer = first.1.map(|o| match o.as_str() {
        "2_Degree" => "CIE1931_2".to_string(),
        "10_Degree" => "CIE1964_10".to_string(),
        _ => o,
    });
    Ok((
        measurements,
        DocumentViewing {
            illuminant: first.0,
            observer,
        },
    ))
}
