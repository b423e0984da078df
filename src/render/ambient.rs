//! A render's uniform sky: the XYZ it reflects towards each view direction,
//! tabulated once per render and interpolated per sample.
//!
//! A sky of radiance L_a is reflected towards E as L_a ρ(E; λ)
//! ([`crate::model::light::ambient`]), which in the render's scale (a white
//! Lambertian surface facing irradiance 1 has Y = 100, so a sky of
//! radiance 1/π, irradiance 1, gives it Y = 100) is
//! XYZ(E) = π L_a Σ_λ w_λ ρ(E; λ).
//!
//! ρ depends on the view's angle θ from the normal and, for brushed
//! roughness, on the strokes' azimuth Δ relative to the view's azimuth,
//! through cos 2Δ only (the strokes are an axis: ρ is even in Δ and of
//! period 180°). The table holds XYZ at
//! * Δ: the Chebyshev–Lobatto points of cos 2Δ ∈ [−1, 1], K + 1 of them (one
//!   for isotropic roughness), K doubled from 2 until the interpolant of
//!   degree K meets the values at the new points at three probe views;
//! * θ: pieces of [0°, 90°], each holding the values at five equally spaced
//!   nodes (a quartic through them), halved until the quartic of a piece
//!   predicts the values midway between its nodes, which become the nodes of
//!   its halves.
//!
//! Each integral is converged to an eighth of the request's tolerance, and
//! both tests hold the interpolation to half of it, relative to the table's
//! largest value (the integrals' own errors must stay below what the tests
//! look for, or they would refine on noise); the plan says how many
//! integrals that took.

use std::f64::consts::PI;
use std::sync::atomic::{AtomicBool, Ordering};
use std::sync::Arc;

use rayon::prelude::*;

use super::Cancelled;
use crate::color::tristimulus::TristimulusWeights;
use crate::model::light::ambient::Hemisphere;
use crate::model::{QuadratureLimits, Roughness, SpectralTerms, Surface};

/// A uniform sky over the scene.
#[derive(Debug, Clone)]
pub struct Ambient {
    /// Its radiance, in the lights' irradiance units per steradian.
    pub radiance: f64,
    /// Its illuminant's tristimulus weights on the render's wavelengths
    /// (white Y = 100).
    pub weights: Arc<TristimulusWeights>,
}

/// What the sky's table took, for the render's plan.
#[derive(Debug, Clone, Default, serde::Serialize, PartialEq)]
pub struct AmbientPlan {
    /// The sky's radiance.
    pub radiance: f64,
    /// Views tabulated from the normal to the horizon.
    pub view_nodes: usize,
    /// Stroke azimuths tabulated per view (1 for isotropic roughness).
    pub stroke_nodes: usize,
    /// Hemisphere integrals computed (the table's and the probes').
    pub integrals: usize,
    /// BRDF evaluations they took.
    pub evaluations: usize,
    /// Whether every integral met the tolerance and every piece its test.
    pub converged: bool,
    /// Tables: 1, or with an artwork one per overprint of its mapped inks.
    pub tables: usize,
    /// The tolerance the table meets, relative to its largest value (the
    /// request's: an eighth of it for each integral, half for the
    /// interpolation).
    pub tolerance: f64,
}

/// What one evaluation of a sky's integrand costs in the work limit's units
/// (one wavelength of one evaluation on the slowest path) when it takes F's
/// moments: the light's direction, the lobe and 33 Chebyshev terms, about
/// 0.35–0.45 µs a thread (an isotropic gold table of 590,000 evaluations took
/// 0.13 s on two threads, a brushed one of 13.3 M 2.2 s; release build, the
/// 2.00 GHz Xeon of BENCHMARKS.md §"A render's sky").
pub const MOMENTS_WORK: f64 = 5.0;

/// The tolerance each of a table's integrals is taken to, for `tolerance`
/// of the table.
pub fn integral_tolerance(tolerance: f64) -> f64 {
    tolerance / 8.0
}

