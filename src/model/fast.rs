//! `precision: "fast"` (issue "Fast and accurate"): the BRDF of many
//! geometries in f32 lanes, with F from a per-wavelength Chebyshev fit
//! ([`super::fresnel_fit`]), and a **certified** error: every lane carries a
//! bound on its own relative error, and lanes whose bound is too large are
//! handed back to be recomputed by the exact path.
//!
//! # The promise
//!
//! Against `precision: "exact"`, every value v of a request satisfies
//! |v_fast − v| ≤ [`REL_ERROR`] · v, except values below [`NEGLIGIBLE`] of
//! the request's largest, M, which satisfy |v_fast − v| ≤ REL_ERROR · M.
//!
//! # How it is kept
//!
//! The lobe (everything but F, the Beckmann exponent included) is evaluated
//! in f32 from the components of the f64 [`Pair`], rotated into the stroke
//! frame in f64 and rounded once ([`FastPairs`]). Counting first-order
//! roundings of u = 2⁻²⁴ through the operations of `lane` gives a relative
//! bound β = (C₀ + C₁x)·u per lane,
//! x being the Beckmann exponent (its relative error C₁u becomes an absolute
//! error C₁u·x of the exponent, and so a relative error of e^−x):
//!
//! | scene     | C₀  | C₁ | where (first-order counts; each input rounds once, each operation once) |
//! |-----------|-----|----|------------------------------------------------------------------------|
//! | bare      | 72  | 13 | x = (a² + b²)/h_z² in the lanes: a = h∥/m∥ 3 (h∥ and 1/m∥ round once each), a² 7, a² + b² 8, h_z² 3, 1/h_z² 4, x 13. Value: exp 3, sec²θ_h 10, sec⁴ 21, D 27, G/(cos ψ cos θ) 19, prefactor and products 3, F's product 1: 50, with 22 to spare; the paper's 1/m(β)² adds 12 (within the spare) |
//! | constant varnish | 80 | 13 | as bare, from the refracted pair; it and the transmittance product are computed in f64 and rounded once; the product adds 2 |
//! | dispersive varnish | 80 | 13 | as a constant varnish, wavelength by wavelength: each block's pairs are refracted in f64 at every wavelength's n_v |
//!
//! F adds its fit's bound ε_F (truncation, Clenshaw rounding and the
//! sensitivity to cos χ's own error). A lane is *certified* when
//! β + ε_F ≤ [`LANE_BUDGET`], its exponent is within exp_neg's range and its
//! value is a normal f32 well away from underflow and overflow — or it is
//! zero by construction (H below the surface); a zero from underflow is not
//! certified. The other lanes get an upper bound on their exact
//! value (`upper`); the caller recomputes exactly those that are not
//! provably below NEGLIGIBLE · M, M being bounded from below by the certified
//! lanes. So the promise holds by construction, as far as first-order
//! counting and the fit's sampled bound go — the margin between
//! [`LANE_BUDGET`] and [`REL_ERROR`] is for what they leave out — and
//! `tests/fast.rs`, the property tests and the stability suite check it
//! (the largest error seen, 3.4e-6, is a sixth of the promise).

use std::f64::consts::PI;

use super::brdf::{lobe, Model};
use super::distribution::Roughness;
use super::fresnel::{accumulate_fresnel_batch, fresnel, FresnelIndex};
use super::fresnel_fit::{clenshaw, FresnelFit, F32_UNIT, MAX_DEGREE};
use super::geometry::Pair;
use super::{batch, fresnel_fit};

/// The relative error `"fast"` promises (see the module documentation).
pub const REL_ERROR: f64 = 2e-5;
/// Values below this fraction of a request's largest are held to
/// [`REL_ERROR`] of the largest instead of their own size.
pub const NEGLIGIBLE: f64 = 1e-6;
/// Largest certified per-lane bound: the promise less a margin for what
/// first-order counting leaves out.
pub const LANE_BUDGET: f64 = 1.6e-5;

/// Beckmann exponents above this are clamped, and such lanes are never
/// certified. e^−64 ≈ 1.6e-28 keeps D and D times the prefactor normal
/// f32s (1/(π m∥ m⊥) ≥ 3.2e-5 and 1/m(β)² ≥ 1e-4 for m ≤ 100, the prefactor
/// ≥ 1/(4 n_v²)), so the only product that can underflow is the lane's last,
/// which rounds monotonically: the clamped value still bounds the exact one
/// from above.
const MAX_EXPONENT_F32: f32 = 64.0;
/// Lanes whose value is below this (f32 near underflow) are not certified.
const SMALLEST_CERTIFIED: f32 = 1e-30;

/// What a request needs for the fast path: the lane constants and, per
/// wavelength, F's fit or `None` where F has to be exact.
#[derive(Debug, Clone)]
pub struct FastScene {
    /// The lane constants: one set, or one per wavelength under a
    /// dispersive varnish.
    params: Vec<LaneParams>,
    fits: Vec<Option<FresnelFit>>,
    /// The exact indices, for wavelengths without a fit.
    indices: Vec<FresnelIndex>,
    roughness: Roughness,
    model: Model,
    /// The varnish index per wavelength (`None`: bare metal).
    n_v: Vec<Option<f64>>,
    /// The largest ε_F of the fitted wavelengths.
    fit_bound: f64,
}

/// The lanes' input: pairs in the stroke frame of the roughness (h∥, h⊥,
/// h_z, cos ψ, cos θ, the rotation done in f64), under a constant varnish
/// refracted and with the transmittances (computed in f64), every component
/// rounded once to f32, structure-of-arrays: 20 bytes a pair (24 under a
/// constant varnish), each component contiguous so that a vector of them
/// loads without transposition — the f32 geometry an f32 renderer's BRDF
/// starts from. Made by [`FastScene::extend_lanes`] for that scene.
#[derive(Debug, Clone, Default)]
pub struct FastPairs {
    /// h∥, h⊥, h_z of h = L + E (under a constant varnish: of the refracted
    /// pair).
    h: [Vec<f32>; 3],
    cos_light: Vec<f32>,
    cos_view: Vec<f32>,
    /// Under a constant varnish only: the product of the two transmittance
    /// factors (T_s T_i for the physical model, T_s T_i/(cos ψ cos θ) for
    /// the paper's), computed in f64.
    transmit: Vec<f32>,
    /// Scratch of a varnish's refraction.
    air: AirColumns,
}

impl FastPairs {
    /// Removes every pair, keeping the allocations.
    pub fn clear(&mut self) {
        self.h.iter_mut().for_each(Vec::clear);
        self.cos_light.clear();
        self.cos_view.clear();
        self.transmit.clear();
    }

    /// Number of pairs.
    pub fn len(&self) -> usize {
        self.cos_light.len()
    }

    /// True when empty.
    pub fn is_empty(&self) -> bool {
        self.cos_light.is_empty()
    }

