//! CxF3 answers of /v1/color and /v1/multiangle (`?format=cxf`, `Accept:
//! application/xml`): the document parsed with quick-xml into a tree here
//! (independently of the crate's reader) and checked for the structure the
//! CxF3 core schema asks (namespace, required elements, unique NCName Ids,
//! references that resolve), its values against the JSON answer of the same
//! request, the out-of-range policy, the grids CxF3 refuses, and the
//! crate's reader on the documents it writes. `.ci/cxf` validates such
//! documents against the XSD itself with xmllint and reads them back with
//! colour-cxf.

mod common;

use std::collections::{HashMap, HashSet};

use common::{app, Client};
use glint::formats::cxf::{observation_of_brdf_angle, read_measurements};
use quick_xml::events::Event;
use quick_xml::name::ResolveResult;
use quick_xml::NsReader;
use serde_json::{json, Value};

const CC: &str = "http://colorexchangeformat.com/CxF3-core";
const GLINT: &str = "urn:glint:cxf:1";

/// An element of a parsed document.
#[derive(Debug)]
struct Node {
    ns: String,
    name: String,
    attributes: HashMap<String, String>,
    text: String,
    children: Vec<Node>,
}

impl Node {
    fn all<'a>(&'a self, name: &'a str) -> impl Iterator<Item = &'a Node> + 'a {
        self.children.iter().filter(move |c| c.name == name)
    }

    fn get(&self, name: &str) -> &Node {
        self.opt(name)
            .unwrap_or_else(|| panic!("<{}> has no <{name}>", self.name))
    }

    fn opt(&self, name: &str) -> Option<&Node> {
        self.children.iter().find(|c| c.name == name)
    }

    fn attr(&self, name: &str) -> &str {
        self.attributes
            .get(name)
            .unwrap_or_else(|| panic!("<{}> has no {name}", self.name))
    }

    fn number(&self, name: &str) -> f64 {
        self.get(name).text.trim().parse().unwrap()
    }

    fn numbers(&self) -> Vec<f64> {
        self.text
            .split_whitespace()
            .map(|t| t.parse().unwrap())
            .collect()
    }

    /// Every element of the subtree, depth first.
    fn walk<'a>(&'a self, out: &mut Vec<&'a Node>) {
        out.push(self);
        for c in &self.children {
            c.walk(out);
        }
    }
}

/// Parses `xml` (well-formed, or the test fails) into its element tree.
fn parse(xml: &str) -> Node {
    let mut reader = NsReader::from_str(xml);
    let mut stack: Vec<Node> = Vec::new();
    loop {
        let (ns, event) = reader.read_resolved_event().expect("well-formed XML");
        let ns = match ns {
            ResolveResult::Bound(n) => n.into_inner().to_string(),
            ResolveResult::Unbound => String::new(),
            ResolveResult::Unknown(p) => panic!("undeclared prefix {p}"),
        };
        match event {
            Event::Start(ref e) | Event::Empty(ref e) => {
                let attributes = e
                    .attributes()
                    .map(|a| {
                        let a = a.unwrap();
                        (
                            a.key.into_inner().to_string(),
                            a.normalized_value(quick_xml::XmlVersion::Implicit1_0)
                                .unwrap()
                                .into_owned(),
                        )
                    })
                    .collect();
                stack.push(Node {
                    ns,
                    name: e.local_name().into_inner().to_string(),
                    attributes,
                    text: String::new(),
                    children: Vec::new(),
                });
                if matches!(event, Event::Empty(_)) {
                    let node = stack.pop().unwrap();
                    stack.last_mut().unwrap().children.push(node);
                }
            }
            Event::End(_) => {
                let node = stack.pop().unwrap();
                match stack.last_mut() {
                    Some(parent) => parent.children.push(node),
                    None => return node,
                }
            }
            Event::Text(t) => {
                if let Some(n) = stack.last_mut() {
                    n.text.push_str(&t.xml10_content());
                }
            }
            Event::GeneralRef(r) => {
                let name: &str = r.as_ref();
                let s = quick_xml::escape::resolve_xml_entity(name).expect("a predefined entity");
                stack.last_mut().unwrap().text.push_str(s);
            }
            Event::Eof => panic!("the document ends inside an element"),
            _ => {}
        }
    }
}

