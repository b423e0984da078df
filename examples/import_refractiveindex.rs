//! Importer for the measured metal optical constants compiled into glint.
//!
//! Reads refractiveindex.info database files (YAML, CC0) and writes the tables
//! glint embeds: one `<id>.csv` per material (header `wavelength_nm,n,k`), an
//! `index.csv` (header `id,name,dataset,reference,licence,notes`) and a
//! `README.md` describing the folder.
//!
//! Usage:
//!
//! ```text
//! cargo run --example import_refractiveindex -- ../shared/data/refractiveindex data/metals
//! ```
//!
//! The first argument is the directory holding the source `<Metal>-<Dataset>.yml`
//! files (see its `SOURCES.md`), the second the output directory (created if
//! missing; files of the same name are overwritten, nothing else is deleted).
//!
//! For every file in the [`MATERIALS`] table the importer takes the single
//! `tabulated nk` block (anything else — no such block, several, a dispersion
//! formula — is an error), converts the wavelength from µm to nm by shifting the
//! decimal point of the source text (so `0.188` becomes exactly `188`, never
//! `187.99999999999997`; E-notation is handled the same way), sorts by
//! wavelength, drops exact duplicate rows, rejects a repeated wavelength with
//! different n/k, and checks that every value is finite with n > 0 and k ≥ 0.
//! n and k are written as the source tokens when those are plain decimals and
//! otherwise rewritten as the exactly equal plain decimal. The whole tabulated
//! range is kept; nothing is cropped, resampled or extrapolated.
//!
//! Nothing is written unless every mapped file imports cleanly.
//!
//! # Adding a metal
//!
//! 1. Copy the refractiveindex.info YAML file into the source directory (and
//!    record it in its `SOURCES.md`).
//! 2. Add one row to [`MATERIALS`]: the source file name, a new id (bare
//!    `<metal>` for the recommended set, `<metal>-<dataset lowercased>` for an
//!    alternative), the English display name, the dataset label, the original
//!    database path and a one-sentence note with the caveats. Rows are written to
//!    `index.csv` in table order: primaries first, then alternatives grouped by
//!    metal.
//! 3. Re-run the command above and commit the regenerated `data/metals/`.

use std::cmp::Ordering;
use std::collections::BTreeSet;
use std::error::Error;
use std::fmt::Write as _;
use std::fs;
use std::path::{Path, PathBuf};

use serde::Deserialize;

type Result<T> = std::result::Result<T, Box<dyn Error>>;

/// Commit of polyanskiy/refractiveindex.info-database the source files come from.
const DATABASE_COMMIT: &str = "ff11b5897ef0754b15d939d921eb6c745693cbd1";

const LICENCE: &str =
    "CC0 1.0 (refractiveindex.info database, commit ff11b5897ef0754b15d939d921eb6c745693cbd1)";

const CITATION: &str = "M. N. Polyanskiy, \"Refractiveindex.info database of optical constants\", \
Sci. Data 11, 94 (2024), doi:10.1038/s41597-023-02898-2";

/// One material of the compiled-in database.
struct Material {
    /// Source file name inside the input directory.
    file: &'static str,
    /// Identifier used in requests and as the CSV file stem.
    id: &'static str,
    /// English display name.
    name: &'static str,
    /// Short dataset label (authors and year).
    dataset: &'static str,
    /// Path of the file inside the database's `database/data/` folder.
    origin: &'static str,
    /// One sentence: role and caveats (from SOURCES.md).
    notes: &'static str,
}

