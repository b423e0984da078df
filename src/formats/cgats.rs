//! CGATS.17 text output (ANSI CGATS.17-2009, as read by ArgyllCMS and
//! print-workflow tools): header keywords, a data format and one data set
//! per result; and the tables of the colour routes in it (openapi/glint.yaml
//! §"POST /v1/color", §"POST /v1/multiangle": `?format=cgats`).

use std::fmt::Write;

use crate::color::cie::Observer;
use crate::color::multiangle::{ASPECULAR_DEG, INCIDENCE_DEG};
use crate::color::tristimulus::Method;
use crate::color::viewing::{ColorResult, Viewing};

/// One CGATS.17 table.
#[derive(Debug, Clone, PartialEq)]
pub struct CgatsTable {
    /// (keyword, value) header lines; values are quoted on output.
    pub keywords: Vec<(String, String)>,
    /// Field names of the data format.
    pub fields: Vec<String>,
    /// One row per data set; the first two fields (SAMPLE_ID, SAMPLE_NAME)
    /// are written as given, numbers with full precision.
    pub rows: Vec<Vec<CgatsValue>>,
}

/// A cell of a data set.
#[derive(Debug, Clone, PartialEq)]
pub enum CgatsValue {
    /// A quoted string.
    Text(String),
    /// An integer.
    Int(i64),
    /// A number, written with 6 decimals.
    Number(f64),
}

/// Keywords defined by CGATS.17 itself; any other needs a `KEYWORD`
/// declaration before use.
const STANDARD_KEYWORDS: [&str; 6] = [
    "ORIGINATOR",
    "DESCRIPTOR",
    "CREATED",
    "MANUFACTURER",
    "MATERIAL",
    "INSTRUMENTATION",
];

impl CgatsTable {
    /// The text of the table.
    pub fn to_text(&self) -> String {
        let mut out = String::from("CGATS.17\n");
        for (key, value) in &self.keywords {
            if !STANDARD_KEYWORDS.contains(&key.as_str()) {
                let _ = writeln!(out, "KEYWORD \"{key}\"");
            }
            let _ = writeln!(out, "{key} \"{}\"", value.replace('"', "'"));
        }
        let _ = writeln!(out, "NUMBER_OF_FIELDS {}", self.fields.len());
        out.push_str("BEGIN_DATA_FORMAT\n");
        out.push_str(&self.fields.join(" "));
        out.push_str("\nEND_DATA_FORMAT\n");
        let _ = writeln!(out, "NUMBER_OF_SETS {}", self.rows.len());
        out.push_str("BEGIN_DATA\n");
        for row in &self.rows {
            let cells: Vec<String> = row
                .iter()
                .map(|c| match c {
                    CgatsValue::Text(s) => format!("\"{}\"", s.replace('"', "'")),
                    CgatsValue::Int(i) => i.to_string(),
                    CgatsValue::Number(x) => format!("{x:.6}"),
                })
                .collect();
            out.push_str(&cells.join(" "));
            out.push('\n');
        }
        out.push_str("END_DATA\n");
        out
    }
}

/// A CGATS file read back: keywords, fields and rows of text cells.
#[derive(Debug, Clone, PartialEq, Default)]
pub struct ParsedCgats {
    /// Header keywords and their (unquoted) values.
    pub keywords: Vec<(String, String)>,
    /// Field names.
    pub fields: Vec<String>,
    /// Data rows, cells unquoted.
    pub rows: Vec<Vec<String>>,
}

/// Splits a CGATS line into tokens, keeping quoted strings whole.
fn tokens(line: &str) -> Vec<String> {
    let mut out = Vec::new();
    let mut chars = line.chars().peekable();
    while let Some(&c) = chars.peek() {
        if c.is_whitespace() {
            chars.next();
        } else if c == '"' {
            chars.next();
            out.push(chars.by_ref().take_while(|&c| c != '"').collect());
        } else {
            let mut t = String::new();
            while let Some(&c) = chars.peek() {
                if c.is_whitespace() {
                    break;
                }
                t.push(c);
                chars.next();
            }
            out.push(t);
        }
    }
    out
}

