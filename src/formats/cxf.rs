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

use std::collections::HashMap;
use std::fmt;

use quick_xml::escape::resolve_xml_entity;
use quick_xml::events::Event;
use quick_xml::name::ResolveResult;
use quick_xml::{NsReader, XmlVersion};

use crate::color::cie::Observer;
use crate::color::multiangle::{ASPECULAR_DEG, INCIDENCE_DEG};
use crate::color::tristimulus::{Illuminant, Method};
use crate::color::viewing::{ColorResult, Viewing};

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

/// A reading error: what is wrong, and where (an element path such as "Object[3]/ColorValues/ColorCIELab/L").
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

// ------------------------------------------------------------------ writing

/// The wavelength increments a CxF3 spectrum may have, nm (the XSD's
/// `reflectance_list`).
pub const CXF_INCREMENTS_NM: [u16; 5] = [1, 2, 5, 10, 20];
/// The range of a CxF3 spectrum's first wavelength, nm (`StartWLType`).
pub const CXF_START_RANGE_NM: [u16; 2] = [360, 400];
/// The open range of a CxF3 reflectance value (`ReflectanceDataType`:
/// −0.1 < R < 3.0, 1.0 = 100 %).
pub const CXF_REFLECTANCE_RANGE: [f64; 2] = [-0.1, 3.0];

/// The wavelength grid of a CxF3 spectrum: `StartWL` and `Increment`, nm.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub struct CxfGrid {
    /// The first wavelength, in [`CXF_START_RANGE_NM`].
    pub start_nm: u16,
    /// The step, one of [`CXF_INCREMENTS_NM`].
    pub increment_nm: u16,
}

/// The CxF3 grid of `wavelengths_nm`, or why it has none: CxF3 spectra
/// start at a whole wavelength within 360–400 nm and step evenly by 1, 2,
/// 5, 10 or 20 nm (a list must be exactly that grid: nothing is resampled).
pub fn cxf_grid(wavelengths_nm: &[f64]) -> Result<CxfGrid, String> {
    const ALLOWED: &str = "a CxF3 spectrum starts at a whole wavelength within 360–400 nm and steps evenly by 1, 2, 5, 10 or 20 nm (e.g. {\"start\": 380, \"stop\": 780, \"step\": 10})";
    let [first, second] = match wavelengths_nm {
        [a, b, ..] => [*a, *b],
        _ => {
            return Err(format!(
                "{ALLOWED}; this grid has {} wavelength(s), at least 2 are needed",
                wavelengths_nm.len()
            ))
        }
    };
    let [lo, hi] = CXF_START_RANGE_NM;
    if first.fract() != 0.0 || !(f64::from(lo)..=f64::from(hi)).contains(&first) {
        return Err(format!("{ALLOWED}; this grid starts at {first} nm"));
    }
    let step = second - first;
    let Some(&increment_nm) = CXF_INCREMENTS_NM.iter().find(|&&s| f64::from(s) == step) else {
        return Err(format!("{ALLOWED}; this grid steps by {step} nm"));
    };
    if let Some(i) = wavelengths_nm
        .iter()
        .enumerate()
        .position(|(i, &l)| l != first + step * i as f64)
    {
        return Err(format!(
            "{ALLOWED}; this grid is uneven: wavelength {} is {} nm, not {} nm",
            i + 1,
            wavelengths_nm[i],
            first + step * i as f64
        ));
    }
    Ok(CxfGrid {
        start_nm: first as u16,
        increment_nm,
    })
}

/// The illuminant of a document's colorimetry.
#[derive(Debug, Clone, Copy, PartialEq)]
pub enum CxfIlluminant<'a> {
    /// A CIE illuminant by its EIlluminantType name, with the white point
    /// (XYZ of the perfect diffuser, Y = 100) as the `Illuminant`'s X, Y, Z.
    Standard {
        /// `D50`, `D65`, `A`, `E`, `F2`, `F7`, `F11`, …
        name: &'a str,
        /// The white point.
        white_xyz: [f64; 3],
    },
    /// A measured SPD, written as a `CustomIlluminant` of SpectralPoints.
    Custom {
        /// Its wavelengths, nm.
        wavelengths_nm: &'a [f64],
        /// Its relative power (Glint scales it to a peak of 1).
        values: &'a [f64],
    },
}

/// One Object of a document: a geometry and its colour.
#[derive(Debug, Clone, PartialEq)]
pub struct CxfObject<'a> {
    /// The Object's `Name`.
    pub name: String,
    /// BRDFAngle: IlluminationAngle, Aspecular and Azimuth, degrees
    /// ([`brdf_angle_of_observation`]).
    pub incidence_deg: f64,
    /// See `incidence_deg`.
    pub aspecular_deg: f64,
    /// See `incidence_deg`.
    pub azimuth_deg: f64,
    /// The model-frame geometry (ψ, θ, φ), degrees, written as tags.
    pub geometry_deg: [f64; 3],
    /// CIELAB relative to the white.
    pub lab: [f64; 3],
    /// CIE XYZ, Y = 100 for the perfect diffuser.
    pub xyz: [f64; 3],
    /// The radiance factors β = π·BRDF on the document's grid (1.0 = the
    /// perfect diffuser: the reflectance factor).
    pub spectrum: &'a [f64],
}

/// What a document says: who wrote it and when, the viewing, the grid and
/// the objects.
#[derive(Debug, Clone, PartialEq)]
pub struct CxfDocument<'a> {
    /// `FileInformation/Creator`.
    pub creator: String,
    /// `FileInformation/CreationDate` and every Object's, xs:dateTime
    /// (`YYYY-MM-DDThh:mm:ssZ`).
    pub created: String,
    /// `FileInformation/Description`.
    pub description: String,
    /// `FileInformation/Comment`.
    pub comment: String,
    /// `FileInformation/Tag`s (name, value).
    pub tags: Vec<(String, String)>,
    /// The illuminant of the colorimetry.
    pub illuminant: CxfIlluminant<'a>,
    /// EObserverType: `2_Degree` or `10_Degree`.
    pub observer: &'a str,
    /// EAstmTableType: `E308_1nm`, `E308_Table5`, …
    pub method: &'a str,
    /// The grid of every spectrum.
    pub grid: CxfGrid,
    /// One per geometry.
    pub objects: Vec<CxfObject<'a>>,
}

/// The BRDFAngle (incidence, aspecular, azimuth), degrees, of the model
/// geometry (ψ, θ, φ): in the plane of incidence (φ = 0 or ±180°) the usual
/// aspecular angle γ = ψ ∓ θ with azimuth 0; out of it γ = ψ − θ and the
/// azimuth φ. The inverse of [`observation_of_brdf_angle`].
pub fn brdf_angle_of_observation(
    incidence_deg: f64,
    observation_deg: f64,
    azimuth_deg: f64,
) -> (f64, f64, f64) {
    if azimuth_deg.abs() == 180.0 {
        (incidence_deg, incidence_deg + observation_deg, 0.0)
    } else {
        (incidence_deg, incidence_deg - observation_deg, azimuth_deg)
    }
}

/// The BRDFAngle `Notation` of (incidence, aspecular, azimuth): `45as15`,
/// with `az90` appended out of the plane of incidence.
pub fn notation(incidence_deg: f64, aspecular_deg: f64, azimuth_deg: f64) -> String {
    if azimuth_deg == 0.0 {
        format!("{}as{}", num(incidence_deg), num(aspecular_deg))
    } else {
        format!(
            "{}as{}az{}",
            num(incidence_deg),
            num(aspecular_deg),
            num(azimuth_deg)
        )
    }
}

/// A finite number as xs:double text: the shortest decimal that reads
/// back as the same f64 (as the JSON answers print it), with an exponent
/// below 10⁻⁵ and from 10¹⁶ on (`4.2e-7`), −0 as 0.
fn num(x: f64) -> String {
    let x = x + 0.0;
    if x != 0.0 && !(1e-5..1e16).contains(&x.abs()) {
        format!("{x:e}")
    } else {
        format!("{x}")
    }
}

/// `s` as XML text or attribute value: markup escaped, and the characters
/// XML 1.0 does not allow dropped.
fn escaped(s: &str) -> String {
    let allowed: String = s
        .chars()
        .filter(|&c| {
            matches!(c, '\t' | '\n' | '\r' | '\u{20}'..='\u{d7ff}' | '\u{e000}'..='\u{fffd}' | '\u{10000}'..)
        })
        .collect();
    quick_xml::escape::escape(allowed.as_str()).into_owned()
}

/// A small indenting XML writer.
struct Xml {
    out: String,
    depth: usize,
}

impl Xml {
    fn indent(&mut self) {
        for _ in 0..self.depth {
            self.out.push_str("  ");
        }
    }

    fn start(&mut self, name: &str, attributes: &[(&str, &str)], empty: bool) {
        self.indent();
        self.out.push('<');
        self.out.push_str(name);
        for (k, v) in attributes {
            self.out.push(' ');
            self.out.push_str(k);
            self.out.push_str("=\"");
            self.out.push_str(&escaped(v));
            self.out.push('"');
        }
        self.out.push_str(if empty { "/>\n" } else { ">\n" });
        if !empty {
            self.depth += 1;
        }
    }

    fn open(&mut self, name: &str, attributes: &[(&str, &str)]) {
        self.start(name, attributes, false);
    }

    fn empty(&mut self, name: &str, attributes: &[(&str, &str)]) {
        self.start(name, attributes, true);
    }

    fn close(&mut self, name: &str) {
        self.depth -= 1;
        self.indent();
        self.out.push_str("</");
        self.out.push_str(name);
        self.out.push_str(">\n");
    }

    fn leaf(&mut self, name: &str, attributes: &[(&str, &str)], text: &str) {
        self.indent();
        self.out.push('<');
        self.out.push_str(name);
        for (k, v) in attributes {
            self.out.push(' ');
            self.out.push_str(k);
            self.out.push_str("=\"");
            self.out.push_str(&escaped(v));
            self.out.push('"');
        }
        self.out.push('>');
        self.out.push_str(&escaped(text));
        self.out.push_str("</");
        self.out.push_str(name);
        self.out.push_str(">\n");
    }

    /// `<prefix:name>` with children `<prefix:c>` holding the three values.
    fn triple(
        &mut self,
        name: &str,
        names: [&str; 3],
        values: &[f64; 3],
        attributes: &[(&str, &str)],
    ) {
        let prefix = name.split_once(':').map_or("", |(p, _)| p);
        self.open(name, attributes);
        for (c, v) in names.iter().zip(values) {
            self.leaf(&format!("{prefix}:{c}"), &[], &num(*v));
        }
        self.close(name);
    }
}