/// The BRDF evaluations a sky's table over `roughness` typically takes (for
/// the work limit, times [`MOMENTS_WORK`] or the wavelengths): about 65 views, times K + 1 stroke
/// azimuths for brushed metal (K about 2 m_max/m_min rounded up to a power
/// of two, from 4 to 32) plus the probes' 3 (2K + 1); each integral some
/// 12,000 evaluations for isotropic roughness and 3,000 per azimuth panel
/// (m_max/m_min of them, at least 8) for brushed. Measured: gold under
/// m = 0.1, 49 integrals of 12,000 evaluations; m∥, m⊥ = 0.08, 0.2: K = 8,
/// 564 of 24,000; 0.04, 0.25: K = 16, 1,340 of 36,000; 0.02, 0.3: K = 32,
/// 2,772 of 50,000. Smoother lobes take more: both counts grow by
/// `smooth_lobe_growth` of m (of m_max for brushed metal, whose ratio
/// already counts the narrow axis).
pub fn typical_evaluations(roughness: &Roughness) -> f64 {
    const VIEWS: f64 = 65.0;
    if roughness.is_isotropic() {
        return VIEWS * 12_000.0 * smooth_lobe_growth(roughness.m_min());
    }
    let growth = smooth_lobe_growth(roughness.m_par().max(roughness.m_perp()));
    let ratio = roughness.m_par().max(roughness.m_perp()) / roughness.m_min();
    let k = (2.0 * ratio)
        .max(4.0)
        .log2()
        .ceil()
        .exp2()
        .min(MAX_STROKE_INTERVALS as f64);
    let integrals = VIEWS * (k + 1.0) + 3.0 * (2.0 * k + 1.0);
    integrals * 3_000.0 * ratio.ceil().max(8.0) * growth
}

/// How many times a rough lobe's evaluations (m ≥ 0.1) a table takes over
/// a smoother isotropic lobe of `m`: more views (pieces halved down to
/// [`MIN_PIECE_DEG`] near grazing) and more points an integral. Measured
/// (`benches/sky_table.sh URL smooth`: gold, tolerance 1e-4, against
/// 65 × 12,000): 0.03, 1.45; 0.01, 2.77;
/// 0.003, 14.6; 0.001, 17.3; 3·10⁻⁴, 24.5; 10⁻⁴, 28.9; 10⁻⁶, 29.1 (from
/// 0.003 down the views reach their floor, which caps the count);
/// interpolated in log m, 1 from m = 0.1 up and 29.1 below 10⁻⁶.
fn smooth_lobe_growth(m: f64) -> f64 {
    const MEASURED: [(f64, f64); 8] = [
        (0.1, 1.0),
        (0.03, 1.45),
        (0.01, 2.77),
        (0.003, 14.6),
        (0.001, 17.3),
        (3e-4, 24.5),
        (1e-4, 28.9),
        (1e-6, 29.1),
    ];
    let x = m.ln();
    match MEASURED.iter().position(|&(mi, _)| m >= mi) {
        Some(0) => MEASURED[0].1,
        Some(i) => {
            let ((m0, g0), (m1, g1)) = (MEASURED[i - 1], MEASURED[i]);
            let f = (x - m0.ln()) / (m1.ln() - m0.ln());
            g0 + f * (g1 - g0)
        }
        None => MEASURED[MEASURED.len() - 1].1,
    }
}

/// Most stroke-azimuth intervals K.
const MAX_STROKE_INTERVALS: usize = 32;
/// Narrowest piece of the view angle, degrees.
const MIN_PIECE_DEG: f64 = 1.0 / 64.0;
/// Views at which the stroke azimuths' resolution is chosen.
const PROBE_VIEWS_DEG: [f64; 3] = [30.0, 60.0, 80.0];

/// The table: XYZ at `theta.len()` views × `strokes` stroke azimuths,
/// view-major.
#[derive(Debug, Clone)]
pub struct AmbientTable {
    /// View nodes, ascending; piece i is nodes 4i to 4i + 4.
    theta: Vec<f64>,
    /// The stroke azimuths' Chebyshev–Lobatto points in cos 2Δ, K + 1 of
    /// them (made once: every lookup interpolates through them).
    points: Vec<f64>,
    values: Vec<[f64; 3]>,
    /// What it took.
    pub plan: AmbientPlan,
}

/// Computes XYZ at (θ, Δ) and counts the work.
struct Integrals<'a> {
    ambient: &'a Ambient,
    surface: Surface,
    hemisphere: Hemisphere<'a>,
    cancel: &'a AtomicBool,
}