/// An NCName of ASCII letters, digits, '.', '-' and '_' not starting with a
/// digit, '.' or '-' (the Ids this service writes).
fn is_ncname(s: &str) -> bool {
    let mut chars = s.chars();
    chars
        .next()
        .is_some_and(|c| c.is_ascii_alphabetic() || c == '_')
        && chars.all(|c| c.is_ascii_alphanumeric() || matches!(c, '.' | '-' | '_'))
}

/// `YYYY-MM-DDThh:mm:ssZ`.
fn is_utc_datetime(s: &str) -> bool {
    let b = s.as_bytes();
    b.len() == 20
        && b.iter().enumerate().all(|(i, &c)| match i {
            4 | 7 => c == b'-',
            10 => c == b'T',
            13 | 16 => c == b':',
            19 => c == b'Z',
            _ => c.is_ascii_digit(),
        })
}

/// The structure the CxF3 core schema asks of a Glint document, checked
/// on its tree: root and namespace, FileInformation, every Object with its
/// CreationDate and a unique NCName Id, every ColorSpecification reference
/// resolving to a unique Id, every spec with TristimulusSpec and a
/// MultiAngle MeasurementSpec; values within the core's ranges. Returns the
/// Objects and the specifications by Id.
fn check_structure(doc: &Node) -> (Vec<&Node>, HashMap<&str, &Node>) {
    assert_eq!((doc.ns.as_str(), doc.name.as_str()), (CC, "CxF"));
    let info = doc.get("FileInformation");
    assert!(info.get("Creator").text.starts_with("Glint "));
    assert!(is_utc_datetime(&info.get("CreationDate").text));
    assert!(!info.get("Description").text.is_empty());
    let resources = doc.get("Resources");
    let objects: Vec<&Node> = resources.get("ObjectCollection").all("Object").collect();
    let specs: Vec<&Node> = resources
        .get("ColorSpecificationCollection")
        .all("ColorSpecification")
        .collect();
    let mut ids = HashSet::new();
    for node in objects.iter().chain(&specs) {
        let id = node.attr("Id");
        assert!(is_ncname(id), "{id}");
        assert!(ids.insert(id), "Id {id} twice");
    }
    let by_id: HashMap<&str, &Node> = specs.iter().map(|s| (s.attr("Id"), *s)).collect();
    let mut all = Vec::new();
    resources.walk(&mut all);
    for node in &all {
        assert_eq!(node.ns, CC, "<{}> outside the CxF3 namespace", node.name);
        if let Some(r) = node.attributes.get("ColorSpecification") {
            assert!(by_id.contains_key(r.as_str()), "reference {r}");
        }
    }
    for o in &objects {
        assert!(is_utc_datetime(&o.get("CreationDate").text));
        assert!(!o.attr("ObjectType").is_empty());
        for s in o.get("ColorValues").all("ReflectanceSpectrum") {
            assert!(s.numbers().iter().all(|&r| r > -0.1 && r < 3.0));
            let start: u16 = s.attr("StartWL").parse().unwrap();
            assert!((360..=400).contains(&start));
        }
        if let Some(lab) = o.get("ColorValues").opt("ColorCIELab") {
            assert!(lab.number("L") >= 0.0);
        }
    }
    for s in &specs {
        let t = s.get("TristimulusSpec");
        assert!(t.opt("Illuminant").is_some() || t.opt("CustomIlluminant").is_some());
        assert!(["2_Degree", "10_Degree"].contains(&t.get("Observer").text.as_str()));
        assert!(["E308_1nm", "E308_Table5"].contains(&t.get("Method").text.as_str()));
        let m = s.get("MeasurementSpec");
        assert_eq!(m.get("MeasurementType").text, "Spectrum_Reflectance");
        let a = m.get("GeometryChoice").get("MultiAngle").get("BRDFAngle");
        assert!(!a.attr("Notation").is_empty());
        let w = m.get("WavelengthRange");
        assert!([1, 2, 5, 10, 20].contains(&w.attr("Increment").parse::<u16>().unwrap()));
    }
    (objects, by_id)
}

fn f(v: &Value) -> f64 {
    v.as_f64().unwrap()
}

fn floats(v: &Value) -> Vec<f64> {
    v.as_array().unwrap().iter().map(f).collect()
}

