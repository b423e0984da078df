//! The scene's absorbing layers and print (openapi/glint.yaml §"Layers and
//! print"): `varnish.layers` and `print.inks`, validated field by field, and
//! sampled onto a request's wavelengths as the model's [`Overlay`].

use super::error::ApiError;
use super::json::{kind, numbers, Obj, Value};
use crate::model::layers::{optical_depth_of_transmittance, Layers};
use crate::model::overlay::Overlay;
use crate::model::print::{Ink, InkLayer, Print, MAX_INKS};
use crate::spectral::Spectrum;

/// Most absorbing layers of one varnish.
pub const MAX_LAYERS: usize = 16;
/// Largest optical depth of one layer or ink: e^−1000 is far below what a
/// double represents, so deeper is the same as this.
pub const MAX_OPTICAL_DEPTH: f64 = 1000.0;
/// Largest absorption coefficient, 1/µm.
pub const MAX_ALPHA_PER_UM: f64 = 1000.0;
/// Allowed layer thicknesses, µm.
pub const THICKNESS_RANGE_UM: [f64; 2] = [0.0, 1000.0];
/// Longest ink name.
pub const MAX_NAME_CHARS: usize = 64;

/// The layers and print of a scene, as the request gave them.
#[derive(Debug, Clone, Default)]
pub struct Coating {
    layers: Vec<Given>,
    print: Option<Vec<GivenInk>>,
}

/// A spectrum and the request field it came from (for the 422 of a
/// wavelength outside its table).
#[derive(Debug, Clone)]
pub struct Given {
    field: String,
    spectrum: Spectrum,
}

/// An ink as the request gave it.
#[derive(Debug, Clone)]
pub struct GivenInk {
    name: String,
    coverage: f64,
    opaque: bool,
    values: Given,
}

impl Coating {
    /// A coating of `layers` (from `varnish.layers`) and `print` (the
    /// `print` member), both optional.
    pub fn new(layers: Option<Vec<Given>>, print: Option<Vec<GivenInk>>) -> Self {
        Coating {
            layers: layers.unwrap_or_default(),
            print,
        }
    }

    /// This coating with one more layer of optical depth `tau`, reported as
    /// `field` when a wavelength falls outside its table.
    pub fn with_layer(&self, field: &str, tau: Spectrum) -> Coating {
        let mut out = self.clone();
        out.layers.push(Given {
            field: field.to_string(),
            spectrum: tau,
        });
        out
    }

    /// The print's ink names, in printing order (none without a print).
    pub fn ink_names(&self) -> Vec<&str> {
        self.print
            .iter()
            .flatten()
            .map(|i| i.name.as_str())
            .collect()
    }

    /// Nothing over the metal but the clear varnish.
    pub fn is_empty(&self) -> bool {
        self.layers.is_empty() && self.print.is_none()
    }

    /// The overlay on `wavelengths_nm` over metal under a varnish of index
    /// `n_v[j]` (1 without a varnish); `None` when the coating is empty.
    /// A wavelength outside a spectrum's table is a 422
    /// `wavelength_out_of_range` on that spectrum's field.
    pub fn overlay(
        &self,
        wavelengths_nm: &[f64],
        n_v: &[f64],
    ) -> Result<Option<Overlay>, ApiError> {
        if self.is_empty() {
            return Ok(None);
        }
        let layers = if self.layers.is_empty() {
            None
        } else {
            let mut tau = vec![0.0; wavelengths_nm.len()];
            for layer in &self.layers {
                for (t, v) in tau.iter_mut().zip(layer.sample(wavelengths_nm)?) {
                    *t += v;
                }
            }
            Some(Layers {
                count: self.layers.len(),
                optical_depth: tau,
            })
        };
        let print = match &self.print {
            None => None,
            Some(inks) => {
                let inks = inks
                    .iter()
                    .map(|ink| {
                        let values = ink.values.sample(wavelengths_nm)?;
                        Ok(Ink {
                            name: ink.name.clone(),
                            coverage: ink.coverage,
                            layer: if ink.opaque {
                                InkLayer::Opaque(values)
                            } else {
                                InkLayer::Transparent(values)
                            },
                        })
                    })
                    .collect::<Result<Vec<_>, ApiError>>()?;
                Some(Print::new(inks)?)
            }
        };
        Ok(Overlay::new(n_v, layers, print.as_ref()))
    }
}