impl Integrals<'_> {
    /// XYZ towards the view at θ with the strokes at Δ from its azimuth
    /// (degrees), with the evaluations and whether the integral converged.
    fn xyz(&self, theta: f64, delta: f64) -> ([f64; 3], usize, bool) {
        let r = self.surface.roughness;
        let surface = Surface {
            roughness: Roughness::anisotropic(r.m_par(), r.m_perp(), delta).unwrap_or(r),
            ..self.surface
        };
        let mut rho = vec![0.0; self.hemisphere.wavelengths()];
        let report = self
            .hemisphere
            .reflectance(theta, &surface, self.cancel, &mut rho);
        let scale = PI * self.ambient.radiance;
        rho.iter_mut().for_each(|v| *v *= scale);
        (
            self.ambient.weights.xyz(&rho),
            report.evaluations,
            report.converged,
        )
    }

    /// XYZ at every (θ, Δ) of `thetas` × `deltas`, view-major, in parallel;
    /// adds to the plan's counts.
    fn grid(
        &self,
        thetas: &[f64],
        deltas: &[f64],
        plan: &mut AmbientPlan,
    ) -> Result<Vec<[f64; 3]>, Cancelled> {
        let cells: Vec<(f64, f64)> = thetas
            .iter()
            .flat_map(|&t| deltas.iter().map(move |&d| (t, d)))
            .collect();
        let out: Vec<([f64; 3], usize, bool)> =
            cells.par_iter().map(|&(t, d)| self.xyz(t, d)).collect();
        if self.cancel.load(Ordering::Relaxed) {
            return Err(Cancelled);
        }
        plan.integrals += out.len();
        for (_, evaluations, converged) in &out {
            plan.evaluations += evaluations;
            plan.converged &= converged;
        }
        Ok(out.into_iter().map(|(v, _, _)| v).collect())
    }
}

/// The stroke azimuths Δ_j = (jπ/K)/2 (degrees) whose cos 2Δ are the
/// Chebyshev–Lobatto points cos(jπ/K), j = 0 … K.
fn stroke_nodes_deg(k: usize) -> Vec<f64> {
    if k == 0 {
        return vec![0.0];
    }
    (0..=k).map(|j| 90.0 * j as f64 / k as f64).collect()
}

/// cos 2Δ of a stroke azimuth Δ in degrees: the variable the table
/// interpolates in.
fn cos_two_delta(delta_deg: f64) -> f64 {
    (2.0 * delta_deg.to_radians()).cos()
}

/// The Chebyshev–Lobatto points cos(jπ/K), j = 0 … K (1 alone for K = 0),
/// as cos 2Δ of [`stroke_nodes_deg`], computed as a lookup computes its y,
/// so that a lookup at a node lands on it.
fn lobatto_points(k: usize) -> Vec<f64> {
    stroke_nodes_deg(k).into_iter().map(cos_two_delta).collect()
}

/// The interpolant through `values` at the Chebyshev–Lobatto `points` of
/// degree `values.len() − 1` ([`lobatto_points`]), at y ∈ [−1, 1] (the
/// barycentric formula of the second kind, weights (−1)^j halved at the
/// ends).
fn chebyshev_lobatto(values: &[[f64; 3]], points: &[f64], y: f64) -> [f64; 3] {
    let k = values.len() - 1;
    if k == 0 {
        return values[0];
    }
    let (mut num, mut den) = ([0.0; 3], 0.0);
    for (j, (v, &node)) in values.iter().zip(points).enumerate() {
        let d = y - node;
        if d == 0.0 {
            return *v;
        }
        let sign = if j % 2 == 0 { 1.0 } else { -1.0 };
        let w = sign * if j == 0 || j == k { 0.5 } else { 1.0 } / d;
        for c in 0..3 {
            num[c] += w * v[c];
        }
        den += w;
    }
    num.map(|n| n / den)
}

/// Nodes of a piece of the view angle.
const NODES_PER_PIECE: usize = 5;

/// The Lagrange weights at s of the nodes s = 0, ¼, ½, ¾, 1: the quartic
/// through values v there is Σ_i weights_i v_i (one set for every component
/// and stroke node of a lookup).
fn quartic_weights(s: f64) -> [f64; NODES_PER_PIECE] {
    std::array::from_fn(|i| {
        let si = i as f64 / 4.0;
        (0..NODES_PER_PIECE)
            .filter(|&j| j != i)
            .map(|j| {
                let sj = j as f64 / 4.0;
                (s - sj) / (si - sj)
            })
            .product()
    })
}