    /// Lengthens every column by `extra` (the transmittance column only if
    /// `transmit`) and returns the new tails: h∥, h⊥, h_z, cos ψ, cos θ and
    /// the transmittance product (empty without `transmit`).
    fn grow(&mut self, extra: usize, transmit: bool) -> ([&mut [f32]; 5], &mut [f32]) {
        let start = self.len();
        let end = start + extra;
        for v in self.h.iter_mut() {
            v.resize(end, 0.0);
        }
        self.cos_light.resize(end, 0.0);
        self.cos_view.resize(end, 0.0);
        if transmit {
            self.transmit.resize(end, 0.0);
        }
        let [h_par, h_perp, h_z] = &mut self.h;
        let transmit = if transmit {
            &mut self.transmit[start..]
        } else {
            &mut []
        };
        (
            [
                &mut h_par[start..],
                &mut h_perp[start..],
                &mut h_z[start..],
                &mut self.cos_light[start..],
                &mut self.cos_view[start..],
            ],
            transmit,
        )
    }

    /// Pairs `range`, borrowed.
    pub fn slice(&self, range: std::ops::Range<usize>) -> FastPairsSlice<'_> {
        FastPairsSlice {
            h: [
                &self.h[0][range.clone()],
                &self.h[1][range.clone()],
                &self.h[2][range.clone()],
            ],
            cos_light: &self.cos_light[range.clone()],
            cos_view: &self.cos_view[range.clone()],
            transmit: if self.transmit.is_empty() {
                &[]
            } else {
                &self.transmit[range]
            },
        }
    }
}

/// The stroke-frame rotation and the rounding to f32 of [`FastPairs`].
#[multiversion::multiversion(targets(
    "x86_64+avx512f+avx512dq+avx512vl+avx2+fma",
    "x86_64+avx2+fma",
    "aarch64+neon"
))]
fn round_lanes_dispatch((c, s): (f64, f64), pairs: &[Pair], out: [&mut [f32]; 5]) {
    let n = pairs.len();
    let [h_par, h_perp, h_z, cos_l, cos_v] = out;
    let (h_par, h_perp, h_z) = (&mut h_par[..n], &mut h_perp[..n], &mut h_z[..n]);
    let (cos_l, cos_v) = (&mut cos_l[..n], &mut cos_v[..n]);
    for i in 0..n {
        let p = &pairs[i];
        let [x, y, z] = p.h;
        let (hp, hq) = (x * c + y * s, y * c - x * s);
        h_par[i] = hp as f32;
        h_perp[i] = hq as f32;
        h_z[i] = z as f32;
        cos_l[i] = p.cos_light as f32;
        cos_v[i] = p.cos_view as f32;
    }
}

/// A block's air pairs in the stroke frame, f64 structure-of-arrays: what a
/// varnish refracts, transposed from the pairs once per block (a dispersive
/// one refracts them at every wavelength).
#[derive(Debug, Clone, Default)]
struct AirColumns {
    h_par: Vec<f64>,
    h_perp: Vec<f64>,
    cos_light: Vec<f64>,
    cos_view: Vec<f64>,
}

impl AirColumns {
    fn fill(&mut self, (c, s): (f64, f64), pairs: &[Pair]) {
        let n = pairs.len();
        for v in [
            &mut self.h_par,
            &mut self.h_perp,
            &mut self.cos_light,
            &mut self.cos_view,
        ] {
            v.clear();
            v.resize(n, 0.0);
        }
        air_columns_dispatch((c, s), pairs, self);
    }
}

#[multiversion::multiversion(targets(
    "x86_64+avx512f+avx512dq+avx512vl+avx2+fma",
    "x86_64+avx2+fma",
    "aarch64+neon"
))]
fn air_columns_dispatch((c, s): (f64, f64), pairs: &[Pair], air: &mut AirColumns) {
    let n = pairs.len();
    let (h_par, h_perp) = (&mut air.h_par[..n], &mut air.h_perp[..n]);
    let (cos_l, cos_v) = (&mut air.cos_light[..n], &mut air.cos_view[..n]);
    for i in 0..n {
        let [x, y, _] = pairs[i].h;
        h_par[i] = x * c + y * s;
        h_perp[i] = y * c - x * s;
        cos_l[i] = pairs[i].cos_light;
        cos_v[i] = pairs[i].cos_view;
    }
}

/// The lanes of a block refracted into a varnish `n_v`, from its
/// [`AirColumns`]: Snell's law scales the tangential part by 1/n_v and
/// cos χ_v = a/n_v with a = sqrt(n_v² − 1 + cos²) (as [`Pair::refracted`]),
/// and the transmittance factors share a
/// ([`super::fresnel::dielectric_transmittance_over_cos`]); in f64, each
/// rounded once.
#[multiversion::multiversion(targets(
    "x86_64+avx512f+avx512dq+avx512vl+avx2+fma",
    "x86_64+avx2+fma",
    "aarch64+neon"
))]
fn refract_columns_dispatch(
    (n_v, physical): (f64, bool),
    air: &AirColumns,
    out: [&mut [f32]; 5],
    transmit: &mut [f32],
) {
    let n = air.cos_light.len();
    let [h_par, h_perp, h_z, cos_l, cos_v] = out;
    let (h_par, h_perp, h_z) = (&mut h_par[..n], &mut h_perp[..n], &mut h_z[..n]);
    let (cos_l, cos_v, transmit) = (&mut cos_l[..n], &mut cos_v[..n], &mut transmit[..n]);
    let (hp, hq) = (&air.h_par[..n], &air.h_perp[..n]);
    let (cl, cv) = (&air.cos_light[..n], &air.cos_view[..n]);
    let inv_n_v = 1.0 / n_v;
    let (k, n_v2) = ((n_v - 1.0) * (n_v + 1.0), n_v * n_v);
    // T(c)/c from a = sqrt(n_v² − 1 + c²), as dielectric_transmittance_over_cos.
    let t_over_cos = |c: f64, a: f64| {
        2.0 * a * (1.0 / ((a + c) * (a + c)) + n_v2 / ((n_v2 * c + a) * (n_v2 * c + a)))
    };
    for i in 0..n {
        let (l, v) = (cl[i], cv[i]);
        let (a_l, a_v) = ((k + l * l).sqrt(), (k + v * v).sqrt());
        let (rl, rv) = ((a_l * inv_n_v).min(1.0), (a_v * inv_n_v).min(1.0));
        h_par[i] = (hp[i] * inv_n_v) as f32;
        h_perp[i] = (hq[i] * inv_n_v) as f32;
        h_z[i] = (rl + rv) as f32;
        cos_l[i] = rl as f32;
        cos_v[i] = rv as f32;
        let (t_l, t_v) = (t_over_cos(l, a_l), t_over_cos(v, a_v));
        transmit[i] = if physical {
            t_l * l * t_v * v
        } else {
            t_l * t_v
        } as f32;
    }
}

/// A borrowed run of [`FastPairs`] (a block).
#[derive(Debug, Clone, Copy)]
pub struct FastPairsSlice<'a> {
    h: [&'a [f32]; 3],
    cos_light: &'a [f32],
    cos_view: &'a [f32],
    transmit: &'a [f32],
}

impl FastPairsSlice<'_> {
    /// Number of pairs.
    pub fn len(&self) -> usize {
        self.cos_light.len()
    }

    /// True when empty.
    pub fn is_empty(&self) -> bool {
        self.cos_light.is_empty()
    }
}

/// Geometries per block: the block's arrays (≈ 60 bytes a lane) stay in L1.
pub const BLOCK: usize = 512;