/// Which of an Object's values the core schema's ranges can hold.
struct Fits {
    spectrum: bool,
    lab: bool,
    xyz: bool,
}

impl Fits {
    fn of(object: &CxfObject) -> Self {
        let [lo, hi] = CXF_REFLECTANCE_RANGE;
        Fits {
            spectrum: object.spectrum.iter().all(|&r| r > lo && r < hi),
            // ColorCIELab: L ≥ 0; ColorCIEXYZ: X, Y, Z ≥ 0.
            lab: object.lab[0] >= 0.0,
            xyz: object.xyz.iter().all(|&x| x >= 0.0),
        }
    }

    fn all(&self) -> bool {
        self.spectrum && self.lab && self.xyz
    }
}

/// Writes `doc` as a CxF3 document valid against the core schema 3.0.018:
/// one Object per geometry (Id `object-N`) with its ReflectanceSpectrum,
/// ColorCIELab and ColorCIEXYZ, each referring to the ColorSpecification
/// `spec-N` of its geometry (TristimulusSpec and a MultiAngle BRDFAngle
/// MeasurementSpec). A value outside the schema's ranges (a radiance factor
/// of 3 or more near the mirror direction, a negative L* or XYZ) is left
/// out of the Object, which says so in its Comment, and written in
/// `CustomResources` in [`GLINT_NAMESPACE`] instead (docs/cxf.md). Refuses
/// (with the reason) a non-finite number or a spectrum whose length is not
/// the grid's, so that no invalid document is ever written.
pub fn write_document(doc: &CxfDocument) -> Result<String, String> {
    check_document(doc)?;
    let mut x = Xml {
        out: String::from("<?xml version=\"1.0\" encoding=\"UTF-8\"?>\n"),
        depth: 0,
    };
    x.open("cc:CxF", &[("xmlns:cc", CXF_NAMESPACE)]);
    x.open("cc:FileInformation", &[]);
    x.leaf("cc:Creator", &[], &doc.creator);
    x.leaf("cc:CreationDate", &[], &doc.created);
    x.leaf("cc:Description", &[], &doc.description);
    x.leaf("cc:Comment", &[], &doc.comment);
    for (name, value) in &doc.tags {
        x.empty("cc:Tag", &[("Name", name), ("Value", value)]);
    }
    x.close("cc:FileInformation");
    x.open("cc:Resources", &[]);
    let fits: Vec<Fits> = doc.objects.iter().map(Fits::of).collect();
    let (start, increment) = (
        doc.grid.start_nm.to_string(),
        doc.grid.increment_nm.to_string(),
    );
    if !doc.objects.is_empty() {
        x.open("cc:ObjectCollection", &[]);
        for (i, (object, fit)) in doc.objects.iter().zip(&fits).enumerate() {
            let (id, spec) = (format!("object-{}", i + 1), format!("spec-{}", i + 1));
            let r = [("ColorSpecification", spec.as_str())];
            x.open(
                "cc:Object",
                &[
                    ("ObjectType", "Standard"),
                    ("Name", &object.name),
                    ("Id", &id),
                ],
            );
            x.leaf("cc:CreationDate", &[], &doc.created);
            if !fit.all() {
                x.leaf("cc:Comment", &[], &out_of_range_comment(object, fit, &id));
            }
            // ColorValues is optional, but not empty.
            let any = fit.spectrum || fit.lab || fit.xyz;
            if any {
                x.open("cc:ColorValues", &[]);
            }
            if fit.spectrum {
                let list: Vec<String> = object.spectrum.iter().map(|&r| num(r)).collect();
                x.leaf(
                    "cc:ReflectanceSpectrum",
                    &[("ColorSpecification", &spec), ("StartWL", &start)],
                    &list.join(" "),
                );
            }
            if fit.lab {
                x.triple("cc:ColorCIELab", ["L", "A", "B"], &object.lab, &r);
            }
            if fit.xyz {
                x.triple("cc:ColorCIEXYZ", ["X", "Y", "Z"], &object.xyz, &r);
            }
            if any {
                x.close("cc:ColorValues");
            }
            x.open("cc:TagCollection", &[("Name", "Glint geometry")]);
            for (name, v) in ["incidence_deg", "observation_deg", "azimuth_deg"]
                .iter()
                .zip(object.geometry_deg)
            {
                x.empty("cc:Tag", &[("Name", name), ("Value", &num(v))]);
            }
            x.close("cc:TagCollection");
            x.close("cc:Object");
        }
        x.close("cc:ObjectCollection");
        x.open("cc:ColorSpecificationCollection", &[]);
        for (i, object) in doc.objects.iter().enumerate() {
            write_specification(
                &mut x,
                doc,
                object,
                &format!("spec-{}", i + 1),
                &start,
                &increment,
            );
        }
        x.close("cc:ColorSpecificationCollection");
    }
    x.close("cc:Resources");
    if fits.iter().any(|f| !f.all()) {
        x.open("cc:CustomResources", &[]);
        x.open(
            "glint:OutOfRangeValues",
            &[("xmlns:glint", GLINT_NAMESPACE)],
        );
        for (i, (object, fit)) in doc.objects.iter().zip(&fits).enumerate() {
            if fit.all() {
                continue;
            }
            let (id, spec) = (format!("object-{}", i + 1), format!("spec-{}", i + 1));
            x.open(
                "glint:Object",
                &[("Id", &id), ("ColorSpecification", &spec)],
            );
            if !fit.spectrum {
                let list: Vec<String> = object.spectrum.iter().map(|&r| num(r)).collect();
                x.leaf(
                    "glint:ReflectanceSpectrum",
                    &[("StartWL", &start), ("Increment", &increment)],
                    &list.join(" "),
                );
            }
            if !fit.lab {
                x.triple("glint:ColorCIELab", ["L", "A", "B"], &object.lab, &[]);
            }
            if !fit.xyz {
                x.triple("glint:ColorCIEXYZ", ["X", "Y", "Z"], &object.xyz, &[]);
            }
            x.close("glint:Object");
        }
        x.close("glint:OutOfRangeValues");
        x.close("cc:CustomResources");
    }
    x.close("cc:CxF");
    Ok(x.out)
}

/// What an Object's Comment says of its values written in CustomResources
/// (the Object `id`), with the ranges they leave.
fn out_of_range_comment(object: &CxfObject, fit: &Fits, id: &str) -> String {
    let mut parts = Vec::new();
    if !fit.spectrum {
        let low = object
            .spectrum
            .iter()
            .cloned()
            .fold(f64::INFINITY, f64::min);
        let peak = object
            .spectrum
            .iter()
            .cloned()
            .fold(f64::NEG_INFINITY, f64::max);
        parts.push(format!(
            "the spectrum (reflectance factors {} to {}; CxF3 allows above -0.1 and below 3.0)",
            num(low),
            num(peak)
        ));
    }
    if !fit.lab {
        parts.push(format!(
            "CIELAB (L* = {}; CxF3 allows L* >= 0)",
            num(object.lab[0])
        ));
    }
    if !fit.xyz {
        let [x, y, z] = object.xyz.map(num);
        parts.push(format!("XYZ ({x}, {y}, {z}; CxF3 allows X, Y, Z >= 0)"));
    }
    format!(
        "Outside the CxF3 core ranges, so written in CustomResources (namespace {GLINT_NAMESPACE}, OutOfRangeValues/Object[@Id='{id}']) instead: {}.",
        parts.join("; ")
    )
}

/// One ColorSpecification: the viewing, and the geometry as a MultiAngle
/// BRDFAngle.
fn write_specification(
    x: &mut Xml,
    doc: &CxfDocument,
    object: &CxfObject,
    id: &str,
    start: &str,
    increment: &str,
) {
    x.open("cc:ColorSpecification", &[("Id", id)]);
    x.open("cc:TristimulusSpec", &[]);
    match doc.illuminant {
        CxfIlluminant::Standard { name, white_xyz } => {
            let [wx, wy, wz] = white_xyz.map(num);
            x.leaf("cc:Illuminant", &[("X", &wx), ("Y", &wy), ("Z", &wz)], name);
        }
        CxfIlluminant::Custom {
            wavelengths_nm,
            values,
        } => {
            x.open(
                "cc:CustomIlluminant",
                &[("Name", "custom SPD of the request (peak 1)")],
            );
            for (l, v) in wavelengths_nm.iter().zip(values) {
                x.leaf("cc:SpectralPoint", &[("WL", &num(*l))], &num(*v));
            }
            x.close("cc:CustomIlluminant");
        }
    }
    x.leaf("cc:Observer", &[], doc.observer);
    x.leaf("cc:Method", &[], doc.method);
    x.close("cc:TristimulusSpec");
    x.open("cc:MeasurementSpec", &[]);
    x.leaf("cc:MeasurementType", &[], "Spectrum_Reflectance");
    x.open("cc:GeometryChoice", &[]);
    x.open("cc:MultiAngle", &[]);
    let n = notation(
        object.incidence_deg,
        object.aspecular_deg,
        object.azimuth_deg,
    );
    x.open("cc:BRDFAngle", &[("Notation", &n)]);
    x.leaf("cc:IlluminationAngle", &[], &num(object.incidence_deg));
    x.leaf("cc:Aspecular", &[], &num(object.aspecular_deg));
    x.leaf("cc:Azimuth", &[], &num(object.azimuth_deg));
    x.close("cc:BRDFAngle");
    x.close("cc:MultiAngle");
    x.close("cc:GeometryChoice");
    x.empty(
        "cc:WavelengthRange",
        &[("StartWL", start), ("Increment", increment)],
    );
    x.close("cc:MeasurementSpec");
    x.close("cc:ColorSpecification");
}