/// The mapping table: source file → id, name, dataset, notes.
/// Order here is the order of `index.csv`.
const MATERIALS: &[Material] = &[
    // ---- primary (recommended for the visible) ----
    Material {
        file: "Fe-Johnson.yml",
        id: "fe",
        name: "Iron",
        dataset: "Johnson & Christy 1974",
        origin: "main/Fe/nk/Johnson.yml",
        notes: "Primary iron set; evaporated films, whose reflectance R(550 nm) ≈ 0.51 is lower than \
                that of Querry's bulk sample (≈ 0.57, see fe-querry).",
    },
    Material {
        file: "Al-Rakic.yml",
        id: "al",
        name: "Aluminium",
        dataset: "Rakić 1995",
        origin: "main/Al/nk/Rakic.yml",
        notes: "Primary aluminium set; a critical compilation for evaporated films with only 10 points \
                in 380–780 nm (spaced about 30–50 nm), whose reflectance agrees with McPeak within \
                0.006 although n differs by up to 0.43.",
    },
    Material {
        file: "Cr-Johnson.yml",
        id: "cr",
        name: "Chromium",
        dataset: "Johnson & Christy 1974",
        origin: "main/Cr/nk/Johnson.yml",
        notes: "Primary chromium set; evaporated films at room temperature, 14 points in 380–780 nm.",
    },
    Material {
        file: "Cu-Johnson.yml",
        id: "cu",
        name: "Copper",
        dataset: "Johnson & Christy 1972",
        origin: "main/Cu/nk/Johnson.yml",
        notes: "Primary copper set; evaporated films at room temperature, 14 points in 380–780 nm.",
    },
    Material {
        file: "Au-Johnson.yml",
        id: "au",
        name: "Gold",
        dataset: "Johnson & Christy 1972",
        origin: "main/Au/nk/Johnson.yml",
        notes: "Primary gold set; evaporated films at room temperature, 14 points in 380–780 nm.",
    },
    Material {
        file: "Ag-Johnson.yml",
        id: "ag",
        name: "Silver",
        dataset: "Johnson & Christy 1972",
        origin: "main/Ag/nk/Johnson.yml",
        notes: "Primary silver set; evaporated films at room temperature, 14 points in 380–780 nm.",
    },
    Material {
        file: "Ni-Johnson.yml",
        id: "ni",
        name: "Nickel",
        dataset: "Johnson & Christy 1974",
        origin: "main/Ni/nk/Johnson.yml",
        notes: "Primary nickel set; evaporated films at room temperature, 14 points in 380–780 nm.",
    },
    Material {
        file: "Ti-Johnson.yml",
        id: "ti",
        name: "Titanium",
        dataset: "Johnson & Christy 1974",
        origin: "main/Ti/nk/Johnson.yml",
        notes: "Primary titanium set; evaporated films at room temperature with R(550 nm) ≈ 0.58, \
                much higher than the annealed Palm film (see ti-palm).",
    },
    Material {
        file: "CuZn-Querry-Cu70Zn30.yml",
        id: "brass",
        name: "Brass (Cu70Zn30)",
        dataset: "Querry 1985, Cu70Zn30",
        origin: "other/alloys/Cu-Zn/nk/Querry-Cu70Zn30.yml",
        notes: "Primary brass set; Querry measured three compositions and 70 % Cu / 30 % Zn is the \
                usual cartridge (common) brass.",
    },
    Material {
        file: "SS-Karlsson-austenitic.yml",
        id: "stainless",
        name: "Stainless steel (austenitic)",
        dataset: "Karlsson & Ribbing 1982, austenitic",
        origin: "other/alloys/stainless steel/nk/Karlsson-austenitic.yml",
        notes: "Primary stainless-steel set (Avesta 832 MV, similar to SS316); the values were \
                digitised from a figure in the paper, so their precision is low.",
    },
    // ---- alternatives, grouped by metal ----
    Material {
        file: "Fe-Querry.yml",
        id: "fe-querry",
        name: "Iron",
        dataset: "Querry 1985",
        origin: "main/Fe/nk/Querry.yml",
        notes: "Alternative iron set; a bulk sample with R(550 nm) ≈ 0.57, higher than the Johnson & \
                Christy films, and the closest of the available sets to the handbook value \
                2.29 + 3.37i at 650 nm.",
    },
    Material {
        file: "Al-McPeak.yml",
        id: "al-mcpeak",
        name: "Aluminium",
        dataset: "McPeak et al. 2015",
        origin: "main/Al/nk/McPeak.yml",
        notes: "Alternative aluminium set; template-stripped evaporated film with 81 points in \
                380–780 nm, reflectance within 0.006 of Rakić 1995 but n differing by up to 0.43, \
                which matters for phase and thin-film interference.",
    },
    Material {
        file: "Al-Rakic-LD.yml",
        id: "al-rakic-ld",
        name: "Aluminium",
        dataset: "Rakić et al. 1998, Lorentz–Drude model",
        origin: "main/Al/nk/Rakic-LD.yml",
        notes: "Alternative aluminium set; a Lorentz–Drude model curve tabulated on a dense grid, not \
                a raw measurement, whose reflectance is within 0.012 of Rakić 1995 over 380–780 nm.",
    },
    Material {
        file: "Cr-Rakic-LD.yml",
        id: "cr-rakic-ld",
        name: "Chromium",
        dataset: "Rakić et al. 1998, Lorentz–Drude model",
        origin: "main/Cr/nk/Rakic-LD.yml",
        notes: "Alternative chromium set; a Lorentz–Drude model curve tabulated on a dense grid, not \
                a raw measurement.",
    },
    Material {
        file: "Cu-McPeak.yml",
        id: "cu-mcpeak",
        name: "Copper",
        dataset: "McPeak et al. 2015",
        origin: "main/Cu/nk/McPeak.yml",
        notes: "Alternative copper set; template-stripped evaporated film, 41 points in 380–780 nm.",
    },
    Material {
        file: "Cu-Babar.yml",
        id: "cu-babar",
        name: "Copper",
        dataset: "Babar & Weaver 2015",
        origin: "main/Cu/nk/Babar.yml",
        notes: "Alternative copper set; a re-measurement of evaporated films, 17 points in 380–780 nm.",
    },
    Material {
        file: "Au-McPeak.yml",
        id: "au-mcpeak",
        name: "Gold",
        dataset: "McPeak et al. 2015",
        origin: "main/Au/nk/McPeak.yml",
        notes: "Alternative gold set; template-stripped evaporated film, 41 points in 380–780 nm.",
    },
    Material {
        file: "Au-Babar.yml",
        id: "au-babar",
        name: "Gold",
        dataset: "Babar & Weaver 2015",
        origin: "main/Au/nk/Babar.yml",
        notes: "Alternative gold set; a re-measurement of evaporated films, 17 points in 380–780 nm.",
    },
    Material {
        file: "Ag-McPeak.yml",
        id: "ag-mcpeak",
        name: "Silver",
        dataset: "McPeak et al. 2015",
        origin: "main/Ag/nk/McPeak.yml",
        notes: "Alternative silver set; template-stripped evaporated film, 41 points in 380–780 nm.",
    },
    Material {
        file: "Ag-Jiang.yml",
        id: "ag-jiang",
        name: "Silver",
        dataset: "Jiang et al. 2016",
        origin: "main/Ag/nk/Jiang.yml",
        notes: "Alternative silver set; overlayer-protected, freshly deposited and annealed films on a \
                dense 1 nm grid (401 points in 380–780 nm).",
    },
    Material {
        file: "Ni-Rakic-LD.yml",
        id: "ni-rakic-ld",
        name: "Nickel",
        dataset: "Rakić et al. 1998, Lorentz–Drude model",
        origin: "main/Ni/nk/Rakic-LD.yml",
        notes: "Alternative nickel set; a Lorentz–Drude model curve tabulated on a dense grid, not a \
                raw measurement.",
    },
    Material {
        file: "Ti-Rakic-LD.yml",
        id: "ti-rakic-ld",
        name: "Titanium",
        dataset: "Rakić et al. 1998, Lorentz–Drude model",
        origin: "main/Ti/nk/Rakic-LD.yml",
        notes: "Alternative titanium set; a Lorentz–Drude model curve tabulated on a dense grid, not \
                a raw measurement.",
    },
    Material {
        file: "Ti-Palm.yml",
        id: "ti-palm",
        name: "Titanium",
        dataset: "Palm et al. 2018",
        origin: "main/Ti/nk/Palm.yml",
        notes: "Alternative titanium set; a 200 nm e-beam film annealed in vacuum that reflects much \
                less than the Johnson & Christy films (R(550 nm) 0.40 against 0.58).",
    },
    Material {
        file: "CuZn-Querry-Cu85Zn15.yml",
        id: "brass-querry-cu85zn15",
        name: "Brass (Cu85Zn15)",
        dataset: "Querry 1985, Cu85Zn15",
        origin: "other/alloys/Cu-Zn/nk/Querry-Cu85Zn15.yml",
        notes: "Alternative brass composition (85 % Cu, 15 % Zn) from the same Querry report as the \
                primary 70/30 set.",
    },
    Material {
        file: "CuZn-Querry-Cu90Zn10.yml",
        id: "brass-querry-cu90zn10",
        name: "Brass (Cu90Zn10)",
        dataset: "Querry 1985, Cu90Zn10",
        origin: "other/alloys/Cu-Zn/nk/Querry-Cu90Zn10.yml",
        notes: "Alternative brass composition (90 % Cu, 10 % Zn) from the same Querry report as the \
                primary 70/30 set.",
    },
    Material {
        file: "SS-Karlsson-ferritic.yml",
        id: "stainless-karlsson-ferritic",
        name: "Stainless steel (ferritic)",
        dataset: "Karlsson & Ribbing 1982, ferritic",
        origin: "other/alloys/stainless steel/nk/Karlsson-ferritic.yml",
        notes: "Alternative stainless-steel set (ferritic Avesta 393 M, similar to S340); the values \
                were digitised from a figure in the paper, so their precision is low.",
    },
    // Zinc: no trustworthy visible data, hence no bare `zn` id.
    Material {
        file: "Zn-Querry.yml",
        id: "zn-querry",
        name: "Zinc",
        dataset: "Querry 1987",
        origin: "main/Zn/nk/Querry.yml",
        notes: "SUSPECT, do not trust for colour: n ≈ 9–14 exceeds k across 360–780 nm (ε₁ > 0), which \
                is implausible for a free-electron metal, and there is no trustworthy visible zinc \
                dataset.",
    },
    Material {
        file: "Zn-Werner-DFT.yml",
        id: "zn-werner-dft",
        name: "Zinc",
        dataset: "Werner et al. 2009, DFT",
        origin: "main/Zn/nk/Werner-DFT.yml",
        notes: "THEORY ONLY, not a measurement: a DFT calculation with just 7 points in 380–780 nm, \
                meant as a cross-check, since there is no trustworthy visible zinc dataset.",
    },
];