/// Brushed gold under varnish at three geometries: in the plane on the
/// mirror side, on the light's side, and out of the plane.
fn scene() -> Value {
    json!({
        "material": {"metal": "au"},
        "roughness": {"m_parallel": 0.15, "m_perpendicular": 0.3, "stroke_azimuth_deg": 20},
        "varnish": {"index": 1.5},
        "geometry": [
            {"incidence_deg": 45, "observation_deg": 30},
            {"incidence_deg": 45, "observation_deg": 65, "azimuth_deg": 180},
            {"incidence_deg": 30, "observation_deg": 20, "azimuth_deg": 90}
        ],
        "wavelengths_nm": {"start": 380, "stop": 780, "step": 10}
    })
}

/// POSTs `body` to `path` and returns the CxF document, checking the status
/// and media type.
async fn cxf(path: &str, body: &Value, accept: Option<&str>) -> String {
    let (status, ct, text) = app().post_text(path, body, accept).await;
    assert_eq!(status, 200, "{text}");
    assert_eq!(ct, "application/xml; charset=utf-8");
    assert!(!text.contains("NaN") && !text.contains("inf"), "{text}");
    text
}

#[tokio::test]
async fn color_document_has_the_json_values() {
    let s = app();
    let mut req = scene();
    req["include_spectrum"] = json!(true);
    let (status, json) = s.post("/v1/color", &req).await;
    assert_eq!(status, 200, "{json}");
    // The spectrum is in the document even when the request does not ask.
    req["include_spectrum"] = json!(false);
    let text = cxf("/v1/color?format=cxf", &req, None).await;
    let doc = parse(&text);
    let (objects, specs) = check_structure(&doc);
    let results = json["results"].as_array().unwrap();
    assert_eq!(objects.len(), results.len());
    // (aspecular, azimuth) computed here from (ψ, θ, φ): γ = ψ − θ on the
    // mirror side, ψ + θ on the light's side, and out of the plane
    // γ = ψ − θ in the plane turned by φ.
    let expected_angles = [(45.0, 15.0, 0.0), (45.0, 110.0, 0.0), (30.0, 10.0, 90.0)];
    let white = floats(&json["white_xyz"]);
    for ((o, r), (psi, gamma, azimuth)) in objects.iter().zip(results).zip(expected_angles) {
        let values = o.get("ColorValues");
        let spectrum = values.get("ReflectanceSpectrum");
        assert_eq!(spectrum.attr("StartWL"), "380");
        assert_eq!(spectrum.numbers(), floats(&r["radiance_factor"]));
        let lab = values.get("ColorCIELab");
        assert_eq!(
            [lab.number("L"), lab.number("A"), lab.number("B")].to_vec(),
            floats(&r["lab"])
        );
        let xyz = values.get("ColorCIEXYZ");
        assert_eq!(
            [xyz.number("X"), xyz.number("Y"), xyz.number("Z")].to_vec(),
            floats(&r["xyz"])
        );
        // Every value refers to the specification of this geometry.
        let spec_id = spectrum.attr("ColorSpecification");
        assert_eq!(lab.attr("ColorSpecification"), spec_id);
        let spec = specs[spec_id];
        let t = spec.get("TristimulusSpec");
        let illuminant = t.get("Illuminant");
        assert_eq!(illuminant.text, "D50");
        let wp: Vec<f64> = ["X", "Y", "Z"]
            .iter()
            .map(|k| illuminant.attr(k).parse().unwrap())
            .collect();
        assert_eq!(wp, white);
        assert_eq!(t.get("Observer").text, "2_Degree");
        assert_eq!(t.get("Method").text, "E308_1nm");
        let m = spec.get("MeasurementSpec");
        let w = m.get("WavelengthRange");
        assert_eq!((w.attr("StartWL"), w.attr("Increment")), ("380", "10"));
        let a = m.get("GeometryChoice").get("MultiAngle").get("BRDFAngle");
        assert_eq!(
            (
                a.number("IlluminationAngle"),
                a.number("Aspecular"),
                a.number("Azimuth")
            ),
            (psi, gamma, azimuth)
        );
        // The geometry back from the BRDFAngle, and as the Object's tags.
        let (theta, phi) = observation_of_brdf_angle(psi, gamma, Some(azimuth));
        assert_eq!(
            (theta, phi),
            (f(&r["observation_deg"]), f(&r["azimuth_deg"]))
        );
        let tags: HashMap<&str, &str> = o
            .get("TagCollection")
            .all("Tag")
            .map(|t| (t.attr("Name"), t.attr("Value")))
            .collect();
        assert_eq!(tags["observation_deg"].parse::<f64>().unwrap(), theta);
        assert_eq!(
            o.attr("Name"),
            format!(
                "{}/{}/{}",
                r["incidence_deg"], r["observation_deg"], r["azimuth_deg"]
            )
            .replace(".0", "")
        );
    }

    // Accept: application/xml is the same document (but for the date).
    let by_accept = cxf("/v1/color", &req, Some("application/xml")).await;
    let strip = |t: &str| {
        t.lines()
            .filter(|l| !l.contains("CreationDate"))
            .collect::<Vec<_>>()
            .join("\n")
    };
    assert_eq!(strip(&by_accept), strip(&text));
    // JSON when it is preferred, and ?format=json wins over Accept.
    let (_, ct, _) = s
        .post_text(
            "/v1/color",
            &req,
            Some("application/xml;q=0.5, application/json"),
        )
        .await;
    assert_eq!(ct, "application/json");
    let (_, ct, _) = s
        .post_text("/v1/color?format=json", &req, Some("application/xml"))
        .await;
    assert_eq!(ct, "application/json");

    // The crate's reader gives back the same values and geometry.
    let read = read_measurements(text.as_bytes()).unwrap();
    assert_eq!(read.len(), 3);
    for (m, r) in read.iter().zip(results) {
        assert_eq!(m.lab.unwrap().to_vec(), floats(&r["lab"]));
        assert_eq!(m.xyz.unwrap().to_vec(), floats(&r["xyz"]));
        let (start, step, values) = m.spectrum.clone().unwrap();
        assert_eq!((start, step), (380.0, 10.0));
        assert_eq!(values, floats(&r["radiance_factor"]));
        assert_eq!(
            (m.illuminant.as_deref(), m.observer.as_deref()),
            (Some("D50"), Some("2_Degree"))
        );
        let (theta, phi) =
            observation_of_brdf_angle(m.incidence_deg, m.aspecular_deg, m.azimuth_deg);
        assert_eq!(
            (theta, phi),
            (f(&r["observation_deg"]), f(&r["azimuth_deg"]))
        );
    }
}