/// The checks that keep [`write_document`] from writing an invalid
/// document: finite numbers, a spectrum per object on the grid, a
/// CxF3 grid, known enumeration values.
fn check_document(doc: &CxfDocument) -> Result<(), String> {
    let [lo, hi] = CXF_START_RANGE_NM;
    if !(lo..=hi).contains(&doc.grid.start_nm)
        || !CXF_INCREMENTS_NM.contains(&doc.grid.increment_nm)
    {
        return Err(format!("grid {:?} is not a CxF3 grid", doc.grid));
    }
    if !OBSERVERS.contains(&doc.observer) || !METHODS.contains(&doc.method) {
        return Err(format!(
            "observer {} or method {} is not a CxF3 name",
            doc.observer, doc.method
        ));
    }
    match doc.illuminant {
        CxfIlluminant::Standard { name, white_xyz } => {
            if !ILLUMINANTS.contains(&name) || white_xyz.iter().any(|v| !v.is_finite()) {
                return Err(format!("illuminant {name} {white_xyz:?}"));
            }
        }
        CxfIlluminant::Custom {
            wavelengths_nm,
            values,
        } => {
            if wavelengths_nm.is_empty()
                || wavelengths_nm.len() != values.len()
                || wavelengths_nm.iter().chain(values).any(|v| !v.is_finite())
            {
                return Err("the custom illuminant is empty, uneven or not finite".into());
            }
        }
    }
    for (i, o) in doc.objects.iter().enumerate() {
        let numbers = [o.incidence_deg, o.aspecular_deg, o.azimuth_deg]
            .into_iter()
            .chain(o.geometry_deg)
            .chain(o.lab)
            .chain(o.xyz)
            .chain(o.spectrum.iter().copied());
        if numbers.clone().any(|v| !v.is_finite()) {
            return Err(format!("object {} has a number that is not finite", i + 1));
        }
        if o.spectrum.len() < 2 {
            return Err(format!(
                "object {} has {} spectral values",
                i + 1,
                o.spectrum.len()
            ));
        }
    }
    if let Some(first) = doc.objects.first() {
        if doc
            .objects
            .iter()
            .any(|o| o.spectrum.len() != first.spectrum.len())
        {
            return Err("the spectra have different lengths".into());
        }
    }
    Ok(())
}

/// The CxF3 method names (EAstmTableType).
const METHODS: [&str; 4] = ["E308_Table5", "E308_Table6", "E308_1nm", "unknown"];

/// The Glint viewing in CxF3 names: the illuminant (with its white), the
/// observer (EObserverType) and the method (EAstmTableType: `integrate` is
/// the 1 nm sum, `astm-e308` the Table 5 weights without bandpass
/// correction).
fn cxf_viewing(v: &Viewing) -> (CxfIlluminant<'_>, &'static str, &'static str) {
    let illuminant = match &v.illuminant {
        Illuminant::Standard(s) => CxfIlluminant::Standard {
            name: s.as_str(),
            white_xyz: v.weights.white,
        },
        Illuminant::Custom {
            wavelengths_nm,
            values,
        } => CxfIlluminant::Custom {
            wavelengths_nm,
            values,
        },
    };
    let observer = match v.observer {
        Observer::Cie1931 => "2_Degree",
        Observer::Cie1964 => "10_Degree",
    };
    let method = match v.method {
        Method::Integrate => "E308_1nm",
        Method::AstmE308 => "E308_Table5",
    };
    (illuminant, observer, method)
}

/// What every Glint document's FileInformation/Comment says.
const COMMENT: &str = "Computed by the Glint model, not measured. Spectra are radiance factors beta = pi * BRDF (1.0 = the perfect diffuser: the CxF3 reflectance factor); XYZ has Y = 100 for the perfect diffuser; CIELAB is relative to the white of the illuminant (the X, Y, Z of the Illuminant element).";

/// A Glint document of `results` under `viewing` (each with its radiance
/// factors), the objects made by `object`.
fn glint_document<'a>(
    viewing: &'a Viewing,
    results: &'a [ColorResult],
    created: &str,
    description: &str,
    mut tags: Vec<(String, String)>,
    object: impl Fn(usize, &ColorResult) -> (String, (f64, f64, f64)),
) -> Result<String, String> {
    let grid = cxf_grid(&viewing.weights.wavelengths_nm)?;
    let (illuminant, observer, method) = cxf_viewing(viewing);
    let mut objects = Vec::with_capacity(results.len());
    for (i, r) in results.iter().enumerate() {
        let spectrum = r
            .radiance_factor
            .as_deref()
            .ok_or_else(|| format!("result {} has no radiance factors", i + 1))?;
        let (name, (incidence_deg, aspecular_deg, azimuth_deg)) = object(i, r);
        let g = &r.geometry;
        objects.push(CxfObject {
            name,
            incidence_deg,
            aspecular_deg,
            azimuth_deg,
            geometry_deg: [g.incidence_deg(), g.observation_deg(), g.azimuth_deg()],
            lab: r.lab,
            xyz: r.xyz,
            spectrum,
        });
    }
    tags.extend([
        (
            "illuminant".to_string(),
            viewing.illuminant.name().to_string(),
        ),
        (
            "observer".to_string(),
            viewing.observer.as_str().to_string(),
        ),
        (
            "method".to_string(),
            match viewing.method {
                Method::Integrate => "integrate",
                Method::AstmE308 => "astm-e308",
            }
            .to_string(),
        ),
    ]);
    write_document(&CxfDocument {
        creator: format!("Glint {}", env!("CARGO_PKG_VERSION")),
        created: created.to_string(),
        description: description.to_string(),
        comment: COMMENT.to_string(),
        tags,
        illuminant,
        observer,
        method,
        grid,
        objects,
    })
}

/// The `/v1/color` document: one Object per geometry, named `ψ/θ/φ` (as
/// the CGATS table's SAMPLE_NAME), its BRDFAngle from
/// [`brdf_angle_of_observation`]. `created` is the xs:dateTime of every
/// CreationDate; each result needs its radiance factors.
pub fn color_document(
    viewing: &Viewing,
    results: &[ColorResult],
    created: &str,
) -> Result<String, String> {
    glint_document(
        viewing,
        results,
        created,
        "Glint /v1/color: colour of the scene per geometry",
        Vec::new(),
        |_, r| {
            let g = &r.geometry;
            let (psi, theta, phi) = (g.incidence_deg(), g.observation_deg(), g.azimuth_deg());
            (
                format!("{}/{}/{}", num(psi), num(theta), num(phi)),
                brdf_angle_of_observation(psi, theta, phi),
            )
        },
    )
}

/// The `/v1/multiangle` document: one Object per aspecular angle
/// ([`ASPECULAR_DEG`], in order, as `results` are), named `45asγ` as its
/// BRDFAngle's Notation (45° illumination, aspecular γ, azimuth 0), and the
/// flop index as the FileInformation tag `FlopIndex` (`undefined` when it
/// is).
pub fn multiangle_document(
    viewing: &Viewing,
    results: &[ColorResult],
    flop_index: Option<f64>,
    created: &str,
) -> Result<String, String> {
    if results.len() != ASPECULAR_DEG.len() {
        return Err(format!("{} multi-angle results", results.len()));
    }
    glint_document(
        viewing,
        results,
        created,
        "Glint /v1/multiangle: 45 degree incidence, aspecular angles -15, 15, 25, 45, 75, 110",
        vec![(
            "FlopIndex".to_string(),
            flop_index
                .filter(|f| f.is_finite())
                .map_or("undefined".to_string(), num),
        )],
        |i, _| {
            let gamma = ASPECULAR_DEG[i];
            (
                notation(INCIDENCE_DEG, gamma, 0.0),
                (INCIDENCE_DEG, gamma, 0.0),
            )
        },
    )
}

// ------------------------------------------------------------------ reading

/// The namespaces the reader keeps elements of.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
enum Ns {
    Cxf,
    Glint,
}

/// A kept element: its local name, unprefixed attributes, text (for the
/// elements whose text is read) and kept children.
#[derive(Debug)]
struct Element {
    ns: Ns,
    name: String,
    attributes: Vec<(String, String)>,
    text: String,
    children: Vec<Element>,
}

impl Element {
    fn attribute(&self, name: &str) -> Option<&str> {
        self.attributes
            .iter()
            .find(|(n, _)| n == name)
            .map(|(_, v)| v.as_str())
    }

    fn children<'a>(&'a self, ns: Ns, name: &'a str) -> impl Iterator<Item = &'a Element> + 'a {
        self.children
            .iter()
            .filter(move |c| c.ns == ns && c.name == name)
    }

    fn child(&self, ns: Ns, name: &str) -> Option<&Element> {
        self.children.iter().find(|c| c.ns == ns && c.name == name)
    }
}

/// The CxF3 elements the reader keeps, and whether their text is read.
const CXF_KEPT: &[(&str, bool)] = &[
    ("CxF", false),
    ("Resources", false),
    ("ObjectCollection", false),
    ("Object", false),
    ("ColorValues", false),
    ("ReflectanceSpectrum", true),
    ("ColorCIELab", false),
    ("ColorCIEXYZ", false),
    ("L", true),
    ("A", true),
    ("B", true),
    ("X", true),
    ("Y", true),
    ("Z", true),
    ("ColorSpecificationCollection", false),
    ("ColorSpecification", false),
    ("TristimulusSpec", false),
    ("Illuminant", true),
    ("CustomIlluminant", false),
    ("Observer", true),
    ("MeasurementSpec", false),
    ("GeometryChoice", false),
    ("MultiAngle", false),
    ("BRDFAngle", false),
    ("IlluminationAngle", true),
    ("Aspecular", true),
    ("Azimuth", true),
    ("WavelengthRange", false),
    ("CustomResources", false),
];

/// Glint's elements in `CustomResources` (docs/cxf.md): the values of an
/// Object that the core ranges cannot hold, in the core's own layout.
const GLINT_KEPT: &[(&str, bool)] = &[
    ("OutOfRangeValues", false),
    ("Object", false),
    ("ReflectanceSpectrum", true),
    ("ColorCIELab", false),
    ("ColorCIEXYZ", false),
    ("L", true),
    ("A", true),
    ("B", true),
    ("X", true),
    ("Y", true),
    ("Z", true),
];

/// Whether an element is kept, and whether its text is read.
fn kept(ns: Ns, name: &str) -> Option<bool> {
    let table = match ns {
        Ns::Cxf => CXF_KEPT,
        Ns::Glint => GLINT_KEPT,
    };
    table
        .iter()
        .find(|(n, _)| *n == name)
        .map(|&(_, text)| text)
}

/// An open element while parsing: kept (with whether its text is read) or
/// skipped with its whole subtree.
enum Open {
    Kept(Element, bool),
    Skipped,
}