// ---------------------------------------------------------------------------
// YAML model (only the keys we need; CONDITIONS, COMMENTS, ... are ignored)

#[derive(Deserialize)]
struct RiiFile {
    #[serde(rename = "REFERENCES")]
    references: String,
    #[serde(rename = "DATA")]
    data: Vec<RiiBlock>,
}

#[derive(Deserialize)]
struct RiiBlock {
    #[serde(rename = "type")]
    kind: String,
    #[serde(default)]
    data: Option<String>,
}

// ---------------------------------------------------------------------------
// Exact decimals: value = digits × 10^exp, digits without leading or trailing
// zeros (empty = zero). Used so that µm → nm is a pure decimal-point shift.

#[derive(Clone, Debug, PartialEq, Eq)]
struct Decimal {
    negative: bool,
    digits: String,
    exp: i32,
}

impl Decimal {
    /// Parses `[+-]digits[.digits][(e|E)[+-]digits]` (at least one mantissa digit).
    fn parse(token: &str) -> Option<Decimal> {
        let bytes = token.as_bytes();
        let mut i = 0;
        let mut negative = false;
        if i < bytes.len() && (bytes[i] == b'+' || bytes[i] == b'-') {
            negative = bytes[i] == b'-';
            i += 1;
        }
        let mut mantissa = String::new();
        let mut frac_len: i64 = 0;
        let mut seen_point = false;
        while i < bytes.len() {
            match bytes[i] {
                b'0'..=b'9' => {
                    mantissa.push(bytes[i] as char);
                    if seen_point {
                        frac_len += 1;
                    }
                }
                b'.' if !seen_point => seen_point = true,
                _ => break,
            }
            i += 1;
        }
        if mantissa.is_empty() {
            return None;
        }
        let mut exp: i64 = 0;
        if i < bytes.len() {
            if bytes[i] != b'e' && bytes[i] != b'E' {
                return None;
            }
            let rest = &token[i + 1..];
            let body = rest.strip_prefix(['+', '-']).unwrap_or(rest);
            if body.is_empty() || body.len() > 6 || !body.bytes().all(|b| b.is_ascii_digit()) {
                return None;
            }
            exp = rest.parse().ok()?;
        }
        let exp = exp - frac_len;
        let trimmed = mantissa.trim_start_matches('0');
        let digits = trimmed.trim_end_matches('0');
        let exp = exp + (trimmed.len() - digits.len()) as i64;
        if digits.is_empty() {
            return Some(Decimal {
                negative: false,
                digits: String::new(),
                exp: 0,
            });
        }
        Some(Decimal {
            negative,
            digits: digits.to_string(),
            exp: i32::try_from(exp).ok()?,
        })
    }