impl Given {
    fn sample(&self, wavelengths_nm: &[f64]) -> Result<Vec<f64>, ApiError> {
        self.spectrum.sample(wavelengths_nm).map_err(|e| ApiError {
            status: axum::http::StatusCode::UNPROCESSABLE_ENTITY,
            code: "wavelength_out_of_range",
            message: format!(
                "wavelength {} nm is outside the table of {}, which covers {}–{} nm; tables are not extrapolated",
                e.lambda_nm, self.field, e.min_nm, e.max_nm
            ),
            field: Some(self.field.clone()),
        })
    }
}

const TABLE_FORM: &str = "{\"wavelengths_nm\": [...], \"values\": [...]}";

/// A number in [lo, hi] or a table of such values at strictly ascending
/// wavelengths (at least two), at `path`.
fn spectrum(v: &Value, path: String, lo: f64, hi: f64, what: &str) -> Result<Given, ApiError> {
    let check = |x: f64, at: &str| {
        if x >= lo && x <= hi {
            Ok(x)
        } else {
            Err(ApiError::invalid(
                at,
                format!("{at} = {x} is out of range: {what}"),
            ))
        }
    };
    let spectrum = match v {
        Value::Number(_) => {
            let x = super::json::number(v, &path, what)?;
            Spectrum::Constant(check(x, &path)?)
        }
        Value::Object(_) => {
            let table = Obj::new(v, path.clone())?;
            table.only(&["wavelengths_nm", "values"])?;
            let w = numbers(
                table.required("wavelengths_nm", "ascending wavelengths in nm")?,
                &table.field("wavelengths_nm"),
                "wavelengths in nm",
            )?;
            let values = numbers(
                table.required("values", "a value at each wavelength")?,
                &table.field("values"),
                what,
            )?;
            if w.len() != values.len() || w.len() < 2 {
                return Err(ApiError::invalid(
                    &path,
                    format!(
                        "{path}: a table needs at least 2 rows and as many values as wavelengths (got {} wavelengths, {} values)",
                        w.len(),
                        values.len()
                    ),
                ));
            }
            for (i, &l) in w.iter().enumerate() {
                if l.is_nan() || l <= 0.0 || (i > 0 && l <= w[i - 1]) {
                    return Err(ApiError::invalid(
                        format!("{path}.wavelengths_nm[{i}]"),
                        format!("{path}.wavelengths_nm[{i}] = {l}: wavelengths must be > 0 nm and strictly ascending"),
                    ));
                }
            }
            for (i, &x) in values.iter().enumerate() {
                check(x, &format!("{path}.values[{i}]"))?;
            }
            Spectrum::Table {
                wavelengths_nm: w,
                values,
            }
        }
        other => {
            return Err(ApiError::invalid(
                &path,
                format!(
                    "{path} must be a number ({what}) or a table {TABLE_FORM}, not {}",
                    kind(other)
                ),
            ))
        }
    };
    Ok(Given {
        field: path,
        spectrum,
    })
}

const LAYER_FORMS: &str = "{\"optical_depth\": τ}, {\"alpha_per_um\": α, \"thickness_um\": d} or {\"internal_transmittance\": T}, each value a number or a table";

/// `varnish.layers`: a list of at most [`MAX_LAYERS`] layers, each one of
/// `LAYER_FORMS`, as optical depths.
pub fn parse_layers(v: &Value) -> Result<Vec<Given>, ApiError> {
    let list = v.as_array().ok_or_else(|| {
        ApiError::invalid(
            "varnish.layers",
            format!(
                "varnish.layers must be a list of layers, each {LAYER_FORMS}; not {}",
                kind(v)
            ),
        )
    })?;
    if list.len() > MAX_LAYERS {
        return Err(ApiError::invalid(
            "varnish.layers",
            format!("{} layers: at most {MAX_LAYERS}", list.len()),
        ));
    }
    list.iter()
        .enumerate()
        .map(|(i, layer)| {
            let path = format!("varnish.layers[{i}]");
            let obj = Obj::new(layer, path.clone())?;
            obj.only(&["optical_depth", "alpha_per_um", "thickness_um", "internal_transmittance"])?;
            let forms = [
                obj.has("optical_depth"),
                obj.has("alpha_per_um") || obj.has("thickness_um"),
                obj.has("internal_transmittance"),
            ];
            if forms.iter().filter(|f| **f).count() != 1 {
                return Err(ApiError::invalid(
                    path,
                    format!("each layer must be exactly one of {LAYER_FORMS}"),
                ));
            }
            if let Some(tau) = obj.get("optical_depth") {
                return spectrum(
                    tau,
                    obj.field("optical_depth"),
                    0.0,
                    MAX_OPTICAL_DEPTH,
                    "an optical depth τ = αd between 0 and 1000",
                );
            }
            if let Some(t) = obj.get("internal_transmittance") {
                let given = spectrum(
                    t,
                    obj.field("internal_transmittance"),
                    f64::MIN_POSITIVE,
                    1.0,
                    "a one-pass normal internal transmittance T = e^−τ, > 0 and ≤ 1 (an opaque layer has no transmittance: use optical_depth)",
                )?;
                return Ok(Given {
                    spectrum: given.spectrum.map(optical_depth_of_transmittance),
                    ..given
                });
            }
            let alpha = spectrum(
                obj.required("alpha_per_um", "the absorption coefficient α in 1/µm, with thickness_um")?,
                obj.field("alpha_per_um"),
                0.0,
                MAX_ALPHA_PER_UM,
                "an absorption coefficient α between 0 and 1000 per µm",
            )?;
            let d = obj.number_in(
                "thickness_um",
                THICKNESS_RANGE_UM[0],
                THICKNESS_RANGE_UM[1],
                "the layer's thickness d in µm, between 0 and 1000",
            )?;
            Ok(Given {
                spectrum: alpha.spectrum.map(|a| a * d),
                ..alpha
            })
        })
        .collect()
}

