//! The metal database: measured n(λ), κ(λ) tables with their provenance,
//! compiled into the binary from `data/metals/` and optionally extended or
//! overridden at start-up from a directory in the same format.
//!
//! Format: `index.csv` with the header `id,name,dataset,reference,licence,notes`
//! and, per id, `<id>.csv` with the header `wavelength_nm,n,k` (vacuum
//! wavelengths in nm, strictly ascending; n > 0, κ ≥ 0). Tables are
//! interpolated linearly in wavelength and never extrapolated.

use std::collections::{BTreeMap, HashMap};
use std::path::Path;
use std::sync::Arc;

use super::spectrum::walk_segments;
use crate::model::IndexSamples;

mod embedded {
    include!(concat!(env!("OUT_DIR"), "/embedded_metals.rs"));
}

/// Errors from loading or sampling tables.
#[derive(Debug, Clone, PartialEq, thiserror::Error)]
#[non_exhaustive]
pub enum DataError {
    /// A malformed file, with the file and 1-based line at fault.
    #[error("{file}, line {line}: {message}")]
    Malformed {
        /// File name.
        file: String,
        /// 1-based line number (0 when the whole file is at fault).
        line: usize,
        /// What is wrong.
        message: String,
    },
    /// A wavelength outside the table; never extrapolated.
    #[error("wavelength {lambda_nm} nm is outside the table of '{id}', which covers {min_nm}–{max_nm} nm; tables are not extrapolated")]
    WavelengthOutOfRange {
        /// Table id.
        id: String,
        /// The wavelength asked for.
        lambda_nm: f64,
        /// First tabulated wavelength.
        min_nm: f64,
        /// Last tabulated wavelength.
        max_nm: f64,
    },
    /// An I/O failure reading a directory.
    #[error("{0}")]
    Io(String),
    /// Samples the model refuses (never from a checked table).
    #[error("{0}")]
    Samples(#[from] crate::model::ModelError),
}

/// Provenance of one table.
#[derive(Debug, Clone, PartialEq)]
pub struct Provenance {
    /// Dataset, e.g. "Johnson & Christy 1974 (refractiveindex.info …)".
    pub dataset: String,
    /// Bibliographic reference.
    pub reference: String,
    /// Licence of the data.
    pub licence: String,
    /// Caveats.
    pub notes: String,
}

/// One metal's optical constants.
#[derive(Debug, Clone, PartialEq)]
pub struct MetalTable {
    /// Database id, e.g. "fe" or "fe-querry".
    pub id: String,
    /// Display name.
    pub name: String,
    /// Where the numbers come from.
    pub provenance: Provenance,
    /// Strictly ascending vacuum wavelengths, nm.
    pub wavelengths_nm: Vec<f64>,
    /// n(λ) > 0.
    pub n: Vec<f64>,
    /// κ(λ) ≥ 0.
    pub kappa: Vec<f64>,
}

/// Why a tabulated index is unacceptable; `row` is 0-based.
#[derive(Debug, Clone, PartialEq)]
pub struct TableFault {
    /// Row at fault, if one.
    pub row: Option<usize>,
    /// What is wrong and what is allowed.
    pub message: String,
}

/// Checks that a table can be interpolated: equal lengths, at least two
/// rows, finite values, strictly ascending positive wavelengths, n > 0,
/// κ ≥ 0.
pub fn check_table(wavelengths_nm: &[f64], n: &[f64], kappa: &[f64]) -> Result<(), TableFault> {
    if wavelengths_nm.len() != n.len() || n.len() != kappa.len() {
        return Err(TableFault {
            row: None,
            message: format!(
                "wavelengths, n and k must have equal lengths (got {}, {}, {})",
                wavelengths_nm.len(),
                n.len(),
                kappa.len()
            ),
        });
    }
    if wavelengths_nm.len() < 2 {
        return Err(TableFault {
            row: None,
            message: "a table needs at least 2 rows to be interpolated".into(),
        });
    }
    for i in 0..wavelengths_nm.len() {
        let (l, ni, ki) = (wavelengths_nm[i], n[i], kappa[i]);
        let fault = |message: String| {
            Err(TableFault {
                row: Some(i),
                message,
            })
        };
        if !(l.is_finite() && l > 0.0) {
            return fault(format!(
                "wavelength must be a finite number > 0 nm (got {l})"
            ));
        }
        if !(ni.is_finite() && ni > 0.0) {
            return fault(format!("n must be finite and > 0 (got {ni})"));
        }
        if !(ki.is_finite() && ki >= 0.0) {
            return fault(format!("k must be finite and ≥ 0 (got {ki})"));
        }
        if i > 0 && l <= wavelengths_nm[i - 1] {
            return fault(format!(
                "wavelengths must be strictly ascending ({l} nm follows {} nm)",
                wavelengths_nm[i - 1]
            ));
        }
    }
    Ok(())
}

impl MetalTable {
    /// [first, last] tabulated wavelength, nm.
    pub fn range_nm(&self) -> [f64; 2] {
        [self.wavelengths_nm[0], *self.wavelengths_nm.last().unwrap()]
    }