    fn is_zero(&self) -> bool {
        self.digits.is_empty()
    }

    /// Multiplies by 10^places.
    fn shifted(&self, places: i32) -> Decimal {
        if self.is_zero() {
            return self.clone();
        }
        Decimal {
            exp: self.exp + places,
            ..self.clone()
        }
    }

    /// Plain decimal notation without exponent, trailing zeros or superfluous point.
    fn to_plain(&self) -> String {
        if self.is_zero() {
            return "0".to_string();
        }
        let mut out = String::new();
        if self.negative {
            out.push('-');
        }
        let len = self.digits.len() as i64;
        let exp = i64::from(self.exp);
        if exp >= 0 {
            out.push_str(&self.digits);
            out.extend(std::iter::repeat_n('0', exp as usize));
        } else {
            let point = len + exp; // digits before the decimal point
            if point > 0 {
                out.push_str(&self.digits[..point as usize]);
                out.push('.');
                out.push_str(&self.digits[point as usize..]);
            } else {
                out.push_str("0.");
                out.extend(std::iter::repeat_n('0', (-point) as usize));
                out.push_str(&self.digits);
            }
        }
        out
    }

    /// Exact comparison of two non-negative decimals.
    fn cmp_nonneg(&self, other: &Decimal) -> Ordering {
        debug_assert!(!self.negative && !other.negative);
        match (self.is_zero(), other.is_zero()) {
            (true, true) => return Ordering::Equal,
            (true, false) => return Ordering::Less,
            (false, true) => return Ordering::Greater,
            _ => {}
        }
        // Position of the most significant digit decides first ...
        let mag = |d: &Decimal| d.digits.len() as i64 + i64::from(d.exp);
        mag(self)
            .cmp(&mag(other))
            // ... then the digit strings (no trailing zeros, so a proper prefix is smaller).
            .then_with(|| self.digits.cmp(&other.digits))
    }
}

/// True if `token` is already a plain decimal (`123`, `1.40`), written verbatim.
fn is_plain_decimal(token: &str) -> bool {
    let mut parts = token.splitn(2, '.');
    let int = parts.next().unwrap_or("");
    let frac = parts.next();
    !int.is_empty()
        && int.bytes().all(|b| b.is_ascii_digit())
        && frac.is_none_or(|f| !f.is_empty() && f.bytes().all(|b| b.is_ascii_digit()))
}

// ---------------------------------------------------------------------------
// Table rows

struct Row {
    /// Source line number inside the file (1-based), for messages.
    line: usize,
    wavelength_nm: Decimal,
    n: Decimal,
    k: Decimal,
    n_text: String,
    k_text: String,
}

fn value_text(token: &str, value: &Decimal) -> String {
    if is_plain_decimal(token) {
        token.to_string()
    } else {
        value.to_plain()
    }
}

fn parse_value(token: &str, what: &str, line: usize) -> Result<(Decimal, f64)> {
    let dec = Decimal::parse(token)
        .ok_or_else(|| format!("line {line}: {what} {token:?} is not a decimal number"))?;
    let float: f64 = token
        .parse()
        .map_err(|e| format!("line {line}: {what} {token:?} does not parse: {e}"))?;
    if !float.is_finite() {
        return Err(format!("line {line}: {what} {token:?} is not finite").into());
    }
    Ok((dec, float))
}

/// Parses the `λ_µm n k` rows of a `tabulated nk` block. `first_line` is the
/// file line number of the block's first row (for messages).
fn parse_rows(block: &str, first_line: usize) -> Result<Vec<Row>> {
    let mut rows = Vec::new();
    for (i, text) in block.lines().enumerate() {
        let line = first_line + i;
        let tokens: Vec<&str> = text.split_whitespace().collect();
        if tokens.is_empty() {
            continue;
        }
        if tokens.len() != 3 {
            return Err(format!(
                "line {line}: expected 3 columns (λ_µm n k), found {}: {text:?}",
                tokens.len()
            )
            .into());
        }
        let (wl_um, wl_f) = parse_value(tokens[0], "wavelength", line)?;
        let (n, n_f) = parse_value(tokens[1], "n", line)?;
        let (k, k_f) = parse_value(tokens[2], "k", line)?;
        if wl_um.negative || wl_um.is_zero() || wl_f <= 0.0 {
            return Err(format!("line {line}: wavelength {} µm is not positive", tokens[0]).into());
        }
        if n.negative || n.is_zero() || n_f <= 0.0 {
            return Err(format!("line {line}: n = {} is not positive", tokens[1]).into());
        }
        if k.negative || k_f < 0.0 {
            return Err(format!("line {line}: k = {} is negative", tokens[2]).into());
        }
        let wavelength_nm = wl_um.shifted(3);
        let nm_f: f64 = wavelength_nm.to_plain().parse()?;
        if !nm_f.is_finite() {
            return Err(format!("line {line}: wavelength {} nm overflows", tokens[0]).into());
        }
        rows.push(Row {
            line,
            n_text: value_text(tokens[1], &n),
            k_text: value_text(tokens[2], &k),
            wavelength_nm,
            n,
            k,
        });
    }
    Ok(rows)
}