/// Reusable buffers of [`FastScene::evaluate_block`], one per thread, so
/// that a block allocates nothing.
#[derive(Debug, Default)]
pub struct Scratch {
    lobes: LaneLobes,
    column: Vec<f32>,
    exact: Vec<f64>,
    upper_one: Vec<f32>,
    /// A dispersive varnish's lanes at one wavelength.
    refracted: FastPairs,
    /// A dispersive varnish's block in the stroke frame, f64.
    air: AirColumns,
}

/// Wavelength `j` of a block exactly, from the f64 batch path's lobes, into
/// column `j` of `out`; returns its largest value.
fn exact_column(
    lobes: &batch::Lobes,
    index: FresnelIndex,
    exact: &mut Vec<f64>,
    out: &mut [f64],
    j: usize,
    nl: usize,
) -> f64 {
    exact.clear();
    exact.resize(lobes.scale.len(), 0.0);
    accumulate_fresnel_batch(&lobes.cos_chi, index, &lobes.scale, exact);
    let mut largest = 0.0f64;
    for (i, &v) in exact.iter().enumerate() {
        out[i * nl + j] = v;
        largest = largest.max(v);
    }
    largest
}

/// Whether a request whose largest value is `largest` can be written in f32
/// within the promise: every value at or above [`NEGLIGIBLE`] of it must be a
/// normal f32 (rounding then adds 2⁻²⁴ relative), and the largest finite.
/// Smaller values lose at most f32's subnormal spacing, far below
/// REL_ERROR · largest. Below 1.2e-32 (a grazing, very rough request can go
/// as low as 1e-51) the answer has to be f64.
pub fn float32_keeps_promise(largest: f64) -> bool {
    largest == 0.0
        || (NEGLIGIBLE * largest >= f32::MIN_POSITIVE as f64 && largest <= f32::MAX as f64)
}

/// Whether a geometry must be recomputed exactly, given `upper` from
/// [`FastScene::evaluate_block`] (0 for certified lanes) and a lower bound
/// on the request's largest value: unless its exact values are provably
/// below [`NEGLIGIBLE`] of the largest, in which case the fast values
/// (between 0 and `upper`) are within [`REL_ERROR`] of the largest.
pub fn needs_exact(upper: f32, largest_lower: f64) -> bool {
    above(upper, negligible_below(largest_lower))
}

/// The largest f32 ≤ [`NEGLIGIBLE`] · `largest_lower`: an f32 `upper`
/// exceeds that product exactly when it exceeds this, so that the test
/// stays in f32 (and vectorises).
fn negligible_below(largest_lower: f64) -> f32 {
    let t = NEGLIGIBLE * largest_lower;
    let t32 = t as f32;
    if t32 as f64 > t {
        // Rounded up: step down to the f32 below (t32 > t ≥ 0).
        f32::from_bits(t32.to_bits() - 1)
    } else {
        t32
    }
}

/// `upper` above the threshold; NaN (which never occurs: `upper` is finite
/// or ∞) counts as above.
#[inline(always)]
fn above(upper: f32, threshold: f32) -> bool {
    upper > threshold || upper.is_nan()
}

impl FastScene {
    /// Fits F at every wavelength of `indices` (the relative indices the
    /// metal sees, as [`super::SpectralTerms::batch_parts`] returns them),
    /// for bare metal or a constant varnish `n_v`.
    pub fn new(
        roughness: &Roughness,
        model: Model,
        n_v: Option<f64>,
        indices: &[FresnelIndex],
    ) -> Self {
        let fits = indices.iter().map(|&i| FresnelFit::new(i)).collect();
        Self::with_fits(roughness, model, n_v, indices, fits)
    }

    /// [`Self::new`] with F's series of exactly `degree` at every wavelength,
    /// whatever their bounds (which the certification then uses): for
    /// studying the degree's trade-off (`examples/tradeoff.rs`).
    pub fn with_fresnel_degree(
        roughness: &Roughness,
        model: Model,
        n_v: Option<f64>,
        indices: &[FresnelIndex],
        degree: usize,
    ) -> Self {
        let fits = indices
            .iter()
            .map(|&i| FresnelFit::with_degree(i, degree))
            .collect();
        Self::with_fits(roughness, model, n_v, indices, fits)
    }

    /// [`Self::new`] with the fits given (one per index, as
    /// [`FresnelFit::new`] makes them): the engine fits many wavelengths in
    /// parallel.
    pub fn with_fits(
        roughness: &Roughness,
        model: Model,
        n_v: Option<f64>,
        indices: &[FresnelIndex],
        fits: Vec<Option<FresnelFit>>,
    ) -> Self {
        Self::with_varnish(roughness, model, vec![n_v; indices.len()], indices, fits)
    }

    /// [`Self::with_fits`] under a varnish whose index differs per
    /// wavelength (`n_v[j]` at wavelength j, `None` for bare metal): the
    /// pairs are then refracted, and the lanes evaluated, per wavelength,
    /// as the exact path does.
    pub fn with_varnish(
        roughness: &Roughness,
        model: Model,
        n_v: Vec<Option<f64>>,
        indices: &[FresnelIndex],
        fits: Vec<Option<FresnelFit>>,
    ) -> Self {
        assert_eq!(fits.len(), indices.len(), "one fit (or None) per index");
        assert_eq!(n_v.len(), indices.len(), "one varnish index per wavelength");
        let n_v: Vec<Option<f64>> = n_v.into_iter().map(|n| n.filter(|&n| n != 1.0)).collect();
        let constant = n_v.windows(2).all(|w| w[0] == w[1]);
        // One set of constants, or one per wavelength under a dispersive
        // varnish (whose lanes are refracted per wavelength).
        let params = if constant {
            vec![LaneParams::new(
                roughness,
                model,
                n_v.first().copied().flatten(),
            )]
        } else {
            n_v.iter()
                .map(|&n| LaneParams::new(roughness, model, n))
                .collect()
        };
        let fit_bound = fits
            .iter()
            .flatten()
            .map(|f| f.rel_error_bound)
            .fold(0.0, f64::max);
        FastScene {
            params,
            fits,
            indices: indices.to_vec(),
            roughness: *roughness,
            model,
            n_v,
            fit_bound,
        }
    }

    /// Wavelengths whose F is evaluated exactly (no fit met its bound).
    pub fn exact_wavelengths(&self) -> usize {
        self.fits.iter().filter(|f| f.is_none()).count()
    }

    /// The highest series degree in use (0 if none).
    pub fn max_degree(&self) -> usize {
        self.fits
            .iter()
            .flatten()
            .map(|f| f.degree())
            .max()
            .unwrap_or(0)
    }