/// Parses `xml` into the tree of kept elements, checking well-formedness
/// and the bounds; the root must be `CxF` in [`CXF_NAMESPACE`].
fn parse_tree(xml: &[u8]) -> Result<Element, CxfError> {
    let text = std::str::from_utf8(xml).map_err(|e| {
        CxfError::new(
            format!(
                "the document is not UTF-8 (invalid byte at offset {}); CxF3 documents are read as UTF-8",
                e.valid_up_to()
            ),
            "",
        )
    })?;
    let text = text.strip_prefix('\u{feff}').unwrap_or(text);
    let mut reader = NsReader::from_str(text);
    let mut stack: Vec<Open> = Vec::new();
    let mut path: Vec<String> = Vec::new();
    let mut root: Option<Element> = None;
    let (mut objects, mut elements) = (0usize, 0usize);
    let where_ = |path: &[String]| path.join("/");
    loop {
        let position = reader.buffer_position();
        let (ns, event) = match reader.read_resolved_event() {
            Ok((ns, event)) => {
                let ns = match ns {
                    ResolveResult::Bound(n) if n.into_inner() == CXF_NAMESPACE => Ok(Some(Ns::Cxf)),
                    ResolveResult::Bound(n) if n.into_inner() == GLINT_NAMESPACE => {
                        Ok(Some(Ns::Glint))
                    }
                    ResolveResult::Unknown(prefix) => Err(prefix),
                    _ => Ok(None),
                };
                (ns, event)
            }
            Err(e) => {
                return Err(CxfError::new(
                    format!(
                        "not well-formed XML at byte {}: {e}",
                        reader.error_position()
                    ),
                    where_(&path),
                ))
            }
        };
        match event {
            Event::Start(ref start) | Event::Empty(ref start) => {
                let empty = matches!(event, Event::Empty(_));
                let local = start.local_name().into_inner().to_string();
                let ns = ns.map_err(|prefix| {
                    CxfError::new(
                        format!(
                            "element <{}> uses the undeclared namespace prefix '{prefix}'",
                            start.name().into_inner()
                        ),
                        where_(&path),
                    )
                })?;
                if root.is_some() {
                    return Err(CxfError::new(
                        format!(
                            "element <{local}> after the end of the root element (byte {position})"
                        ),
                        "",
                    ));
                }
                if stack.len() >= MAX_DEPTH {
                    return Err(CxfError::new(
                        format!("elements nest deeper than {MAX_DEPTH} levels"),
                        where_(&path),
                    ));
                }
                if stack.is_empty() && !(ns == Some(Ns::Cxf) && local == "CxF") {
                    return Err(CxfError::new(
                        format!("the root element is <{}>; a CxF3 document's root is CxF in the namespace {CXF_NAMESPACE}", start.name().into_inner()),
                        "",
                    ));
                }
                let parent_kept = matches!(stack.last(), None | Some(Open::Kept(..)));
                let keep = match ns {
                    Some(ns) if parent_kept => kept(ns, &local).map(|text| (ns, text)),
                    _ => None,
                };
                path.push(local.clone());
                let Some((ns, with_text)) = keep else {
                    stack.push(Open::Skipped);
                    if empty {
                        close(&mut stack, &mut path, &mut root);
                    }
                    continue;
                };
                elements += 1;
                if elements > MAX_ELEMENTS {
                    return Err(CxfError::new(
                        format!("the document has more than {MAX_ELEMENTS} elements with values"),
                        where_(&path),
                    ));
                }
                if ns == Ns::Cxf && local == "Object" {
                    objects += 1;
                    if objects > MAX_OBJECTS {
                        return Err(CxfError::new(
                            format!("the document has more than {MAX_OBJECTS} objects"),
                            where_(&path),
                        ));
                    }
                }
                let mut attributes = Vec::new();
                for attribute in start.attributes() {
                    let attribute = attribute.map_err(|e| {
                        CxfError::new(
                            format!("malformed attribute at byte {position}: {e}"),
                            where_(&path),
                        )
                    })?;
                    // Namespace declarations and qualified attributes
                    // (xsi:…) carry nothing the reader uses.
                    if attribute.key.prefix().is_some() || attribute.key.into_inner() == "xmlns" {
                        continue;
                    }
                    let value = attribute
                        .normalized_value(XmlVersion::Implicit1_0)
                        .map_err(|e| {
                            CxfError::new(
                                format!("attribute {}: {e}", attribute.key.into_inner()),
                                where_(&path),
                            )
                        })?;
                    attributes.push((attribute.key.into_inner().to_string(), value.into_owned()));
                }
                stack.push(Open::Kept(
                    Element {
                        ns,
                        name: local,
                        attributes,
                        text: String::new(),
                        children: Vec::new(),
                    },
                    with_text,
                ));
                if empty {
                    close(&mut stack, &mut path, &mut root);
                }
            }
            Event::End(_) => {
                if stack.is_empty() {
                    // quick-xml reports unmatched end tags itself.
                    return Err(CxfError::new("an end tag without its start tag", ""));
                }
                close(&mut stack, &mut path, &mut root);
            }
            Event::Text(t) => {
                let content = t.xml10_content();
                append_text(&mut stack, &path, &content, root.is_some())?;
            }
            Event::CData(c) => {
                let content = c.xml10_content();
                append_text(&mut stack, &path, &content, root.is_some())?;
            }
            Event::GeneralRef(r) => {
                let name: &str = r.as_ref();
                let resolved = match r.resolve_char_ref() {
                    Ok(Some(c)) => c.to_string(),
                    Ok(None) => match resolve_xml_entity(name) {
                        Some(s) => s.to_string(),
                        None => {
                            return Err(CxfError::new(
                                format!("unknown entity &{name}; (only the five XML entities and character references are allowed)"),
                                where_(&path),
                            ))
                        }
                    },
                    Err(e) => {
                        return Err(CxfError::new(
                            format!("bad character reference &{name};: {e}"),
                            where_(&path),
                        ))
                    }
                };
                append_text(&mut stack, &path, &resolved, root.is_some())?;
            }
            Event::DocType(_) => {
                return Err(CxfError::new(
                    "a DOCTYPE declaration is not allowed in a CxF3 document",
                    "",
                ))
            }
            Event::Eof => break,
            Event::Decl(_) | Event::PI(_) | Event::Comment(_) => {}
        }
    }
    if !stack.is_empty() {
        return Err(CxfError::new(
            format!(
                "the document ends inside <{}> (truncated?)",
                path.last().map_or("", String::as_str)
            ),
            where_(&path),
        ));
    }
    root.ok_or_else(|| CxfError::new("the document has no root element (empty?)", ""))
}

/// Closes the innermost open element: a kept one joins its parent (or
/// becomes the root).
fn close(stack: &mut Vec<Open>, path: &mut Vec<String>, root: &mut Option<Element>) {
    path.pop();
    if let Some(Open::Kept(element, _)) = stack.pop() {
        match stack.last_mut() {
            Some(Open::Kept(parent, _)) => parent.children.push(element),
            Some(Open::Skipped) => {}
            None => *root = Some(element),
        }
    }
}

/// Adds text to the open element when its text is read; text outside the
/// root must be white space.
fn append_text(
    stack: &mut [Open],
    path: &[String],
    text: &str,
    after_root: bool,
) -> Result<(), CxfError> {
    match stack.last_mut() {
        Some(Open::Kept(element, true)) => {
            if element.text.len() + text.len() > MAX_TEXT_BYTES {
                return Err(CxfError::new(
                    format!(
                        "the text of <{}> is longer than {MAX_TEXT_BYTES} bytes",
                        element.name
                    ),
                    path.join("/"),
                ));
            }
            element.text.push_str(text);
            Ok(())
        }
        Some(_) => Ok(()),
        None if text.trim().is_empty() => Ok(()),
        None => Err(CxfError::new(
            format!(
                "text {} the root element",
                if after_root { "after" } else { "before" }
            ),
            "",
        )),
    }
}

/// The CxF3 illuminant names (EIlluminantType).
const ILLUMINANTS: [&str; 23] = [
    "A", "B", "C", "D50", "D55", "D60", "D65", "D75", "E", "F2", "F3", "F7", "F9", "F10", "F11",
    "F12", "9300", "TL84", "TL83", "UL30", "UL35", "UL50", "Custom",
];

/// The CxF3 observer names (EObserverType).
const OBSERVERS: [&str; 3] = ["2_Degree", "10_Degree", "Custom_CMF"];

/// A finite number from an element's text or an attribute (xs:double;
/// INF and NaN are refused).
fn number(text: &str, path: &str, what: &str) -> Result<f64, CxfError> {
    let t = text.trim();
    match t.parse::<f64>() {
        Ok(x) if x.is_finite() => Ok(x),
        _ => Err(CxfError::new(
            format!(
                "{what} must be a finite number, not '{}'",
                t.chars().take(40).collect::<String>()
            ),
            path,
        )),
    }
}

/// The number in the child `name` of `parent`.
fn child_number(parent: &Element, ns: Ns, name: &str, path: &str) -> Result<f64, CxfError> {
    let p = format!("{path}/{name}");
    match parent.child(ns, name) {
        Some(c) => number(&c.text, &p, name),
        None => Err(CxfError::new(
            format!("<{}> has no {name}", parent.name),
            path,
        )),
    }
}

/// One BRDFAngle of a specification.
#[derive(Debug, Clone)]
struct Angle {
    notation: String,
    incidence_deg: f64,
    aspecular_deg: f64,
    azimuth_deg: Option<f64>,
}

/// What a ColorSpecification says about the values that refer to it.
#[derive(Debug)]
struct Spec {
    angles: Vec<Angle>,
    by_notation: HashMap<String, usize>,
    illuminant: Option<String>,
    observer: Option<String>,
    /// WavelengthRange (StartWL, Increment).
    start_nm: Option<f64>,
    increment_nm: Option<f64>,
}