#[tokio::test]
async fn multiangle_document_has_the_six_angles_and_the_flop_index() {
    let s = app();
    let mut req = json!({
        "material": {"metal": "al"},
        "roughness": {"m": 0.3},
        "varnish": {"index": 1.5},
        "illuminant": "D65",
        "observer": "CIE1964_10",
        "method": "astm-e308",
        "wavelengths_nm": {"start": 400, "stop": 700, "step": 20}
    });
    let text = cxf("/v1/multiangle?format=cxf", &req, None).await;
    let doc = parse(&text);
    let (objects, specs) = check_structure(&doc);
    // /v1/color with the spectrum at the six geometries evaluates every
    // wavelength as the CxF answer does: the same values, exactly.
    let gammas = [-15.0, 15.0, 25.0, 45.0, 75.0, 110.0];
    req["geometry"] = gammas
        .iter()
        .map(|&g: &f64| {
            let signed = 45.0 - g;
            json!({"incidence_deg": 45, "observation_deg": signed.abs(),
                   "azimuth_deg": if signed >= 0.0 { 0 } else { 180 }})
        })
        .collect();
    req["include_spectrum"] = json!(true);
    let (status, color) = s.post("/v1/color", &req).await;
    assert_eq!(status, 200, "{color}");
    let results = color["results"].as_array().unwrap();
    let mut l = HashMap::new();
    for ((o, gamma), r) in objects.iter().zip(gammas).zip(results) {
        assert_eq!(o.attr("Name"), format!("45as{gamma}"));
        let values = o.get("ColorValues");
        assert_eq!(
            values.get("ReflectanceSpectrum").numbers(),
            floats(&r["radiance_factor"])
        );
        let lab = values.get("ColorCIELab");
        assert_eq!(lab.number("L"), f(&r["lab"][0]));
        l.insert(gamma as i64, lab.number("L"));
        let spec = specs[lab.attr("ColorSpecification")];
        let t = spec.get("TristimulusSpec");
        assert_eq!(t.get("Illuminant").text, "D65");
        assert_eq!(t.get("Observer").text, "10_Degree");
        assert_eq!(t.get("Method").text, "E308_Table5");
        let m = spec.get("MeasurementSpec");
        let w = m.get("WavelengthRange");
        assert_eq!((w.attr("StartWL"), w.attr("Increment")), ("400", "20"));
        let a = m.get("GeometryChoice").get("MultiAngle").get("BRDFAngle");
        assert_eq!(a.attr("Notation"), format!("45as{gamma}"));
        assert_eq!(
            (a.number("IlluminationAngle"), a.number("Aspecular")),
            (45.0, gamma)
        );
    }
    // FI = 2.69 (L*15 − L*110)^1.11 / L*45^0.86 of the document's own L*.
    let fi = 2.69 * (l[&15] - l[&110]).powf(1.11) / l[&45].powf(0.86);
    let tag = doc
        .get("FileInformation")
        .all("Tag")
        .find(|t| t.attr("Name") == "FlopIndex")
        .unwrap();
    let written: f64 = tag.attr("Value").parse().unwrap();
    assert!((written - fi).abs() <= 1e-12 * fi, "{written} {fi}");
    // The JSON multi-angle answer skips negligible wavelengths: its L*
    // agrees within the tolerance.
    let (_, json) = s
        .post(
            "/v1/multiangle",
            &json!({
                "material": {"metal": "al"}, "roughness": {"m": 0.3}, "varnish": {"index": 1.5},
                "illuminant": "D65", "observer": "CIE1964_10", "method": "astm-e308",
                "wavelengths_nm": {"start": 400, "stop": 700, "step": 20}
            }),
        )
        .await;
    for (r, gamma) in json["results"].as_array().unwrap().iter().zip(gammas) {
        let lj = f(&r["lab"][0]);
        assert!(
            (lj - l[&(gamma as i64)]).abs() <= 1e-3 * lj.max(1.0),
            "{gamma}"
        );
    }
}