    /// The BRDF of every pair at every wavelength into `out` (row-major,
    /// `out[i · wavelengths + j]`). Writes into `upper[i]` 0 for a certified
    /// geometry, else an upper bound on its exact values (possibly ∞), for
    /// [`needs_exact`]; returns a lower bound on the largest exact value among
    /// the certified geometries.
    pub fn evaluate_block(
        &self,
        pairs: &[Pair],
        lanes: FastPairsSlice<'_>,
        out: &mut [f64],
        upper: &mut [f32],
        scratch: &mut Scratch,
    ) -> f64 {
        let (n, nl) = (pairs.len(), self.indices.len());
        debug_assert_eq!(lanes.len(), n);
        debug_assert_eq!(out.len(), n * nl);
        debug_assert_eq!(upper.len(), n);
        let Scratch {
            lobes,
            column,
            exact,
            ..
        } = scratch;
        if self.params.len() > 1 {
            return self.evaluate_dispersive(pairs, lanes, out, upper, scratch);
        }
        let params = &self.params[0];
        if let [Some(fit)] = &self.fits[..] {
            // One wavelength with a fit: one loop, straight into the values.
            column.resize(n, 0.0);
            let lower = fused_dispatch(params, self.fit_bound, fit, lanes, column, upper);
            out.iter_mut()
                .zip(column.iter())
                .for_each(|(o, &v)| *o = v as f64);
            return lower as f64;
        }
        lobes.resize(n);
        lobes_dispatch(params, self.fit_bound, lanes, lobes, upper);
        column.resize(n, 0.0);
        let mut largest_lower = 0.0f64;
        let mut exact_lobes = None;
        for (j, fit) in self.fits.iter().enumerate() {
            match fit {
                Some(fit) => {
                    let lower = fresnel_dispatch(fit, lobes, column);
                    largest_lower = largest_lower.max(lower as f64);
                    if nl == 1 {
                        out.iter_mut()
                            .zip(column.iter())
                            .for_each(|(o, &v)| *o = v as f64);
                    } else {
                        for (i, &v) in column.iter().enumerate() {
                            out[i * nl + j] = v as f64;
                        }
                    }
                }
                None => {
                    // This wavelength exactly, through the f64 batch path.
                    let lobes = exact_lobes.get_or_insert_with(|| {
                        batch::lobes(pairs, &self.roughness, self.model, self.n_v[j])
                    });
                    largest_lower =
                        largest_lower.max(exact_column(lobes, self.indices[j], exact, out, j, nl));
                }
            }
        }
        largest_lower
    }

    /// One wavelength with a fit, from prepared lanes, into f32 `out`: the
    /// lanes alone (for benchmarks against f32 peers). `upper` as in
    /// [`Self::evaluate_block`]; returns the largest certified lower bound.
    ///
    /// # Panics
    /// Unless the scene has exactly one wavelength, with a fit, and no
    /// dispersive varnish.
    pub fn evaluate_lanes(
        &self,
        lanes: FastPairsSlice<'_>,
        out: &mut [f32],
        upper: &mut [f32],
    ) -> f32 {
        let ([params], [Some(fit)]) = (&self.params[..], &self.fits[..]) else {
            panic!("evaluate_lanes needs one fitted wavelength and one set of lane constants");
        };
        fused_dispatch(params, self.fit_bound, fit, lanes, out, upper)
    }

    /// Appends the lanes of `pairs` to `lanes`.
    pub fn extend_lanes(&self, lanes: &mut FastPairs, pairs: &[Pair]) {
        // Under a dispersive varnish: refracted for the first wavelength
        // (the others are refracted in turn by `evaluate_dispersive`).
        self.append_lanes(lanes, pairs, self.n_v[0]);
    }

    /// Appends the lanes of `pairs` refracted into `n_v` (`None`: bare).
    fn append_lanes(&self, lanes: &mut FastPairs, pairs: &[Pair], n_v: Option<f64>) {
        let (c, s) = self.roughness.stroke_direction();
        match n_v {
            None => {
                let (columns, _) = lanes.grow(pairs.len(), false);
                round_lanes_dispatch((c, s), pairs, columns);
            }
            Some(n_v) => {
                let physical = self.model == Model::Physical;
                let mut air = std::mem::take(&mut lanes.air);
                air.fill((c, s), pairs);
                let (columns, transmit) = lanes.grow(pairs.len(), true);
                refract_columns_dispatch((n_v, physical), &air, columns, transmit);
                lanes.air = air;
            }
        }
    }

    /// [`Self::evaluate_block`] under a dispersive varnish: per wavelength,
    /// the block's pairs refracted in f64 at its n_v (the first wavelength's
    /// are `lanes`), the lanes, F and the certification; a geometry's
    /// `upper` is the largest of its wavelengths'.
    fn evaluate_dispersive(
        &self,
        pairs: &[Pair],
        lanes: FastPairsSlice<'_>,
        out: &mut [f64],
        upper: &mut [f32],
        scratch: &mut Scratch,
    ) -> f64 {
        let (n, nl) = (pairs.len(), self.indices.len());
        let Scratch {
            column,
            exact,
            upper_one,
            refracted,
            air,
            ..
        } = scratch;
        column.resize(n, 0.0);
        upper_one.resize(n, 0.0);
        upper.fill(0.0);
        if nl > 1 {
            air.fill(self.roughness.stroke_direction(), pairs);
        }
        let physical = self.model == Model::Physical;
        let mut largest_lower = 0.0f64;
        for (j, (fit, params)) in self.fits.iter().zip(&self.params).enumerate() {
            match fit {
                Some(fit) => {
                    // `lanes` carry the first wavelength's refraction.
                    let lanes = if j == 0 {
                        lanes
                    } else {
                        refracted.clear();
                        match self.n_v[j] {
                            Some(n_v) => {
                                let (columns, transmit) = refracted.grow(n, true);
                                refract_columns_dispatch((n_v, physical), air, columns, transmit);
                            }
                            None => self.append_lanes(refracted, pairs, None),
                        }
                        refracted.slice(0..n)
                    };
                    let lower =
                        fused_dispatch(params, self.fit_bound, fit, lanes, column, upper_one);
                    largest_lower = largest_lower.max(lower as f64);
                    for i in 0..n {
                        out[i * nl + j] = column[i] as f64;
                        upper[i] = max(upper[i], upper_one[i]);
                    }
                }
                None => {
                    let lobes = batch::lobes(pairs, &self.roughness, self.model, self.n_v[j]);
                    largest_lower =
                        largest_lower.max(exact_column(&lobes, self.indices[j], exact, out, j, nl));
                }
            }
        }
        largest_lower
    }

    /// The exact values of one geometry (what `precision: "exact"` gives),
    /// for the geometries [`Self::evaluate_block`] could not certify.
    pub fn exact_row(&self, pair: &Pair, row: &mut [f64]) {
        row.fill(0.0);
        if self.params.len() == 1 {
            // One lobe for every wavelength.
            if let Some(l) = lobe(pair, &self.roughness, self.model, self.n_v[0]) {
                for (slot, &index) in row.iter_mut().zip(&self.indices) {
                    *slot = l.scale * fresnel(l.cos_chi, index);
                }
            }
            return;
        }
        for ((slot, &index), &n_v) in row.iter_mut().zip(&self.indices).zip(&self.n_v) {
            if let Some(l) = lobe(pair, &self.roughness, self.model, n_v) {
                *slot = l.scale * fresnel(l.cos_chi, index);
            }
        }
    }

