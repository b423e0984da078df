//! CxF3 (the X-Rite Color Exchange Format, core schema 3.0.018, namespace
//! [`CXF_NAMESPACE`]; ISO 17972-1 builds on it): a reader of multi-angle
//! measurements ([`read_measurements`], for `POST /v1/fit`).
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
    /// `BRDFAngle/Azimuth`, degrees, when given ([`observation_of_brdf_angle`]).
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
