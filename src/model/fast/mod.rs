//! `precision: "fast"`: the BRDF of many geometries in f32 lanes, with F
//! from a per-wavelength Chebyshev fit ([`super::fresnel_fit`]), and a
//! **certified** error: every lane carries a bound on its own relative
//! error, and lanes whose bound is too large are handed back to be
//! recomputed by the exact path.
//!
//! # The promise
//!
//! Against `precision: "exact"`, every value v of a request satisfies
//! |v_fast − v| ≤ [`REL_ERROR`] · v, except values below [`NEGLIGIBLE`] of
//! the request's largest, M, which satisfy |v_fast − v| ≤ REL_ERROR · M.
//!
//! # How it is kept
//!
//! The lanes evaluate the one lobe of [`mod@super::lobe`] in f32
//! ([`super::lobe::lobe`]`::<f32, …>`), from stage 1 of the lobe computed in
//! f64 (the stroke frame; under a varnish the refraction and the
//! transmittances, at each wavelength's n_v when it disperses) and rounded
//! once ([`FastPairs`]). Counting first-order roundings of u = 2⁻²⁴
//! through the operations of that formulation gives a relative bound
//! β = (C₀ + C₁x)·u per lane, x being the Beckmann exponent (its relative
//! error C₁u becomes an absolute error C₁u·x of the exponent, and so a
//! relative error of e^−x):
//!
//! | scene     | C₀  | C₁ | where (first-order counts; each input rounds once, each operation once) |
//! |-----------|-----|----|------------------------------------------------------------------------|
//! | bare      | 72  | 13 | x = (a² + b²)/h_z² ([`super::distribution::Beckmann::eval`]): a = h∥/m∥ 3 (h∥ and 1/m∥ round once each), a² 7, a² + b² 8 (one fused rounding), h_z² 3, 1/h_z² 4, x 13. Value: exp 3, sec²θ_h = \|h\|²/h_z² 10, sec⁴ 21, D 27, G/(cos ψ cos θ) ([`super::geometry::HalfVector::g_over_cosines`]: d₁ 3, d₂ 7, d₁d₂ 11, the quotient 19), prefactor and products 3, F's product 1: 50, with 22 to spare; the paper's 1/m(β)² adds 12 (within the spare); isotropic roughness takes fewer roundings on the same path |
//! | varnish   | 80  | 13 | as bare, from the refracted pair; it and the transmittance factor are computed in f64 and rounded once; the factor's product adds 2; the paper's G itself ([`super::geometry::HalfVector::g`]) takes 11 instead of 19; a dispersive varnish refracts each block in f64 at every wavelength's n_v |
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
//! `tests/fast.rs`, the property tests and the stability suite check it.

mod lanes;

pub use lanes::{FastPairs, FastPairsSlice};

use lanes::{
    append, fresnel_dispatch, fused_dispatch, lobes_dispatch, rows_dispatch, LaneLobes, Lanes,
    SpectralSeries,
};

use super::batch;
use super::brdf::Model;
use super::distribution::Roughness;
use super::fresnel::{accumulate_fresnel_batch, fresnel, FresnelIndex};
use super::fresnel_fit::FresnelFit;
use super::geometry::{BlockPairs, Pair, PairSource};
use super::lobe::LobeSetup;
use super::overlay::Overlay;
use super::real::Real;
use crate::parallel::Executor;
use std::sync::atomic::{AtomicBool, Ordering};

/// The relative error `"fast"` promises (see the module documentation).
pub const REL_ERROR: f64 = 2e-5;
/// Values below this fraction of a request's largest are held to
/// [`REL_ERROR`] of the largest instead of their own size.
pub const NEGLIGIBLE: f64 = 1e-6;
/// Largest certified per-lane bound: the promise less a margin for what
/// first-order counting leaves out.
pub const LANE_BUDGET: f64 = 1.6e-5;
/// Lanes whose value is below this (f32 near underflow) are not certified.
/// Exponents past [`crate::model::real::Real::MAX_EXPONENT`] (64 in f32,
/// e^−64 ≈ 1.6e-28) are clamped, which keeps D and D times the prefactor
/// normal f32s (1/(π m∥ m⊥) ≥ 3.2e-5 and 1/m(β)² ≥ 1e-4 for m ≤ 100, the
/// prefactor ≥ 1/(4 n_v²)), so that the only product that can underflow is
/// a lane's last, which rounds monotonically: a clamped value still bounds
/// the exact one from above, and such lanes are never certified.
const SMALLEST_CERTIFIED: f32 = 1e-30;