/// The quartic through the values `v` at s = 0, ¼, ½, ¾, 1, at s.
#[cfg(test)]
fn quartic(v: [f64; NODES_PER_PIECE], s: f64) -> f64 {
    quartic_weights(s).iter().zip(v).map(|(w, v)| w * v).sum()
}

/// Σ_i weights_i values_i for each component of [f64; 3] values.
fn weighted(weights: &[f64; NODES_PER_PIECE], values: [&[f64; 3]; NODES_PER_PIECE]) -> [f64; 3] {
    [0, 1, 2].map(|c| {
        (0..NODES_PER_PIECE)
            .map(|i| weights[i] * values[i][c])
            .sum()
    })
}

/// Largest difference between `got` and `want`, component by component.
fn largest_gap(got: &[[f64; 3]], want: &[[f64; 3]]) -> f64 {
    got.iter()
        .zip(want)
        .flat_map(|(g, w)| (0..3).map(move |c| (g[c] - w[c]).abs()))
        .fold(0.0, f64::max)
}

/// Largest component of `values`.
fn largest(values: &[[f64; 3]]) -> f64 {
    values
        .iter()
        .flat_map(|v| v.iter().map(|c| c.abs()))
        .fold(0.0, f64::max)
}

/// A piece of the view angle being refined: its five equally spaced nodes,
/// with the values there.
struct Piece {
    theta: [f64; NODES_PER_PIECE],
    values: [Vec<[f64; 3]>; NODES_PER_PIECE],
}

impl AmbientTable {
    /// Tabulates the sky `ambient` over `surface` with `terms`, each
    /// integral and the interpolation to `tolerance`; `Err(Cancelled)` as
    /// soon as `cancel` is set.
    pub fn new(
        ambient: &Ambient,
        surface: &Surface,
        terms: &SpectralTerms,
        tolerance: f64,
        limits: &QuadratureLimits,
        cancel: &AtomicBool,
    ) -> Result<Self, Cancelled> {
        let integrals = Integrals {
            ambient,
            surface: *surface,
            hemisphere: Hemisphere::new(terms, integral_tolerance(tolerance), limits),
            cancel,
        };
        let mut plan = AmbientPlan {
            radiance: ambient.radiance,
            converged: true,
            tables: 1,
            tolerance,
            ..AmbientPlan::default()
        };
        let tolerance = tolerance / 2.0;
        let k = if surface.roughness.is_isotropic() {
            0
        } else {
            Self::stroke_resolution(&integrals, tolerance, &mut plan)?
        };
        let deltas = stroke_nodes_deg(k);
        // Two pieces to start with, each of five nodes.
        let intervals = 2 * (NODES_PER_PIECE - 1);
        let starts: Vec<f64> = (0..=intervals)
            .map(|i| 90.0 * i as f64 / intervals as f64)
            .collect();
        let first = integrals.grid(&starts, &deltas, &mut plan)?;
        let row =
            |values: &[[f64; 3]], i: usize| values[i * deltas.len()..][..deltas.len()].to_vec();
        let mut open: Vec<Piece> = (0..2)
            .map(|p| {
                let at = |n: usize| p * (NODES_PER_PIECE - 1) + n;
                Piece {
                    theta: [0, 1, 2, 3, 4].map(|n| starts[at(n)]),
                    values: [0, 1, 2, 3, 4].map(|n| row(&first, at(n))),
                }
            })
            .collect();
        let mut scale = largest(&first);
        let mut done: Vec<Piece> = Vec::new();
        while !open.is_empty() {
            // The midpoints between the nodes of every open piece, computed
            // together.
            let middles: Vec<f64> = open
                .iter()
                .flat_map(|p| (0..4).map(|n| 0.5 * (p.theta[n] + p.theta[n + 1])))
                .collect();
            let values = integrals.grid(&middles, &deltas, &mut plan)?;
            scale = scale.max(largest(&values));
            let mut next = Vec::new();
            for (i, p) in open.into_iter().enumerate() {
                let fresh: [Vec<[f64; 3]>; 4] = [0, 1, 2, 3].map(|n| row(&values, 4 * i + n));
                let mut gap = 0.0f64;
                for (n, want) in fresh.iter().enumerate() {
                    let weights = quartic_weights((2 * n + 1) as f64 / 8.0);
                    let got: Vec<[f64; 3]> = (0..deltas.len())
                        .map(|j| weighted(&weights, p.values.each_ref().map(|v| &v[j])))
                        .collect();
                    gap = gap.max(largest_gap(&got, want));
                }
                let [t0, t1, t2, t3, t4] = p.theta;
                let [v0, v1, v2, v3, v4] = p.values;
                let [f0, f1, f2, f3] = fresh;
                let halves = [
                    Piece {
                        theta: [t0, 0.5 * (t0 + t1), t1, 0.5 * (t1 + t2), t2],
                        values: [v0, f0, v1, f1, v2.clone()],
                    },
                    Piece {
                        theta: [t2, 0.5 * (t2 + t3), t3, 0.5 * (t3 + t4), t4],
                        values: [v2, f2, v3, f3, v4],
                    },
                ];
                if gap <= tolerance * scale {
                    done.extend(halves);
                } else if t4 - t0 <= MIN_PIECE_DEG {
                    plan.converged = false;
                    done.extend(halves);
                } else {
                    next.extend(halves);
                }
            }
            open = next;
        }
        done.sort_by(|x, y| x.theta[0].total_cmp(&y.theta[0]));
        let last = NODES_PER_PIECE - 1;
        let mut theta = Vec::with_capacity(last * done.len() + 1);
        let mut values = Vec::with_capacity((last * done.len() + 1) * deltas.len());
        for (i, p) in done.iter().enumerate() {
            let from = if i == 0 { 0 } else { 1 };
            for n in from..NODES_PER_PIECE {
                theta.push(p.theta[n]);
                values.extend_from_slice(&p.values[n]);
            }
        }
        plan.view_nodes = theta.len();
        plan.stroke_nodes = deltas.len();
        Ok(AmbientTable {
            theta,
            points: lobatto_points(k),
            values,
            plan,
        })
    }

