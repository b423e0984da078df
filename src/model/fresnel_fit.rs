//! F(cos χ) at one wavelength as a Chebyshev series evaluated in f32, for
//! `precision: "fast"` (issue "Fast and accurate"; [`super::fast`]).
//!
//! For a fixed index N, F is a smooth function of c = cos χ on [0, 1]: its
//! singularities (the branch points c² = 1 − N² and the zeros of the
//! denominators) lie off the interval unless the interface is nearly
//! lossless, so its Chebyshev series converges geometrically. A fit is made
//! from the exact [`fresnel`] at Chebyshev nodes and **accepted only with a
//! bound**: [`FresnelFit::rel_error_bound`] adds
//!
//! * the truncation error, measured against the exact F at
//!   [`CHECK_POINTS`] + 1 points, times 1.5 (the error curve of a converged
//!   series is a smooth near-equioscillation, so its maximum between points
//!   exceeds the sampled one by far less);
//! * the f32 rounding of Clenshaw's recurrence, from the running-error bound
//!   of N. J. Higham, *Accuracy and Stability of Numerical Algorithms*
//!   (2002), §5.1 (each rounding of b_k reaches the sum through U_{k−1}(t),
//!   |U_{k−1}| ≤ k), and of the f32 coefficients;
//! * the sensitivity |c F′/F| times the relative error the caller's cos χ
//!   carries ([`COS_CHI_ULPS`]).
//!
//! Near-lossless interfaces (κ ≈ 0, where F has a square-root branch point
//! at the critical angle or vanishes at n = 1) fail the bound and are
//! evaluated exactly.

use super::fresnel::{fresnel, FresnelIndex};

/// Series degrees tried, in order; each is compiled as its own loop.
pub const DEGREES: [usize; 5] = [8, 12, 16, 24, 32];
/// Largest degree.
pub const MAX_DEGREE: usize = 32;
/// Uniform points in c at which the fit is checked (plus c = 1).
pub const CHECK_POINTS: usize = 512;
// The rounding term is taken at every 4th check point, the last included.
const _: () = assert!(CHECK_POINTS.is_multiple_of(4));
/// Relative error (in units of f32 rounding, 2⁻²⁴) that the fast lobe's
/// cos χ may carry: |h|² from rounded (bare) or refracted (varnished)
/// components, its square root and a halving; 3 bare, 7 varnished.
pub const COS_CHI_ULPS: f64 = 8.0;
/// A fit is used only if its bound is at most this.
pub const MAX_REL_ERROR: f64 = 6e-6;
/// The bound a fit aims at: the lowest degree reaching it is taken (a tight
/// ε_F leaves more of the lanes' budget to the lobe, so fewer lanes fall back
/// to exact); failing that, the lowest within [`MAX_REL_ERROR`].
pub const TARGET_REL_ERROR: f64 = 1.5e-6;

/// f32 unit roundoff, 2⁻²⁴.
pub const F32_UNIT: f64 = 1.0 / 16_777_216.0;

/// F at one wavelength as a0 + Σ a_k T_k(2c − 1), k = 1..degree.
#[derive(Debug, Clone, PartialEq)]
pub struct FresnelFit {
    /// a_0 (already halved), a_1, …, a_degree, then zeros.
    coefficients: [f32; MAX_DEGREE + 1],
    degree: usize,
    /// Bound on |F_fit(c) − F(c)|/F(c) over c ∈ [0, 1], cos χ error included.
    pub rel_error_bound: f64,
}