    /// All of `pairs` in one thread: blocks (their lanes prepared as they
    /// come), then the exact recomputation
    /// of every uncertain geometry not provably negligible. Returns how many
    /// were recomputed. (The engine does the same across its pool.)
    pub fn evaluate(&self, pairs: &[Pair], out: &mut [f64]) -> usize {
        let (n, nl) = (pairs.len(), self.indices.len());
        let mut upper = vec![0.0f32; n];
        let mut scratch = Scratch::default();
        // The lanes of one block at a time, reused: they stay in L1.
        let mut lanes = FastPairs::default();
        let mut largest_lower = 0.0f64;
        for ((block, values), upper) in pairs
            .chunks(BLOCK)
            .zip(out.chunks_mut(BLOCK * nl))
            .zip(upper.chunks_mut(BLOCK))
        {
            lanes.clear();
            self.extend_lanes(&mut lanes, block);
            let slice = lanes.slice(0..block.len());
            let lower = self.evaluate_block(block, slice, values, upper, &mut scratch);
            largest_lower = largest_lower.max(lower);
        }
        let mut recomputed = 0;
        for_each_needing_exact(&upper, largest_lower, |i| {
            self.exact_row(&pairs[i], &mut out[i * nl..][..nl]);
            recomputed += 1;
        });
        recomputed
    }
}

/// Calls `f(i)` for every `i` with [`needs_exact`]`(upper[i], largest_lower)`,
/// scanning 64 at a time with a vectorisable test (the usual answer is none).
pub fn for_each_needing_exact(upper: &[f32], largest_lower: f64, mut f: impl FnMut(usize)) {
    let threshold = negligible_below(largest_lower);
    for (c, chunk) in upper.chunks(64).enumerate() {
        if chunk
            .iter()
            .fold(false, |any, &u| any | above(u, threshold))
        {
            for (i, &u) in chunk.iter().enumerate() {
                if above(u, threshold) {
                    f(c * 64 + i);
                }
            }
        }
    }
}

/// Constants of a batch, in f32 where the lanes use them.
#[derive(Debug, Clone, Copy)]
struct LaneParams {
    physical: bool,
    /// The lanes' input is the pair refracted into the varnish (see
    /// [`FastScene::extend_lanes`]).
    prerefracted: bool,
    /// 1/m∥, 1/m⊥: the tangential scale of the exponent.
    inv_m_par: f32,
    inv_m_perp: f32,
    /// 1/(π m∥ m⊥) (physical) — the paper's D uses 1/m(β)² instead.
    d_norm: f32,
    /// 1/m(β)² at the normal (paper, H along N).
    inv_m2_at_normal: f32,
    /// 1/4 or 1/(4π), times 1/n_v² for the physical varnish.
    prefactor: f32,
    /// β = (c0 + c1·x)·u.
    c0: f32,
    c1: f32,
}

impl LaneParams {
    /// The constants for a varnish `n_v` (`None`: bare), whose lanes read
    /// the refracted pair (its tangential part already over n_v).
    fn new(r: &Roughness, model: Model, n_v: Option<f64>) -> Self {
        let (cos_sigma, sin_sigma) = r.stroke_direction();
        let physical = model == Model::Physical;
        let prerefracted = n_v.is_some();
        // The counts of the module documentation's table.
        let (c0, c1) = if prerefracted {
            (80.0, 13.0)
        } else {
            (72.0, 13.0)
        };
        let n_v2_prefactor = n_v.map_or(1.0, |n| n * n);
        let inv_m2_at_normal = cos_sigma * cos_sigma / (r.m_par * r.m_par)
            + sin_sigma * sin_sigma / (r.m_perp * r.m_perp);
        LaneParams {
            physical,
            prerefracted,
            inv_m_par: (1.0 / r.m_par) as f32,
            inv_m_perp: (1.0 / r.m_perp) as f32,
            d_norm: (1.0 / (PI * r.m_par * r.m_perp)) as f32,
            inv_m2_at_normal: inv_m2_at_normal as f32,
            prefactor: if physical {
                (0.25 / n_v2_prefactor) as f32
            } else {
                (0.25 / PI) as f32
            },
            c0: (c0 * F32_UNIT) as f32,
            c1: (c1 * F32_UNIT) as f32,
        }
    }
}

/// λ-independent lane results: value = scale · F(cos χ), and `weight`,
/// 1 − [`LANE_BUDGET`] for a certified lane (its value times this is a
/// lower bound on the exact one), 0 for the others.
#[derive(Debug, Default)]
struct LaneLobes {
    scale: Vec<f32>,
    cos_chi: Vec<f32>,
    weight: Vec<f32>,
}

impl LaneLobes {
    fn resize(&mut self, n: usize) {
        self.scale.resize(n, 0.0);
        self.cos_chi.resize(n, 0.0);
        self.weight.resize(n, 0.0);
    }
}

/// e^(−x) for x ∈ [0, 64] in f32 without branches: x = k ln 2 + r,
/// |r| ≤ ln 2/2, e^(−r) by Horner on its Taylor series to r⁷ (remainder
/// < 6e-9), 2^(−k) from exponent bits. Relative error ≤ 3u.
#[inline(always)]
fn exp_neg(x: f32) -> f32 {
    // ln 2 = LN_2_HI + LN_2_LO with k·LN_2_HI exact for k < 2⁹ (Cephes).
    const LN_2_HI: f32 = 0.693_359_4;
    const LN_2_LO: f32 = -2.121_944_4e-4;
    const SHIFTER: f32 = 12_582_912.0; // 1.5·2²³
    let x = min(max(x, 0.0), MAX_EXPONENT_F32);
    let shifted = x * std::f32::consts::LOG2_E + SHIFTER;
    let k = shifted - SHIFTER;
    // The integer k sits in the low mantissa bits of `shifted`.
    let k_bits = shifted.to_bits().wrapping_sub(SHIFTER.to_bits());
    let r = (k * LN_2_HI - x) + k * LN_2_LO;
    let mut p = 1.0 / 5040.0f32;
    for c in [
        1.0 / 720.0,
        1.0 / 120.0,
        1.0 / 24.0,
        1.0 / 6.0,
        0.5,
        1.0,
        1.0,
    ] {
        p = p.mul_add(r, c);
    }
    // k ∈ [0, 126]: exponent field 127 − k ≥ 1, a normal number.
    p * f32::from_bits((127u32.wrapping_sub(k_bits)) << 23)
}

/// min and max as one compare and blend each (`f32::min` also orders NaN,
/// which these lanes do not need: a NaN lobe fails certification anyway).
#[inline(always)]
fn min(a: f32, b: f32) -> f32 {
    if a < b {
        a
    } else {
        b
    }
}

#[inline(always)]
fn max(a: f32, b: f32) -> f32 {
    if a > b {
        a
    } else {
        b
    }
}

#[inline(always)]
fn select(condition: bool, yes: f32, no: f32) -> f32 {
    let mask = (condition as u32).wrapping_neg();
    f32::from_bits((yes.to_bits() & mask) | (no.to_bits() & !mask))
}

