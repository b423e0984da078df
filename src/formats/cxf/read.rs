//! The CxF3 reader of multi-angle measurements, bounded against hostile input.

use std::collections::HashMap;

use quick_xml::escape::resolve_xml_entity;
use quick_xml::events::Event;
use quick_xml::name::ResolveResult;
use quick_xml::{NsReader, XmlVersion};

use super::*;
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

/// The text of `element`, which must be one of the schema's `names` for a
/// `what` (at `path`).
fn schema_name(
    element: &Element,
    names: &[&str],
    what: &str,
    path: &str,
) -> Result<String, CxfError> {
    let name = element.text.trim();
    if !names.contains(&name) {
        return Err(CxfError::new(
            format!(
                "{what} '{name}' is not a CxF3 {what} ({})",
                names.join(", ")
            ),
            path,
        ));
    }
    Ok(name.to_string())
}

/// Reads one ColorSpecification (at `path`).
fn read_spec(spec: &Element, path: &str) -> Result<Spec, CxfError> {
    let (mut illuminant, mut observer) = (None, None);
    if let Some(t) = spec.child(Ns::Cxf, "TristimulusSpec") {
        let tp = format!("{path}/TristimulusSpec");
        if let Some(i) = t.child(Ns::Cxf, "Illuminant") {
            illuminant = Some(schema_name(
                i,
                &ILLUMINANTS,
                "illuminant",
                &format!("{tp}/Illuminant"),
            )?);
        } else if t.child(Ns::Cxf, "CustomIlluminant").is_some() {
            illuminant = Some("Custom".to_string());
        }
        if let Some(o) = t.child(Ns::Cxf, "Observer") {
            observer = Some(schema_name(
                o,
                &OBSERVERS,
                "observer",
                &format!("{tp}/Observer"),
            )?);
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