    /// n and κ at `lambda_nm` by linear interpolation; an error outside the
    /// table (never extrapolated).
    pub fn at(&self, lambda_nm: f64) -> Result<(f64, f64), DataError> {
        let [min_nm, max_nm] = self.range_nm();
        if !(lambda_nm >= min_nm && lambda_nm <= max_nm) {
            return Err(DataError::WavelengthOutOfRange {
                id: self.id.clone(),
                lambda_nm,
                min_nm,
                max_nm,
            });
        }
        let w = &self.wavelengths_nm;
        // First index with w[i] ≥ λ; the segment is [i − 1, i].
        let i = w.partition_point(|&x| x < lambda_nm).max(1);
        let t = (lambda_nm - w[i - 1]) / (w[i] - w[i - 1]);
        let lerp = |v: &[f64]| v[i - 1] + t * (v[i] - v[i - 1]);
        Ok((lerp(&self.n), lerp(&self.kappa)))
    }

    /// The table sampled on `wavelengths_nm`, once per request: equal to
    /// [`Self::at`] at every wavelength, but walking the table along a grid
    /// in ascending order instead of searching it per wavelength.
    pub fn sample(&self, wavelengths_nm: &[f64]) -> Result<IndexSamples, DataError> {
        let m = wavelengths_nm.len();
        let (mut n, mut kappa) = (vec![0.0; m], vec![0.0; m]);
        walk_segments(&self.wavelengths_nm, wavelengths_nm, |j, i, t| {
            n[j] = self.n[i - 1] + t * (self.n[i] - self.n[i - 1]);
            kappa[j] = self.kappa[i - 1] + t * (self.kappa[i] - self.kappa[i - 1]);
        })
        .map_err(|e| DataError::WavelengthOutOfRange {
            id: self.id.clone(),
            lambda_nm: e.lambda_nm,
            min_nm: e.min_nm,
            max_nm: e.max_nm,
        })?;
        Ok(IndexSamples::new(wavelengths_nm.to_vec(), n, kappa)?)
    }
}

/// All metals the service knows, in index order.
#[derive(Debug, Clone, Default)]
pub struct Database {
    order: Vec<String>,
    metals: BTreeMap<String, Arc<MetalTable>>,
}

#[derive(serde::Deserialize)]
struct IndexRow {
    id: String,
    name: String,
    dataset: String,
    reference: String,
    licence: String,
    notes: String,
}

impl Database {
    /// The database compiled into the binary from `data/metals/`.
    pub fn embedded() -> Self {
        let tables = embedded::EMBEDDED_TABLES;
        Self::from_sources("index.csv", embedded::EMBEDDED_INDEX, |id| {
            tables
                .iter()
                .find(|(t, _)| *t == id)
                .map(|(_, text)| text.to_string())
                .ok_or_else(|| DataError::Io(format!("{id}.csv is not embedded")))
        })
        .expect("the embedded metal database is validated by its tests")
    }

    /// Reads `index.csv` and the `<id>.csv` it lists from `dir`.
    pub fn from_dir(dir: &Path) -> Result<Self, DataError> {
        let index_path = dir.join("index.csv");
        let index = read_capped(&index_path)?;
        Self::from_sources(&index_path.display().to_string(), &index, |id| {
            read_capped(&dir.join(format!("{id}.csv")))
        })
    }

