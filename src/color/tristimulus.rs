//! Tristimulus values from sampled radiance factors, as openapi/glint.yaml §"POST
//! /v1/color" defines them, reduced to per-sample weights.
//!
//! * `integrate`: β(λ) at the request's wavelengths is interpolated linearly
//!   onto the 1 nm grid over [start, stop] and XYZ = 100 Σ S x̄ β / Σ S ȳ.
//!   Because the interpolation is linear in β, the sum is Σ_j W_j β(λ_j) with
//!   weights W_j that depend only on the grid, the illuminant and the
//!   observer: they are built once per request and each geometry then costs
//!   three dot products.
//! * `astm-e308`: the ASTM E308 weighting factors for a 10 or 20 nm interval,
//!   derived as ASTM E2022 prescribes from the 1 nm tables (Lagrange
//!   interpolation: quadratic in the end intervals, cubic inside), with the
//!   E308 rule for a truncated range: the weights of unmeasured wavelengths
//!   are added to those of the first and last measured ones. The standard
//!   builds its Table 5 from 1 nm data over 360–830 nm, ours cover 380–780
//!   nm: the nodes next to each end (those touching the first or last
//!   interval) therefore differ from Table 5 (Z at 420 nm, D65 2° 20 nm:
//!   12.192 against 12.203), the others agree to its printed three decimals.
//!
//! References: ASTM E308-22, ASTM E2022-16; CIE 15:2018 §7.

use super::cie::{Observer, StandardIlluminant, TABLE_LEN, TABLE_RANGE_NM};

/// The illuminant of a colour request.
#[derive(Debug, Clone, PartialEq)]
pub enum Illuminant {
    /// A CIE standard illuminant (1 nm tables).
    Standard(StandardIlluminant),
    /// A measured SPD, interpolated linearly onto 1 nm.
    Custom {
        /// Ascending wavelengths, nm.
        wavelengths_nm: Vec<f64>,
        /// Relative power, ≥ 0.
        values: Vec<f64>,
    },
}

impl Illuminant {
    /// The API name (`custom` for a measured SPD).
    pub fn name(&self) -> &'static str {
        match self {
            Illuminant::Standard(s) => s.as_str(),
            Illuminant::Custom { .. } => "custom",
        }
    }

    /// Relative power at 380 + i nm, i < [`TABLE_LEN`]; `None` outside a
    /// custom SPD's range (never extrapolated).
    fn power(&self, i: usize) -> Option<f64> {
        match self {
            Illuminant::Standard(s) => Some(s.power(i)),
            Illuminant::Custom {
                wavelengths_nm: w,
                values: v,
            } => {
                let l = TABLE_RANGE_NM[0] + i as f64;
                if l < w[0] || l > *w.last().unwrap() {
                    return None;
                }
                let j = w.partition_point(|&x| x < l).max(1);
                let t = (l - w[j - 1]) / (w[j] - w[j - 1]);
                Some(v[j - 1] + t * (v[j] - v[j - 1]))
            }
        }
    }
}

/// How tristimulus values are computed.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Hash)]
pub enum Method {
    /// Linear interpolation onto 1 nm and summation.
    Integrate,
    /// ASTM E308 weighting factors (10 or 20 nm).
    AstmE308,
}

/// Why weights cannot be built for a request.
#[derive(Debug, Clone, PartialEq, thiserror::Error)]
#[non_exhaustive]
pub enum WeightsError {
    /// A wavelength outside the CIE tables.
    #[error("colour wavelengths must lie within 380–780 nm, where the CIE 1 nm tables are defined (got {0} nm)")]
    OutsideTables(f64),
    /// Fewer than two wavelengths or an empty range.
    #[error("colour needs at least two ascending wavelengths spanning a range")]
    TooFew,
    /// Wavelengths not ascending.
    #[error("colour wavelengths must be strictly ascending")]
    NotAscending,
    /// A custom SPD that does not cover the colour range.
    #[error("the illuminant SPD covers {0}–{1} nm but the colour range is {2}–{3} nm; it must cover the whole range")]
    IlluminantRange(f64, f64, f64, f64),
    /// E308 needs a regular 10 or 20 nm grid aligned with the tables.
    #[error("astm-e308 needs wavelengths on a regular 10 or 20 nm grid starting at a multiple of the interval (e.g. 380, 390, …, 780); got {0}")]
    E308Grid(String),
    /// An illuminant without power where ȳ is defined.
    #[error(
        "the illuminant has no power where the observer's ȳ is non-zero, so Y cannot be normalised"
    )]
    Dark,
}