/// What a request needs for the fast path: the lobes and, per wavelength,
/// F's fit or `None` where F has to be exact.
#[derive(Debug, Clone)]
pub struct FastScene {
    /// The lobe: one, or one per wavelength under a dispersive varnish.
    setups: Vec<LobeSetup>,
    /// Their lanes' constants, in the same order.
    lanes: Vec<Lanes>,
    fits: Vec<Option<FresnelFit>>,
    /// The exact indices, for wavelengths without a fit.
    indices: Vec<FresnelIndex>,
    roughness: Roughness,
    model: Model,
    /// The varnish index per wavelength (`None`: bare metal).
    n_v: Vec<Option<f64>>,
    /// The largest ε_F of the fitted wavelengths.
    fit_bound: f64,
    /// Layers and print over the metal, applied in f64 to each block's
    /// values ([`Self::evaluate_block`]).
    overlay: Option<Overlay>,
    /// Every wavelength's series side by side, for a spectrum per geometry
    /// at once: with one lobe, more than one wavelength and a fit at each.
    series: Option<SpectralSeries>,
}

/// Geometries per block: the block's arrays (≈ 60 bytes a lane) stay in L1.
pub const BLOCK: usize = 512;
/// Geometries per tile of F's columns at many wavelengths: 64 × 4 bytes a
/// wavelength, 20 kB at 81, stay in L1 while they are written out as rows.
const SUB: usize = 64;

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