/// Parses a single-table CGATS.17 text (enough to check our own output and
/// to read simple files): returns an error naming the line at fault.
pub fn parse(text: &str) -> Result<ParsedCgats, String> {
    let mut parsed = ParsedCgats::default();
    let mut lines = text.lines().enumerate();
    let (_, first) = lines.next().ok_or("empty file")?;
    if !first.trim().starts_with("CGATS") {
        return Err("line 1: expected a CGATS identifier".into());
    }
    let (mut fields_declared, mut sets_declared) = (None, None);
    while let Some((n, line)) = lines.next() {
        let t = tokens(line);
        let Some(head) = t.first() else { continue };
        if head.starts_with('#') {
            continue; // a comment line
        }
        match head.as_str() {
            "KEYWORD" => {}
            "NUMBER_OF_FIELDS" => fields_declared = t.get(1).and_then(|v| v.parse::<usize>().ok()),
            "NUMBER_OF_SETS" => sets_declared = t.get(1).and_then(|v| v.parse::<usize>().ok()),
            "BEGIN_DATA_FORMAT" => {
                for (_, l) in lines.by_ref() {
                    if l.trim() == "END_DATA_FORMAT" {
                        break;
                    }
                    parsed.fields.extend(tokens(l));
                }
            }
            "BEGIN_DATA" => {
                for (m, l) in lines.by_ref() {
                    if l.trim() == "END_DATA" {
                        break;
                    }
                    let row = tokens(l);
                    if row.len() != parsed.fields.len() {
                        return Err(format!(
                            "line {}: {} cells for {} fields",
                            m + 1,
                            row.len(),
                            parsed.fields.len()
                        ));
                    }
                    parsed.rows.push(row);
                }
            }
            key => match t.get(1) {
                Some(v) => parsed.keywords.push((key.to_string(), v.clone())),
                None => return Err(format!("line {}: keyword {key} without a value", n + 1)),
            },
        }
    }
    if fields_declared != Some(parsed.fields.len()) {
        return Err("NUMBER_OF_FIELDS does not match the data format".into());
    }
    if sets_declared != Some(parsed.rows.len()) {
        return Err("NUMBER_OF_SETS does not match the data".into());
    }
    Ok(parsed)
}

/// `YYYY-MM-DDThh:mm:ssZ` of a Unix time (UTC), for the CREATED keyword.
pub fn iso8601_utc(unix_seconds: u64) -> String {
    let days = (unix_seconds / 86_400) as i64;
    let secs = unix_seconds % 86_400;
    // Civil date from days since 1970-01-01 (H. Hinnant's algorithm).
    let z = days + 719_468;
    let era = z.div_euclid(146_097);
    let doe = z.rem_euclid(146_097);
    let yoe = (doe - doe / 1460 + doe / 36_524 - doe / 146_096) / 365;
    let doy = doe - (365 * yoe + yoe / 4 - yoe / 100);
    let mp = (5 * doy + 2) / 153;
    let day = doy - (153 * mp + 2) / 5 + 1;
    let month = if mp < 10 { mp + 3 } else { mp - 9 };
    let year = yoe + era * 400 + i64::from(month <= 2);
    format!(
        "{year:04}-{month:02}-{day:02}T{:02}:{:02}:{:02}Z",
        secs / 3600,
        secs / 60 % 60,
        secs % 60
    )
}

/// The colour fields of every colour data set, after the sample and
/// geometry: XYZ (Y = 100 for the perfect diffuser) and CIELAB.
const COLOR_FIELDS: [&str; 6] = ["XYZ_X", "XYZ_Y", "XYZ_Z", "LAB_L", "LAB_A", "LAB_B"];