/// Per-sample weights: XYZ = Σ_j `weights[j]` · β(λ_j), on the scale where
/// the perfect diffuser (β ≡ 1) has Y = 100.
#[derive(Debug, Clone, PartialEq)]
pub struct TristimulusWeights {
    /// The sample wavelengths, nm.
    pub wavelengths_nm: Vec<f64>,
    /// (W_x, W_y, W_z) per sample.
    pub weights: Vec<[f64; 3]>,
    /// XYZ of the perfect diffuser, Σ_j W_j.
    pub white: [f64; 3],
}

impl TristimulusWeights {
    /// XYZ of radiance factors `beta` sampled at `wavelengths_nm`.
    pub fn xyz(&self, beta: &[f64]) -> [f64; 3] {
        let mut xyz = [0.0; 3];
        for (w, b) in self.weights.iter().zip(beta) {
            for k in 0..3 {
                xyz[k] += w[k] * b;
            }
        }
        xyz
    }

    /// The samples whose weights matter: dropping the others changes each
    /// tristimulus value by at most `rel` of the white's (for a spectrally
    /// flat β; proportionally more where β varies). Smallest weights go first.
    pub fn needed(&self, rel: f64) -> Vec<bool> {
        let n = self.weights.len();
        let mut keep = vec![true; n];
        let total: [f64; 3] =
            [0, 1, 2].map(|k| self.weights.iter().map(|w| w[k].abs()).sum::<f64>());
        let share = |j: usize| {
            (0..3)
                .map(|k| self.weights[j][k].abs() / total[k].max(f64::MIN_POSITIVE))
                .fold(0.0, f64::max)
        };
        let mut order: Vec<usize> = (0..n).collect();
        order.sort_by(|&a, &b| share(a).total_cmp(&share(b)));
        let mut dropped = [0.0; 3];
        for j in order {
            let after: [f64; 3] = [0, 1, 2]
                .map(|k| dropped[k] + self.weights[j][k].abs() / total[k].max(f64::MIN_POSITIVE));
            if after.iter().any(|&d| d > rel) {
                break;
            }
            dropped = after;
            keep[j] = false;
        }
        keep
    }
}

fn check_samples(wavelengths_nm: &[f64]) -> Result<(), WeightsError> {
    if wavelengths_nm.len() < 2 {
        return Err(WeightsError::TooFew);
    }
    for w in wavelengths_nm.windows(2) {
        if w[1] <= w[0] {
            return Err(WeightsError::NotAscending);
        }
    }
    for &l in wavelengths_nm {
        if !(TABLE_RANGE_NM[0]..=TABLE_RANGE_NM[1]).contains(&l) {
            return Err(WeightsError::OutsideTables(l));
        }
    }
    Ok(())
}

/// S(λ) x̄, ȳ, z̄ at every 1 nm row, or an error if the illuminant does not
/// cover rows `first..=last`.
fn spectral_products(
    illuminant: &Illuminant,
    observer: Observer,
    first: usize,
    last: usize,
) -> Result<Vec<[f64; 3]>, WeightsError> {
    (0..TABLE_LEN)
        .map(|i| {
            let s = match illuminant.power(i) {
                Some(s) => s,
                None if i < first || i > last => 0.0,
                None => {
                    let Illuminant::Custom {
                        wavelengths_nm: w, ..
                    } = illuminant
                    else {
                        unreachable!("standard illuminants cover the tables")
                    };
                    return Err(WeightsError::IlluminantRange(
                        w[0],
                        *w.last().unwrap(),
                        TABLE_RANGE_NM[0] + first as f64,
                        TABLE_RANGE_NM[0] + last as f64,
                    ));
                }
            };
            let c = observer.cmf(i);
            Ok([s * c[0], s * c[1], s * c[2]])
        })
        .collect()
}

fn normalised(
    wavelengths_nm: &[f64],
    mut weights: Vec<[f64; 3]>,
) -> Result<TristimulusWeights, WeightsError> {
    let sum_y: f64 = weights.iter().map(|w| w[1]).sum();
    let k = 100.0 / sum_y;
    if !(sum_y.is_finite() && sum_y > 0.0 && k.is_finite()) {
        return Err(WeightsError::Dark);
    }
    weights.iter_mut().for_each(|w| *w = w.map(|v| v * k));
    let white = [0, 1, 2].map(|c| weights.iter().map(|w| w[c]).sum());
    Ok(TristimulusWeights {
        wavelengths_nm: wavelengths_nm.to_vec(),
        weights,
        white,
    })
}