/// Sorts by wavelength, drops exact duplicates, rejects conflicting duplicates.
/// Returns the number of dropped rows.
fn sort_and_dedupe(rows: &mut Vec<Row>) -> Result<usize> {
    rows.sort_by(|a, b| a.wavelength_nm.cmp_nonneg(&b.wavelength_nm)); // stable
    let before = rows.len();
    let mut kept: Vec<Row> = Vec::with_capacity(rows.len());
    for row in rows.drain(..) {
        if let Some(prev) = kept.last() {
            if prev.wavelength_nm == row.wavelength_nm {
                if prev.n == row.n && prev.k == row.k {
                    continue;
                }
                return Err(format!(
                    "wavelength {} nm appears twice with different values: \
                     line {} (n {}, k {}) and line {} (n {}, k {})",
                    row.wavelength_nm.to_plain(),
                    prev.line,
                    prev.n_text,
                    prev.k_text,
                    row.line,
                    row.n_text,
                    row.k_text
                )
                .into());
            }
        }
        kept.push(row);
    }
    // Distinct decimals must stay distinct (strictly increasing) as f64 too,
    // since that is what the service interpolates with.
    for pair in kept.windows(2) {
        let a: f64 = pair[0].wavelength_nm.to_plain().parse()?;
        let b: f64 = pair[1].wavelength_nm.to_plain().parse()?;
        if a >= b {
            return Err(format!(
                "wavelengths {} and {} nm are not distinguishable as f64",
                pair[0].wavelength_nm.to_plain(),
                pair[1].wavelength_nm.to_plain()
            )
            .into());
        }
    }
    *rows = kept;
    Ok(before - rows.len())
}

// ---------------------------------------------------------------------------
// REFERENCES: strip HTML, collapse whitespace, append DOIs.

fn decode_entities(s: &str) -> String {
    s.replace("&nbsp;", " ")
        .replace("&lt;", "<")
        .replace("&gt;", ">")
        .replace("&quot;", "\"")
        .replace("&#39;", "'")
        .replace("&apos;", "'")
        .replace("&amp;", "&")
}

fn href_of(tag: &str) -> Option<String> {
    let pos = tag.find("href=")?;
    let rest = &tag[pos + 5..];
    let quote = rest.chars().next()?;
    let value = if quote == '"' || quote == '\'' {
        let body = &rest[1..];
        &body[..body.find(quote)?]
    } else {
        rest.split(|c: char| c.is_whitespace() || c == '>').next()?
    };
    Some(decode_entities(value))
}

fn doi_of(url: &str) -> Option<&str> {
    let lower = url.to_ascii_lowercase();
    let pos = lower.find("doi.org/")?;
    let doi = &url[pos + "doi.org/".len()..];
    (!doi.is_empty()).then_some(doi)
}

/// Plain-text reference: tags removed (anchor text kept), non-DOI link targets
/// kept in parentheses after their text, whitespace collapsed, and
/// ` doi:<DOI>` appended for every DOI link.
fn clean_reference(html: &str) -> String {
    let mut text = String::new();
    let mut dois: Vec<String> = Vec::new();
    let mut open_links: Vec<Option<String>> = Vec::new();
    let mut rest = html;
    while let Some(start) = rest.find('<') {
        text.push_str(&rest[..start]);
        let Some(len) = rest[start..].find('>') else {
            break; // unterminated '<': keep it literally below
        };
        let tag = rest[start + 1..start + len].trim();
        rest = &rest[start + len + 1..];
        let name = tag
            .trim_start_matches('/')
            .split(|c: char| c.is_whitespace() || c == '/')
            .next()
            .unwrap_or("")
            .to_ascii_lowercase();
        let closing = tag.starts_with('/');
        match (name.as_str(), closing) {
            ("a", false) => open_links.push(href_of(tag)),
            ("a", true) => {
                if let Some(Some(url)) = open_links.pop() {
                    match doi_of(&url) {
                        Some(doi) => {
                            if !dois.iter().any(|d| d == doi) {
                                dois.push(doi.to_string());
                            }
                        }
                        None => {
                            let _ = write!(text, " ({url})");
                        }
                    }
                }
            }
            ("br" | "p" | "div" | "li", _) => text.push(' '),
            _ => {}
        }
    }
    text.push_str(rest);
    let mut out = decode_entities(&text)
        .split_whitespace()
        .collect::<Vec<_>>()
        .join(" ");
    for doi in dois {
        out.push_str(" doi:");
        out.push_str(&doi);
    }
    out
}

// ---------------------------------------------------------------------------

struct Imported {
    material: &'static Material,
    reference: String,
    rows: Vec<Row>,
    dropped: usize,
}