/// The `/v1/color` table: one data set per geometry, named
/// `incidence/observation/azimuth`, with the radiance factors in percent
/// (SPECTRAL_NM_*) when `include_spectrum`.
pub fn color_table(
    viewing: &Viewing,
    results: &[ColorResult],
    include_spectrum: bool,
) -> CgatsTable {
    let mut fields = color_fields(&["INCIDENCE_DEG", "OBSERVATION_DEG", "AZIMUTH_DEG"]);
    let mut keywords = color_header(
        viewing,
        "Glint /v1/color: colour of the scene per geometry (Y = 100 for the perfect diffuser)",
    );
    if include_spectrum {
        fields.extend(spectral_fields(viewing));
        keywords.extend(spectral_keywords(viewing));
    }
    let rows = results
        .iter()
        .enumerate()
        .map(|(i, r)| {
            let g = &r.geometry;
            let mut row = vec![
                CgatsValue::Int(i as i64 + 1),
                CgatsValue::Text(format!(
                    "{}/{}/{}",
                    g.incidence_deg(),
                    g.observation_deg(),
                    g.azimuth_deg()
                )),
                CgatsValue::Number(g.incidence_deg()),
                CgatsValue::Number(g.observation_deg()),
                CgatsValue::Number(g.azimuth_deg()),
            ];
            push_color(&mut row, r);
            if let Some(beta) = &r.radiance_factor {
                row.extend(beta.iter().map(|b| CgatsValue::Number(100.0 * b)));
            }
            row
        })
        .collect();
    CgatsTable {
        keywords,
        fields,
        rows,
    }
}

/// The `/v1/multiangle` table: one data set per aspecular angle
/// ([`ASPECULAR_DEG`], in order, as `results` are), named `45asγ`, and the
/// flop index as a keyword.
pub fn multiangle_table(
    viewing: &Viewing,
    results: &[ColorResult],
    flop_index: Option<f64>,
) -> CgatsTable {
    let fields = color_fields(&[
        "ASPECULAR_DEG",
        "INCIDENCE_DEG",
        "OBSERVATION_DEG",
        "AZIMUTH_DEG",
    ]);
    let mut keywords = color_header(
        viewing,
        "Glint /v1/multiangle: 45° incidence, aspecular angles -15, 15, 25, 45, 75, 110",
    );
    keywords.push((
        "FLOP_INDEX".into(),
        flop_index.map_or("undefined".into(), |f| format!("{f:.4}")),
    ));
    let rows = results
        .iter()
        .zip(ASPECULAR_DEG)
        .enumerate()
        .map(|(i, (r, g))| {
            let mut row = vec![
                CgatsValue::Int(i as i64 + 1),
                CgatsValue::Text(format!("45as{g}")),
                CgatsValue::Number(g),
                CgatsValue::Number(INCIDENCE_DEG),
                CgatsValue::Number(r.geometry.observation_deg()),
                CgatsValue::Number(r.geometry.azimuth_deg()),
            ];
            push_color(&mut row, r);
            row
        })
        .collect();
    CgatsTable {
        keywords,
        fields,
        rows,
    }
}

/// SAMPLE_ID, SAMPLE_NAME, the given geometry fields, then the colour fields.
fn color_fields(geometry: &[&str]) -> Vec<String> {
    ["SAMPLE_ID", "SAMPLE_NAME"]
        .iter()
        .chain(geometry)
        .chain(&COLOR_FIELDS)
        .map(|f| f.to_string())
        .collect()
}

/// The cells of [`COLOR_FIELDS`].
fn push_color(row: &mut Vec<CgatsValue>, r: &ColorResult) {
    row.extend(r.xyz.iter().chain(&r.lab).map(|&x| CgatsValue::Number(x)));
}

/// The header keywords of a colour table: who made it and when, and the
/// viewing (CGATS.17 ILLUMINATION_NAME, OBSERVER_ANGLE, WEIGHTING_FUNCTION).
fn color_header(v: &Viewing, descriptor: &str) -> Vec<(String, String)> {
    let now = std::time::SystemTime::now()
        .duration_since(std::time::UNIX_EPOCH)
        .map_or(0, |d| d.as_secs());
    vec![
        (
            "ORIGINATOR".into(),
            format!("Glint {}", env!("CARGO_PKG_VERSION")),
        ),
        ("CREATED".into(), iso8601_utc(now)),
        ("DESCRIPTOR".into(), descriptor.into()),
        ("ILLUMINATION_NAME".into(), v.illuminant.name().into()),
        (
            "OBSERVER_ANGLE".into(),
            match v.observer {
                Observer::Cie1931 => "2",
                Observer::Cie1964 => "10",
            }
            .into(),
        ),
        (
            "WEIGHTING_FUNCTION".into(),
            match v.method {
                Method::Integrate => "integrate, 1 nm",
                Method::AstmE308 => "ASTM E308",
            }
            .into(),
        ),
    ]
}