/// One lane: the same equations as [`super::batch`]'s lobe (and so as
/// [`super::brdf::lobe`]), in f32, with its bound β.
#[inline(always)]
fn lane<const PHYSICAL: bool, const PRE: bool>(
    p: &LaneParams,
    [h_par, h_perp, h_z, cos_l, cos_v, transmit]: [f32; 6],
) -> (f32, f32, f32) {
    // The tangential half vector in the stroke frame over m∥, m⊥ (under a
    // varnish, of the refracted pair: its tangential part carries 1/n_v).
    let (a, b) = (h_par * p.inv_m_par, h_perp * p.inv_m_perp);
    let t2 = h_par.mul_add(h_par, h_perp * h_perp);
    let valid = h_z > 0.0;
    let h_z2 = h_z * h_z;
    let inv_h_z2 = 1.0 / select(valid, h_z2, 1.0);
    let norm2 = t2 + h_z2;
    let weighted = a.mul_add(a, b * b);
    let x = weighted * inv_h_z2;
    let sec2 = norm2 * inv_h_z2;
    let d_factor = if PHYSICAL {
        p.d_norm
    } else {
        // 1/m(β)² = (h∥²/m∥² + h⊥²/m⊥²)/|h_t|².
        let tilted = t2 > 0.0;
        select(
            tilted,
            weighted / select(tilted, t2, 1.0),
            p.inv_m2_at_normal,
        )
    };
    let d = exp_neg(x) * (sec2 * sec2) * d_factor;
    // G = min(1, k cos θ, k cos ψ) with k = 4h_z/|h|² (Eq. 18), and
    // G/(cos ψ cos θ) = min(1/d₁, 4h_z/d₂) = min(d₂, 4h_z d₁)/(d₁ d₂) with
    // d₁ = cos ψ cos θ, d₂ = |h|² max(cos ψ, cos θ): one division, the
    // divider being what limits these lanes. d₁ is raised to 1e-18 so that the
    // 90° limit 4h_z/d₂ comes out (1/d₁ > 1e18 exceeds 4h_z/d₂ ≤ 8/h_z² once
    // h_z ≥ 1e-6; smaller h_z are flagged), and d₁ d₂ stays a normal f32.
    let four_h_z = 4.0 * h_z;
    let geometric = if PRE {
        // Refracted input: the cosines and h_z are the varnish's, and the
        // transmittance factors come computed.
        if PHYSICAL {
            let d1 = max(cos_l * cos_v, 1e-18);
            let d2 = norm2 * max(cos_l, cos_v);
            transmit * (min(d2, four_h_z * d1) / (d1 * d2))
        } else {
            let g = min(min(norm2, four_h_z * cos_v), four_h_z * cos_l) / select(valid, norm2, 1.0);
            transmit * g
        }
    } else {
        let d1 = max(cos_l * cos_v, 1e-18);
        let d2 = norm2 * max(cos_l, cos_v);
        min(d2, four_h_z * d1) / (d1 * d2)
    };
    // What the counted bound does not cover gets β = ∞: a half vector
    // within 1e-6 of the horizon, or an exponent past exp_neg's clamp.
    let covered = (h_z >= 1e-6) & (x <= MAX_EXPONENT_F32);
    let scale = select(valid, p.prefactor * d * geometric, 0.0);
    let cos_chi = min(0.5 * norm2.sqrt(), 1.0);
    // β = 0 marks the lanes that are zero by construction (h_z ≤ 0).
    let beta = select(
        valid,
        select(covered, p.c1.mul_add(x, p.c0), f32::INFINITY),
        0.0,
    );
    (scale, cos_chi, beta)
}

#[multiversion::multiversion(targets(
    "x86_64+avx512f+avx512dq+avx512vl+avx2+fma",
    "x86_64+avx2+fma",
    "aarch64+neon"
))]
fn lobes_dispatch<'a>(
    p: &LaneParams,
    fit_bound: f64,
    lanes: FastPairsSlice<'a>,
    out: &mut LaneLobes,
    upper: &mut [f32],
) {
    match (p.physical, p.prerefracted) {
        (true, true) => lobes_loop::<true, true>(p, fit_bound, lanes, out, upper),
        (false, true) => lobes_loop::<false, true>(p, fit_bound, lanes, out, upper),
        (true, false) => lobes_loop::<true, false>(p, fit_bound, lanes, out, upper),
        (false, false) => lobes_loop::<false, false>(p, fit_bound, lanes, out, upper),
    }
}

/// A block's lane inputs, each column cut to the block's length (so that
/// indexing them needs no bounds checks in the lane loops); the transmittance
/// product only where the scene has it.
struct Columns<'a, const PRE: bool> {
    h: [&'a [f32]; 3],
    cos_light: &'a [f32],
    cos_view: &'a [f32],
    transmit: &'a [f32],
}

impl<'a, const PRE: bool> Columns<'a, PRE> {
    #[inline(always)]
    fn new(lanes: FastPairsSlice<'a>) -> Self {
        let n = lanes.len();
        let [xs, ys, zs] = lanes.h;
        Columns {
            h: [&xs[..n], &ys[..n], &zs[..n]],
            cos_light: &lanes.cos_light[..n],
            cos_view: &lanes.cos_view[..n],
            transmit: if PRE { &lanes.transmit[..n] } else { &[] },
        }
    }

    /// The inputs of [`lane`] for lane `i`.
    #[inline(always)]
    fn at(&self, i: usize) -> [f32; 6] {
        [
            self.h[0][i],
            self.h[1][i],
            self.h[2][i],
            self.cos_light[i],
            self.cos_view[i],
            if PRE { self.transmit[i] } else { 1.0 },
        ]
    }
}

/// The lanes, and their certification: a lane is certified when its bound
/// β + ε_F is within [`LANE_BUDGET`] and its lobe is zero by construction
/// or a normal f32 away from underflow. Otherwise `upper` bounds its exact
/// values — scale·(1 + bound) since F ≤ 1; clamped exponents and underflow
/// only overestimate — or is ∞ when nothing is known.
#[inline(always)]
fn lobes_loop<const PHYSICAL: bool, const PRE: bool>(
    p: &LaneParams,
    fit_bound: f64,
    lanes: FastPairsSlice<'_>,
    out: &mut LaneLobes,
    upper: &mut [f32],
) {
    let limits = Limits::new(fit_bound);
    let n = lanes.len();
    let columns = Columns::<PRE>::new(lanes);
    let (scale, cos_chi, weight) = (
        &mut out.scale[..n],
        &mut out.cos_chi[..n],
        &mut out.weight[..n],
    );
    let upper = &mut upper[..n];
    for i in 0..n {
        let (s, c, beta) = lane::<PHYSICAL, PRE>(p, columns.at(i));
        let (w, u) = limits.certify(s, beta);
        scale[i] = s;
        cos_chi[i] = c;
        weight[i] = w;
        upper[i] = u;
    }
}

/// The certification's limits, rounded towards safety: the fit's bound up,
/// the budget down.
#[derive(Clone, Copy)]
struct Limits {
    fit_bound: f32,
    budget: f32,
}

impl Limits {
    fn new(fit_bound: f64) -> Self {
        Limits {
            fit_bound: (fit_bound * (1.0 + 1e-6)) as f32,
            budget: (LANE_BUDGET * (1.0 - 1e-6)) as f32,
        }
    }