    fn from_sources(
        index_name: &str,
        index: &str,
        mut read_table: impl FnMut(&str) -> Result<String, DataError>,
    ) -> Result<Self, DataError> {
        let mut db = Database::default();
        let mut reader = csv::Reader::from_reader(index.as_bytes());
        let malformed = |line: usize, message: String| DataError::Malformed {
            file: index_name.to_string(),
            line,
            message,
        };
        let header = reader
            .headers()
            .map_err(|e| malformed(1, e.to_string()))?
            .clone();
        let expected = ["id", "name", "dataset", "reference", "licence", "notes"];
        if header.iter().collect::<Vec<_>>() != expected {
            return Err(malformed(
                1,
                format!("header must be {}", expected.join(",")),
            ));
        }
        // The line each id was listed on, to refuse a second listing.
        let mut listed: HashMap<String, usize> = HashMap::new();
        for record in reader.records() {
            let record = record.map_err(|e| {
                let line = e.position().map_or(0, |p| p.line() as usize);
                malformed(line, e.to_string())
            })?;
            let line = record.position().map_or(0, |p| p.line() as usize);
            let row: IndexRow = record
                .deserialize(Some(&header))
                .map_err(|e| malformed(line, e.to_string()))?;
            if let Some(first) = listed.insert(row.id.clone(), line) {
                return Err(malformed(
                    line,
                    format!(
                        "id '{}' is listed twice (first on line {first}); each id once",
                        row.id
                    ),
                ));
            }
            let valid_id = !row.id.is_empty()
                && row
                    .id
                    .chars()
                    .all(|c| c.is_ascii_lowercase() || c.is_ascii_digit() || c == '-' || c == '_');
            if !valid_id {
                return Err(malformed(
                    line,
                    format!(
                        "id '{}' must be lowercase letters, digits, '-' or '_'",
                        row.id
                    ),
                ));
            }
            let text = read_table(&row.id)?;
            let (wavelengths_nm, n, kappa) = parse_table(&format!("{}.csv", row.id), &text)?;
            let table = MetalTable {
                id: row.id.clone(),
                name: row.name,
                provenance: Provenance {
                    dataset: row.dataset,
                    reference: row.reference,
                    licence: row.licence,
                    notes: row.notes,
                },
                wavelengths_nm,
                n,
                kappa,
            };
            db.insert(table);
        }
        Ok(db)
    }

    /// Adds a table, replacing one of the same id (keeping its position).
    pub fn insert(&mut self, table: MetalTable) {
        if !self.metals.contains_key(&table.id) {
            self.order.push(table.id.clone());
        }
        self.metals.insert(table.id.clone(), Arc::new(table));
    }

    /// This database with every table of `other` added or overriding.
    pub fn merged_with(mut self, other: Database) -> Self {
        for id in &other.order {
            self.insert((*other.metals[id]).clone());
        }
        self
    }

    /// The table of `id`.
    pub fn get(&self, id: &str) -> Option<&Arc<MetalTable>> {
        self.metals.get(id)
    }

    /// All tables in index order.
    pub fn iter(&self) -> impl Iterator<Item = &Arc<MetalTable>> {
        self.order.iter().map(|id| &self.metals[id])
    }

    /// All ids in index order.
    pub fn ids(&self) -> impl Iterator<Item = &str> {
        self.order.iter().map(String::as_str)
    }
}

/// The columns of a table: wavelengths (nm), n, κ.
pub type Columns = (Vec<f64>, Vec<f64>, Vec<f64>);

/// Largest `--data` file read (index or table): 16 MiB, some forty times a
/// table at 1 nm from 200 nm to 20 µm.
pub const MAX_DATA_FILE_BYTES: u64 = 16 << 20;

/// The text of `path`, refused past [`MAX_DATA_FILE_BYTES`] before it is read.
fn read_capped(path: &Path) -> Result<String, DataError> {
    let io = |e: std::io::Error| DataError::Io(format!("{}: {e}", path.display()));
    let size = std::fs::metadata(path).map_err(io)?.len();
    if size > MAX_DATA_FILE_BYTES {
        return Err(DataError::Io(format!(
            "{}: {size} bytes; a data file may have at most {MAX_DATA_FILE_BYTES}",
            path.display()
        )));
    }
    std::fs::read_to_string(path).map_err(io)
}

/// Parses and validates a `wavelength_nm,n,k` table.
pub fn parse_table(file: &str, text: &str) -> Result<Columns, DataError> {
    let malformed = |line: usize, message: String| DataError::Malformed {
        file: file.to_string(),
        line,
        message,
    };
    let mut reader = csv::Reader::from_reader(text.as_bytes());
    let header = reader.headers().map_err(|e| malformed(1, e.to_string()))?;
    if header.iter().map(str::trim).collect::<Vec<_>>() != ["wavelength_nm", "n", "k"] {
        return Err(malformed(1, "header must be wavelength_nm,n,k".into()));
    }
    let (mut w, mut n, mut k) = (Vec::new(), Vec::new(), Vec::new());
    let mut lines = Vec::new();
    for record in reader.records() {
        let record = record
            .map_err(|e| malformed(e.position().map_or(0, |p| p.line() as usize), e.to_string()))?;
        let line = record.position().map_or(0, |p| p.line() as usize);
        let field = |i: usize, name: &str| -> Result<f64, DataError> {
            let raw = record.get(i).unwrap_or("").trim();
            raw.parse::<f64>()
                .map_err(|_| malformed(line, format!("{name} '{raw}' is not a number")))
        };
        if record.len() != 3 {
            return Err(malformed(
                line,
                format!("expected 3 fields, found {}", record.len()),
            ));
        }
        w.push(field(0, "wavelength_nm")?);
        n.push(field(1, "n")?);
        k.push(field(2, "k")?);
        lines.push(line);
    }
    check_table(&w, &n, &k)
        .map_err(|fault| malformed(fault.row.map_or(0, |r| lines[r]), fault.message))?;
    Ok((w, n, k))
}

#[cfg(test)]
mod tests {
    use super::*;