/// SPECTRAL_NM_λ per wavelength of the viewing's grid.
fn spectral_fields(v: &Viewing) -> Vec<String> {
    v.weights
        .wavelengths_nm
        .iter()
        .map(|&l| {
            if l.fract() == 0.0 {
                format!("SPECTRAL_NM_{l:03}")
            } else {
                // Sub-nanometre grids keep distinct column names.
                format!("SPECTRAL_NM_{l:.2}")
            }
        })
        .collect()
}

/// The keywords that describe the SPECTRAL_NM_* columns.
fn spectral_keywords(v: &Viewing) -> Vec<(String, String)> {
    let w = &v.weights.wavelengths_nm;
    vec![
        ("SPECTRAL_BANDS".into(), w.len().to_string()),
        ("SPECTRAL_START_NM".into(), format!("{}", w[0])),
        ("SPECTRAL_END_NM".into(), format!("{}", w[w.len() - 1])),
        // Radiance factors in percent: 100 is the perfect diffuser.
        ("SPECTRAL_NORM".into(), "100".into()),
    ]
}

/// (wavelengths in nm, values) of a spectrum.
pub type Samples = (Vec<f64>, Vec<f64>);

/// One measurement read from a multi-angle instrument's CGATS export
/// ([`read_measurements`]).
#[derive(Debug, Clone, PartialEq)]
pub struct CgatsMeasurement {
    /// SAMPLE_NAME (or SAMPLE_ID), with the geometry for a wide layout.
    pub name: String,
    /// Incidence ψ, degrees from the normal.
    pub incidence_deg: f64,
    /// Aspecular angle γ, degrees from the mirror direction towards the light.
    pub aspecular_deg: f64,
    /// CIELAB, when the file has LAB_L, LAB_A, LAB_B.
    pub lab: Option<[f64; 3]>,
    /// XYZ (Y = 100 for the perfect diffuser), when it has XYZ_X, _Y, _Z.
    pub xyz: Option<[f64; 3]>,
    /// (wavelengths in nm, reflectance factors, 1.0 = 100 %), when it has
    /// SPECTRAL_NM columns.
    pub spectrum: Option<Samples>,
}

/// What a multi-angle CGATS export says about its colorimetry.
#[derive(Debug, Clone, PartialEq, Default)]
pub struct CgatsViewing {
    /// ILLUMINATION_NAME (or ILLUMINANT), e.g. "D65".
    pub illuminant: Option<String>,
    /// OBSERVER_ANGLE (or OBSERVER), "2" or "10".
    pub observer: Option<String>,
}