const INK_FORMS: &str = "{\"name\": ..., \"optical_depth\": τ, \"coverage\": c} (transparent) or {\"name\": ..., \"albedo\": ρ, \"coverage\": c} (opaque)";

/// `print`: `{"inks": [...]}`, at most [`MAX_INKS`] inks of unique names,
/// in printing order.
pub fn parse_print(v: &Value) -> Result<Vec<GivenInk>, ApiError> {
    let obj = Obj::new(v, "print")?;
    obj.only(&["inks"])?;
    let inks = obj.required("inks", "a list of inks")?;
    let list = inks.as_array().ok_or_else(|| {
        ApiError::invalid(
            "print.inks",
            format!(
                "print.inks must be a list of inks, each {INK_FORMS}; not {}",
                kind(inks)
            ),
        )
    })?;
    if list.len() > MAX_INKS {
        return Err(ApiError::invalid(
            "print.inks",
            format!(
                "{} inks: a print has at most {MAX_INKS} (2^{MAX_INKS} = 256 overprints)",
                list.len()
            ),
        ));
    }
    let mut parsed: Vec<GivenInk> = Vec::with_capacity(list.len());
    for (i, ink) in list.iter().enumerate() {
        let path = format!("print.inks[{i}]");
        let obj = Obj::new(ink, path.clone())?;
        obj.only(&["name", "optical_depth", "albedo", "coverage"])?;
        let name = obj
            .required("name", "a name, unique within the print")?
            .as_str()
            .filter(|n| !n.is_empty() && n.chars().count() <= MAX_NAME_CHARS)
            .ok_or_else(|| {
                ApiError::invalid(
                    obj.field("name"),
                    format!("{path}.name must be a non-empty string of at most {MAX_NAME_CHARS} characters"),
                )
            })?;
        if parsed.iter().any(|p| p.name == name) {
            return Err(ApiError::invalid(
                obj.field("name"),
                format!(
                    "{path}.name: another ink is already named \"{name}\"; names must be unique"
                ),
            ));
        }
        let coverage = obj.number_in(
            "coverage",
            0.0,
            1.0,
            "the fraction of the area the ink covers, between 0 and 1",
        )?;
        let (opaque, values) = match (obj.get("optical_depth"), obj.get("albedo")) {
            (Some(tau), None) => (
                false,
                spectrum(
                    tau,
                    obj.field("optical_depth"),
                    0.0,
                    MAX_OPTICAL_DEPTH,
                    "a transparent ink's optical depth between 0 and 1000",
                )?,
            ),
            (None, Some(rho)) => (
                true,
                spectrum(
                    rho,
                    obj.field("albedo"),
                    0.0,
                    1.0,
                    "an opaque ink's albedo between 0 and 1",
                )?,
            ),
            _ => {
                return Err(ApiError::invalid(
                    path,
                    format!("an ink has exactly one of optical_depth (transparent) and albedo (opaque): {INK_FORMS}"),
                ))
            }
        };
        parsed.push(GivenInk {
            name: name.to_string(),
            coverage,
            opaque,
            values,
        });
    }
    Ok(parsed)
}