#[tokio::test]
async fn radiance_factors_beyond_the_schema_go_to_custom_resources() {
    // Smooth bare silver at the mirror direction: β ≫ 3 there, ≪ 3 at 0°.
    let req = json!({
        "material": {"metal": "ag"},
        "roughness": {"m": 0.05},
        "geometry": [{"incidence_deg": 45, "observation_deg": 45}, {"incidence_deg": 45, "observation_deg": 0}],
        "wavelengths_nm": {"start": 400, "stop": 700, "step": 5},
        "include_spectrum": true
    });
    let (_, json) = app().post("/v1/color", &req).await;
    let mirror = floats(&json["results"][0]["radiance_factor"]);
    assert!(mirror.iter().any(|&b| b >= 3.0), "{mirror:?}");
    let text = cxf("/v1/color?format=cxf", &req, None).await;
    let doc = parse(&text);
    let (objects, _) = check_structure(&doc);
    // The mirror Object keeps Lab and XYZ (valid there: L* > 100 is
    // allowed), says where its spectrum is, and has no ReflectanceSpectrum.
    let values = objects[0].get("ColorValues");
    assert!(values.opt("ReflectanceSpectrum").is_none());
    assert_eq!(
        values.get("ColorCIELab").number("L"),
        f(&json["results"][0]["lab"][0])
    );
    assert!(values.get("ColorCIELab").number("L") > 100.0);
    assert!(objects[0].get("Comment").text.contains("CustomResources"));
    assert!(objects[1]
        .get("ColorValues")
        .opt("ReflectanceSpectrum")
        .is_some());
    assert!(objects[1].opt("Comment").is_none());
    // The spectrum itself, in Glint's namespace, for that Object only.
    let custom = doc.get("CustomResources");
    let block = custom.get("OutOfRangeValues");
    assert_eq!(block.ns, GLINT);
    let held: Vec<&Node> = block.all("Object").collect();
    assert_eq!(held.len(), 1);
    assert_eq!(held[0].attr("Id"), objects[0].attr("Id"));
    let s = held[0].get("ReflectanceSpectrum");
    assert_eq!((s.attr("StartWL"), s.attr("Increment")), ("400", "5"));
    assert_eq!(s.numbers(), mirror);
    // The reader finds it where it is.
    let read = read_measurements(text.as_bytes()).unwrap();
    assert_eq!(read[0].spectrum.as_ref().unwrap().2, mirror);
    assert_eq!(
        read[1].spectrum.as_ref().unwrap().2,
        floats(&json["results"][1]["radiance_factor"])
    );
}