/// Measurements of a multi-angle instrument from CGATS.17 text, in either
/// layout such exports use:
///
/// * one data set per angle: the geometry in ASPECULAR_DEG (with
///   INCIDENCE_DEG, 45° when absent), in a GEOMETRY, MEASUREMENT_GEOMETRY
///   or ANGLE field, or in the SAMPLE_NAME, as X-Rite's notation `45as15`
///   (`45as-15`, `45asm15`);
/// * one data set per sample with a column per angle: `LAB_L_45AS15`,
///   `LAB_L_AS15` (45° incidence), likewise for LAB_A, LAB_B, XYZ_*.
///
/// Colour: LAB_L/A/B, XYZ_X/Y/Z and SPECTRAL_NM_λ (or SPECTRAL_NMλ, NMλ),
/// the spectral values scaled by the SPECTRAL_NORM keyword (100 when absent:
/// CGATS reflectance is in percent). Glint's own `/v1/multiangle` CGATS
/// answer reads back with it. Errors name the line, field or data set.
pub fn read_measurements(text: &str) -> Result<(Vec<CgatsMeasurement>, CgatsViewing), String> {
    let parsed = parse(text)?;
    let keyword = |names: &[&str]| {
        parsed
            .keywords
            .iter()
            .find(|(k, _)| names.iter().any(|n| k.eq_ignore_ascii_case(n)))
            .map(|(_, v)| v.trim().to_string())
    };
    let viewing = CgatsViewing {
        illuminant: keyword(&["ILLUMINATION_NAME", "ILLUMINANT"]),
        observer: keyword(&["OBSERVER_ANGLE", "OBSERVER"]),
    };
    let norm = match keyword(&["SPECTRAL_NORM"]) {
        None => 100.0,
        Some(v) => match v.parse::<f64>() {
            Ok(n) if n.is_finite() && n > 0.0 => n,
            _ => return Err(format!("SPECTRAL_NORM \"{v}\" is not a positive number")),
        },
    };
    let field = |name: &str| {
        parsed
            .fields
            .iter()
            .position(|f| f.eq_ignore_ascii_case(name))
    };
    let number = |row: usize, col: usize| -> Result<f64, String> {
        let cell = &parsed.rows[row][col];
        cell.parse::<f64>()
            .ok()
            .filter(|x| x.is_finite())
            .ok_or_else(|| {
                format!(
                    "data set {}: field {} is \"{cell}\", not a number",
                    row + 1,
                    parsed.fields[col]
                )
            })
    };
    let name_of = |row: usize| -> String {
        field("SAMPLE_NAME")
            .or_else(|| field("SAMPLE_ID"))
            .map_or_else(|| format!("{}", row + 1), |c| parsed.rows[row][c].clone())
    };
    let triple = |row: usize, names: [&str; 3], suffix: &str| -> Result<Option<[f64; 3]>, String> {
        let cols: Vec<Option<usize>> = names
            .iter()
            .map(|n| field(&format!("{n}{suffix}")))
            .collect();
        match cols.iter().filter(|c| c.is_some()).count() {
            0 => Ok(None),
            3 => Ok(Some([
                number(row, cols[0].unwrap())?,
                number(row, cols[1].unwrap())?,
                number(row, cols[2].unwrap())?,
            ])),
            _ => Err(format!(
                "{}{suffix}: the three fields {} go together",
                names[0],
                names.join(", ")
            )),
        }
    };
    let spectral: Vec<(usize, f64)> = parsed
        .fields
        .iter()
        .enumerate()
        .filter_map(|(c, f)| {
            let upper = f.to_ascii_uppercase();
            let nm = upper
                .strip_prefix("SPECTRAL_NM_")
                .or_else(|| upper.strip_prefix("SPECTRAL_NM"))
                .or_else(|| upper.strip_prefix("NM_"))
                .or_else(|| upper.strip_prefix("NM"))?;
            nm.parse::<f64>()
                .ok()
                .filter(|l| l.is_finite())
                .map(|l| (c, l))
        })
        .collect();
    if spectral.windows(2).any(|w| w[1].1 <= w[0].1) {
        return Err("the SPECTRAL_NM fields must be in ascending wavelength".into());
    }
    let spectrum = |row: usize| -> Result<Option<Samples>, String> {
        if spectral.is_empty() {
            return Ok(None);
        }
        let values = spectral
            .iter()
            .map(|&(c, _)| number(row, c).map(|v| v / norm))
            .collect::<Result<Vec<f64>, String>>()?;
        Ok(Some((spectral.iter().map(|s| s.1).collect(), values)))
    };
    const LAB: [&str; 3] = ["LAB_L", "LAB_A", "LAB_B"];
    const XYZ: [&str; 3] = ["XYZ_X", "XYZ_Y", "XYZ_Z"];
    let mut out = Vec::new();
    // The wide layout: one column group per geometry suffix.
    let mut suffixes: Vec<(String, (f64, f64))> = Vec::new();
    for f in &parsed.fields {
        let upper = f.to_ascii_uppercase();
        for prefix in LAB.iter().chain(&XYZ) {
            if let Some(rest) = upper.strip_prefix(&format!("{prefix}_")) {
                if let Some(g) = geometry_name(rest) {
                    let suffix = format!("_{rest}");
                    if !suffixes.iter().any(|(s, _)| *s == suffix) {
                        suffixes.push((suffix, g));
                    }
                }
            }
        }
    }
    if !suffixes.is_empty() {
        for row in 0..parsed.rows.len() {
            for (suffix, (incidence, aspecular)) in &suffixes {
                let (lab, xyz) = (triple(row, LAB, suffix)?, triple(row, XYZ, suffix)?);
                out.push(CgatsMeasurement {
                    name: format!("{} {}as{}", name_of(row), incidence, aspecular),
                    incidence_deg: *incidence,
                    aspecular_deg: *aspecular,
                    lab,
                    xyz,
                    spectrum: None,
                });
            }
        }
        return Ok((out, viewing));
    }
    let named = ["GEOMETRY", "MEASUREMENT_GEOMETRY", "ANGLE"]
        .iter()
        .find_map(|n| field(n));
    for row in 0..parsed.rows.len() {
        let (incidence, aspecular) = if let Some(c) = field("ASPECULAR_DEG") {
            let incidence = match field("INCIDENCE_DEG") {
                Some(i) => number(row, i)?,
                None => 45.0,
            };
            (incidence, number(row, c)?)
        } else {
            let text = match named {
                Some(c) => parsed.rows[row][c].clone(),
                None => name_of(row),
            };
            text.split_whitespace()
                .find_map(geometry_name)
                .ok_or_else(|| format!(
                    "data set {}: no geometry — expected an ASPECULAR_DEG field, a GEOMETRY field or a sample name with the angle as 45as15 (\"{text}\")",
                    row + 1
                ))?
        };
        let m = CgatsMeasurement {
            name: name_of(row),
            incidence_deg: incidence,
            aspecular_deg: aspecular,
            lab: triple(row, LAB, "")?,
            xyz: triple(row, XYZ, "")?,
            spectrum: spectrum(row)?,
        };
        if m.lab.is_none() && m.xyz.is_none() && m.spectrum.is_none() {
            return Err(format!(
                "data set {}: no colour — expected LAB_L/A/B, XYZ_X/Y/Z or SPECTRAL_NM fields",
                row + 1
            ));
        }
        out.push(m);
    }
    Ok((out, viewing))
}

