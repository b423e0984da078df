//! The lanes of `precision: "fast"`: the lobe of [`crate::model::lobe`] in
//! f32 over structure-of-arrays blocks, F from its Chebyshev fit, and the
//! certification of each lane against the bound counted in
//! [`super`]'s table.

use super::{LANE_BUDGET, SMALLEST_CERTIFIED};
use crate::model::fresnel_fit::{self, clenshaw, FresnelFit, F32_UNIT, MAX_DEGREE};
use crate::model::geometry::Pair;
use crate::model::lobe::{lobe, LobeConsts, LobeInput, LobeKind, LobeSetup};
use crate::model::real::Real;

/// The lanes' input: the [`LobeInput`] of each pair (stage 1 of the lobe,
/// in f64: the stroke frame and, under a varnish, the refraction and the
/// transmittances), every component rounded once to f32,
/// structure-of-arrays: 20 bytes a pair (24 under a varnish), each
/// component contiguous so that a vector of them loads without
/// transposition — the f32 geometry an f32 renderer's BRDF starts from.
/// Made by [`super::FastScene::extend_lanes`] for that scene.
#[derive(Debug, Clone, Default)]
pub struct FastPairs {
    /// h∥, h⊥, h_z of h = L + E (under a constant varnish: of the refracted
    /// pair).
    h: [Vec<f32>; 3],
    cos_light: Vec<f32>,
    cos_view: Vec<f32>,
    /// Under a varnish only: the transmittance factor
    /// ([`LobeInput::transmit`]).
    transmit: Vec<f32>,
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
    pub(super) fn grow(&mut self, extra: usize, transmit: bool) -> ([&mut [f32]; 5], &mut [f32]) {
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

/// A borrowed run of [`FastPairs`] (a block).
#[derive(Debug, Clone, Copy)]
pub struct FastPairsSlice<'a> {
    pub(super) h: [&'a [f32]; 3],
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

/// The lanes' constants: the lobe's in f32, and the counted bound
/// β = (C₀ + C₁x)·u of this formulation (the table of [`super`]).
#[derive(Debug, Clone, Copy)]
pub(super) struct Lanes {
    pub(super) kind: LobeKind,
    consts: LobeConsts<f32>,
    c0: f32,
    c1: f32,
}

impl Lanes {
    pub(super) fn new(setup: &LobeSetup) -> Self {
        let kind = setup.kind();
        // The counts of the module documentation's table.
        let (c0, c1) = if kind.varnished {
            (80.0, 13.0)
        } else {
            (72.0, 13.0)
        };
        Lanes {
            kind,
            consts: setup.consts::<f32>(),
            c0: (c0 * F32_UNIT) as f32,
            c1: (c1 * F32_UNIT) as f32,
        }
    }
}

/// Appends stage 1 of `setup`'s lobe for `pairs` (in f64, rounded once) to
/// `lanes`.
pub(super) fn append(lanes: &mut FastPairs, setup: &LobeSetup, pairs: &[Pair]) {
    let (columns, transmit) = lanes.grow(pairs.len(), setup.kind().varnished);
    fill_dispatch(setup, pairs, columns, transmit);
}

#[multiversion::multiversion(targets(
    "x86_64+avx512f+avx512dq+avx512vl+avx2+fma",
    "x86_64+avx2+fma",
    "aarch64+neon"
))]
fn fill_dispatch(setup: &LobeSetup, pairs: &[Pair], out: [&mut [f32]; 5], transmit: &mut [f32]) {
    if setup.kind().varnished {
        fill_loop::<true>(setup, pairs, out, transmit)
    } else {
        fill_loop::<false>(setup, pairs, out, transmit)
    }
}