    /// K for brushed roughness: doubled from 2 until the interpolant of
    /// degree K meets, at the probe views, the values at the points that
    /// degree 2K adds, to the tolerance (at most [`MAX_STROKE_INTERVALS`]).
    fn stroke_resolution(
        integrals: &Integrals,
        tolerance: f64,
        plan: &mut AmbientPlan,
    ) -> Result<usize, Cancelled> {
        let mut k = 2;
        let mut coarse = integrals.grid(&PROBE_VIEWS_DEG, &stroke_nodes_deg(k), plan)?;
        loop {
            let points = lobatto_points(k);
            let fine_k = 2 * k;
            let new: Vec<f64> = (0..k)
                .map(|j| 90.0 * (2 * j + 1) as f64 / fine_k as f64)
                .collect();
            let fresh = integrals.grid(&PROBE_VIEWS_DEG, &new, plan)?;
            let scale = largest(&coarse).max(largest(&fresh));
            let mut gap = 0.0f64;
            for v in 0..PROBE_VIEWS_DEG.len() {
                let at = &coarse[v * (k + 1)..][..k + 1];
                for (j, delta) in new.iter().enumerate() {
                    let y = cos_two_delta(*delta);
                    let want = fresh[v * k + j];
                    gap = gap.max(largest_gap(&[chebyshev_lobatto(at, &points, y)], &[want]));
                }
            }
            if gap <= tolerance * scale {
                return Ok(k);
            }
            if fine_k >= MAX_STROKE_INTERVALS {
                plan.converged = false;
                return Ok(fine_k);
            }
            // Interleave: the 2K + 1 points' values, in order.
            let mut merged = Vec::with_capacity(PROBE_VIEWS_DEG.len() * (fine_k + 1));
            for v in 0..PROBE_VIEWS_DEG.len() {
                for j in 0..=fine_k {
                    merged.push(if j % 2 == 0 {
                        coarse[v * (k + 1) + j / 2]
                    } else {
                        fresh[v * k + j / 2]
                    });
                }
            }
            coarse = merged;
            k = fine_k;
        }
    }