/// Reads one ColorSpecification (at `path`).
fn read_spec(spec: &Element, path: &str) -> Result<Spec, CxfError> {
    let (mut illuminant, mut observer) = (None, None);
    if let Some(t) = spec.child(Ns::Cxf, "TristimulusSpec") {
        let tp = format!("{path}/TristimulusSpec");
        if let Some(i) = t.child(Ns::Cxf, "Illuminant") {
            let name = i.text.trim();
            if !ILLUMINANTS.contains(&name) {
                return Err(CxfError::new(
                    format!(
                        "illuminant '{name}' is not a CxF3 illuminant ({})",
                        ILLUMINANTS.join(", ")
                    ),
                    format!("{tp}/Illuminant"),
                ));
            }
            illuminant = Some(name.to_string());
        } else if t.child(Ns::Cxf, "CustomIlluminant").is_some() {
            illuminant = Some("Custom".to_string());
        }
        if let Some(o) = t.child(Ns::Cxf, "Observer") {
            let name = o.text.trim();
            if !OBSERVERS.contains(&name) {
                return Err(CxfError::new(
                    format!(
                        "observer '{name}' is not a CxF3 observer ({})",
                        OBSERVERS.join(", ")
                    ),
                    format!("{tp}/Observer"),
                ));
            }
            observer = Some(name.to_string());
        }
    }
    let mp = format!("{path}/MeasurementSpec");
    let measurement = spec
        .child(Ns::Cxf, "MeasurementSpec")
        .ok_or_else(|| CxfError::new("the ColorSpecification has no MeasurementSpec", path))?;
    let gp = format!("{mp}/GeometryChoice");
    let geometry = measurement
        .child(Ns::Cxf, "GeometryChoice")
        .ok_or_else(|| CxfError::new("the MeasurementSpec has no GeometryChoice", mp.as_str()))?;
    let multi = geometry.child(Ns::Cxf, "MultiAngle").ok_or_else(|| {
        CxfError::new(
            "the geometry is not MultiAngle: only MultiAngle/BRDFAngle geometries (illumination, aspecular and azimuth angles) can be read as multi-angle measurements",
            gp.as_str(),
        )
    })?;
    let mut angles = Vec::new();
    let mut by_notation = HashMap::new();
    let count = multi.children(Ns::Cxf, "BRDFAngle").count();
    for (k, a) in multi.children(Ns::Cxf, "BRDFAngle").enumerate() {
        let ap = if count > 1 {
            format!("{gp}/MultiAngle/BRDFAngle[{}]", k + 1)
        } else {
            format!("{gp}/MultiAngle/BRDFAngle")
        };
        let azimuth_deg = match a.child(Ns::Cxf, "Azimuth") {
            Some(z) => Some(number(&z.text, &format!("{ap}/Azimuth"), "Azimuth")?),
            None => None,
        };
        let notation = a.attribute("Notation").unwrap_or("").trim().to_string();
        by_notation.entry(notation.clone()).or_insert(k);
        angles.push(Angle {
            notation,
            incidence_deg: child_number(a, Ns::Cxf, "IlluminationAngle", &ap)?,
            aspecular_deg: child_number(a, Ns::Cxf, "Aspecular", &ap)?,
            azimuth_deg,
        });
    }
    if angles.is_empty() {
        return Err(CxfError::new(
            "MultiAngle lists no BRDFAngle",
            format!("{gp}/MultiAngle"),
        ));
    }
    let (mut start_nm, mut increment_nm) = (None, None);
    if let Some(w) = measurement.child(Ns::Cxf, "WavelengthRange") {
        let wp = format!("{mp}/WavelengthRange");
        if let Some(s) = w.attribute("StartWL") {
            start_nm = Some(number(s, &wp, "StartWL")?);
        }
        if let Some(s) = w.attribute("Increment") {
            let inc = number(s, &wp, "Increment")?;
            if inc <= 0.0 {
                return Err(CxfError::new(
                    format!("Increment must be > 0, not {inc}"),
                    wp,
                ));
            }
            increment_nm = Some(inc);
        }
    }
    Ok(Spec {
        angles,
        by_notation,
        illuminant,
        observer,
        start_nm,
        increment_nm,
    })
}

/// The values of one Object at one specification and angle.
#[derive(Debug, Default)]
struct Group {
    lab: Option<[f64; 3]>,
    xyz: Option<[f64; 3]>,
    spectrum: Option<(f64, f64, Vec<f64>)>,
}

/// Three numbers in the children `names` of `element` (at `path`).
fn triple(element: &Element, names: [&str; 3], path: &str) -> Result<[f64; 3], CxfError> {
    let mut out = [0.0; 3];
    for (o, name) in out.iter_mut().zip(names) {
        *o = child_number(element, element.ns, name, path)?;
    }
    Ok(out)
}

/// A spectrum's values (white-space separated finite numbers) and its grid:
/// `StartWL` from the element, else from the specification's
/// WavelengthRange; the increment from the WavelengthRange.
fn spectrum(element: &Element, spec: &Spec, path: &str) -> Result<(f64, f64, Vec<f64>), CxfError> {
    let mut values = Vec::new();
    for (i, token) in element.text.split_ascii_whitespace().enumerate() {
        if i >= MAX_SPECTRUM_VALUES {
            return Err(CxfError::new(
                format!("the spectrum has more than {MAX_SPECTRUM_VALUES} values"),
                path,
            ));
        }
        values.push(number(token, path, &format!("spectral value {}", i + 1))?);
    }
    if values.is_empty() {
        return Err(CxfError::new("the spectrum has no values", path));
    }
    let start = match element.attribute("StartWL") {
        Some(s) => number(s, path, "StartWL")?,
        None => spec.start_nm.ok_or_else(|| {
            CxfError::new(
                "the spectrum has no StartWL, and neither has its ColorSpecification's WavelengthRange",
                path,
            )
        })?,
    };
    let increment = match element.attribute("Increment") {
        // Glint's out-of-range spectra carry their increment themselves.
        Some(s) if element.ns == Ns::Glint => {
            let inc = number(s, path, "Increment")?;
            if inc <= 0.0 {
                return Err(CxfError::new(format!("Increment must be > 0, not {inc}"), path));
            }
            inc
        }
        _ => spec.increment_nm.ok_or_else(|| {
            CxfError::new(
                "the spectrum's ColorSpecification has no MeasurementSpec/WavelengthRange Increment, so its wavelengths are unknown",
                path,
            )
        })?,
    };
    Ok((start, increment, values))
}