impl FresnelFit {
    /// The lowest-degree fit of F for `index` whose bound is at most
    /// [`MAX_REL_ERROR`], or `None` if even [`MAX_DEGREE`] does not reach it.
    pub fn new(index: FresnelIndex) -> Option<Self> {
        let checks = checks(index)?;
        // The degree-32 interpolant once; lower degrees are its truncations,
        // starting from the lowest whose dropped tail is a small part of the
        // budget, each accepted only if its full bound holds.
        let full = chebyshev_interpolant(index);
        let f_min = checks.iter().map(|c| c.1).fold(f64::INFINITY, f64::min);
        let tail = |degree: usize| full[degree + 1..].iter().map(|a| a.abs()).sum::<f64>();
        let first = DEGREES
            .iter()
            .position(|&d| tail(d) <= 0.25 * MAX_REL_ERROR * f_min)
            .unwrap_or(DEGREES.len() - 1);
        let mut within_max = None;
        for &degree in &DEGREES[first..] {
            let fit = Self::truncated(&full, degree, &checks);
            if fit.rel_error_bound <= TARGET_REL_ERROR {
                return Some(fit);
            }
            if within_max.is_none() && fit.rel_error_bound <= MAX_REL_ERROR {
                within_max = Some(fit);
            }
        }
        within_max
    }

    /// The fit of exactly `degree` (one of [`DEGREES`]) whatever its bound —
    /// for studying the degree's trade-off; `None` where F vanishes.
    pub fn with_degree(index: FresnelIndex, degree: usize) -> Option<Self> {
        assert!(
            DEGREES.contains(&degree),
            "degree {degree} is not one of {DEGREES:?}"
        );
        let checks = checks(index)?;
        Some(Self::truncated(
            &chebyshev_interpolant(index),
            degree,
            &checks,
        ))
    }

    /// The series `full` truncated after `degree`, and its bound.
    fn truncated(full: &[f64; MAX_DEGREE + 1], degree: usize, checks: &[(f64, f64, f64)]) -> Self {
        let nodes = degree + 1;
        let mut a = [0.0f64; MAX_DEGREE + 1];
        a[..nodes].copy_from_slice(&full[..nodes]);
        let mut coefficients = [0.0f32; MAX_DEGREE + 1];
        for (c32, c64) in coefficients.iter_mut().zip(a) {
            *c32 = c64 as f32;
        }
        let coefficient_rounding: f64 = a.iter().map(|x| x.abs()).sum::<f64>() * F32_UNIT;
        let mut truncation = 0.0f64;
        let mut rounding = 0.0f64;
        let mut sensitivity = 0.0f64;
        let series = clenshaw_at_checks(&a[..nodes]);
        for (j, (&(c, f, c_slope), s)) in checks.iter().zip(series).enumerate() {
            let t = 2.0 * c - 1.0;
            truncation = truncation.max((s - f).abs() / f);
            // The running bound is a smooth function of t (a weighted sum of
            // |b_k(t)|, polynomials): every 4th point (the last one, t = 1,
            // among them), with a margin of 1.25.
            if j % 4 == 0 {
                let running = 1.25 * clenshaw_rounding_bound(&a[..nodes], t);
                rounding = rounding.max((running + coefficient_rounding) / f);
            }
            // The caller's c has relative error COS_CHI_ULPS·u; t = 2c − 1
            // adds one rounding of |t|.
            let dc = COS_CHI_ULPS * F32_UNIT * c + 0.5 * F32_UNIT * t.abs();
            sensitivity = sensitivity.max(c_slope / c.max(f64::MIN_POSITIVE) * dc / f);
        }
        FresnelFit {
            coefficients,
            degree,
            rel_error_bound: 1.5 * truncation + rounding + sensitivity,
        }
    }

    /// The series degree.
    pub fn degree(&self) -> usize {
        self.degree
    }

    /// The coefficients, zero past [`Self::degree`].
    pub fn coefficients(&self) -> &[f32; MAX_DEGREE + 1] {
        &self.coefficients
    }

    /// F_fit(c) in f32 (the lane loops inline [`clenshaw`] instead).
    pub fn eval(&self, cos_chi: f32) -> f32 {
        match self.degree {
            8 => clenshaw::<8>(&self.coefficients, cos_chi),
            12 => clenshaw::<12>(&self.coefficients, cos_chi),
            16 => clenshaw::<16>(&self.coefficients, cos_chi),
            24 => clenshaw::<24>(&self.coefficients, cos_chi),
            _ => clenshaw::<32>(&self.coefficients, cos_chi),
        }
    }
}