#[inline(always)]
fn fill_loop<const VARNISHED: bool>(
    setup: &LobeSetup,
    pairs: &[Pair],
    out: [&mut [f32]; 5],
    transmit: &mut [f32],
) {
    let n = pairs.len();
    let [h_par, h_perp, h_z, cos_l, cos_v] = out;
    let (h_par, h_perp, h_z) = (&mut h_par[..n], &mut h_perp[..n], &mut h_z[..n]);
    let (cos_l, cos_v) = (&mut cos_l[..n], &mut cos_v[..n]);
    let transmit = if VARNISHED {
        &mut transmit[..n]
    } else {
        &mut []
    };
    for i in 0..n {
        let input = setup.input_of::<VARNISHED>(&pairs[i]).rounded::<f32>();
        h_par[i] = input.h_par;
        h_perp[i] = input.h_perp;
        h_z[i] = input.h_z;
        cos_l[i] = input.cos_light;
        cos_v[i] = input.cos_view;
        if VARNISHED {
            transmit[i] = input.transmit;
        }
    }
}

/// One lane: the lobe (the formulation of [`crate::model::lobe::lobe`], in
/// f32, with the stroke frame kept for isotropic roughness too, which the
/// count covers) and its bound β. What the count does not cover gets
/// β = ∞: a half vector within [`Real::MIN_H_Z_EXACT`] of the horizon, or
/// an exponent past exp_neg's clamp. β = 0 marks the lanes that are zero by
/// construction (h_z ≤ 0).
#[inline(always)]
fn lane<const PHYSICAL: bool, const PRE: bool>(
    p: &Lanes,
    input: LobeInput<f32>,
) -> (f32, f32, f32) {
    let v = lobe::<f32, PHYSICAL, PRE, false>(&p.consts, input);
    let covered = (input.h_z >= f32::MIN_H_Z_EXACT) & (v.exponent <= f32::MAX_EXPONENT);
    let beta = Real::select(
        v.valid,
        Real::select(covered, p.c1.mul_add(v.exponent, p.c0), f32::INFINITY),
        0.0,
    );
    (v.scale, v.cos_chi, beta)
}

/// λ-independent lane results: value = scale · F(cos χ), and `weight`,
/// 1 − [`LANE_BUDGET`] for a certified lane (its value times this is a
/// lower bound on the exact one), 0 for the others.
#[derive(Debug, Default)]
pub(super) struct LaneLobes {
    scale: Vec<f32>,
    cos_chi: Vec<f32>,
    weight: Vec<f32>,
}

impl LaneLobes {
    pub(super) fn resize(&mut self, n: usize) {
        self.scale.resize(n, 0.0);
        self.cos_chi.resize(n, 0.0);
        self.weight.resize(n, 0.0);
    }
}

#[multiversion::multiversion(targets(
    "x86_64+avx512f+avx512dq+avx512vl+avx2+fma",
    "x86_64+avx2+fma",
    "aarch64+neon"
))]
pub(super) fn lobes_dispatch<'a>(
    p: &Lanes,
    fit_bound: f64,
    lanes: FastPairsSlice<'a>,
    out: &mut LaneLobes,
    upper: &mut [f32],
) {
    match (p.kind.physical, p.kind.varnished) {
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

    /// The input of [`lane`] for lane `i`.
    #[inline(always)]
    fn at(&self, i: usize) -> LobeInput<f32> {
        LobeInput {
            h_par: self.h[0][i],
            h_perp: self.h[1][i],
            h_z: self.h[2][i],
            cos_light: self.cos_light[i],
            cos_view: self.cos_view[i],
            transmit: if PRE { self.transmit[i] } else { 1.0 },
        }
    }
}

/// The lanes, and their certification: a lane is certified when its bound
/// β + ε_F is within [`LANE_BUDGET`] and its lobe is zero by construction
/// or a normal f32 away from underflow. Otherwise `upper` bounds its exact
/// values — scale·(1 + bound) since F ≤ 1; clamped exponents and underflow
/// only overestimate — or is ∞ when nothing is known.
#[inline(always)]
fn lobes_loop<const PHYSICAL: bool, const PRE: bool>(
    p: &Lanes,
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
        let above = s * (1.0 + Real::min(bound, 1.0)) * (1.0 + 1e-6) + SMALLEST_CERTIFIED;
        (
            Real::select(certified, (1.0 - LANE_BUDGET) as f32, 0.0),
            Real::select(certified, 0.0, Real::select(known, above, f32::INFINITY)),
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
pub(super) fn fused_dispatch<'a>(
    p: &Lanes,
    fit_bound: f64,
    fit: &FresnelFit,
    lanes: FastPairsSlice<'a>,
    out: &mut [f32],
    upper: &mut [f32],
) -> f32 {
    let args = (p, fit_bound, fit, lanes, out, upper);
    match (p.kind.physical, p.kind.varnished) {
        (true, true) => fused_degree::<true, true>(args),
        (false, true) => fused_degree::<false, true>(args),
        (true, false) => fused_degree::<true, false>(args),
        (false, false) => fused_degree::<false, false>(args),
    }
}

/// The arguments of [`fused_dispatch`], passed on.
type FusedArgs<'a, 'b> = (
    &'a Lanes,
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
    p: &Lanes,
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
        let lower = Real::select(w > 0.0, v * w, 0.0);
        largest_bits = largest_bits.max(lower.to_bits());
    }
    f32::from_bits(largest_bits)
}

#[multiversion::multiversion(targets(
    "x86_64+avx512f+avx512dq+avx512vl+avx2+fma",
    "x86_64+avx2+fma",
    "aarch64+neon"
))]
pub(super) fn fresnel_dispatch(
    fit: &FresnelFit,
    lobes: &LaneLobes,
    start: usize,
    out: &mut [f32],
) -> f32 {
    let a = fit.coefficients();
    match fit.degree() {
        8 => fresnel_loop::<8>(a, lobes, start, out),
        12 => fresnel_loop::<12>(a, lobes, start, out),
        16 => fresnel_loop::<16>(a, lobes, start, out),
        24 => fresnel_loop::<24>(a, lobes, start, out),
        _ => fresnel_loop::<32>(a, lobes, start, out),
    }
}