#[tokio::test]
async fn default_and_custom_viewing() {
    let s = app();
    // No wavelengths: 2 nm (the JSON default's 4 nm is no CxF3 step).
    let mut req = scene();
    req.as_object_mut().unwrap().remove("wavelengths_nm");
    let text = cxf("/v1/color?format=cxf", &req, None).await;
    req["wavelengths_nm"] = json!({"start": 380, "stop": 780, "step": 2});
    req["include_spectrum"] = json!(true);
    let (_, json) = s.post("/v1/color", &req).await;
    let read = read_measurements(text.as_bytes()).unwrap();
    assert_eq!(read[0].spectrum.as_ref().unwrap().1, 2.0);
    assert_eq!(
        read[0].lab.unwrap().to_vec(),
        floats(&json["results"][0]["lab"])
    );

    // A custom SPD: a CustomIlluminant of its points (scaled to peak 1).
    let wl: Vec<f64> = (0..=40).map(|i| 380.0 + 10.0 * i as f64).collect();
    let spd: Vec<f64> = wl.iter().map(|l| 2.0 + (l - 380.0) / 100.0).collect();
    req["illuminant"] = json!({"wavelengths_nm": wl, "values": spd});
    req["wavelengths_nm"] = json!({"start": 380, "stop": 780, "step": 5});
    let text = cxf("/v1/color?format=cxf", &req, None).await;
    let doc = parse(&text);
    let (_, specs) = check_structure(&doc);
    let peak = spd.iter().cloned().fold(0.0, f64::max);
    for spec in specs.values() {
        let custom = spec.get("TristimulusSpec").get("CustomIlluminant");
        let points: Vec<(f64, f64)> = custom
            .all("SpectralPoint")
            .map(|p| (p.attr("WL").parse().unwrap(), p.text.parse().unwrap()))
            .collect();
        let expected: Vec<(f64, f64)> = wl.iter().zip(&spd).map(|(&l, &v)| (l, v / peak)).collect();
        assert_eq!(points, expected);
    }
    let (_, json) = s.post("/v1/color", &req).await;
    let read = read_measurements(text.as_bytes()).unwrap();
    assert_eq!(read[1].illuminant.as_deref(), Some("Custom"));
    assert_eq!(
        read[1].xyz.unwrap().to_vec(),
        floats(&json["results"][1]["xyz"])
    );
}

#[tokio::test]
async fn grids_cxf_cannot_hold_are_refused() {
    let s = app();
    for (grid, needle) in [
        (
            json!({"start": 380, "stop": 780, "step": 4}),
            "steps by 4 nm",
        ),
        (
            json!({"start": 380.5, "stop": 780, "step": 5}),
            "starts at 380.5 nm",
        ),
        (
            json!({"start": 410, "stop": 780, "step": 10}),
            "starts at 410 nm",
        ),
        (json!([380, 390, 410, 420]), "uneven"),
        (json!([400]), "at least 2"),
    ] {
        for path in ["/v1/color?format=cxf", "/v1/multiangle?format=cxf"] {
            let mut req = scene();
            if path.starts_with("/v1/multiangle") {
                req.as_object_mut().unwrap().remove("geometry");
            }
            req["wavelengths_nm"] = grid.clone();
            let (status, _, text) = s.post_text(path, &req, None).await;
            let body: Value = serde_json::from_str(&text).unwrap();
            assert_eq!(status, 422, "{grid} {path}: {text}");
            assert_eq!(body["error"]["field"], "wavelengths_nm", "{text}");
            let message = body["error"]["message"].as_str().unwrap();
            assert!(
                message.contains("1, 2, 5, 10 or 20 nm") && message.contains(needle),
                "{message}"
            );
        }
    }
    // The same grids are fine in JSON.
    let mut req = scene();
    req["wavelengths_nm"] = json!({"start": 380, "stop": 780, "step": 4});
    assert_eq!(s.post("/v1/color", &req).await.0, 200);
    // An unknown format lists cxf among the allowed.
    let (status, _, text) = s.post_text("/v1/color?format=xml", &req, None).await;
    assert_eq!(status, 422);
    assert!(text.contains("json, cgats, cxf"), "{text}");
}

#[tokio::test]
async fn oversized_cxf_answers_are_refused_before_work() {
    let mut req = scene();
    req["geometry"] = json!({
        "incidence_deg": {"start": 0, "stop": 80, "step": 1},
        "observation_deg": {"start": 0, "stop": 80, "step": 1},
        "azimuth_deg": {"start": 0, "stop": 90, "step": 45}
    });
    let (status, _, text) = app().post_text("/v1/color?format=cxf", &req, None).await;
    assert_eq!(status, 413, "{text}");
    assert!(text.contains("at most 10000"), "{text}");
}