/// The check points (c, F(c), |c F′(c)|) of a fit, or `None` when F comes
/// within 1e-6 of zero (a near-lossless interface, where a relative bound
/// means nothing).
fn checks(index: FresnelIndex) -> Option<Vec<(f64, f64, f64)>> {
    let f: Vec<f64> = (0..=CHECK_POINTS)
        .map(|j| fresnel(j as f64 / CHECK_POINTS as f64, index))
        .collect();
    // |c F′(c)| by differences of neighbouring check points (one-sided at
    // the ends), with a margin of 1.25 for their O(h²) error.
    let checks: Vec<(f64, f64, f64)> = (0..=CHECK_POINTS)
        .map(|j| {
            let (lo, hi) = (j.saturating_sub(1), (j + 1).min(CHECK_POINTS));
            let slope = (f[hi] - f[lo]) * CHECK_POINTS as f64 / (hi - lo) as f64;
            let c = j as f64 / CHECK_POINTS as f64;
            (c, f[j], 1.25 * (c * slope).abs())
        })
        .collect();
    checks.iter().all(|&(_, f, _)| f > 1e-6).then_some(checks)
}

/// The coefficients a_0/2, a_1, …, a_32 of the degree-32 polynomial that
/// interpolates F at the 33 Chebyshev nodes of [0, 1] (a discrete cosine
/// transform, with T_k(t_j) by the three-term recurrence).
fn chebyshev_interpolant(index: FresnelIndex) -> [f64; MAX_DEGREE + 1] {
    use std::f64::consts::PI;
    let nodes = MAX_DEGREE + 1;
    let mut a = [0.0f64; MAX_DEGREE + 1];
    for j in 0..nodes {
        let t = (PI * (j as f64 + 0.5) / nodes as f64).cos();
        let v = fresnel(0.5 * (t + 1.0), index);
        let (mut t_prev, mut t_k) = (1.0, t);
        a[0] += v;
        for a_k in a.iter_mut().skip(1) {
            *a_k += v * t_k;
            (t_prev, t_k) = (t_k, 2.0 * t * t_k - t_prev);
        }
    }
    for a_k in a.iter_mut() {
        *a_k *= 2.0 / nodes as f64;
    }
    a[0] *= 0.5;
    a
}

/// Σ a_k T_k(t) by Clenshaw in f64 at the check points t = 2j/CHECK_POINTS − 1,
/// all points at once (the loop over points vectorises).
fn clenshaw_at_checks(a: &[f64]) -> Vec<f64> {
    let ts: Vec<f64> = (0..=CHECK_POINTS)
        .map(|j| 2.0 * (j as f64 / CHECK_POINTS as f64) - 1.0)
        .collect();
    let (mut b1, mut b2) = (vec![0.0f64; ts.len()], vec![0.0f64; ts.len()]);
    for &a_k in a[1..].iter().rev() {
        for ((b1, b2), &t) in b1.iter_mut().zip(b2.iter_mut()).zip(&ts) {
            (*b1, *b2) = (a_k + 2.0 * t * *b1 - *b2, *b1);
        }
    }
    ts.iter()
        .zip(b1.iter().zip(&b2))
        .map(|(&t, (&b1, &b2))| a[0] + t * b1 - b2)
        .collect()
}

/// The bound on the f32 rounding of [`clenshaw`]'s recurrence for
/// Σ a_k T_k(t): Σ_k k · u(|a_k − b_{k+2}| + |b_k|) for the two roundings of
/// each step (the subtraction, then the FMA), plus those of the final step
/// (the b_k from an f64 run).
fn clenshaw_rounding_bound(a: &[f64], t: f64) -> f64 {
    let (mut b1, mut b2) = (0.0f64, 0.0f64);
    let mut bound = 0.0;
    for k in (1..a.len()).rev() {
        let partial = a[k] - b2;
        let b = partial + 2.0 * t * b1;
        bound += k as f64 * F32_UNIT * (partial.abs() + b.abs());
        (b1, b2) = (b, b1);
    }
    let partial = a[0] - b2;
    bound + F32_UNIT * (partial.abs() + (partial + t * b1).abs())
}