    /// (weight, upper) of a lane whose lobe is `s` with bound β: see
    /// [`lobes_loop`].
    #[inline(always)]
    fn certify(self, s: f32, beta: f32) -> (f32, f32) {
        let bound = beta + self.fit_bound;
        // A zero is certified only where the lobe vanishes by construction
        // (β = 0); a zero or a tiny value from underflow is not, since the
        // exact value may be all the request has (its largest).
        let structural_zero = (s == 0.0) & (beta == 0.0);
        let normal = structural_zero | ((s >= SMALLEST_CERTIFIED) & s.is_finite());
        let certified = normal & (bound <= self.budget);
        let known = s.is_finite() & !bound.is_nan();
        let above = s * (1.0 + min(bound, 1.0)) * (1.0 + 1e-6) + SMALLEST_CERTIFIED;
        (
            select(certified, (1.0 - LANE_BUDGET) as f32, 0.0),
            select(certified, 0.0, select(known, above, f32::INFINITY)),
        )
    }
}

/// One wavelength with a fit: the lanes, F and the certification in one
/// loop (nothing stored between them); returns the largest lower bound as
/// [`fresnel_loop`] does.
#[multiversion::multiversion(targets(
    "x86_64+avx512f+avx512dq+avx512vl+avx2+fma",
    "x86_64+avx2+fma",
    "aarch64+neon"
))]
fn fused_dispatch<'a>(
    p: &LaneParams,
    fit_bound: f64,
    fit: &FresnelFit,
    lanes: FastPairsSlice<'a>,
    out: &mut [f32],
    upper: &mut [f32],
) -> f32 {
    let args = (p, fit_bound, fit, lanes, out, upper);
    match (p.physical, p.prerefracted) {
        (true, true) => fused_degree::<true, true>(args),
        (false, true) => fused_degree::<false, true>(args),
        (true, false) => fused_degree::<true, false>(args),
        (false, false) => fused_degree::<false, false>(args),
    }
}

/// The arguments of [`fused_dispatch`], passed on.
type FusedArgs<'a, 'b> = (
    &'a LaneParams,
    f64,
    &'a FresnelFit,
    FastPairsSlice<'b>,
    &'a mut [f32],
    &'a mut [f32],
);

#[inline(always)]
fn fused_degree<const PHYSICAL: bool, const PRE: bool>(
    (p, fit_bound, fit, lanes, out, upper): FusedArgs<'_, '_>,
) -> f32 {
    let a = fit.coefficients();
    let limits = Limits::new(fit_bound);
    match fit.degree() {
        8 => fused_loop::<PHYSICAL, PRE, 8>(p, limits, a, lanes, out, upper),
        12 => fused_loop::<PHYSICAL, PRE, 12>(p, limits, a, lanes, out, upper),
        16 => fused_loop::<PHYSICAL, PRE, 16>(p, limits, a, lanes, out, upper),
        24 => fused_loop::<PHYSICAL, PRE, 24>(p, limits, a, lanes, out, upper),
        _ => fused_loop::<PHYSICAL, PRE, 32>(p, limits, a, lanes, out, upper),
    }
}

#[inline(always)]
fn fused_loop<const PHYSICAL: bool, const PRE: bool, const D: usize>(
    p: &LaneParams,
    limits: Limits,
    a: &[f32; MAX_DEGREE + 1],
    lanes: FastPairsSlice<'_>,
    out: &mut [f32],
    upper: &mut [f32],
) -> f32 {
    let n = lanes.len();
    let columns = Columns::<PRE>::new(lanes);
    let (out, upper) = (&mut out[..n], &mut upper[..n]);
    let mut largest_bits = 0u32;
    for i in 0..n {
        let (s, c, beta) = lane::<PHYSICAL, PRE>(p, columns.at(i));
        let (w, u) = limits.certify(s, beta);
        let v = s * clenshaw::<D>(a, c);
        out[i] = v;
        upper[i] = u;
        let lower = select(w > 0.0, v * w, 0.0);
        largest_bits = largest_bits.max(lower.to_bits());
    }
    f32::from_bits(largest_bits)
}

#[multiversion::multiversion(targets(
    "x86_64+avx512f+avx512dq+avx512vl+avx2+fma",
    "x86_64+avx2+fma",
    "aarch64+neon"
))]
fn fresnel_dispatch(fit: &FresnelFit, lobes: &LaneLobes, out: &mut [f32]) -> f32 {
    let a = fit.coefficients();
    match fit.degree() {
        8 => fresnel_loop::<8>(a, lobes, out),
        12 => fresnel_loop::<12>(a, lobes, out),
        16 => fresnel_loop::<16>(a, lobes, out),
        24 => fresnel_loop::<24>(a, lobes, out),
        _ => fresnel_loop::<32>(a, lobes, out),
    }
}

/// `out[i]` = scale · F_fit(cos χ); returns the largest lower bound
/// (value · weight) over the certified lanes, as the largest bit pattern —
/// the bounds are ≥ 0, whose bits order like the numbers, and an integer
/// maximum vectorises where a float one does not.
#[inline(always)]
fn fresnel_loop<const D: usize>(
    a: &[f32; MAX_DEGREE + 1],
    lobes: &LaneLobes,
    out: &mut [f32],
) -> f32 {
    let n = out.len();
    let (cos_chi, scale, weight) = (&lobes.cos_chi[..n], &lobes.scale[..n], &lobes.weight[..n]);
    let mut largest_bits = 0u32;
    for i in 0..n {
        let v = scale[i] * clenshaw::<D>(a, cos_chi[i]);
        out[i] = v;
        let lower = select(weight[i] > 0.0, v * weight[i], 0.0);
        largest_bits = largest_bits.max(lower.to_bits());
    }
    f32::from_bits(largest_bits)
}

// The fit module's degrees are the ones dispatched above.
const _: () = assert!(fresnel_fit::DEGREES.len() == 5 && fresnel_fit::MAX_DEGREE == 32);

#[cfg(test)]
mod tests {
    use super::*;
    use crate::model::geometry::uniform_pairs;

    /// Directions uniform over the hemisphere, plus grazing and mirror pairs.
    fn pairs(count: usize, seed: u64) -> Vec<Pair> {
        let mut out = uniform_pairs(count, seed);
        for psi in [0.0, 1e-6, 30.0, 60.0, 89.0, 90.0 - 1e-6, 90.0] {
            for theta in [0.0, 30.0, 60.0, 89.9, 90.0] {
                for phi in [0.0, 1e-7, 90.0, 180.0] {
                    out.push(Pair::in_plane_deg(psi, theta, phi));
                }
            }
        }
        out
    }

    /// The promise of the module documentation, checked value by value.
    fn assert_within_promise(fast: &[f64], exact: &[f64], what: &str) {
        let largest = exact.iter().copied().fold(0.0, f64::max);
        for (i, (&f, &e)) in fast.iter().zip(exact).enumerate() {
            assert!(f.is_finite() && f >= 0.0, "{what}: value {i} = {f}");
            let allowed = REL_ERROR
                * if e >= NEGLIGIBLE * largest {
                    e
                } else {
                    largest
                };
            assert!(
                (f - e).abs() <= allowed,
                "{what}: value {i}: fast {f:e}, exact {e:e} (largest {largest:e})"
            );
        }
    }