    /// XYZ reflected towards a view at θ (degrees from the normal) with the
    /// strokes at Δ (degrees) from the view's azimuth.
    pub fn xyz(&self, theta: f64, delta: f64) -> [f64; 3] {
        let theta = theta.clamp(0.0, 90.0);
        // The piece holding θ: the last whose start is at or below it.
        let last = NODES_PER_PIECE - 1;
        let pieces = (self.theta.len() - 1) / last;
        let starts = |i: usize| self.theta[last * i];
        let (mut lo, mut hi) = (0, pieces);
        while hi - lo > 1 {
            let mid = (lo + hi) / 2;
            if starts(mid) <= theta {
                lo = mid;
            } else {
                hi = mid;
            }
        }
        let first = last * lo;
        let (a, b) = (self.theta[first], self.theta[first + last]);
        let weights = quartic_weights((theta - a) / (b - a));
        let strokes = self.points.len();
        let node = |n: usize| &self.values[(first + n) * strokes..][..strokes];
        let nodes = [0, 1, 2, 3, 4].map(node);
        let mut at = [[0.0; 3]; MAX_STROKE_INTERVALS + 1];
        for (j, v) in at[..strokes].iter_mut().enumerate() {
            *v = weighted(&weights, nodes.map(|n| &n[j]));
        }
        chebyshev_lobatto(&at[..strokes], &self.points, cos_two_delta(delta))
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::model::light::ambient::hemispherical_reflectance;
    use crate::model::{IndexSamples, Model, Varnish, VarnishIndex};

    /// The Chebyshev–Lobatto interpolant of degree K reproduces every
    /// polynomial of degree ≤ K in y, between its nodes and at them.
    #[test]
    fn the_stroke_interpolant_is_exact_for_polynomials_of_its_degree() {
        let p = |y: f64| [1.0 - 2.0 * y + 3.0 * y * y, y.powi(4), 0.5 * y * y * y - y];
        for k in [4, 8] {
            let values: Vec<[f64; 3]> = (0..=k)
                .map(|j| p((PI * j as f64 / k as f64).cos()))
                .collect();
            for y in [-1.0, -0.77, -0.2, 0.0, 0.31, 0.9, 1.0] {
                let got = chebyshev_lobatto(&values, &lobatto_points(k), y);
                for c in 0..3 {
                    assert!((got[c] - p(y)[c]).abs() < 1e-13, "K {k}, y {y}: {got:?}");
                }
            }
        }
        assert_eq!(
            chebyshev_lobatto(&[[1.0, 2.0, 3.0]], &lobatto_points(0), 0.3),
            [1.0, 2.0, 3.0]
        );
        // The nodes' Δ: cos 2Δ_j = cos(jπ/K).
        let d = stroke_nodes_deg(4);
        for (j, delta) in d.iter().enumerate() {
            let want = (PI * j as f64 / 4.0).cos();
            assert!(((2.0 * delta.to_radians()).cos() - want).abs() < 1e-15);
        }
    }

    #[test]
    fn the_view_pieces_are_quartics_through_their_five_nodes() {
        let f = |s: f64| 3.0 - s + 7.0 * s * s - 2.0 * s.powi(3) + 0.5 * s.powi(4);
        let nodes = [0, 1, 2, 3, 4].map(|i| f(i as f64 / 4.0));
        for s in [0.0, 0.125, 0.25, 0.6, 0.9, 1.0] {
            assert!((quartic(nodes, s) - f(s)).abs() < 1e-13);
        }
    }

    /// Two wavelengths, the first weighing (1, 1, 0), the second (0, 0, 1):
    /// the table's X and Y are π L_a ρ(550 nm), its Z π L_a ρ(650 nm).
    fn unit_weights() -> Arc<TristimulusWeights> {
        Arc::new(TristimulusWeights {
            wavelengths_nm: vec![550.0, 650.0],
            weights: vec![[1.0, 1.0, 0.0], [0.0, 0.0, 1.0]],
            white: [1.0; 3],
        })
    }

    fn table(
        roughness: Roughness,
        n_v: Option<f64>,
        tol: f64,
    ) -> (AmbientTable, Surface, SpectralTerms) {
        let varnish = n_v.map(|n| Varnish::new(VarnishIndex::Constant(n)).unwrap());
        let surface = Surface {
            roughness,
            varnish,
            model: Model::Physical,
        };
        let terms = SpectralTerms::new(
            &IndexSamples::new(vec![550.0, 650.0], vec![0.47, 0.17], vec![2.4, 3.6]).unwrap(),
            varnish.as_ref(),
        );
        let ambient = Ambient {
            radiance: 1.0 / PI,
            weights: unit_weights(),
        };
        let never = AtomicBool::new(false);
        let t = AmbientTable::new(
            &ambient,
            &surface,
            &terms,
            tol,
            &QuadratureLimits::default(),
            &never,
        )
        .expect("not cancelled");
        (t, surface, terms)
    }

    /// ρ integrated at (θ, Δ) directly, at both wavelengths.
    fn direct(surface: &Surface, terms: &SpectralTerms, theta: f64, delta: f64) -> [f64; 2] {
        let r = surface.roughness;
        let s = Surface {
            roughness: Roughness::anisotropic(r.m_par(), r.m_perp(), delta).unwrap(),
            ..*surface
        };
        let mut out = [0.0; 2];
        let never = AtomicBool::new(false);
        hemispherical_reflectance(
            theta,
            &s,
            terms,
            1e-8,
            &QuadratureLimits::default(),
            &never,
            &mut out,
        );
        out
    }

    /// The work limit's estimate of a table is at least half the table's
    /// work and at most four times it (a varnished m = 0.3 takes half a bare
    /// one's evaluations), for a smooth lobe (m = 0.01, which takes 2.8 times
    /// a rough one's) and the rough, varnished and brushed ones of the test
    /// below; and a smoother surface is never estimated cheaper.
    #[test]
    fn the_estimate_is_the_tables_work_to_a_small_factor() {
        let cases = [
            (Roughness::isotropic(0.01).unwrap(), None),
            (Roughness::isotropic(0.05).unwrap(), None),
            (Roughness::isotropic(0.3).unwrap(), Some(1.5)),
            (Roughness::anisotropic(0.08, 0.2, 0.0).unwrap(), None),
        ];
        for (roughness, n_v) in cases {
            let (t, _, _) = table(roughness, n_v, 1e-4);
            let ratio = typical_evaluations(&roughness) / t.plan.evaluations as f64;
            assert!(
                (0.5..=4.0).contains(&ratio),
                "{roughness:?}: {ratio} ({:?})",
                t.plan
            );
        }
        let mut previous = 0.0;
        for m in [
            1.0, 0.3, 0.1, 0.05, 0.01, 0.004, 0.003, 1e-3, 1e-4, 1e-6, 1e-9,
        ] {
            let estimate = typical_evaluations(&Roughness::isotropic(m).unwrap());
            assert!(estimate >= previous, "m = {m}: {estimate} < {previous}");
            previous = estimate;
        }
        assert_eq!(smooth_lobe_growth(0.03), 1.45);
        assert_eq!(smooth_lobe_growth(1e-12), 29.1);
    }

    /// Between its nodes, the table is within its tolerance (relative to
    /// its largest value) of the integral computed there, for isotropic and
    /// brushed roughness, bare and varnished, at each wavelength through its
    /// own weights; and a sky of radiance 1/π gives XYZ = ρ.
    #[test]
    fn the_table_between_its_nodes_is_the_integral_to_its_tolerance() {
        let tol = 1e-4;
        let cases = [
            (Roughness::isotropic(0.05).unwrap(), None),
            (Roughness::isotropic(0.3).unwrap(), Some(1.5)),
            (Roughness::anisotropic(0.08, 0.2, 0.0).unwrap(), None),
        ];
        for (roughness, n_v) in cases {
            let (t, surface, terms) = table(roughness, n_v, tol);
            assert!(t.plan.converged, "{roughness:?}: {:?}", t.plan);
            assert_eq!(t.plan.stroke_nodes == 1, roughness.is_isotropic());
            let largest = largest(&t.values);
            let mut worst = 0.0f64;
            for theta in [3.1, 17.0, 44.4, 71.3, 86.9, 89.5] {
                for delta in [0.0, 13.0, 58.0, 131.0, -77.0] {
                    let want = direct(&surface, &terms, theta, delta);
                    let got = t.xyz(theta, delta);
                    assert_eq!(got[0], got[1]);
                    worst = worst
                        .max((got[1] - want[0]).abs() / largest)
                        .max((got[2] - want[1]).abs() / largest);
                }
            }
            assert!(worst <= tol, "{roughness:?}: {worst:e} ({:?})", t.plan);
        }
    }
}