    const HEADER: &str = "id,name,dataset,reference,licence,notes\n";
    const TABLE: &str = "wavelength_nm,n,k\n400,1.0,2.0\n500,1.1,2.1\n";

    fn index_error(index: &str) -> String {
        Database::from_sources("index.csv", index, |_| Ok(TABLE.to_string()))
            .map(|_| ())
            .unwrap_err()
            .to_string()
    }

    #[test]
    fn an_index_error_names_the_line_it_is_on() {
        let index = format!("{HEADER}ok,A,d,r,l,n\nBad Id,B,d,r,l,n\n");
        let e = index_error(&index);
        assert!(e.contains("line 3"), "{e}");
        assert!(e.contains("Bad Id"), "{e}");
    }

    #[test]
    fn an_id_listed_twice_is_refused() {
        let index = format!("{HEADER}x1,A,d,r,l,n\ny2,B,d,r,l,n\nx1,C,d,r,l,n\n");
        let e = index_error(&index);
        assert!(e.contains("line 4") && e.contains("first on line 2"), "{e}");
    }

    #[test]
    fn a_data_file_past_the_cap_is_refused_unread() {
        let dir = std::env::temp_dir().join(format!("glint-cap-{}", std::process::id()));
        std::fs::create_dir_all(&dir).unwrap();
        std::fs::write(dir.join("index.csv"), format!("{HEADER}big,Big,d,r,l,n\n")).unwrap();
        let file = std::fs::File::create(dir.join("big.csv")).unwrap();
        // Sparse: the size is what is checked, nothing is written.
        file.set_len(MAX_DATA_FILE_BYTES + 1).unwrap();
        let e = Database::from_dir(&dir)
            .map(|_| ())
            .unwrap_err()
            .to_string();
        std::fs::remove_dir_all(&dir).unwrap();
        assert!(
            e.contains("big.csv") && e.contains("at most 16777216"),
            "{e}"
        );
    }

    #[test]
    fn embedded_database_has_the_required_metals_with_provenance() {
        let db = Database::embedded();
        for id in [
            "fe",
            "al",
            "cr",
            "cu",
            "au",
            "ag",
            "ni",
            "ti",
            "brass",
            "stainless",
            "fe-querry",
        ] {
            let t = db.get(id).unwrap_or_else(|| panic!("{id} missing"));
            assert!(!t.provenance.reference.is_empty() && t.provenance.licence.contains("CC0"));
            let [lo, hi] = t.range_nm();
            assert!(
                lo <= 380.0 && hi >= 780.0,
                "{id} does not cover the visible"
            );
        }
        assert!(db.get("sn").is_none() && db.get("zn").is_none());
        assert_eq!(db.ids().next(), Some("fe"));
    }