/// a0 + Σ_{k=1..D} a_k T_k(2c − 1) in f32 by Clenshaw's recurrence; D is a
/// compile-time constant so that lane loops unroll it.
#[inline(always)]
pub fn clenshaw<const D: usize>(a: &[f32; MAX_DEGREE + 1], cos_chi: f32) -> f32 {
    let t = 2.0 * cos_chi - 1.0;
    let two_t = 2.0 * t;
    let (mut b1, mut b2) = (0.0f32, 0.0f32);
    let mut k = D;
    while k >= 1 {
        // a_k − b_{k+2} does not wait for b_{k+1}: the chain through the
        // recurrence is one FMA a step, not an FMA and a subtraction.
        let b = two_t.mul_add(b1, a[k] - b2);
        (b1, b2) = (b, b1);
        k -= 1;
    }
    t.mul_add(b1, a[0] - b2)
}

#[cfg(test)]
mod tests {
    use super::*;

    /// Indices across the embedded metals' range, bare and under varnish.
    fn metal_indices() -> Vec<(f64, f64, f64)> {
        let mut out = Vec::new();
        for (n, k) in [
            (0.2, 3.0),
            (0.05, 2.0),
            (0.49, 4.86),
            (1.5, 1.9),
            (2.29, 3.37),
            (3.0, 4.0),
            (1.2, 7.0),
            (0.1, 10.0),
        ] {
            for n_v in [1.0, 1.5, 2.0] {
                out.push((n, k, n_v));
            }
        }
        out
    }

    #[test]
    fn fits_of_metals_meet_their_bound_on_a_dense_grid() {
        for (n, k, n_v) in metal_indices() {
            let index = FresnelIndex::relative(n, k, n_v);
            let fit = FresnelFit::new(index)
                .unwrap_or_else(|| panic!("no fit for n = {n}, κ = {k}, n_v = {n_v}"));
            assert!(fit.rel_error_bound <= MAX_REL_ERROR);
            // 20 001 points, none of them check points, evaluated in f32 from
            // an f32 cos χ: the error the lanes see, cos χ rounding included.
            for j in 0..20_000 {
                let c = (j as f64 + 0.37) / 20_000.0;
                let exact = fresnel(c, index);
                let got = fit.eval(c as f32) as f64;
                assert!(
                    (got - exact).abs() <= fit.rel_error_bound * exact,
                    "n = {n}, κ = {k}, n_v = {n_v}, degree {}: c = {c}: {got} vs {exact} (bound {:e})",
                    fit.degree,
                    fit.rel_error_bound
                );
            }
        }
    }

    #[test]
    fn near_lossless_interfaces_are_refused() {
        // n = 1, κ = 0 reflects nothing; glass from inside has total
        // internal reflection with a branch point at its critical angle.
        assert!(FresnelFit::new(FresnelIndex::new(1.0, 0.0)).is_none());
        assert!(FresnelFit::new(FresnelIndex::new(0.66, 0.0)).is_none());
    }

    #[test]
    fn clenshaw_sums_the_chebyshev_series() {
        // 0.25 + 0.5 T1 + 0.125 T2 with T1 = t, T2 = 2t² − 1 at c = 0.8, t = 0.6.
        let mut a = [0.0f32; MAX_DEGREE + 1];
        a[..3].copy_from_slice(&[0.25, 0.5, 0.125]);
        let t = 0.6f64;
        let want = 0.25 + 0.5 * t + 0.125 * (2.0 * t * t - 1.0);
        assert!((clenshaw::<8>(&a, 0.8) as f64 - want).abs() < 1e-7);
    }