impl Imported {
    fn first_nm(&self) -> String {
        self.rows
            .first()
            .map(|r| r.wavelength_nm.to_plain())
            .unwrap_or_default()
    }
    fn last_nm(&self) -> String {
        self.rows
            .last()
            .map(|r| r.wavelength_nm.to_plain())
            .unwrap_or_default()
    }
    fn visible_count(&self) -> usize {
        let lo = Decimal::parse("380").unwrap();
        let hi = Decimal::parse("780").unwrap();
        self.rows
            .iter()
            .filter(|r| {
                r.wavelength_nm.cmp_nonneg(&lo) != Ordering::Less
                    && r.wavelength_nm.cmp_nonneg(&hi) != Ordering::Greater
            })
            .count()
    }
}

/// Line number (1-based) in `source` of the first row of `block` (the data
/// string of the `tabulated nk` block), located by text; 1 if not found.
fn data_first_line(source: &str, block: &str) -> usize {
    let first_row = block
        .lines()
        .find(|l| !l.trim().is_empty())
        .unwrap_or("")
        .trim();
    source
        .lines()
        .position(|l| !first_row.is_empty() && l.trim() == first_row)
        .map_or(1, |p| p + 1)
}

fn import(material: &'static Material, src_dir: &Path) -> Result<Imported> {
    let path = src_dir.join(material.file);
    let source =
        fs::read_to_string(&path).map_err(|e| format!("cannot read {}: {e}", path.display()))?;
    let file: RiiFile = serde_yaml_ng::from_str(&source).map_err(|e| {
        format!(
            "{}: not a refractiveindex.info YAML file: {e}",
            path.display()
        )
    })?;

    let kinds: Vec<&str> = file.data.iter().map(|b| b.kind.as_str()).collect();
    if let Some(formula) = kinds.iter().find(|k| k.trim_start().starts_with("formula")) {
        return Err(format!(
            "{}: DATA contains a dispersion formula ({formula:?}); only `tabulated nk` is supported",
            path.display()
        )
        .into());
    }
    let nk: Vec<&RiiBlock> = file
        .data
        .iter()
        .filter(|b| b.kind.trim() == "tabulated nk")
        .collect();
    let block = match nk.as_slice() {
        [one] if file.data.len() == 1 => *one,
        [] => {
            return Err(format!(
                "{}: no `tabulated nk` block in DATA (found {kinds:?})",
                path.display()
            )
            .into())
        }
        [_] => {
            return Err(format!(
                "{}: expected DATA to hold only the `tabulated nk` block, found {kinds:?}",
                path.display()
            )
            .into())
        }
        _ => {
            return Err(format!(
                "{}: {} `tabulated nk` blocks in DATA, expected exactly one",
                path.display(),
                nk.len()
            )
            .into())
        }
    };
    let data = block
        .data
        .as_deref()
        .ok_or_else(|| format!("{}: `tabulated nk` block has no `data`", path.display()))?;

    let mut rows = parse_rows(data, data_first_line(&source, data))
        .map_err(|e| format!("{}: {e}", path.display()))?;
    let dropped = sort_and_dedupe(&mut rows).map_err(|e| format!("{}: {e}", path.display()))?;
    if rows.len() < 2 {
        return Err(format!(
            "{}: only {} distinct rows; at least 2 are needed to interpolate",
            path.display(),
            rows.len()
        )
        .into());
    }
    Ok(Imported {
        material,
        reference: clean_reference(&file.references),
        rows,
        dropped,
    })
}

fn check_table() -> Result<()> {
    let mut ids = BTreeSet::new();
    let mut files = BTreeSet::new();
    for m in MATERIALS {
        let valid = !m.id.is_empty()
            && m.id
                .bytes()
                .all(|b| b.is_ascii_lowercase() || b.is_ascii_digit() || b == b'-')
            && !m.id.starts_with('-')
            && !m.id.ends_with('-');
        if !valid {
            return Err(format!("mapping table: invalid id {:?}", m.id).into());
        }
        if !ids.insert(m.id) {
            return Err(format!("mapping table: duplicate id {:?}", m.id).into());
        }
        if !files.insert(m.file) {
            return Err(format!("mapping table: file {:?} mapped twice", m.file).into());
        }
        if m.name.is_empty() || m.dataset.is_empty() || m.origin.is_empty() || m.notes.is_empty() {
            return Err(format!("mapping table: empty field in row {:?}", m.id).into());
        }
    }
    Ok(())
}

fn write_table(out_dir: &Path, imported: &Imported) -> Result<()> {
    let path = out_dir.join(format!("{}.csv", imported.material.id));
    let mut w = csv::Writer::from_path(&path)?;
    w.write_record(["wavelength_nm", "n", "k"])?;
    for row in &imported.rows {
        w.write_record([
            row.wavelength_nm.to_plain().as_str(),
            &row.n_text,
            &row.k_text,
        ])?;
    }
    w.flush()?;
    Ok(())
}

fn dataset_field(m: &Material) -> String {
    format!("{} (refractiveindex.info {})", m.dataset, m.origin)
}

fn write_index(out_dir: &Path, all: &[Imported]) -> Result<()> {
    let mut w = csv::Writer::from_path(out_dir.join("index.csv"))?;
    w.write_record(["id", "name", "dataset", "reference", "licence", "notes"])?;
    for imp in all {
        let m = imp.material;
        let notes = m.notes.split_whitespace().collect::<Vec<_>>().join(" ");
        w.write_record([
            m.id,
            m.name,
            &dataset_field(m),
            &imp.reference,
            LICENCE,
            &notes,
        ])?;
    }
    w.flush()?;
    Ok(())
}