/// Weights of the `integrate` method for samples at `wavelengths_nm`.
pub fn integrate_weights(
    wavelengths_nm: &[f64],
    illuminant: &Illuminant,
    observer: Observer,
) -> Result<TristimulusWeights, WeightsError> {
    check_samples(wavelengths_nm)?;
    let (start, stop) = (wavelengths_nm[0], *wavelengths_nm.last().unwrap());
    let first = (start - TABLE_RANGE_NM[0]).ceil() as usize;
    let last = (stop - TABLE_RANGE_NM[0]).floor() as usize;
    let products = spectral_products(illuminant, observer, first, last)?;
    let mut weights = vec![[0.0; 3]; wavelengths_nm.len()];
    for (i, p) in products.iter().enumerate().take(last + 1).skip(first) {
        let l = TABLE_RANGE_NM[0] + i as f64;
        let j = wavelengths_nm
            .partition_point(|&x| x < l)
            .clamp(1, wavelengths_nm.len() - 1);
        let t = (l - wavelengths_nm[j - 1]) / (wavelengths_nm[j] - wavelengths_nm[j - 1]);
        for k in 0..3 {
            weights[j - 1][k] += (1.0 - t) * p[k];
            weights[j][k] += t * p[k];
        }
    }
    normalised(wavelengths_nm, weights)
}

/// Lagrange coefficients L_i(r) of the nodes 0, 1, …, `nodes` − 1 at r.
fn lagrange(r: f64, nodes: usize) -> Vec<f64> {
    (0..nodes)
        .map(|i| {
            (0..nodes)
                .filter(|&m| m != i)
                .map(|m| (r - m as f64) / (i as f64 - m as f64))
                .product()
        })
        .collect()
}

/// ASTM E2022 weighting factors for the interval `step` (nm) over the whole
/// 380–780 nm table range, before normalisation.
fn e2022_full_range(products: &[[f64; 3]], step: usize) -> Vec<[f64; 3]> {
    let count = (TABLE_LEN - 1) / step + 1;
    let mut w: Vec<[f64; 3]> = (0..count).map(|i| products[i * step]).collect();
    let inner = step - 1;
    // Boundary intervals: quadratic through nodes 0, 1, 2 (and mirrored).
    let boundary: Vec<Vec<f64>> = (1..step)
        .map(|j| lagrange(j as f64 / step as f64, 3))
        .collect();
    // Interior intervals: cubic through nodes 0..3, points between 1 and 2.
    let interior: Vec<Vec<f64>> = (1..step)
        .map(|j| lagrange(1.0 + j as f64 / step as f64, 4))
        .collect();
    let last = count - 1;
    for j in 0..inner {
        let first_row = products[j + 1];
        let last_row = products[(last - 1) * step + 1 + j];
        for k in 0..3 {
            for c in 0..3 {
                w[k][c] += boundary[j][k] * first_row[c];
                // In the last interval the nodes run backwards from the end.
                w[last - k][c] += boundary[inner - 1 - j][k] * last_row[c];
            }
        }
    }
    for interval in 1..last - 1 {
        for (j, coeffs) in interior.iter().enumerate() {
            let row = products[interval * step + 1 + j];
            for (node, coeff) in coeffs.iter().enumerate() {
                for c in 0..3 {
                    w[interval - 1 + node][c] += coeff * row[c];
                }
            }
        }
    }
    w
}

/// Weights of the `astm-e308` method for samples at `wavelengths_nm`.
pub fn astm_e308_weights(
    wavelengths_nm: &[f64],
    illuminant: &Illuminant,
    observer: Observer,
) -> Result<TristimulusWeights, WeightsError> {
    check_samples(wavelengths_nm)?;
    let grid_error = || {
        WeightsError::E308Grid(format!(
            "{} samples from {} to {} nm",
            wavelengths_nm.len(),
            wavelengths_nm[0],
            wavelengths_nm.last().unwrap()
        ))
    };
    let step = wavelengths_nm[1] - wavelengths_nm[0];
    let step_nm = match step {
        10.0 => 10usize,
        20.0 => 20usize,
        _ => return Err(grid_error()),
    };
    let offset = wavelengths_nm[0] - TABLE_RANGE_NM[0];
    let regular = wavelengths_nm
        .iter()
        .enumerate()
        .all(|(i, &l)| l == wavelengths_nm[0] + step * i as f64);
    if !regular || offset.fract() != 0.0 || !(offset as usize).is_multiple_of(step_nm) {
        return Err(grid_error());
    }
    // E2022 weights over the whole table range need the illuminant there.
    let products = spectral_products(illuminant, observer, 0, TABLE_LEN - 1)?;
    let full = e2022_full_range(&products, step_nm);
    let first = offset as usize / step_nm;
    let last_index = first + wavelengths_nm.len() - 1;
    let mut weights = full[first..=last_index].to_vec();
    // Truncated range (E308 §7.3): unmeasured weights go to the end samples.
    for row in &full[..first] {
        for c in 0..3 {
            weights[0][c] += row[c];
        }
    }
    let n = weights.len();
    for row in &full[last_index + 1..] {
        for c in 0..3 {
            weights[n - 1][c] += row[c];
        }
    }
    normalised(wavelengths_nm, weights)
}

#[cfg(test)]
mod tests;