/// The smallest f32 at or above `x` (an upper bound stays one when it is
/// rounded to f32; ∞ past f32's range).
fn f32_at_or_above(x: f64) -> f32 {
    let rounded = x as f32;
    if (rounded as f64) < x {
        rounded.next_up()
    } else {
        rounded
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
        // One lobe, or one per wavelength under a dispersive varnish (whose
        // lanes are refracted per wavelength).
        let setups: Vec<LobeSetup> = if constant {
            vec![LobeSetup::new(
                roughness,
                model,
                n_v.first().copied().flatten(),
            )]
        } else {
            n_v.iter()
                .map(|&n| LobeSetup::new(roughness, model, n))
                .collect()
        };
        let fit_bound = fits
            .iter()
            .flatten()
            .map(|f| f.rel_error_bound)
            .fold(0.0, f64::max);
        let all_fitted: Option<Vec<&FresnelFit>> = fits.iter().map(Option::as_ref).collect();
        let series = all_fitted
            .filter(|f| constant && f.len() > 1)
            .map(|f| SpectralSeries::new(&f));
        FastScene {
            series,
            lanes: setups.iter().map(Lanes::new).collect(),
            setups,
            fits,
            indices: indices.to_vec(),
            roughness: *roughness,
            model,
            n_v,
            fit_bound,
            overlay: None,
        }
    }

    /// This scene with layers and a print over the metal (`None`: none).
    /// The promise holds unchanged: m and w are computed in f64, a
    /// certified value v (within β of its exact value) becomes m·v + w,
    /// within β of m·v_exact + w since m, w ≥ 0; an uncertain one's bound
    /// becomes m·upper + w.
    pub fn with_overlay(mut self, overlay: Option<Overlay>) -> Self {
        self.overlay = overlay;
        self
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
        let lower = self.evaluate_metal_block(pairs, lanes, out, upper, scratch);
        match &self.overlay {
            None => lower,
            Some(overlay) => overlay_block(overlay, pairs, out, upper),
        }
    }

    /// [`Self::evaluate_block`] for the metal alone.
    fn evaluate_metal_block(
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
        if self.setups.len() > 1 {
            return self.evaluate_dispersive(pairs, lanes, out, upper, scratch);
        }
        let Scratch {
            lobes,
            column,
            exact,
            ..
        } = scratch;
        let params = &self.lanes[0];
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
        if let Some(series) = &self.series {
            // Every wavelength fitted: each geometry's spectrum at once,
            // written as its row.
            return rows_dispatch(series, lobes, 0, out) as f64;
        }
        let mut largest_lower = 0.0f64;
        // The fitted wavelengths, SUB geometries at a time: each one's
        // column of F into an L1-sized tile, then the tile written out as
        // the geometries' rows (contiguous f64 stores, where writing each
        // column straight into the rows would store to a new cache line
        // every value).
        let fitted: Vec<(usize, &FresnelFit)> = (self.fits.iter().enumerate())
            .filter_map(|(j, f)| f.as_ref().map(|f| (j, f)))
            .collect();
        if !fitted.is_empty() {
            column.resize(SUB * fitted.len(), 0.0);
            for start in (0..n).step_by(SUB) {
                let m = SUB.min(n - start);
                for (c, (_, fit)) in fitted.iter().enumerate() {
                    let tile = &mut column[c * SUB..c * SUB + m];
                    let lower = fresnel_dispatch(fit, lobes, start, tile);
                    largest_lower = largest_lower.max(lower as f64);
                }
                for i in 0..m {
                    let row = &mut out[(start + i) * nl..][..nl];
                    for (c, &(j, _)) in fitted.iter().enumerate() {
                        row[j] = column[c * SUB + i] as f64;
                    }
                }
            }
        }
        // The wavelengths without a fit exactly, through the f64 batch path.
        if fitted.len() < nl {
            let lobes = batch::lobes(pairs, &self.roughness, self.model, self.n_v[0]);
            for j in (0..nl).filter(|&j| self.fits[j].is_none()) {
                largest_lower =
                    largest_lower.max(exact_column(&lobes, self.indices[j], exact, out, j, nl));
            }
        }
        largest_lower
    }

    /// One wavelength with a fit, from prepared lanes, into f32 `out`: the
    /// lanes alone (for benchmarks against f32 peers). `upper` as in
    /// [`Self::evaluate_block`]; returns the largest certified lower bound,
    /// or `None` unless the scene has exactly one wavelength, with a fit, no
    /// dispersive varnish and nothing over the metal.
    pub fn evaluate_lanes(
        &self,
        lanes: FastPairsSlice<'_>,
        out: &mut [f32],
        upper: &mut [f32],
    ) -> Option<f32> {
        let ([params], [Some(fit)], None) = (&self.lanes[..], &self.fits[..], &self.overlay) else {
            return None;
        };
        Some(fused_dispatch(
            params,
            self.fit_bound,
            fit,
            lanes,
            out,
            upper,
        ))
    }

    /// Appends the lanes of `pairs` to `lanes` (under a dispersive varnish,
    /// refracted for the first wavelength; `evaluate_dispersive` refracts
    /// them for the others in turn).
    pub fn extend_lanes(&self, lanes: &mut FastPairs, pairs: &[Pair]) {
        append(lanes, &self.setups[0], pairs);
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
            ..
        } = scratch;
        column.resize(n, 0.0);
        upper_one.resize(n, 0.0);
        upper.fill(0.0);
        let mut largest_lower = 0.0f64;
        for (j, fit) in self.fits.iter().enumerate() {
            match fit {
                Some(fit) => {
                    // `lanes` carry the first wavelength's refraction.
                    let lanes = if j == 0 {
                        lanes
                    } else {
                        refracted.clear();
                        append(refracted, &self.setups[j], pairs);
                        refracted.slice(0..n)
                    };
                    let lower = fused_dispatch(
                        &self.lanes[j],
                        self.fit_bound,
                        fit,
                        lanes,
                        column,
                        upper_one,
                    );
                    largest_lower = largest_lower.max(lower as f64);
                    for i in 0..n {
                        out[i * nl + j] = column[i] as f64;
                        upper[i] = Real::max(upper[i], upper_one[i]);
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
        if let [setup] = &self.setups[..] {
            // One lobe for every wavelength.
            if let Some(l) = setup.exact(pair) {
                for (slot, &index) in row.iter_mut().zip(&self.indices) {
                    *slot = l.scale * fresnel(l.cos_chi, index);
                }
            }
        } else {
            for ((slot, &index), setup) in row.iter_mut().zip(&self.indices).zip(&self.setups) {
                if let Some(l) = setup.exact(pair) {
                    *slot = l.scale * fresnel(l.cos_chi, index);
                }
            }
        }
        if let Some(overlay) = &self.overlay {
            overlay.apply_row(pair, row);
        }
    }

    /// Every geometry of `source` (pairs, or geometries made into pairs a
    /// block at a time) at every wavelength into `out` (row-major), on
    /// `executor`: blocks through the lanes, then, once the request's
    /// largest value is bounded from below, the exact recomputation of every
    /// uncertain geometry that is not provably negligible. Returns how many
    /// were recomputed, or `None` as soon as `cancel` is set.
    pub fn evaluate<S: PairSource>(
        &self,
        executor: Executor,
        source: &[S],
        out: &mut [f64],
        cancel: &AtomicBool,
    ) -> Option<usize> {
        let nl = self.indices.len();
        let cancelled = || cancel.load(Ordering::Relaxed);
        let mut upper = vec![0.0f32; source.len()];
        let lowers = executor.map_blocks2(
            source,
            BLOCK,
            (&mut *out, nl),
            (&mut upper, 1),
            || {
                (
                    Scratch::default(),
                    BlockPairs::default(),
                    FastPairs::default(),
                )
            },
            |(scratch, block_pairs, lanes), _, block, values, upper| {
                if cancelled() {
                    return 0.0;
                }
                let pairs = S::pairs(block, block_pairs);
                lanes.clear();
                self.extend_lanes(lanes, pairs);
                let lanes = lanes.slice(0..pairs.len());
                self.evaluate_block(pairs, lanes, values, upper, scratch)
            },
        );
        if cancelled() {
            return None;
        }
        let largest_lower = lowers.into_iter().fold(0.0, f64::max);
        let recomputed = executor.map_blocks2(
            source,
            BLOCK,
            (out, nl),
            (&mut upper, 1),
            BlockPairs::default,
            |block_pairs, _, block, values, upper| {
                let mut count = 0;
                if cancelled() {
                    return count;
                }
                let mut uncertain = Vec::new();
                for_each_needing_exact(upper, largest_lower, |i| uncertain.push(i));
                if !uncertain.is_empty() {
                    let pairs = S::pairs(block, block_pairs);
                    for &i in &uncertain {
                        self.exact_row(&pairs[i], &mut values[i * nl..][..nl]);
                    }
                    count = uncertain.len();
                }
                count
            },
        );
        (!cancelled()).then(|| recomputed.iter().sum())
    }
}

/// The overlay applied to a block of metal values `out` (rows of `pairs`)
/// and their bounds `upper`: each row becomes m·v + w ([`Overlay::apply_row`],
/// in f64), an uncertain row's bound m_max·upper + w_max rounded up to f32.
/// Where m = 0 at every wavelength the metal is hidden and the row is w
/// exactly, certified whatever the metal's lanes gave. Returns a lower bound
/// on the largest exact value of the certified rows: their largest value
/// less [`LANE_BUDGET`] of it.
fn overlay_block(overlay: &Overlay, pairs: &[Pair], out: &mut [f64], upper: &mut [f32]) -> f64 {
    let nl = out.len() / pairs.len().max(1);
    let mut lower = 0.0f64;
    for ((pair, row), up) in pairs.iter().zip(out.chunks_mut(nl)).zip(upper.iter_mut()) {
        let (m, w) = overlay.apply_row(pair, row);
        if *up != 0.0 && m == 0.0 {
            row.fill(0.0);
            overlay.apply_row(pair, row);
            *up = 0.0;
        }
        if *up == 0.0 {
            let largest = row.iter().fold(0.0f64, |a, &v| a.max(v));
            lower = lower.max(largest * (1.0 - LANE_BUDGET));
        } else {
            *up = f32_at_or_above(*up as f64 * m + w);
        }
    }
    lower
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

#[cfg(test)]
mod tests;