fn readme(all: &[Imported]) -> String {
    let mut s = String::new();
    let _ = writeln!(
        s,
        "# Metal optical constants (compiled into glint)

<!-- Generated by examples/import_refractiveindex.rs; edit the importer, not this file. -->

This folder holds the tabulated complex refractive index N = n + ik of the metals that glint
knows by id. The tables come unchanged from the [refractiveindex.info database][rii]
(CC0 1.0, commit `{DATABASE_COMMIT}`);
only the wavelength unit is changed (µm → nm, by moving the decimal point, so no value is
rounded).

## Files

- `index.csv` — one row per material, header `id,name,dataset,reference,licence,notes`:
  the id used in requests, an English name, the dataset and its path in the database, the
  original paper (with DOI where there is one), the licence and a one-line caveat. Primary
  (recommended) sets have a bare id (`fe`, `al`, …); alternatives are `<id>-<dataset>`.
- `<id>.csv` — header `wavelength_nm,n,k`, one row per tabulated wavelength, strictly
  ascending. `wavelength_nm` is the **vacuum** wavelength in nanometres; n > 0 and k ≥ 0 are
  dimensionless. The full tabulated range of the source is kept (many tables extend far into
  the UV and IR).

The service interpolates n and k **linearly in wavelength** between tabulated points and
**never extrapolates**: a wavelength outside a table's range is an error for that material,
not a guess.

## Regenerating

```sh
cargo run --example import_refractiveindex -- ../shared/data/refractiveindex data/metals
```

The source files and their provenance are described in `SOURCES.md` next to them. To add a
metal, add a row to the mapping table in `examples/import_refractiveindex.rs` and re-run.

## Tin and zinc

- **Tin (Sn)**: the database has no visible-range data for tin; the only set
  (Golovashkin & Motulevich 1964) starts at 730 nm, so it is not imported (it would have to be
  extrapolated over 380–730 nm). Palik's handbook has Sn, but it is not CC0.
- **Zinc (Zn)**: there is no trustworthy visible dataset, so there is no bare `zn` id.
  `zn-querry` (Querry 1987) has n ≈ 9–14 > k across 360–780 nm (ε₁ > 0), implausible for a
  free-electron metal, and is flagged as suspect; `zn-werner-dft` is a DFT calculation
  (theory, 7 points in 380–780 nm), kept only as a cross-check.

Supply your own measured table for these (or any other) metals, as below.

## Using your own data

Either put a CSV in the same format (`wavelength_nm,n,k`, vacuum nm) in a directory together
with an `index.csv` (same header, one row per table, `id` = the CSV file stem) and start the
service with

```sh
glint serve --data DIR
```

Its tables add to the compiled-in ones, or replace those with the same id; they are validated
at start-up (ascending wavelengths, n > 0, k ≥ 0), and a bad row stops the service with an
error that names the file and line. Or send the table inline in a request instead of a material id (numbers illustrative):

```json
{{\"material\": {{\"nk\": {{\"wavelengths_nm\": [400, 550, 700], \"n\": [1.2, 1.0, 0.9], \"k\": [2.1, 2.6, 3.4]}}}}}}
```

## Citation

If you publish results based on these tables, please cite the database,

> {CITATION}

and the original paper given in the `reference` column of `index.csv`.

[rii]: https://github.com/polyanskiy/refractiveindex.info-database

## Contents

| id | name | rows | range (nm) | rows in 380–780 nm |
|---|---|---:|---|---:|"
    );
    for imp in all {
        let _ = writeln!(
            s,
            "| `{}` | {} | {} | {}–{} | {} |",
            imp.material.id,
            imp.material.name,
            imp.rows.len(),
            imp.first_nm(),
            imp.last_nm(),
            imp.visible_count()
        );
    }
    s
}

fn run(src_dir: &Path, out_dir: &Path) -> Result<()> {
    check_table()?;

    // Import everything first so that a failure writes nothing.
    let mut all = Vec::with_capacity(MATERIALS.len());
    let mut errors = Vec::new();
    for m in MATERIALS {
        match import(m, src_dir) {
            Ok(imp) => all.push(imp),
            Err(e) => errors.push(e.to_string()),
        }
    }
    if !errors.is_empty() {
        return Err(format!("import failed, nothing written:\n  {}", errors.join("\n  ")).into());
    }

    fs::create_dir_all(out_dir).map_err(|e| format!("cannot create {}: {e}", out_dir.display()))?;
    for imp in &all {
        write_table(out_dir, imp)?;
    }
    write_index(out_dir, &all)?;
    fs::write(out_dir.join("README.md"), readme(&all))?;

    println!(
        "{:<28} {:>5}  {:<22} {:>8}",
        "id", "rows", "range nm", "380-780"
    );
    for imp in &all {
        let dropped = if imp.dropped > 0 {
            format!("  ({} duplicate rows dropped)", imp.dropped)
        } else {
            String::new()
        };
        println!(
            "{:<28} {:>5}  {:<22} {:>8}{dropped}",
            imp.material.id,
            imp.rows.len(),
            format!("{}–{}", imp.first_nm(), imp.last_nm()),
            imp.visible_count()
        );
    }

    // Point out source files that are deliberately (or accidentally) not mapped.
    let mapped: BTreeSet<&str> = MATERIALS.iter().map(|m| m.file).collect();
    let mut unmapped: Vec<String> = fs::read_dir(src_dir)?
        .filter_map(|e| e.ok())
        .map(|e| e.file_name().to_string_lossy().into_owned())
        .filter(|n| n.ends_with(".yml") && !mapped.contains(n.as_str()))
        .collect();
    unmapped.sort();
    for name in &unmapped {
        println!("not imported (not in the mapping table): {name}");
    }

    // And output CSVs that this run did not produce (stale or user-added).
    let written: BTreeSet<String> = all
        .iter()
        .map(|i| format!("{}.csv", i.material.id))
        .collect();
    let mut stray: Vec<String> = fs::read_dir(out_dir)?
        .filter_map(|e| e.ok())
        .map(|e| e.file_name().to_string_lossy().into_owned())
        .filter(|n| n.ends_with(".csv") && n != "index.csv" && !written.contains(n))
        .collect();
    stray.sort();
    for name in &stray {
        println!(
            "warning: {} is not listed in index.csv",
            out_dir.join(name).display()
        );
    }

    println!(
        "wrote {} tables, index.csv and README.md to {}",
        all.len(),
        out_dir.display()
    );
    Ok(())
}