/// Adds one value element (`ColorCIELab`, `ColorCIEXYZ` or
/// `ReflectanceSpectrum`, at `vp`) referring to `spec_id` to its Object's
/// `groups`, reading the specification into `specs` on first use.
fn read_value<'a>(
    spec_id: &'a str,
    value: &Element,
    vp: &str,
    spec_elements: &HashMap<&str, (usize, &Element)>,
    specs: &mut HashMap<&'a str, Spec>,
    groups: &mut Vec<((&'a str, usize), Group)>,
) -> Result<(), CxfError> {
    if spec_id.is_empty() {
        return Err(CxfError::new(
            format!("<{}> has no ColorSpecification attribute", value.name),
            vp,
        ));
    }
    if !specs.contains_key(spec_id) {
        let Some(&(k, element)) = spec_elements.get(spec_id) else {
            return Err(CxfError::new(
                format!(
                    "refers to ColorSpecification '{spec_id}', which the document does not define"
                ),
                vp,
            ));
        };
        let spec = read_spec(element, &format!("ColorSpecification[{}]", k + 1))?;
        specs.insert(spec_id, spec);
    }
    let spec = &specs[spec_id];
    let angle = if spec.angles.len() == 1 {
        0
    } else {
        let name = value.attribute("Name").unwrap_or("").trim();
        *spec.by_notation.get(name).ok_or_else(|| {
            CxfError::new(
                format!(
                    "ColorSpecification '{spec_id}' lists {} BRDFAngles; the value's Name ('{name}') must be the Notation of one of them",
                    spec.angles.len()
                ),
                vp,
            )
        })?
    };
    let key = (spec_id, angle);
    let index = match groups.iter().position(|(k, _)| *k == key) {
        Some(index) => index,
        None => {
            groups.push((key, Group::default()));
            groups.len() - 1
        }
    };
    let group = &mut groups[index].1;
    let twice = || {
        CxfError::new(
            format!(
                "a second <{}> for ColorSpecification '{spec_id}' in one Object",
                value.name
            ),
            vp,
        )
    };
    match value.name.as_str() {
        "ColorCIELab" => {
            if group.lab.is_some() {
                return Err(twice());
            }
            group.lab = Some(triple(value, ["L", "A", "B"], vp)?);
        }
        "ColorCIEXYZ" => {
            if group.xyz.is_some() {
                return Err(twice());
            }
            group.xyz = Some(triple(value, ["X", "Y", "Z"], vp)?);
        }
        _ => {
            if group.spectrum.is_some() {
                return Err(twice());
            }
            group.spectrum = Some(spectrum(value, spec, vp)?);
        }
    }
    Ok(())
}

/// Reads the measurements of a CxF3 document: one per Object and
/// ColorSpecification that its `ColorCIELab`, `ColorCIEXYZ` and
/// `ReflectanceSpectrum` values refer to (values of other kinds are
/// ignored, and so are Objects without any of these). The specification
/// must have a `MeasurementSpec/GeometryChoice/MultiAngle`; when it lists
/// several BRDFAngles, a value chooses its own by a `Name` equal to the
/// angle's `Notation`, giving one measurement per angle. The illuminant
/// and observer are those of the specification's `TristimulusSpec`
/// (`Custom` for a `CustomIlluminant`); a spectrum's grid is its `StartWL`
/// (else the WavelengthRange's) and the WavelengthRange's `Increment`.
/// Values that Glint wrote outside the core ranges, in its
/// `CustomResources` block ([`GLINT_NAMESPACE`]), are read as the Object's
/// own. Errors name the element at fault; the input is bounded as the
/// module says and never makes the reader panic.
pub fn read_measurements(xml: &[u8]) -> Result<Vec<CxfMeasurement>, CxfError> {
    let root = parse_tree(xml)?;
    let resources = root.child(Ns::Cxf, "Resources");
    let objects: Vec<&Element> = resources
        .into_iter()
        .flat_map(|r| r.children(Ns::Cxf, "ObjectCollection"))
        .flat_map(|c| c.children(Ns::Cxf, "Object"))
        .collect();
    if objects.is_empty() {
        return Err(CxfError::new(
            "the document has no Resources/ObjectCollection/Object",
            "CxF",
        ));
    }
    // The specifications by Id, read once each when first referred to.
    let mut spec_elements: HashMap<&str, (usize, &Element)> = HashMap::new();
    for (k, s) in resources
        .into_iter()
        .flat_map(|r| r.children(Ns::Cxf, "ColorSpecificationCollection"))
        .flat_map(|c| c.children(Ns::Cxf, "ColorSpecification"))
        .enumerate()
    {
        let id = s.attribute("Id").unwrap_or("");
        if spec_elements.insert(id, (k, s)).is_some() {
            return Err(CxfError::new(
                format!("two ColorSpecifications have the Id '{id}'"),
                format!("ColorSpecification[{}]", k + 1),
            ));
        }
    }
    let mut specs: HashMap<&str, Spec> = HashMap::new();
    // Glint's out-of-range values, by Object Id.
    let mut extra: HashMap<&str, Vec<(&str, &Element)>> = HashMap::new();
    for o in root
        .children(Ns::Cxf, "CustomResources")
        .flat_map(|c| c.children(Ns::Glint, "OutOfRangeValues"))
        .flat_map(|c| c.children(Ns::Glint, "Object"))
    {
        let (Some(id), Some(spec)) = (o.attribute("Id"), o.attribute("ColorSpecification")) else {
            return Err(CxfError::new(
                "a Glint out-of-range Object needs Id and ColorSpecification attributes",
                "CustomResources/OutOfRangeValues/Object",
            ));
        };
        extra
            .entry(id)
            .or_default()
            .extend(o.children.iter().map(|c| (spec, c)));
    }

    let mut out = Vec::new();
    for (i, object) in objects.iter().enumerate() {
        let op = format!("Object[{}]", i + 1);
        let object_id = object.attribute("Id").unwrap_or("");
        let core: Vec<(&str, &Element)> = object
            .child(Ns::Cxf, "ColorValues")
            .into_iter()
            .flat_map(|v| v.children.iter())
            .map(|c| (c.attribute("ColorSpecification").unwrap_or(""), c))
            .collect();
        let glint: &[(&str, &Element)] = extra.get(object_id).map_or(&[], Vec::as_slice);
        // (spec id, angle index) → values, in document order.
        let mut groups: Vec<((&str, usize), Group)> = Vec::new();
        for (values, base) in [
            (core.as_slice(), format!("{op}/ColorValues")),
            (
                glint,
                format!("CustomResources/OutOfRangeValues/Object[@Id='{object_id}']"),
            ),
        ] {
            let mut totals: HashMap<&str, usize> = HashMap::new();
            for (_, v) in values {
                *totals.entry(v.name.as_str()).or_insert(0) += 1;
            }
            let mut seen: HashMap<&str, usize> = HashMap::new();
            for &(spec_id, value) in values {
                if !matches!(
                    value.name.as_str(),
                    "ReflectanceSpectrum" | "ColorCIELab" | "ColorCIEXYZ"
                ) {
                    continue;
                }
                let total = totals[value.name.as_str()];
                let n = seen.entry(value.name.as_str()).or_insert(0);
                *n += 1;
                let vp = if total > 1 {
                    format!("{base}/{}[{n}]", value.name)
                } else {
                    format!("{base}/{}", value.name)
                };
                read_value(spec_id, value, &vp, &spec_elements, &mut specs, &mut groups)?;
            }
        }
        let name = object.attribute("Name").unwrap_or("").to_string();
        let several = groups.len() > 1;
        for ((spec_id, angle), group) in groups {
            let spec = &specs[spec_id];
            let a = &spec.angles[angle];
            out.push(CxfMeasurement {
                name: if several {
                    format!("{name} ({})", a.notation)
                } else {
                    name.clone()
                },
                incidence_deg: a.incidence_deg,
                aspecular_deg: a.aspecular_deg,
                azimuth_deg: a.azimuth_deg,
                lab: group.lab,
                xyz: group.xyz,
                spectrum: group.spectrum,
                illuminant: spec.illuminant.clone(),
                observer: spec.observer.clone(),
            });
        }
    }
    if out.is_empty() {
        return Err(CxfError::new(
            "no Object has ColorCIELab, ColorCIEXYZ or ReflectanceSpectrum values",
            "CxF/Resources/ObjectCollection",
        ));
    }
    Ok(out)
}

#[cfg(test)]
mod tests {
    use super::*;

    /// A multi-angle instrument export in the usual layout: `cc:` prefix,
    /// one ColorSpecification per angle, each Object's values referring to
    /// them, the grid in the specification's WavelengthRange.
    const INSTRUMENT: &str = r#"<?xml version="1.0" encoding="UTF-8"?>
<cc:CxF xmlns:cc="http://colorexchangeformat.com/CxF3-core" xmlns:xsi="http://www.w3.org/2001/XMLSchema-instance">
  <cc:FileInformation><cc:Creator>Spectro 12</cc:Creator></cc:FileInformation>
  <cc:Resources>
    <cc:ObjectCollection>
      <cc:Object ObjectType="Standard" Name="Silver &amp; blue" Id="o1">
        <cc:CreationDate>2025-01-02T03:04:05Z</cc:CreationDate>
        <cc:ColorValues>
          <cc:ReflectanceSpectrum ColorSpecification="m15" StartWL="400">1.2 1.25
            1.3</cc:ReflectanceSpectrum>
          <cc:ColorCIELab ColorSpecification="m15"><cc:L>120.5</cc:L><cc:A>-1.25</cc:A><cc:B>3e-1</cc:B></cc:ColorCIELab>
          <cc:ColorCIELab ColorSpecification="m45"><cc:L>60</cc:L><cc:A>0</cc:A><cc:B>-2</cc:B></cc:ColorCIELab>
          <cc:ColorSRGB ColorSpecification="m45"><cc:R>1</cc:R><cc:G>2</cc:G><cc:B>3</cc:B></cc:ColorSRGB>
        </cc:ColorValues>
        <cc:PhysicalAttributes><cc:Image ImageFileName="a.png">iVBORw0KGgo=</cc:Image></cc:PhysicalAttributes>
      </cc:Object>
      <cc:Object ObjectType="Trial" Name="Trial 1" Id="o2">
        <cc:CreationDate>2025-01-02T03:04:05Z</cc:CreationDate>
        <cc:ColorValues>
          <cc:ColorCIEXYZ ColorSpecification="m45"><cc:X>40.5</cc:X><cc:Y>42</cc:Y><cc:Z>35.25</cc:Z></cc:ColorCIEXYZ>
        </cc:ColorValues>
      </cc:Object>
      <cc:Object ObjectType="Substrate" Name="no colour" Id="o3">
        <cc:CreationDate>2025-01-02T03:04:05Z</cc:CreationDate>
      </cc:Object>
    </cc:ObjectCollection>
    <cc:ColorSpecificationCollection>
      <cc:ColorSpecification Id="m15">
        <cc:TristimulusSpec><cc:Illuminant>D50</cc:Illuminant><cc:Observer>10_Degree</cc:Observer><cc:Method>E308_Table5</cc:Method></cc:TristimulusSpec>
        <cc:MeasurementSpec>
          <cc:MeasurementType>Spectrum_Reflectance</cc:MeasurementType>
          <cc:GeometryChoice><cc:MultiAngle><cc:BRDFAngle Notation="45as15"><cc:IlluminationAngle>45</cc:IlluminationAngle><cc:Aspecular>15</cc:Aspecular></cc:BRDFAngle></cc:MultiAngle></cc:GeometryChoice>
          <cc:WavelengthRange StartWL="400" Increment="10"/>
        </cc:MeasurementSpec>
      </cc:ColorSpecification>
      <cc:ColorSpecification Id="m45">
        <cc:TristimulusSpec><cc:CustomIlluminant Name="LED"><cc:SpectralPoint WL="400">1</cc:SpectralPoint></cc:CustomIlluminant><cc:Observer>2_Degree</cc:Observer><cc:Method>E308_1nm</cc:Method></cc:TristimulusSpec>
        <cc:MeasurementSpec>
          <cc:MeasurementType>Spectrum_Reflectance</cc:MeasurementType>
          <cc:GeometryChoice><cc:MultiAngle><cc:BRDFAngle Notation="45as45"><cc:IlluminationAngle>45</cc:IlluminationAngle><cc:Aspecular>45</cc:Aspecular><cc:Azimuth>-90</cc:Azimuth></cc:BRDFAngle></cc:MultiAngle></cc:GeometryChoice>
        </cc:MeasurementSpec>
      </cc:ColorSpecification>
    </cc:ColorSpecificationCollection>
  </cc:Resources>
</cc:CxF>
"#;

    #[test]
    fn reads_an_instrument_export() {
        let m = read_measurements(INSTRUMENT.as_bytes()).unwrap();
        assert_eq!(m.len(), 3, "{m:#?}");
        // Object 1 at two geometries: named with the notation.
        assert_eq!(m[0].name, "Silver & blue (45as15)");
        assert_eq!(
            (m[0].incidence_deg, m[0].aspecular_deg, m[0].azimuth_deg),
            (45.0, 15.0, None)
        );
        assert_eq!(m[0].lab, Some([120.5, -1.25, 0.3]));
        assert_eq!(m[0].xyz, None);
        assert_eq!(m[0].spectrum, Some((400.0, 10.0, vec![1.2, 1.25, 1.3])));
        assert_eq!(m[0].illuminant.as_deref(), Some("D50"));
        assert_eq!(m[0].observer.as_deref(), Some("10_Degree"));
        assert_eq!(m[1].name, "Silver & blue (45as45)");
        assert_eq!((m[1].aspecular_deg, m[1].azimuth_deg), (45.0, Some(-90.0)));
        assert_eq!(m[1].lab, Some([60.0, 0.0, -2.0]));
        assert_eq!(m[1].spectrum, None);
        assert_eq!(m[1].illuminant.as_deref(), Some("Custom"));
        assert_eq!(m[1].observer.as_deref(), Some("2_Degree"));
        // Object 2 at one geometry keeps its name; Object 3 has no values.
        assert_eq!(m[2].name, "Trial 1");
        assert_eq!(m[2].xyz, Some([40.5, 42.0, 35.25]));
    }

    /// One specification listing every angle: each value names its own by
    /// the angle's Notation; the default namespace instead of a prefix.
    #[test]
    fn one_specification_with_several_angles() {
        let doc = r#"<CxF xmlns="http://colorexchangeformat.com/CxF3-core"><Resources>
<ObjectCollection><Object ObjectType="Standard" Name="s" Id="a"><CreationDate>2025-01-01T00:00:00</CreationDate><ColorValues>
<ColorCIELab ColorSpecification="ma" Name="45as-15"><L>150</L><A>1</A><B>2</B></ColorCIELab>
<ColorCIELab ColorSpecification="ma" Name="45as110"><L>20</L><A>3</A><B>4</B></ColorCIELab>
</ColorValues></Object></ObjectCollection>
<ColorSpecificationCollection><ColorSpecification Id="ma"><MeasurementSpec><MeasurementType>Spectrum_Reflectance</MeasurementType>
<GeometryChoice><MultiAngle>
<BRDFAngle Notation="45as-15"><IlluminationAngle>45</IlluminationAngle><Aspecular>-15</Aspecular></BRDFAngle>
<BRDFAngle Notation="45as110"><IlluminationAngle>45</IlluminationAngle><Aspecular>110</Aspecular></BRDFAngle>
</MultiAngle></GeometryChoice></MeasurementSpec></ColorSpecification></ColorSpecificationCollection>
</Resources></CxF>"#;
        let m = read_measurements(doc.as_bytes()).unwrap();
        assert_eq!(m.len(), 2);
        assert_eq!(
            (m[0].aspecular_deg, m[0].lab),
            (-15.0, Some([150.0, 1.0, 2.0]))
        );
        assert_eq!(
            (m[1].aspecular_deg, m[1].lab),
            (110.0, Some([20.0, 3.0, 4.0]))
        );
        assert_eq!(m[1].name, "s (45as110)");
        assert_eq!(m[0].illuminant, None);
        // A Name that matches no Notation is refused where it stands.
        let bad = doc.replace("Name=\"45as110\"", "Name=\"45as75\"");
        let e = read_measurements(bad.as_bytes()).unwrap_err();
        assert_eq!(e.path, "Object[1]/ColorValues/ColorCIELab[2]");
        assert!(e.message.contains("Notation"), "{e}");
    }

    fn error_of(doc: &str) -> CxfError {
        read_measurements(doc.as_bytes()).unwrap_err()
    }

    #[test]
    fn errors_name_the_element() {
        let e = error_of(&INSTRUMENT.replace("<cc:L>120.5</cc:L>", "<cc:L>bright</cc:L>"));
        assert_eq!(e.path, "Object[1]/ColorValues/ColorCIELab[1]/L");
        assert!(
            e.message.contains("finite number") && e.message.contains("bright"),
            "{e}"
        );
        for not_finite in ["NaN", "INF", "-inf", "1e400"] {
            let e = error_of(
                &INSTRUMENT.replace("<cc:X>40.5</cc:X>", &format!("<cc:X>{not_finite}</cc:X>")),
            );
            assert_eq!(
                e.path, "Object[2]/ColorValues/ColorCIEXYZ/X",
                "{not_finite}"
            );
        }
        let e = error_of(&INSTRUMENT.replace("<cc:B>3e-1</cc:B>", ""));
        assert_eq!(e.path, "Object[1]/ColorValues/ColorCIELab[1]");
        assert!(e.message.contains("no B"), "{e}");
        let e = error_of(&INSTRUMENT.replace(
            "ColorSpecification=\"m45\"><cc:X>",
            "ColorSpecification=\"m99\"><cc:X>",
        ));
        assert_eq!(e.path, "Object[2]/ColorValues/ColorCIEXYZ");
        assert!(e.message.contains("'m99'"), "{e}");
        let e = error_of(&INSTRUMENT.replace(
            "<cc:MultiAngle><cc:BRDFAngle Notation=\"45as15\"><cc:IlluminationAngle>45</cc:IlluminationAngle><cc:Aspecular>15</cc:Aspecular></cc:BRDFAngle></cc:MultiAngle>",
            "<cc:SphereGeometry>Specular_Included</cc:SphereGeometry>",
        ));
        assert_eq!(
            e.path,
            "ColorSpecification[1]/MeasurementSpec/GeometryChoice"
        );
        assert!(e.message.contains("MultiAngle"), "{e}");
        let e = error_of(&INSTRUMENT.replace(
            "<cc:Illuminant>D50</cc:Illuminant>",
            "<cc:Illuminant>D51</cc:Illuminant>",
        ));
        assert_eq!(e.path, "ColorSpecification[1]/TristimulusSpec/Illuminant");
        let e = error_of(&INSTRUMENT.replace(" Increment=\"10\"", ""));
        assert_eq!(e.path, "Object[1]/ColorValues/ReflectanceSpectrum");
        assert!(e.message.contains("Increment"), "{e}");
        let e = error_of(&INSTRUMENT.replace("1.25\n", "1.25 x\n"));
        assert!(e.message.contains("spectral value 3"), "{e}");
        let e = error_of(&INSTRUMENT.replace("<cc:Aspecular>15</cc:Aspecular>", ""));
        assert_eq!(
            e.path,
            "ColorSpecification[1]/MeasurementSpec/GeometryChoice/MultiAngle/BRDFAngle"
        );
        assert!(e.message.contains("no Aspecular"), "{e}");
        let e = error_of(&INSTRUMENT.replace("Id=\"m45\"", "Id=\"m15\""));
        assert!(e.message.contains("two ColorSpecifications"), "{e}");
        let e = error_of(&INSTRUMENT.replace(
            "<cc:ColorCIELab ColorSpecification=\"m45\">",
            "<cc:ColorCIELab ColorSpecification=\"m15\">",
        ));
        assert!(e.message.contains("a second <ColorCIELab>"), "{e}");
    }

    #[test]
    fn refuses_what_is_not_cxf3() {
        for (doc, part) in [
            ("", "no root element"),
            ("<CxF/>", "root element"),
            ("<x:CxF xmlns:x=\"http://example.com/other\"/>", "root element"),
            ("<cc:CxF xmlns:cc=\"http://colorexchangeformat.com/CxF3-core\"/>", "no Resources"),
            ("<cc:CxF xmlns:cc=\"http://colorexchangeformat.com/CxF3-core\"/><more/>", "after the end"),
            ("<cc:CxF xmlns:cc=\"http://colorexchangeformat.com/CxF3-core\"><zz:Resources/></cc:CxF>", "undeclared namespace prefix"),
            ("<cc:CxF xmlns:cc=\"http://colorexchangeformat.com/CxF3-core\"><cc:Resources>", "truncated"),
            ("<cc:CxF xmlns:cc=\"http://colorexchangeformat.com/CxF3-core\"></cc:Resources>", "well-formed"),
            ("<!DOCTYPE lol [<!ENTITY a \"aaaaaaaa\"><!ENTITY b \"&a;&a;&a;&a;\">]><cc:CxF xmlns:cc=\"http://colorexchangeformat.com/CxF3-core\">&b;</cc:CxF>", "DOCTYPE"),
            ("hello <cc:CxF xmlns:cc=\"http://colorexchangeformat.com/CxF3-core\"/>", "before the root"),
        ] {
            let e = error_of(doc);
            assert!(e.message.contains(part), "{doc:?}: {e}");
        }
        let e = read_measurements(b"<cc:CxF \xff/>").unwrap_err();
        assert!(e.message.contains("not UTF-8"), "{e}");
        let e = error_of(&INSTRUMENT.replace("Spectrum_Reflectance", "&foo;"));
        assert!(
            e.message.contains("&foo;") || e.message.contains("foo"),
            "{e}"
        );
    }

    #[test]
    fn bounds_hostile_input() {
        // Nesting far deeper than the bound, and unbalanced.
        let deep = format!(
            "<cc:CxF xmlns:cc=\"{CXF_NAMESPACE}\">{}",
            "<cc:Resources>".repeat(100_000)
        );
        let e = error_of(&deep);
        assert!(e.message.contains("deeper than 64"), "{e}");
        // Deep but under the bound, in elements the reader skips: fine.
        let skipped = format!(
            "<cc:CxF xmlns:cc=\"{CXF_NAMESPACE}\"><cc:Resources>{}{}</cc:Resources></cc:CxF>",
            "<a>".repeat(60),
            "</a>".repeat(60)
        );
        assert!(error_of(&skipped)
            .message
            .contains("no Resources/ObjectCollection/Object"));
        // Too many objects.
        let object = "<cc:Object ObjectType=\"S\" Name=\"n\" Id=\"i\"/>";
        let many = format!(
            "<cc:CxF xmlns:cc=\"{CXF_NAMESPACE}\"><cc:Resources><cc:ObjectCollection>{}</cc:ObjectCollection></cc:Resources></cc:CxF>",
            object.repeat(MAX_OBJECTS + 1)
        );
        assert!(error_of(&many).message.contains("more than 10000 objects"));
        // A spectrum text longer than the bound; a long skipped text is fine.
        let long = INSTRUMENT.replace("1.2 1.25", &"0.5 ".repeat(MAX_TEXT_BYTES / 4 + 1));
        assert!(error_of(&long).message.contains("longer than"));
        let image = INSTRUMENT.replace("iVBORw0KGgo=", &"A".repeat(2 * MAX_TEXT_BYTES));
        assert_eq!(read_measurements(image.as_bytes()).unwrap().len(), 3);
    }

    /// Every prefix of a valid document, and deterministic garbage, give an
    /// error or measurements, never a panic.
    #[test]
    fn truncated_and_garbage_input_never_panics() {
        let doc = INSTRUMENT.as_bytes();
        for end in 0..doc.len() {
            let _ = read_measurements(&doc[..end]);
        }
        assert!(read_measurements(&doc[..doc.len() - 12]).is_err());
        // xorshift64: bytes flipped in the document, and pure noise.
        let mut state = 0x9e37_79b9_7f4a_7c15u64;
        let mut next = || {
            state ^= state << 13;
            state ^= state >> 7;
            state ^= state << 17;
            state
        };
        for _ in 0..2000 {
            let mut bytes = doc.to_vec();
            for _ in 0..1 + next() % 4 {
                let i = (next() % bytes.len() as u64) as usize;
                let alphabet = b"<>&;\"'/=: \x00\xc3a1";
                bytes[i] = alphabet[(next() % alphabet.len() as u64) as usize];
            }
            let _ = read_measurements(&bytes);
            let noise: Vec<u8> = (0..next() % 200).map(|_| next() as u8).collect();
            let _ = read_measurements(&noise);
        }
    }

    #[test]
    fn cxf_grids() {
        let grid = |start: f64, stop: f64, step: f64| {
            cxf_grid(&crate::spectral::arange(start, stop, step))
        };
        assert_eq!(
            grid(380.0, 780.0, 10.0),
            Ok(CxfGrid {
                start_nm: 380,
                increment_nm: 10
            })
        );
        assert_eq!(
            grid(360.0, 830.0, 1.0),
            Ok(CxfGrid {
                start_nm: 360,
                increment_nm: 1
            })
        );
        assert_eq!(
            grid(400.0, 700.0, 20.0),
            Ok(CxfGrid {
                start_nm: 400,
                increment_nm: 20
            })
        );
        for (bad, part) in [
            (grid(380.0, 780.0, 4.0), "steps by 4 nm"),
            (grid(380.0, 780.0, 2.5), "steps by 2.5 nm"),
            (grid(380.5, 780.0, 5.0), "starts at 380.5 nm"),
            (grid(355.0, 780.0, 5.0), "starts at 355 nm"),
            (grid(410.0, 780.0, 10.0), "starts at 410 nm"),
            (
                cxf_grid(&[380.0, 390.0, 410.0]),
                "wavelength 3 is 410 nm, not 400 nm",
            ),
            (cxf_grid(&[400.0]), "at least 2"),
            (cxf_grid(&[]), "at least 2"),
        ] {
            let message = bad.unwrap_err();
            assert!(
                message.contains(part) && message.contains("1, 2, 5, 10 or 20 nm"),
                "{message}"
            );
        }
    }

    #[test]
    fn numbers_read_back_as_the_same_f64() {
        assert_eq!(num(-0.0), "0");
        assert_eq!(num(0.1), "0.1");
        assert_eq!(num(45.0), "45");
        assert_eq!(num(-15.0), "-15");
        assert_eq!(num(4.2e-7), "4.2e-7");
        assert_eq!(num(3e20), "3e20");
        for x in [
            f64::MIN_POSITIVE,
            5e-324,
            1e-5,
            9.999_999_999_999_999e-6,
            0.1 + 0.2,
            1.0 / 3.0,
            123_456.789_012_345_67,
            1e16,
            f64::MAX,
            -2.5e-300,
        ] {
            assert_eq!(num(x).parse::<f64>().unwrap(), x, "{x:e}");
        }
    }

    #[test]
    fn text_is_escaped_and_kept_to_xml_characters() {
        assert_eq!(
            escaped("a<b & \"c\" 'd'>"),
            "a&lt;b &amp; &quot;c&quot; &apos;d&apos;&gt;"
        );
        assert_eq!(escaped("bell\u{7}\u{0}tab\tok\u{fffe}"), "belltab\tok");
    }

    #[test]
    fn brdf_angles_invert_the_observation() {
        for psi in [0.0, 17.0, 45.0, 80.0] {
            for theta in [0.0, 10.0, 45.0, 65.0, 89.0] {
                for phi in [-180.0, -90.0, -30.0, 0.0, 45.0, 90.0, 180.0] {
                    let (inc, gamma, azimuth) = brdf_angle_of_observation(psi, theta, phi);
                    assert_eq!(inc, psi);
                    let (t, p) = observation_of_brdf_angle(inc, gamma, Some(azimuth));
                    assert!((t - theta).abs() < 1e-12, "{psi} {theta} {phi}: {t}");
                    // θ = 0 has no azimuth; ±180° are the same direction.
                    if theta > 0.0 {
                        let d = (p - phi).rem_euclid(360.0);
                        assert!(
                            !(1e-12..=360.0 - 1e-12).contains(&d),
                            "{psi} {theta} {phi}: {p}"
                        );
                    }
                }
            }
        }
        assert_eq!(
            brdf_angle_of_observation(45.0, 30.0, 0.0),
            (45.0, 15.0, 0.0)
        );
        assert_eq!(
            brdf_angle_of_observation(45.0, 65.0, -180.0),
            (45.0, 110.0, 0.0)
        );
        assert_eq!(notation(45.0, 15.0, 0.0), "45as15");
        assert_eq!(notation(45.0, -15.0, 0.0), "45as-15");
        assert_eq!(notation(30.0, 10.0, 90.0), "30as10az90");
    }

    /// A document of three objects: in range, β ≥ 3, and (as the ASTM E308
    /// weights' negative lobes could give) negative X and L*.
    fn sample<'a>(spectra: &'a [Vec<f64>; 3], spd: &'a ([f64; 3], [f64; 3])) -> CxfDocument<'a> {
        let object = |i: usize, name: &str, lab: [f64; 3], xyz: [f64; 3]| CxfObject {
            name: name.to_string(),
            incidence_deg: 45.0,
            aspecular_deg: [15.0, 0.0, 110.0][i],
            azimuth_deg: 0.0,
            geometry_deg: [45.0, [30.0, 45.0, 65.0][i], [0.0, 0.0, 180.0][i]],
            lab,
            xyz,
            spectrum: &spectra[i],
        };
        CxfDocument {
            creator: "Glint test".into(),
            created: "2026-01-02T03:04:05Z".into(),
            description: "a <test> & more".into(),
            comment: String::new(),
            tags: vec![("FlopIndex".into(), "12.5".into())],
            illuminant: CxfIlluminant::Custom {
                wavelengths_nm: &spd.0,
                values: &spd.1,
            },
            observer: "10_Degree",
            method: "E308_Table5",
            grid: CxfGrid {
                start_nm: 400,
                increment_nm: 20,
            },
            objects: vec![
                object(
                    0,
                    "45/30/0 & \"friends\"",
                    [50.0, 1.5, -2.25],
                    [20.0, 18.5, 15.0],
                ),
                object(1, "mirror", [650.5, 0.5, 2.0], [19000.0, 19500.0, 16000.0]),
                object(2, "odd", [-0.001, 0.0, 0.0], [-1e-6, 1e-7, 2e-7]),
            ],
        }
    }

    #[test]
    fn written_documents_read_back() {
        let spectra = [
            vec![0.25, 0.5, 0.75],
            vec![150.0, 2.9, 160.0],
            vec![1e-9, 2e-9, 3e-9],
        ];
        let spd = ([400.0, 450.5, 700.0], [0.0, 1.0, 0.5]);
        let doc = sample(&spectra, &spd);
        let xml = write_document(&doc).unwrap();
        assert!(xml.starts_with("<?xml version=\"1.0\" encoding=\"UTF-8\"?>\n<cc:CxF xmlns:cc=\"http://colorexchangeformat.com/CxF3-core\">"));
        assert!(xml.contains("<cc:Description>a &lt;test&gt; &amp; more</cc:Description>"));
        assert!(xml.contains("<cc:SpectralPoint WL=\"450.5\">1</cc:SpectralPoint>"));
        // The in-range object in the core; the others' values that the
        // core cannot hold in Glint's block, each said in a Comment.
        assert_eq!(xml.matches("<cc:ReflectanceSpectrum ").count(), 2);
        assert_eq!(xml.matches("<glint:ReflectanceSpectrum ").count(), 1);
        assert_eq!(
            xml.matches("<cc:Comment>Outside the CxF3 core ranges")
                .count(),
            2
        );
        assert!(
            xml.contains("CIELAB (L* = -0.001; CxF3 allows L* &gt;= 0); XYZ (-1e-6, 1e-7, 2e-7;")
        );
        assert_eq!(xml.matches("<glint:ColorCIELab>").count(), 1);
        assert_eq!(xml.matches("<glint:ColorCIEXYZ>").count(), 1);
        let m = read_measurements(xml.as_bytes()).unwrap();
        assert_eq!(m.len(), 3);
        for (read, (written, spectrum)) in m.iter().zip(doc.objects.iter().zip(&spectra)) {
            assert_eq!(read.name, written.name);
            assert_eq!(read.lab, Some(written.lab));
            assert_eq!(read.xyz, Some(written.xyz));
            assert_eq!(read.spectrum, Some((400.0, 20.0, spectrum.clone())));
            assert_eq!(
                (read.incidence_deg, read.aspecular_deg, read.azimuth_deg),
                (45.0, written.aspecular_deg, Some(0.0))
            );
            assert_eq!(read.illuminant.as_deref(), Some("Custom"));
            assert_eq!(read.observer.as_deref(), Some("10_Degree"));
        }
        // Standard illuminant: the white point on the Illuminant element.
        let mut standard = sample(&spectra, &spd);
        standard.illuminant = CxfIlluminant::Standard {
            name: "D65",
            white_xyz: [95.04, 100.0, 108.88],
        };
        let xml = write_document(&standard).unwrap();
        assert!(
            xml.contains("<cc:Illuminant X=\"95.04\" Y=\"100\" Z=\"108.88\">D65</cc:Illuminant>")
        );
        assert_eq!(
            read_measurements(xml.as_bytes()).unwrap()[0]
                .illuminant
                .as_deref(),
            Some("D65")
        );
    }

    /// An Object none of whose values fits has no ColorValues (the schema
    /// allows none, not an empty one); all of them are read back.
    #[test]
    fn an_object_with_nothing_in_range() {
        let spectra = [
            vec![0.25, 0.5, 0.75],
            vec![0.1, 0.2, 0.3],
            vec![5.0, 6.0, 7.0],
        ];
        let spd = ([400.0, 500.0, 700.0], [0.5, 1.0, 0.5]);
        let xml = write_document(&sample(&spectra, &spd)).unwrap();
        assert_eq!(xml.matches("<cc:ColorValues>").count(), 2);
        let m = read_measurements(xml.as_bytes()).unwrap();
        assert_eq!(m[2].spectrum, Some((400.0, 20.0, vec![5.0, 6.0, 7.0])));
        assert_eq!(m[2].lab, Some([-0.001, 0.0, 0.0]));
        assert_eq!(m[2].xyz, Some([-1e-6, 1e-7, 2e-7]));
    }

    #[test]
    fn the_writer_refuses_what_would_be_invalid() {
        let spectra = [
            vec![0.25, 0.5, 0.75],
            vec![0.1, 0.2, 0.3],
            vec![0.1, 0.2, 0.3],
        ];
        let spd = ([400.0, 500.0, 700.0], [0.5, 1.0, 0.5]);
        let mut doc = sample(&spectra, &spd);
        doc.objects[1].lab[2] = f64::NAN;
        assert!(write_document(&doc).unwrap_err().contains("not finite"));
        let nan = [
            vec![0.25, f64::INFINITY, 0.75],
            vec![0.1, 0.2, 0.3],
            vec![0.1, 0.2, 0.3],
        ];
        assert!(write_document(&sample(&nan, &spd)).is_err());
        let short = [vec![0.25, 0.5, 0.75], vec![0.1, 0.2], vec![0.1, 0.2, 0.3]];
        assert!(write_document(&sample(&short, &spd)).is_err());
        let mut doc = sample(&spectra, &spd);
        doc.grid.increment_nm = 4;
        assert!(write_document(&doc).is_err());
        let mut doc = sample(&spectra, &spd);
        doc.observer = "CIE1931_2";
        assert!(write_document(&doc).is_err());
    }

    #[test]
    fn brdf_angles_to_observation() {
        // The multi-angle convention of /v1/multiangle (color::multiangle).
        for gamma in crate::color::multiangle::ASPECULAR_DEG {
            assert_eq!(
                observation_of_brdf_angle(45.0, gamma, None),
                crate::color::multiangle::observation_of_aspecular(gamma)
            );
        }
        // An azimuth turns the plane of the viewing direction.
        assert_eq!(
            observation_of_brdf_angle(45.0, 15.0, Some(90.0)),
            (30.0, 90.0)
        );
        assert_eq!(
            observation_of_brdf_angle(45.0, 75.0, Some(90.0)),
            (30.0, -90.0)
        );
        assert_eq!(
            observation_of_brdf_angle(30.0, 30.0, Some(-45.0)),
            (0.0, -45.0)
        );
        assert_eq!(
            observation_of_brdf_angle(45.0, 110.0, Some(0.0)),
            (65.0, 180.0)
        );
    }
}