    /// Each check point carries 1.25 |c F′(c)|: the differences of its
    /// neighbours against a central difference 1e-6 wide, for gold's index
    /// at 550 nm (0.43 + 2.45i), to the O(h²) of the check grid.
    #[test]
    fn check_points_carry_the_slope_of_f() {
        let index = FresnelIndex::new(0.43, 2.45);
        let checks = checks(index).unwrap();
        assert_eq!(checks.len(), CHECK_POINTS + 1);
        for j in [1, 100, 256, 400, CHECK_POINTS - 1] {
            let (c, f, slope) = checks[j];
            assert_eq!(c, j as f64 / CHECK_POINTS as f64);
            assert_eq!(f, fresnel(c, index));
            let h = 1e-6;
            let derivative = (fresnel(c + h, index) - fresnel(c - h, index)) / (2.0 * h);
            let want = 1.25 * (c * derivative).abs();
            assert!(
                (slope - want).abs() <= 1e-3 * want,
                "j = {j}: {slope:e} vs {want:e}"
            );
        }
    }

    /// A fit's bound where the series is exact and F has no slope is the
    /// rounding term alone: 1.25 × the recurrence's bound plus the
    /// coefficients' rounding, over F, at every 4th check point (the last
    /// among them). For 0.5 + 0.4 T2, F = 0.1 + 0.8t², by hand (as in the
    /// test below): k = 2 gives 2u(0.4 + 0.4), k = 1 gives u(0 + 0.8|t|), the
    /// final step u(0.1 + F); the coefficients round by u(0.5 + 0.4). F is
    /// smallest in the middle, so the largest ratio is near t = 0, away from
    /// the ends. With check points that carry a slope |c F′| = g·c the
    /// sensitivity term adds, at every point, g · (8u·c + u|t|/2) / F: c's
    /// error of COS_CHI_ULPS = 8 ulps and t = 2c − 1's rounding.
    #[test]
    fn the_rounding_and_sensitivity_terms_are_taken_over_f() {
        let mut full = [0.0f64; MAX_DEGREE + 1];
        full[0] = 0.5;
        full[2] = 0.4;
        let t_of = |j: usize| 2.0 * (j as f64 / CHECK_POINTS as f64) - 1.0;
        let f_of = |t: f64| 0.1 + 0.8 * t * t;
        let u = F32_UNIT;
        let rounding = (0..=CHECK_POINTS)
            .filter(|j| j % 4 == 0)
            .map(|j| {
                let t = t_of(j);
                let running = 1.6 * u + 0.8 * t.abs() * u + (0.1 + f_of(t)) * u;
                (1.25 * running + 0.9 * u) / f_of(t)
            })
            .fold(0.0, f64::max);
        // Near the middle, not at the ends.
        assert!(rounding > 30.0 * u);
        for g in [0.0, 0.8] {
            let checks: Vec<(f64, f64, f64)> = (0..=CHECK_POINTS)
                .map(|j| {
                    let c = j as f64 / CHECK_POINTS as f64;
                    (c, f_of(t_of(j)), g * c)
                })
                .collect();
            let sensitivity = (0..=CHECK_POINTS)
                .map(|j| {
                    let (c, t) = (j as f64 / CHECK_POINTS as f64, t_of(j));
                    g * (8.0 * u * c + 0.5 * u * t.abs()) / f_of(t)
                })
                .fold(0.0, f64::max);
            let want = rounding + sensitivity;
            let fit = FresnelFit::truncated(&full, 2, &checks);
            assert!(
                (fit.rel_error_bound - want).abs() <= 1e-8 * want,
                "g = {g}: {:e} vs {want:e}",
                fit.rel_error_bound
            );
            assert!(g == 0.0 || sensitivity > 10.0 * u);
        }
    }

    /// The degree-32 interpolant takes F's values at the 33 Chebyshev nodes
    /// t_j = cos(π(j + ½)/33) of [−1, 1] (c = (t + 1)/2), summed here as
    /// a₀ + Σ a_k cos(k·θ_j) with θ_j = π(j + ½)/33 (T_k(cos θ) = cos kθ):
    /// for gold, and for an index of 0.6 whose total internal reflection
    /// puts a kink in F at cos χ = 0.8, so that its series does not
    /// converge and another degree-32 interpolant would miss these nodes.
    #[test]
    fn the_interpolant_takes_f_at_the_33_chebyshev_nodes() {
        use std::f64::consts::PI;
        for index in [FresnelIndex::new(0.47, 2.4), FresnelIndex::new(0.6, 0.0)] {
            let a = chebyshev_interpolant(index);
            for j in 0..33 {
                let theta = PI * (j as f64 + 0.5) / 33.0;
                let sum: f64 = a[0]
                    + (1..=MAX_DEGREE)
                        .map(|k| a[k] * (k as f64 * theta).cos())
                        .sum::<f64>();
                let f = fresnel(0.5 * (theta.cos() + 1.0), index);
                assert!((sum - f).abs() <= 1e-14, "{index:?} node {j}: {sum} vs {f}");
            }
        }
    }