    /// Linear interpolation in λ between the published rows of each source
    /// (the rows as printed in the papers, transcribed by refractiveindex.info
    /// and listed here in µm), computed by hand: a wrong interpolation, a
    /// shifted row or a unit slip in the importer fails.
    #[test]
    fn interpolation_between_published_rows_is_linear_in_wavelength() {
        let db = Database::embedded();
        let check = |id: &str, l: f64, n: f64, k: f64| {
            let (ni, ki) = db.get(id).unwrap().at(l).unwrap();
            assert!(
                (ni - n).abs() < 1e-12 && (ki - k).abs() < 1e-12,
                "{id}@{l}: {ni}+{ki}i, want {n}+{k}i"
            );
        };
        // Johnson & Christy 1974 (Phys. Rev. B 9, 5056), Fe: 0.617 µm
        // 2.88 + 3.05i, 0.659 µm 2.92 + 3.10i. At 650 nm t = 33/42:
        // n = 2.88 + 0.04·33/42 = 2.911428571…, κ = 3.05 + 0.05·33/42 = 3.089285714….
        check(
            "fe",
            650.0,
            2.88 + 0.04 * 33.0 / 42.0,
            3.05 + 0.05 * 33.0 / 42.0,
        );
        // Johnson & Christy 1972 (Phys. Rev. B 6, 4370), Cu: 0.5486 µm
        // 1.02 + 2.577i, 0.5821 µm 0.70 + 2.704i. At 550 nm t = 1.4/33.5:
        // n = 1.02 − 0.32·t = 1.006626866…, κ = 2.577 + 0.127·t = 2.582307462….
        let t = 1.4 / 33.5;
        check("cu", 550.0, 1.02 - 0.32 * t, 2.577 + 0.127 * t);
        // Tabulated points come back as printed: Querry 1985 (CRDC-CR-85034)
        // Fe at 0.650 µm 2.427 + 3.361i; McPeak et al. 2015 (ACS Photonics
        // 2, 326) Au at 0.55 µm 0.323930966 + 2.597158307i.
        check("fe-querry", 650.0, 2.427, 3.361);
        check("au-mcpeak", 550.0, 0.323930966, 2.597158307);
        // Halfway between Querry's 0.640 µm (2.408 + 3.336i) and 0.650 µm rows.
        check(
            "fe-querry",
            645.0,
            (2.408 + 2.427) / 2.0,
            (3.336 + 3.361) / 2.0,
        );
    }

    #[test]
    fn tabulated_points_are_returned_exactly_and_ends_are_inclusive() {
        let db = Database::embedded();
        let fe = db.get("fe").unwrap();
        for i in 0..fe.wavelengths_nm.len() {
            assert_eq!(fe.at(fe.wavelengths_nm[i]).unwrap(), (fe.n[i], fe.kappa[i]));
        }
        let [lo, hi] = fe.range_nm();
        assert!(matches!(
            fe.at(hi + 1e-9),
            Err(DataError::WavelengthOutOfRange { .. })
        ));
        assert!(fe.at(lo - 1e-9).is_err());
        let msg = fe.at(5000.0).unwrap_err().to_string();
        assert!(msg.contains("188") && msg.contains("1937"), "{msg}");
    }

    #[test]
    fn sampling_a_grid_equals_interpolating_each_wavelength() {
        // The walk of `sample` against the search of `at`, for grids in
        // ascending order (tabulated points and ends included), descending
        // and shuffled.
        let db = Database::embedded();
        for id in ["al", "ag-jiang", "fe"] {
            let t = db.get(id).unwrap();
            let [lo, hi] = t.range_nm();
            let mut grid: Vec<f64> = (0..=400)
                .map(|i| lo + (hi - lo) * i as f64 / 400.0)
                .collect();
            grid.extend_from_slice(&t.wavelengths_nm[..20]);
            grid.sort_by(f64::total_cmp);
            let mut descending = grid.clone();
            descending.reverse();
            let shuffled: Vec<f64> = (0..grid.len())
                .map(|i| grid[(i * 7919) % grid.len()])
                .collect();
            for g in [grid, descending, shuffled] {
                let s = t.sample(&g).unwrap();
                for (j, &l) in g.iter().enumerate() {
                    assert_eq!((s.n()[j], s.kappa()[j]), t.at(l).unwrap(), "{id} at {l}");
                }
            }
            assert!(t.sample(&[lo, hi + 1.0]).is_err());
        }
    }

    #[test]
    fn malformed_tables_name_file_and_line() {
        let err = parse_table("x.csv", "wavelength_nm,n,k\n400,1,2\n390,1,2\n").unwrap_err();
        assert_eq!(
            err.to_string(),
            "x.csv, line 3: wavelengths must be strictly ascending (390 nm follows 400 nm)"
        );
        let err = parse_table("x.csv", "wavelength_nm,n,k\n400,1,2\n500,-1,2\n").unwrap_err();
        assert!(err.to_string().starts_with("x.csv, line 3: n must be"));
        let err = parse_table("x.csv", "wavelength_nm,n,k\n400,1,2\n500,1,-0.1\n").unwrap_err();
        assert!(err.to_string().contains("k must be"));
        let err = parse_table("x.csv", "wavelength_nm,n,k\n400,1,abc\n").unwrap_err();
        assert!(err.to_string().contains("line 2") && err.to_string().contains("'abc'"));
        assert!(parse_table("x.csv", "lambda,n,k\n400,1,2\n500,1,2\n").is_err());
    }
}