    #[test]
    fn fast_is_within_its_promise_of_exact() {
        let ps = pairs(4000, 0x2545_F491_4F6C_DD1D);
        let spectra: [&[(f64, f64)]; 3] = [
            &[(0.2, 3.0)],
            &[(0.49, 4.86), (1.5, 1.9), (0.05, 2.0)],
            // A near-lossless wavelength, evaluated exactly, beside a metal.
            &[(1.0, 0.0), (2.29, 3.37)],
        ];
        for model in [Model::Physical, Model::Paper] {
            for n_v in [None, Some(1.5)] {
                for r in [
                    Roughness::anisotropic(0.2, 0.3, 0.0),
                    Roughness::anisotropic(0.05, 0.4, 30.0),
                    Roughness::isotropic(1e-3),
                    Roughness::isotropic(1.0),
                ] {
                    for spectrum in spectra {
                        let indices: Vec<FresnelIndex> = spectrum
                            .iter()
                            .map(|&(n, k)| FresnelIndex::relative(n, k, n_v.unwrap_or(1.0)))
                            .collect();
                        let scene = FastScene::new(&r, model, n_v, &indices);
                        let nl = indices.len();
                        let mut fast = vec![0.0; ps.len() * nl];
                        scene.evaluate(&ps, &mut fast);
                        let mut exact = vec![0.0; ps.len() * nl];
                        for (p, row) in ps.iter().zip(exact.chunks_mut(nl)) {
                            scene.exact_row(p, row);
                        }
                        assert_within_promise(
                            &fast,
                            &exact,
                            &format!("{model:?} {n_v:?} {r:?} {spectrum:?}"),
                        );
                    }
                }
            }
        }
    }

    #[test]
    fn dispersive_varnish_is_within_the_promise_and_matches_the_exact_path() {
        use crate::model::{IndexSamples, SpectralTerms, Varnish, VarnishIndex};
        let ps = pairs(3000, 0x5DEE_CE66_D1CE_4E5B);
        let varnish = Varnish {
            index: VarnishIndex::Cauchy {
                a: 1.5,
                b_um2: 0.01,
            },
        };
        let samples = IndexSamples {
            wavelengths_nm: vec![400.0, 550.0, 700.0],
            n: vec![0.49, 0.96, 1.83],
            kappa: vec![4.86, 6.69, 8.31],
        };
        let terms = SpectralTerms::new(&samples, Some(&varnish));
        assert_eq!(terms.varnish_kind(), "dispersive");
        let (n_v, indices) = terms.per_wavelength();
        for model in [Model::Physical, Model::Paper] {
            let r = Roughness::anisotropic(0.1, 0.3, 20.0);
            let fits = indices.iter().map(|&i| FresnelFit::new(i)).collect();
            let scene = FastScene::with_varnish(&r, model, n_v.clone(), &indices, fits);
            let mut fast = vec![0.0; ps.len() * 3];
            scene.evaluate(&ps, &mut fast);
            let mut exact = vec![0.0; ps.len() * 3];
            for (p, row) in ps.iter().zip(exact.chunks_mut(3)) {
                scene.exact_row(p, row);
                // exact_row is the exact path's value.
                let mut want = [0.0; 3];
                terms.accumulate(p, &r, model, 1.0, &mut want);
                assert_eq!(row, &want[..]);
            }
            assert_within_promise(&fast, &exact, &format!("dispersive {model:?}"));
        }
    }

    /// Found by the property test: a request whose only value (1.4e-51)
    /// underflows f32. Its zero lane must not be certified as a zero by
    /// construction; it is recomputed, being the request's largest.
    #[test]
    fn a_value_below_f32_range_is_recomputed_not_certified_as_zero() {
        use crate::model::{IndexSamples, SpectralTerms, Varnish, VarnishIndex};
        let r = Roughness::anisotropic(5.0, 3.527945080031028e-4, -99.85857129495335);
        let varnish = Varnish {
            index: VarnishIndex::Constant(2.443287573412699),
        };
        let samples = IndexSamples {
            wavelengths_nm: vec![550.0],
            n: vec![0.02],
            kappa: vec![9.613255956895113],
        };
        let terms = SpectralTerms::new(&samples, Some(&varnish));
        let (n_v, indices) = terms.per_wavelength();
        let fits = indices.iter().map(|&i| FresnelFit::new(i)).collect();
        let scene = FastScene::with_varnish(&r, Model::Physical, n_v, &indices, fits);
        let ps = [Pair::in_plane_deg(
            89.999999,
            89.999999,
            -10.554963326191043,
        )];
        let mut exact = [0.0];
        scene.exact_row(&ps[0], &mut exact);
        assert!(exact[0] > 0.0 && exact[0] < 1e-45, "exact {:e}", exact[0]);
        let mut fast = [0.0];
        assert_eq!(scene.evaluate(&ps, &mut fast), 1);
        assert_eq!(fast, exact);
    }

    /// A lane is certified where its counted bound allows, and never past
    /// exp_neg's clamp, where the clamped lobe only bounds the value.
    #[test]
    fn clamped_exponents_are_not_certified() {
        let r = Roughness::isotropic(0.05);
        let index = FresnelIndex::new(0.2, 3.0);
        let scene = FastScene::new(&r, Model::Physical, None, &[index]);
        // tan²θ_h / m² = x: just past the clamp, and well within the bound.
        for (x, certified) in [(64.5, false), (5.0, true)] {
            let theta_h = (x * 0.05f64 * 0.05).sqrt().atan().to_degrees();
            // In the plane, with H tilted by θ_h towards the view.
            let p = Pair::in_plane_deg(30.0 - theta_h, 30.0 + theta_h, 0.0);
            let (mut fast, mut exact) = ([0.0], [0.0]);
            scene.exact_row(&p, &mut exact);
            // A geometry alone in its request is recomputed unless certified.
            assert_eq!(
                scene.evaluate(&[p], &mut fast),
                usize::from(!certified),
                "x = {x}"
            );
            assert_within_promise(&fast, &exact, &format!("x = {x}"));
        }
    }

    #[test]
    fn float32_keeps_the_promise_only_where_negligible_values_stay_normal() {
        assert!(float32_keeps_promise(0.0));
        assert!(float32_keeps_promise(1.0));
        assert!(float32_keeps_promise(1.2e-32));
        assert!(!float32_keeps_promise(1.1e-32));
        assert!(!float32_keeps_promise(1.4e-51));
        assert!(!float32_keeps_promise(1e39));
    }

    /// The f32 threshold decides exactly as the f64 comparison it replaces.
    #[test]
    fn the_f32_threshold_is_the_f64_comparison() {
        for largest in [0.0, 1e-300, 3.0e-33, 1.0, 0.1, 7.3e12, 1e300, f64::INFINITY] {
            let t = NEGLIGIBLE * largest;
            let t32 = negligible_below(largest);
            for u in [
                0.0,
                t32,
                f32::from_bits(t32.to_bits().saturating_add(1)),
                t as f32,
                1e-30,
                1.0,
                f32::INFINITY,
                f32::NAN,
            ] {
                let want = u.is_nan() || u as f64 > t;
                assert_eq!(
                    needs_exact(u, largest),
                    want,
                    "u = {u:e}, largest = {largest:e}"
                );
            }
        }
    }

    #[test]
    fn exp_neg_is_within_three_units_of_f32_rounding() {
        for i in 0..64_000 {
            let x = i as f32 * 1e-3;
            let want = (-(x as f64)).exp();
            let got = exp_neg(x) as f64;
            assert!((got - want).abs() <= 3.0 * F32_UNIT * want, "x = {x}");
        }
    }
}
