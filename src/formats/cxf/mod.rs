//! CxF3 (the X-Rite Color Exchange Format, core schema 3.0.018, namespace
//! [`CXF_NAMESPACE`]; ISO 17972-1 builds on it): a reader of multi-angle
//! measurements ([`read_measurements`], for `POST /v1/fit`) and the writer of
//! the `/v1/color` and `/v1/multiangle` documents ([`color_document`],
//! [`multiangle_document`], on [`write_document`]).
//!
//! Pure: bytes in, values out; no I/O. The reader never panics on hostile
//! input and bounds what it keeps ([`MAX_OBJECTS`], [`MAX_DEPTH`],
//! [`MAX_TEXT_BYTES`], [`MAX_ELEMENTS`]); docs/cxf.md describes the mapping.
//!
//! References: X-Rite, *CxF3 core schema* `CxF3_Core.xsd` 3.0.018 (shipped in
//! `data/cxf/` with its licence); W3C, *Namespaces in XML 1.0*.

mod read;
#[cfg(test)]
mod tests;
mod write;

use std::fmt;

pub use read::read_measurements;
pub use write::{
    brdf_angle_of_observation, color_document, cxf_grid, multiangle_document, notation,
    write_document, CxfDocument, CxfGrid, CxfIlluminant, CxfObject, CXF_INCREMENTS_NM,
    CXF_REFLECTANCE_RANGE, CXF_START_RANGE_NM,
};

/// The namespace of the CxF3 core schema.
pub const CXF_NAMESPACE: &str = "http://colorexchangeformat.com/CxF3-core";

/// Glint's own namespace, for what the core schema cannot hold (values
/// outside its ranges, in `CustomResources`; docs/cxf.md).
pub const GLINT_NAMESPACE: &str = "urn:glint:cxf:1";

/// Most `Object` elements a document may hold.
pub const MAX_OBJECTS: usize = 10_000;
/// Deepest element nesting accepted (CxF3 itself needs about 8 levels).
pub const MAX_DEPTH: usize = 64;
/// Longest text of one element the reader keeps (a 1 nm spectrum over
/// 360–830 nm takes about 12 KiB).
pub const MAX_TEXT_BYTES: usize = 64 << 10;
/// Most elements the reader keeps (those it reads values from; others are
/// checked for well-formedness and dropped).
pub const MAX_ELEMENTS: usize = 1_000_000;
/// Most values in one spectrum.
pub const MAX_SPECTRUM_VALUES: usize = 4096;

/// The CxF3 illuminant names (EIlluminantType).
pub(crate) const ILLUMINANTS: [&str; 23] = [
    "A", "B", "C", "D50", "D55", "D60", "D65", "D75", "E", "F2", "F3", "F7", "F9", "F10", "F11",
    "F12", "9300", "TL84", "TL83", "UL30", "UL35", "UL50", "Custom",
];

/// The CxF3 observer names (EObserverType).
pub(crate) const OBSERVERS: [&str; 3] = ["2_Degree", "10_Degree", "Custom_CMF"];

/// One measured object of a CxF3 document with MultiAngle geometry.
///
/// One is read per Object and ColorSpecification it refers to (and per
/// BRDFAngle of that specification, when it lists several and the values
/// name theirs: see [`read_measurements`]).
#[derive(Debug, Clone, PartialEq)]
pub struct CxfMeasurement {
    /// The Object's `Name` (with the BRDFAngle's `Notation` in parentheses
    /// when the Object holds values at several geometries).
    pub name: String,
    /// `BRDFAngle/IlluminationAngle`, degrees.
    pub incidence_deg: f64,
    /// `BRDFAngle/Aspecular`, degrees from the mirror direction towards the
    /// light.
    pub aspecular_deg: f64,
    /// `BRDFAngle/Azimuth`, degrees, when given. The XSD leaves its meaning
    /// open ("if an out-of-plane illumination angle is used"); in Glint's
    /// documents it turns the plane of an out-of-plane observation relative
    /// to the plane of incidence ([`observation_of_brdf_angle`]), and is
    /// never a rotation of the sample.
    pub azimuth_deg: Option<f64>,
    /// `ColorCIELab` L, A, B.
    pub lab: Option<[f64; 3]>,
    /// `ColorCIEXYZ` X, Y, Z (Y = 100 for the perfect diffuser).
    pub xyz: Option<[f64; 3]>,
    /// (start_nm, increment_nm, values as reflectance factor, 1.0 = 100 %)
    pub spectrum: Option<(f64, f64, Vec<f64>)>,
    /// The illuminant and observer of the ColorSpecification it refers to, as the XSD names them ("D50", "2_Degree", ...).
    pub illuminant: Option<String>,
    /// The observer of that ColorSpecification (`2_Degree`, `10_Degree` or
    /// `Custom_CMF`).
    pub observer: Option<String>,
}

/// A reading error: what is wrong, and where (an element path such as `Object[3]/ColorValues/ColorCIELab/L`).
#[derive(Debug, Clone, PartialEq, Eq)]
pub struct CxfError {
    /// What is wrong, and what is allowed.
    pub message: String,
    /// The element at fault; empty for the document as a whole.
    pub path: String,
}

impl CxfError {
    fn new(message: impl Into<String>, path: impl Into<String>) -> Self {
        CxfError {
            message: message.into(),
            path: path.into(),
        }
    }
}

impl fmt::Display for CxfError {
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        if self.path.is_empty() {
            f.write_str(&self.message)
        } else {
            write!(f, "{}: {}", self.path, self.message)
        }
    }
}

impl std::error::Error for CxfError {}

/// The observation (θ, φ) of a BRDFAngle, degrees, in the model's frame
/// (φ = 0 is the mirror side of the plane of incidence): the viewing
/// direction lies in the plane turned by `azimuth_deg` (0 when absent) about
/// the normal, at the signed angle `incidence_deg − aspecular_deg` from the
/// normal; θ is its size and a negative angle turns φ by 180°. With no
/// azimuth this is the multi-angle convention of `POST /v1/multiangle`
/// (45as15 is θ = 30°, φ = 0; 45as110 is θ = 65°, φ = 180°). φ is given in
/// (−180°, 180°].
pub fn observation_of_brdf_angle(
    incidence_deg: f64,
    aspecular_deg: f64,
    azimuth_deg: Option<f64>,
) -> (f64, f64) {
    let signed = incidence_deg - aspecular_deg;
    let azimuth = azimuth_deg.unwrap_or(0.0);
    let phi = if signed >= 0.0 {
        azimuth
    } else {
        azimuth + 180.0
    };
    let phi = phi.rem_euclid(360.0);
    (signed.abs(), if phi > 180.0 { phi - 360.0 } else { phi })
}