    /// A series cut short: 0.5 + 0.4 T₂ + 0.01 T₄ truncated after T₂ errs
    /// by 0.01 |T₄(t)| against F = 0.1 + 0.8t² + 0.01 T₄(t), T₄ = 8t⁴ − 8t² + 1;
    /// the bound is 1.5 times the largest relative truncation plus the
    /// rounding term of the kept series (as in the test above, over this F).
    #[test]
    fn the_truncation_term_is_the_largest_relative_error_of_the_cut_series() {
        let mut full = [0.0f64; MAX_DEGREE + 1];
        (full[0], full[2], full[4]) = (0.5, 0.4, 0.01);
        let t_of = |j: usize| 2.0 * (j as f64 / CHECK_POINTS as f64) - 1.0;
        let t4 = |t: f64| 8.0 * t.powi(4) - 8.0 * t * t + 1.0;
        let f_of = |t: f64| 0.1 + 0.8 * t * t + 0.01 * t4(t);
        let checks: Vec<(f64, f64, f64)> = (0..=CHECK_POINTS)
            .map(|j| (j as f64 / CHECK_POINTS as f64, f_of(t_of(j)), 0.0))
            .collect();
        let u = F32_UNIT;
        let truncation = (0..=CHECK_POINTS)
            .map(|j| 0.01 * t4(t_of(j)).abs() / f_of(t_of(j)))
            .fold(0.0, f64::max);
        let rounding = (0..=CHECK_POINTS)
            .filter(|j| j % 4 == 0)
            .map(|j| {
                let t = t_of(j);
                let kept = 0.1 + 0.8 * t * t;
                let running = 1.6 * u + 0.8 * t.abs() * u + (0.1 + kept) * u;
                (1.25 * running + 0.9 * u) / f_of(t)
            })
            .fold(0.0, f64::max);
        let want = 1.5 * truncation + rounding;
        let fit = FresnelFit::truncated(&full, 2, &checks);
        assert!(
            (fit.rel_error_bound - want).abs() <= 1e-6 * want,
            "{:e} vs {want:e}",
            fit.rel_error_bound
        );
        assert!(truncation > 1e3 * rounding);
    }

    /// The recurrence's rounding bound worked by hand for 0.25 + 0.5 T1 at
    /// t = 0.5, u = 2⁻²⁴: the step k = 1 has a₁ − b₃ = 0.5 and b₁ = 0.5,
    /// 1 · u(0.5 + 0.5) = u; the final step a₀ − b₂ = 0.25 and the value
    /// 0.25 + t b₁ = 0.5, u(0.25 + 0.5) = 0.75u. A constant series has only the
    /// final step, u(|a₀| + |a₀|).
    #[test]
    fn the_recurrence_rounding_bound_counts_each_step() {
        let u = F32_UNIT;
        assert_eq!(clenshaw_rounding_bound(&[0.25, 0.5], 0.5), 1.75 * u);
        assert_eq!(clenshaw_rounding_bound(&[-0.5], 0.3), u);
        // k weighs each step: 0.5 T2 alone at t = 0 has b₂ = 0.5, b₁ = 0:
        // 2u(0.5 + 0.5) at k = 2, nothing at k = 1 (a₁ − b₃ = 0, b₁ = 0 − 0),
        // and the final step a₀ − b₂ = −0.5, value −0.5: u(0.5 + 0.5).
        assert_eq!(clenshaw_rounding_bound(&[0.0, 0.0, 0.5], 0.0), 3.0 * u);
    }
}
