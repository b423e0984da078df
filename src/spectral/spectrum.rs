//! Spectra given in a request — an absorbing layer's optical depth, an ink's
//! albedo — and the one piecewise-linear interpolation every table of Glint
//! is sampled with (the metal tables too): linear in wavelength between
//! tabulated points, never extrapolated.

/// A wavelength outside a table: `lambda_nm` is not in [`min_nm`, `max_nm`].
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct OutsideTable {
    /// The wavelength asked for.
    pub lambda_nm: f64,
    /// First tabulated wavelength.
    pub min_nm: f64,
    /// Last tabulated wavelength.
    pub max_nm: f64,
}

/// Walks the table wavelengths `table_nm` (strictly ascending, at least two)
/// along `wavelengths_nm`, calling `at(j, i, t)` for each wavelength j: it
/// lies on the segment [i − 1, i] at the fraction t ∈ [0, 1], so that a
/// column v interpolates to v\[i − 1\] + t (v\[i\] − v\[i − 1\]). Ascending
/// wavelengths walk the table once; others search it. Stops at the first
/// wavelength outside the table.
pub fn walk_segments(
    table_nm: &[f64],
    wavelengths_nm: &[f64],
    mut at: impl FnMut(usize, usize, f64),
) -> Result<(), OutsideTable> {
    let w = table_nm;
    let (min_nm, max_nm) = (w[0], w[w.len() - 1]);
    // Invariant before each step: i ≥ 1 and, unless restarting, w[i − 1] < λ.
    let mut i = 1;
    for (j, &l) in wavelengths_nm.iter().enumerate() {
        if !(l >= min_nm && l <= max_nm) {
            return Err(OutsideTable {
                lambda_nm: l,
                min_nm,
                max_nm,
            });
        }
        if w[i - 1] >= l {
            // Not ascending (or at the first point): search.
            i = w.partition_point(|&x| x < l).max(1);
        }
        while w[i] < l {
            i += 1;
        }
        at(j, i, (l - w[i - 1]) / (w[i] - w[i - 1]));
    }
    Ok(())
}

/// A spectrum of a request: one value at every wavelength, or a table.
#[derive(Debug, Clone, PartialEq)]
pub enum Spectrum {
    /// The same value everywhere.
    Constant(f64),
    /// Values at strictly ascending wavelengths (at least two), interpolated
    /// linearly and never extrapolated.
    Table {
        /// Wavelengths, nm.
        wavelengths_nm: Vec<f64>,
        /// A value at each.
        values: Vec<f64>,
    },
}

impl Spectrum {
    /// The spectrum at each of `wavelengths_nm`.
    pub fn sample(&self, wavelengths_nm: &[f64]) -> Result<Vec<f64>, OutsideTable> {
        match self {
            Spectrum::Constant(v) => Ok(vec![*v; wavelengths_nm.len()]),
            Spectrum::Table {
                wavelengths_nm: w,
                values: v,
            } => {
                let mut out = vec![0.0; wavelengths_nm.len()];
                walk_segments(w, wavelengths_nm, |j, i, t| {
                    out[j] = v[i - 1] + t * (v[i] - v[i - 1]);
                })?;
                Ok(out)
            }
        }
    }

    /// Every value given (the constant, or the table's values).
    pub fn values(&self) -> &[f64] {
        match self {
            Spectrum::Constant(v) => std::slice::from_ref(v),
            Spectrum::Table { values, .. } => values,
        }
    }

    /// The same spectrum with every value mapped by `f` (a table keeps its
    /// wavelengths): e.g. a transmittance made an optical depth. Mapping
    /// the points and then interpolating is what the request means: its
    /// points are the data.
    pub fn map(&self, f: impl Fn(f64) -> f64) -> Spectrum {
        match self {
            Spectrum::Constant(v) => Spectrum::Constant(f(*v)),
            Spectrum::Table {
                wavelengths_nm,
                values,
            } => Spectrum::Table {
                wavelengths_nm: wavelengths_nm.clone(),
                values: values.iter().map(|&v| f(v)).collect(),
            },
        }
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    fn table() -> Spectrum {
        Spectrum::Table {
            wavelengths_nm: vec![400.0, 500.0, 700.0],
            values: vec![1.0, 0.5, 0.0],
        }
    }

    #[test]
    fn a_table_is_linear_between_its_points_and_exact_at_them() {
        // 450 nm: halfway from 1 to 0.5; 600 nm: halfway from 0.5 to 0.
        let got = table()
            .sample(&[400.0, 450.0, 500.0, 600.0, 700.0])
            .unwrap();
        assert_eq!(got, [1.0, 0.75, 0.5, 0.25, 0.0]);
        // In any order.
        assert_eq!(table().sample(&[600.0, 450.0]).unwrap(), [0.25, 0.75]);
        assert_eq!(
            Spectrum::Constant(0.3).sample(&[1.0, 2.0]).unwrap(),
            [0.3, 0.3]
        );
    }

    #[test]
    fn a_table_is_never_extrapolated() {
        for l in [399.999, 700.001, f64::NAN] {
            let e = table().sample(&[500.0, l]).unwrap_err();
            assert!(e.lambda_nm.is_nan() || e.lambda_nm == l);
            assert_eq!((e.min_nm, e.max_nm), (400.0, 700.0));
        }
    }

    #[test]
    fn mapping_keeps_the_wavelengths() {
        let doubled = table().map(|v| 2.0 * v);
        assert_eq!(doubled.sample(&[450.0]).unwrap(), [1.5]);
        assert_eq!(doubled.values(), [2.0, 1.0, 0.0]);
    }
}