/// (incidence, aspecular) of X-Rite's geometry notation: `45as15`,
/// `45as-15`, `45asm15` (m for minus), `as15` (45° incidence); any case.
fn geometry_name(text: &str) -> Option<(f64, f64)> {
    let lower = text.to_ascii_lowercase();
    let (incidence, aspecular) = lower.split_once("as")?;
    let incidence = if incidence.is_empty() {
        45.0
    } else {
        incidence.parse::<f64>().ok()?
    };
    let aspecular = match aspecular.strip_prefix('m') {
        Some(rest) => -rest.parse::<f64>().ok()?,
        None => aspecular.parse::<f64>().ok()?,
    };
    (incidence.is_finite() && aspecular.is_finite()).then_some((incidence, aspecular))
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn writes_and_reads_back_a_table() {
        let table = CgatsTable {
            keywords: vec![
                ("ORIGINATOR".into(), "Glint".into()),
                ("ILLUMINATION_NAME".into(), "D50".into()),
            ],
            fields: vec!["SAMPLE_ID".into(), "SAMPLE_NAME".into(), "LAB_L".into()],
            rows: vec![
                vec![
                    CgatsValue::Int(1),
                    CgatsValue::Text("45 0 0".into()),
                    CgatsValue::Number(52.25),
                ],
                vec![
                    CgatsValue::Int(2),
                    CgatsValue::Text("45 30 0".into()),
                    CgatsValue::Number(101.5),
                ],
            ],
        };
        let text = table.to_text();
        assert!(text.starts_with("CGATS.17\nORIGINATOR \"Glint\"\nKEYWORD \"ILLUMINATION_NAME\"\n"));
        let parsed = parse(&text).unwrap();
        assert_eq!(parsed.fields, ["SAMPLE_ID", "SAMPLE_NAME", "LAB_L"]);
        assert_eq!(parsed.rows[1], ["2", "45 30 0", "101.500000"]);
        assert_eq!(
            parsed.keywords[1],
            ("ILLUMINATION_NAME".into(), "D50".into())
        );
        assert!(parse(&text.replace("NUMBER_OF_SETS 2", "NUMBER_OF_SETS 3")).is_err());
    }

    /// An export in the layout of a multi-angle instrument's (one data set
    /// per angle, the geometry in the sample name, CRLF line ends, a
    /// comment), its values read back as written.
    #[test]
    fn reads_a_multi_angle_export() {
        let text = "CGATS.17\r\n# exported by the instrument's software\r\nORIGINATOR \"MA-T12\"\r\nKEYWORD \"ILLUMINATION_NAME\"\r\nILLUMINATION_NAME \"D65\"\r\nKEYWORD \"OBSERVER_ANGLE\"\r\nOBSERVER_ANGLE \"10\"\r\nNUMBER_OF_FIELDS 5\r\nBEGIN_DATA_FORMAT\r\nSAMPLE_ID SAMPLE_NAME LAB_L LAB_A LAB_B\r\nEND_DATA_FORMAT\r\nNUMBER_OF_SETS 3\r\nBEGIN_DATA\r\n1 \"Gold 45as-15\" 120.5 8.25 40.0\r\n2 \"Gold 45as15\" 95.0 7.5 35.25\r\n3 \"Gold 45as110\" 20.0 1.0 4.5\r\nEND_DATA\r\n";
        let (m, viewing) = read_measurements(text).unwrap();
        assert_eq!(viewing.illuminant.as_deref(), Some("D65"));
        assert_eq!(viewing.observer.as_deref(), Some("10"));
        assert_eq!(m.len(), 3);
        assert_eq!((m[0].incidence_deg, m[0].aspecular_deg), (45.0, -15.0));
        assert_eq!((m[2].incidence_deg, m[2].aspecular_deg), (45.0, 110.0));
        assert_eq!(m[1].lab, Some([95.0, 7.5, 35.25]));
        assert_eq!(m[1].xyz, None);
        assert_eq!(m[0].name, "Gold 45as-15");
    }

    /// The wide layout: one data set per sample, a column group per angle.
    #[test]
    fn reads_the_wide_layout() {
        let text = "CGATS.17\nNUMBER_OF_FIELDS 7\nBEGIN_DATA_FORMAT\nSAMPLE_NAME LAB_L_45AS15 LAB_A_45AS15 LAB_B_45AS15 LAB_L_45ASM15 LAB_A_45ASM15 LAB_B_45ASM15\nEND_DATA_FORMAT\nNUMBER_OF_SETS 1\nBEGIN_DATA\n\"Silver\" 90 0.5 -1 130 0.25 -2\nEND_DATA\n";
        let (m, _) = read_measurements(text).unwrap();
        assert_eq!(m.len(), 2);
        assert_eq!(
            (m[0].aspecular_deg, m[0].lab),
            (15.0, Some([90.0, 0.5, -1.0]))
        );
        assert_eq!(
            (m[1].aspecular_deg, m[1].lab),
            (-15.0, Some([130.0, 0.25, -2.0]))
        );
    }

    /// Spectra in percent (the default) or by SPECTRAL_NORM, and the errors
    /// that name what is missing.
    #[test]
    fn spectra_and_errors() {
        let text = "CGATS.17\nNUMBER_OF_FIELDS 5\nBEGIN_DATA_FORMAT\nSAMPLE_ID ASPECULAR_DEG SPECTRAL_NM_400 SPECTRAL_NM_410 SPECTRAL_NM_420\nEND_DATA_FORMAT\nNUMBER_OF_SETS 1\nBEGIN_DATA\n1 25 50 150 20\nEND_DATA\n";
        let (m, _) = read_measurements(text).unwrap();
        assert_eq!(
            m[0].spectrum,
            Some((vec![400.0, 410.0, 420.0], vec![0.5, 1.5, 0.2]))
        );
        let normed = text.replace("NUMBER_OF_FIELDS", "SPECTRAL_NORM \"1\"\nNUMBER_OF_FIELDS");
        assert_eq!(
            read_measurements(&normed).unwrap().0[0]
                .spectrum
                .as_ref()
                .unwrap()
                .1,
            [50.0, 150.0, 20.0]
        );
        let no_geometry = text.replace("ASPECULAR_DEG", "OTHER");
        assert!(read_measurements(&no_geometry)
            .unwrap_err()
            .contains("no geometry"));
        let bad = text.replace("1 25 50", "1 25 abc");
        assert!(read_measurements(&bad)
            .unwrap_err()
            .contains("SPECTRAL_NM_400"));
        assert_eq!(geometry_name("45asm15"), Some((45.0, -15.0)));
        assert_eq!(geometry_name("as110"), Some((45.0, 110.0)));
        assert_eq!(geometry_name("45x15"), None);
    }

    #[test]
    fn iso_dates() {
        assert_eq!(iso8601_utc(0), "1970-01-01T00:00:00Z");
        assert_eq!(iso8601_utc(951_782_400), "2000-02-29T00:00:00Z");
        assert_eq!(iso8601_utc(1_797_222_896), "2026-12-14T04:34:56Z");
    }
}