/// `out[i]` = scale · F_fit(cos χ) of lane `start + i`; returns the largest lower bound
/// (value · weight) over the certified lanes, as the largest bit pattern —
/// the bounds are ≥ 0, whose bits order like the numbers, and an integer
/// maximum vectorises where a float one does not.
#[inline(always)]
fn fresnel_loop<const D: usize>(
    a: &[f32; MAX_DEGREE + 1],
    lobes: &LaneLobes,
    start: usize,
    out: &mut [f32],
) -> f32 {
    let n = out.len();
    let lanes = start..start + n;
    let (cos_chi, scale, weight) = (
        &lobes.cos_chi[lanes.clone()],
        &lobes.scale[lanes.clone()],
        &lobes.weight[lanes],
    );
    let mut largest_bits = 0u32;
    for i in 0..n {
        let v = scale[i] * clenshaw::<D>(a, cos_chi[i]);
        out[i] = v;
        let lower = Real::select(weight[i] > 0.0, v * weight[i], 0.0);
        largest_bits = largest_bits.max(lower.to_bits());
    }
    f32::from_bits(largest_bits)
}

// The fit module's degrees are the ones dispatched above.
const _: () = assert!(fresnel_fit::DEGREES.len() == 5 && fresnel_fit::MAX_DEGREE == 32);

/// Wavelengths a group: one 256-bit vector of f32, the unit the rows
/// kernel is written in.
const GROUP: usize = 8;
/// Groups whose Clenshaw recurrences run side by side: the chain of one
/// fused multiply-add a step (b_k waits on b_{k+1}) is four cycles long on
/// current cores, so four independent chains keep two FMA ports busy, with
/// b₁ and b₂ of all four in 8 of the 16 AVX2 registers.
const GROUPS_PER_CHUNK: usize = 4;
/// Wavelengths a chunk.
const CHUNK: usize = GROUP * GROUPS_PER_CHUNK;

/// One degree's coefficients of a chunk's wavelengths, a group a vector,
/// aligned so that no vector's load crosses a cache line.
#[derive(Debug, Clone, Copy)]
#[repr(C, align(32))]
struct ChunkCoefficients([[f32; GROUP]; GROUPS_PER_CHUNK]);