fn main() {
    let args: Vec<PathBuf> = std::env::args_os().skip(1).map(PathBuf::from).collect();
    let [src_dir, out_dir] = args.as_slice() else {
        eprintln!(
            "usage: cargo run --example import_refractiveindex -- <source dir with *.yml> <output dir>"
        );
        std::process::exit(2);
    };
    if let Err(e) = run(src_dir, out_dir) {
        eprintln!("error: {e}");
        std::process::exit(1);
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    fn nm(token: &str) -> String {
        Decimal::parse(token).unwrap().shifted(3).to_plain()
    }

    #[test]
    fn micrometres_to_nanometres_is_exact() {
        assert_eq!(nm("0.188"), "188");
        assert_eq!(nm("0.2066"), "206.6");
        assert_eq!(nm("0.2100"), "210");
        assert_eq!(nm("12.40"), "12400");
        assert_eq!(nm("10"), "10000");
        assert_eq!(nm("6.1992e-02"), "61.992");
        assert_eq!(nm("2.4797e+02"), "247970");
        assert_eq!(nm("1.2399E-04"), "0.12399");
        assert_eq!(nm("0.226076263"), "226.076263");
        assert_eq!(nm("5e-7"), "0.0005");
    }

    #[test]
    fn plain_decimals_and_normalisation() {
        assert!(is_plain_decimal("1.40"));
        assert!(is_plain_decimal("12"));
        assert!(!is_plain_decimal("1."));
        assert!(!is_plain_decimal(".5"));
        assert!(!is_plain_decimal("9.4537e-03"));
        let d = Decimal::parse("9.999946E-01").unwrap();
        assert_eq!(value_text("9.999946E-01", &d), "0.9999946");
        assert_eq!(Decimal::parse("0.0e0").unwrap().to_plain(), "0");
        assert_eq!(Decimal::parse("1.40"), Decimal::parse("1.4"));
        assert!(Decimal::parse("nan").is_none());
        assert!(Decimal::parse("1e").is_none());
        assert!(Decimal::parse("1.2.3").is_none());
    }

    #[test]
    fn exact_ordering() {
        let d = |s| Decimal::parse(s).unwrap();
        assert_eq!(d("0.19").cmp_nonneg(&d("0.188")), Ordering::Greater);
        assert_eq!(d("1e2").cmp_nonneg(&d("99.999")), Ordering::Greater);
        assert_eq!(d("0.1").cmp_nonneg(&d("0.10")), Ordering::Equal);
        assert_eq!(d("0").cmp_nonneg(&d("1e-9")), Ordering::Less);
    }

    #[test]
    fn sorting_and_duplicates() {
        let mut rows = parse_rows("0.3 1 2\n0.2 1 2\n0.3 1.0 2.00\n", 1).unwrap();
        assert_eq!(sort_and_dedupe(&mut rows).unwrap(), 1);
        assert_eq!(rows.len(), 2);
        assert_eq!(rows[0].wavelength_nm.to_plain(), "200");
        let mut bad = parse_rows("0.3 1 2\n0.3 1 2.1\n", 1).unwrap();
        assert!(sort_and_dedupe(&mut bad).is_err());
        assert!(parse_rows("0.3 0 2\n", 1).is_err());
        assert!(parse_rows("0.3 1 -2\n", 1).is_err());
        assert!(parse_rows("0.3 1\n", 1).is_err());
        assert!(parse_rows("0.3 inf 1\n", 1).is_err());
    }

    #[test]
    fn references_are_cleaned() {
        let html = "P. B. Johnson and R. W. Christy.\n    Optical constants of the noble metals.\n    \
                    <a href=\"https://doi.org/10.1103/PhysRevB.6.4370\"><i>Phys. Rev. B</i> <b>6</b>, 4370-4379 (1972)</a>\n";
        assert_eq!(
            clean_reference(html),
            "P. B. Johnson and R. W. Christy. Optical constants of the noble metals. \
             Phys. Rev. B 6, 4370-4379 (1972) doi:10.1103/PhysRevB.6.4370"
        );
        let querry = "M. R. Querry. Optical constants, <a href=\"https://apps.dtic.mil/sti/citations/ADA158623\">\
                      <i>Contractor Report</i> CRDC-CR-85034 (1985)</a>\n";
        assert_eq!(
            clean_reference(querry),
            "M. R. Querry. Optical constants, Contractor Report CRDC-CR-85034 (1985) \
             (https://apps.dtic.mil/sti/citations/ADA158623)"
        );
    }

    #[test]
    fn table_is_consistent() {
        check_table().unwrap();
        assert!(!MATERIALS
            .iter()
            .any(|m| m.id == "zn" || m.file.starts_with("Sn-")));
    }
}
