//! The CxF3 writer: the `/v1/color` and `/v1/multiangle` documents.

use crate::color::cie::Observer;
use crate::color::multiangle::{ASPECULAR_DEG, INCIDENCE_DEG};
use crate::color::tristimulus::{Illuminant, Method};
use crate::color::viewing::{ColorResult, Viewing};

use super::*;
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
pub(super) fn num(x: f64) -> String {
    let x = x + 0.0;
    if x != 0.0 && !(1e-5..1e16).contains(&x.abs()) {
        format!("{x:e}")
    } else {
        format!("{x}")
    }
}

/// `s` as XML text or attribute value: markup escaped, and the characters
/// XML 1.0 does not allow dropped.
pub(super) fn escaped(s: &str) -> String {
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

    /// `<name` and its attributes, escaped.
    fn tag(&mut self, name: &str, attributes: &[(&str, &str)]) {
        self.out.push('<');
        self.out.push_str(name);
        for (k, v) in attributes {
            self.out.push(' ');
            self.out.push_str(k);
            self.out.push_str("=\"");
            self.out.push_str(&escaped(v));
            self.out.push('"');
        }
    }

    fn start(&mut self, name: &str, attributes: &[(&str, &str)], empty: bool) {
        self.indent();
        self.tag(name, attributes);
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
        self.tag(name, attributes);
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