/// Every wavelength's series of F side by side, for evaluating a
/// geometry's whole spectrum at once, in chunks of [`CHUNK`] wavelengths:
/// `a[c · (degree + 1) + k].0[g][l]` is a_k of wavelength 32c + 8g + l, zero
/// past that wavelength's own degree and past the last wavelength (up to
/// the chunk's end: a chunk of fewer groups would take as long, its time
/// being the chains' latency). Clenshaw's recurrence through leading zero
/// coefficients stays exactly zero, so each wavelength's value is the one
/// its own series gives ([`fresnel_loop`]), to the bit, and carries the same
/// bound.
#[derive(Debug, Clone)]
pub(super) struct SpectralSeries {
    a: Vec<ChunkCoefficients>,
    degree: usize,
    wavelengths: usize,
}

impl SpectralSeries {
    /// The series of `fits`, one per wavelength.
    pub(super) fn new(fits: &[&FresnelFit]) -> Self {
        let wavelengths = fits.len();
        let chunks = wavelengths.div_ceil(CHUNK);
        let degree = fits.iter().map(|f| f.degree()).max().unwrap_or(0);
        let degree = *fresnel_fit::DEGREES
            .iter()
            .find(|&&d| d >= degree)
            .unwrap_or(&fresnel_fit::MAX_DEGREE);
        let zero = ChunkCoefficients([[0.0; GROUP]; GROUPS_PER_CHUNK]);
        let mut a = vec![zero; chunks * (degree + 1)];
        for (j, fit) in fits.iter().enumerate() {
            let (c, g, l) = (j / CHUNK, j % CHUNK / GROUP, j % GROUP);
            for (k, &coefficient) in fit.coefficients()[..=degree].iter().enumerate() {
                a[c * (degree + 1) + k].0[g][l] = coefficient;
            }
        }
        SpectralSeries {
            a,
            degree,
            wavelengths,
        }
    }
}

// The recurrence of `chunk` takes two degrees a step.
const _: () = {
    let mut i = 0;
    while i < fresnel_fit::DEGREES.len() {
        assert!(fresnel_fit::DEGREES[i].is_multiple_of(2));
        i += 1;
    }
};

/// `out[i · nl + j]` = scale · F_j(cos χ) of lane `start + i`, every
/// wavelength j of `series` at once (a row per geometry, stored
/// contiguously); returns the largest lower bound over the certified lanes,
/// as [`fresnel_dispatch`] does.
///
/// The degree is a run-time count, unlike the other kernels' compiled
/// degrees: given a known count of a few steps the compiler unrolls the
/// recurrence and then orders it group after group, one dependent chain at
/// a time, where the loop keeps the four chains interleaved (BENCHMARKS.md,
/// "Fast spectra"). With AVX-512 it pairs the groups into 512-bit vectors.
#[multiversion::multiversion(targets(
    "x86_64+avx512f+avx512dq+avx512vl+avx2+fma",
    "x86_64+avx2+fma",
    "aarch64+neon"
))]
pub(super) fn rows_dispatch(
    series: &SpectralSeries,
    lobes: &LaneLobes,
    start: usize,
    out: &mut [f64],
) -> f32 {
    rows(series, lobes, start, out)
}

/// The body of [`rows_dispatch`], inlined into each of its versions (and
/// callable as compiled for the baseline, which the tests compare).
#[inline(always)]
fn rows(series: &SpectralSeries, lobes: &LaneLobes, start: usize, out: &mut [f64]) -> f32 {
    let nl = series.wavelengths;
    let mut largest_bits = 0u32;
    for (i, row) in out.chunks_exact_mut(nl).enumerate() {
        let lane = start + i;
        let (scale, weight) = (lobes.scale[lane], lobes.weight[lane]);
        let t = 2.0 * lobes.cos_chi[lane] - 1.0;
        // Each lane's largest value's bits, reduced once a row.
        let mut row_max = [0u32; GROUP];
        for (a, row) in series
            .a
            .chunks_exact(series.degree + 1)
            .zip(row.chunks_mut(CHUNK))
        {
            chunk(a, t, scale, row, &mut row_max);
        }
        let row_max = row_max.into_iter().fold(0, u32::max);
        let lower = Real::select(weight > 0.0, f32::from_bits(row_max) * weight, 0.0);
        largest_bits = largest_bits.max(lower.to_bits());
    }
    f32::from_bits(largest_bits)
}

/// One chunk's series `a` (a_0 … a_D) at t = 2 cos χ − 1, times `scale`,
/// into `row`, the part of a geometry's row the chunk covers (shorter at
/// the row's end): the operations of [`clenshaw`] lane by lane, two degrees
/// a step so that b₁ and b₂ trade places without moves; each lane's largest
/// value's bits into `row_max` (past the last wavelength the coefficients
/// are zero, and so are the values).
#[inline(always)]
fn chunk(a: &[ChunkCoefficients], t: f32, scale: f32, row: &mut [f64], row_max: &mut [u32; GROUP]) {
    const G: usize = GROUPS_PER_CHUNK;
    let two_t = 2.0 * t;
    let (mut b1, mut b2) = ([[0.0f32; GROUP]; G], [[0.0f32; GROUP]; G]);
    // (a_{k−1}, a_k) for k = D, D − 2, …, 2.
    for pair in a[1..].rchunks_exact(2) {
        let (ak1, ak) = (&pair[0].0, &pair[1].0);
        // b_k into b₂'s place, then b_{k−1} into b₁'s.
        for g in 0..G {
            for l in 0..GROUP {
                b2[g][l] = two_t.mul_add(b1[g][l], ak[g][l] - b2[g][l]);
            }
        }
        for g in 0..G {
            for l in 0..GROUP {
                b1[g][l] = two_t.mul_add(b2[g][l], ak1[g][l] - b1[g][l]);
            }
        }
    }
    let a0 = &a[0].0;
    for g in 0..G {
        let mut v = [0.0f32; GROUP];
        for l in 0..GROUP {
            v[l] = scale * t.mul_add(b1[g][l], a0[g][l] - b2[g][l]);
            row_max[l] = row_max[l].max(v[l].to_bits());
        }
        match row.get_mut(g * GROUP..(g + 1) * GROUP) {
            Some(out) => {
                let out: &mut [f64; GROUP] = out.try_into().unwrap();
                for l in 0..GROUP {
                    out[l] = v[l] as f64;
                }
            }
            None => {
                for (o, &x) in row.iter_mut().skip(g * GROUP).zip(&v) {
                    *o = x as f64;
                }
            }
        }
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::model::distribution::Roughness;
    use crate::model::fresnel::FresnelIndex;

    /// The spectrum of a row is each wavelength's own series to the bit,
    /// whatever its degree (shorter series padded with zeros) and however
    /// many wavelengths a row has (full chunks, tails, a stride past the
    /// last); the lower bound is the largest certified value times its
    /// weight, and uncertified lanes (weight 0) count for nothing, even one
    /// that overflowed (∞ · 0 would be NaN). 17 wavelengths are fewer than a
    /// chunk but more than a tail.
    #[test]
    fn a_row_is_every_wavelengths_own_series_to_the_bit() {
        for nl in [2, 7, 8, 17, 33, 81, 101] {
            let fits: Vec<FresnelFit> = (0..nl)
                .map(|j| {
                    let index = FresnelIndex::new(0.2 + 0.02 * j as f64, 2.0 + 0.05 * j as f64);
                    let degree = fresnel_fit::DEGREES[j % fresnel_fit::DEGREES.len()];
                    FresnelFit::with_degree(index, degree).expect("a lossy index")
                })
                .collect();
            let series = SpectralSeries::new(&fits.iter().collect::<Vec<_>>());
            let lobes = some_lobes();
            let n = lobes.scale.len() - 1;
            let mut out = vec![f64::NAN; n * nl];
            let lower = rows_dispatch(&series, &lobes, 1, &mut out);
            // The kernel as compiled for the baseline, not the run-time
            // instruction set: the same values and bound.
            let mut baseline = vec![f64::NAN; n * nl];
            assert_eq!(rows(&series, &lobes, 1, &mut baseline), lower, "{nl} λ");
            assert_eq!(baseline, out, "{nl} λ");
            let mut want_lower = 0.0f32;
            for i in 0..n {
                let lane = i + 1;
                for (j, fit) in fits.iter().enumerate() {
                    let want = lobes.scale[lane] * fit.eval(lobes.cos_chi[lane]);
                    assert_eq!(out[i * nl + j], want as f64, "{nl} λ, lane {lane}, λ {j}");
                    if lobes.weight[lane] > 0.0 {
                        want_lower = want_lower.max(want * lobes.weight[lane]);
                    }
                }
            }
            assert_eq!(lower, want_lower, "{nl} λ");
        }
    }

    /// Lanes of every kind: certified ones (weight > 0), uncertified ones,
    /// an overflowed one (∞, uncertified), a zero.
    fn some_lobes() -> LaneLobes {
        LaneLobes {
            scale: vec![0.5, 3.0, 0.0, 1e-3, 7.0, 2.0, f32::INFINITY],
            cos_chi: vec![0.9, 0.01, 0.5, 1.0, 0.3, 0.7, 0.4],
            weight: vec![0.0, 0.999, 0.999, 0.5, 0.0, 0.9, 0.0],
        }
    }

    /// One wavelength's values are scale · F_fit(cos χ) lane by lane, and the
    /// lower bound the largest certified value times its weight, the
    /// overflowed lane counting for nothing.
    #[test]
    fn one_wavelengths_values_are_the_fit_times_the_scale() {
        let lobes = some_lobes();
        for degree in fresnel_fit::DEGREES {
            let fit = FresnelFit::with_degree(FresnelIndex::new(0.3, 2.8), degree).unwrap();
            let n = lobes.scale.len() - 1;
            let mut out = vec![f32::NAN; n];
            let lower = fresnel_dispatch(&fit, &lobes, 1, &mut out);
            let mut want_lower = 0.0f32;
            for (i, &v) in out.iter().enumerate() {
                let lane = i + 1;
                let want = lobes.scale[lane] * fit.eval(lobes.cos_chi[lane]);
                assert_eq!(v, want, "degree {degree}, lane {lane}");
                if lobes.weight[lane] > 0.0 {
                    want_lower = want_lower.max(want * lobes.weight[lane]);
                }
            }
            assert_eq!(lower, want_lower, "degree {degree}");
        }
    }

    /// A roughness so small that the lobe's constants overflow f32
    /// (1/m² = 10⁵⁰): no lane is certified, every upper bound is infinite
    /// (so that every value is recomputed), and the lower bound is 0, not a
    /// NaN from ∞ · 0.
    #[test]
    fn lanes_that_overflow_are_never_certified() {
        use crate::model::geometry::Pair;
        let r = Roughness::isotropic(1e-25).unwrap();
        let setup = LobeSetup::new(&r, crate::model::brdf::Model::Physical, None);
        let p = Lanes::new(&setup);
        let pairs = [
            Pair::in_plane_deg(30.0, 30.0, 0.0),
            Pair::in_plane_deg(30.0, 31.0, 0.0),
            Pair::in_plane_deg(60.0, 20.0, 90.0),
        ];
        let mut lanes = FastPairs::default();
        append(&mut lanes, &setup, &pairs);
        let fit = FresnelFit::new(FresnelIndex::new(0.3, 2.8)).expect("a lossy index");
        let (mut out, mut upper) = ([0.0f32; 3], [0.0f32; 3]);
        let lower = fused_dispatch(&p, 1e-6, &fit, lanes.slice(0..3), &mut out, &mut upper);
        assert_eq!(lower, 0.0);
        assert_eq!(upper, [f32::INFINITY; 3]);
    }

    /// β of a lane, by hand: (C₀ + C₁x)·u (bare metal: 72 and 13, u =
    /// 2⁻²⁴) where the count covers it; ∞ for a half vector within
    /// MIN_H_Z_EXACT of the horizon even where its exponent is small (the
    /// grazing mirror pair, H along N: x = 0), and for an exponent past
    /// exp_neg's clamp on a half vector well above it; 0 below the surface.
    #[test]
    fn a_lanes_bound_is_the_count_where_it_covers_and_infinite_elsewhere() {
        let r = Roughness::isotropic(0.5).unwrap();
        let lanes = Lanes::new(&LobeSetup::new(
            &r,
            crate::model::brdf::Model::Physical,
            None,
        ));
        let input = |h: [f32; 3]| LobeInput {
            h_par: h[0],
            h_perp: h[1],
            h_z: h[2],
            cos_light: h[2] / 2.0,
            cos_view: h[2] / 2.0,
            transmit: 1.0,
        };
        let beta = |h| lane::<true, false>(&lanes, input(h)).2;
        let u = F32_UNIT;
        // tan²θ_h = (0.3² + 0.4²)/1² = 0.25, x = 0.25/0.5² = 1.
        let b = beta([0.3, 0.4, 1.0]) as f64;
        assert!((b - (72.0 + 13.0) * u).abs() <= 1e-6 * b, "{b:e}");
        // tan²θ_h = 0.5²/2² = 1/16, x = (1/16)/0.5² = 1/4.
        let b = beta([0.5, 0.0, 2.0]) as f64;
        assert!((b - (72.0 + 13.0 / 4.0) * u).abs() <= 1e-6 * b, "{b:e}");
        assert_eq!(beta([0.0, 0.0, 0.5 * f32::MIN_H_Z_EXACT]), f32::INFINITY);
        // h∥ = 0.5 √(2 x_max) over h_z = 1: x = 2 x_max, past the clamp.
        let past = 0.5 * (2.0 * f32::MAX_EXPONENT).sqrt();
        assert_eq!(beta([past, 0.0, 1.0]), f32::INFINITY);
        // … and just within it, the count: x = x_max/2.
        let within = 0.5 * (0.5 * f32::MAX_EXPONENT).sqrt();
        let b = beta([within, 0.0, 1.0]) as f64;
        let x = 0.5 * f32::MAX_EXPONENT as f64;
        assert!((b - (72.0 + 13.0 * x) * u).abs() <= 1e-5 * b, "{b:e}");
        assert_eq!(beta([0.3, 0.4, -0.1]), 0.0);
    }

    /// The certification of one lane, case by case (fit bound 10⁻⁶, budget
    /// [`LANE_BUDGET`] = 1.6·10⁻⁵): certified lanes weigh 1 − budget with
    /// no upper bound (0); the others get an upper bound at or above both
    /// s·(1 + min(β + ε_F, 1)), computed exactly (in f64), and 10⁻³⁰ (what
    /// an underflowed lane may hide), infinite where s or the bound is not a
    /// number.
    #[test]
    fn a_lane_is_certified_only_within_the_budget_and_away_from_underflow() {
        let fit = 1e-6;
        let limits = Limits::new(fit);
        let weight = (1.0 - LANE_BUDGET) as f32;
        let uncertified = |s: f32, beta: f32| {
            let (w, upper) = limits.certify(s, beta);
            assert_eq!(w, 0.0, "s = {s:e}, β = {beta:e}");
            if s.is_finite() && !beta.is_nan() {
                let bounded = s as f64 * (1.0 + (beta as f64 + fit).min(1.0));
                assert!(
                    upper as f64 >= bounded && upper >= SMALLEST_CERTIFIED,
                    "s = {s:e}, β = {beta:e}: {upper:e}"
                );
                let slack = (bounded + SMALLEST_CERTIFIED as f64) * (1.0 + 3e-6);
                assert!(upper as f64 <= slack, "s = {s:e}, β = {beta:e}: {upper:e}");
            } else {
                assert_eq!(upper, f32::INFINITY, "s = {s:e}, β = {beta:e}");
            }
        };
        // β + ε_F = 1.1·10⁻⁵ ≤ budget; a zero by construction (β = 0).
        assert_eq!(limits.certify(1.0, 1e-5), (weight, 0.0));
        assert_eq!(limits.certify(3.0e20, 1e-5), (weight, 0.0));
        assert_eq!(limits.certify(0.0, 0.0), (weight, 0.0));
        // β alone is within the budget, β + ε_F = 1.65·10⁻⁵ is not.
        uncertified(1.0, 1.55e-5);
        uncertified(1.0, f32::INFINITY);
        // A zero or a value below 10⁻³⁰ from underflow, with β > 0.
        uncertified(0.0, 1e-6);
        uncertified(1e-35, 1e-6);
        uncertified(f32::INFINITY, 1e-6);
        uncertified(f32::NAN, 1e-6);
        uncertified(1.0, f32::NAN);
    }
}
