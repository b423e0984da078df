//! Fresnel reflectance F for unpolarised light, Eq. (13), (14), (17), in the
//! real a/b form and the stable formulation of docs/model.md §"Fresnel F"
//! and §"Numerics". (The varnish's closed-form transmittance is
//! [`super::varnish::Interface`].)
//!
//! References: the paper, Eq. (13)–(17); K. D. Möller, *Optics* (1988) for the
//! a/b decomposition.

use super::real::Real;

/// A relative complex index N = n + iκ (κ ≥ 0) with the wavelength-constant
/// parts of the Fresnel formula precomputed: built once per wavelength, used
/// for every geometry.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct FresnelIndex {
    /// (n − 1)(n + 1) − κ², i.e. n² − κ² − 1 without cancellation at n ≈ 1.
    u0: f64,
    /// n κ.
    n_kappa: f64,
}

/// A product nκ below this is taken as 0 (a lossless index). F depends on it
/// only through b = nκ/a, and changes by about 4·sqrt(nκ)/cos χ at most (at
/// the critical angle, where a = b = sqrt(nκ)): 4e-30/cos χ here, far below
/// F's resolution. Kept, such a product lets the scale L = max(a, b) of
/// `fresnel_at` fall to sqrt(nκ) wherever u = 0 (at the critical angle, or
/// at normal incidence on an index with n below 1e-8, whose n² is lost in
/// u0 = n² − κ² − 1), and below L ≈ 1e-38 its products of degree 8 in L
/// underflow to 0/0.
pub const NEGLIGIBLE_N_KAPPA: f64 = 1e-60;

/// nκ, or 0 below [`NEGLIGIBLE_N_KAPPA`].
fn n_kappa(n_kappa: f64) -> f64 {
    if n_kappa < NEGLIGIBLE_N_KAPPA {
        0.0
    } else {
        n_kappa
    }
}

impl FresnelIndex {
    /// The index n + iκ of a metal in air.
    pub fn new(n: f64, kappa: f64) -> Self {
        FresnelIndex {
            u0: (n - 1.0) * (n + 1.0) - kappa * kappa,
            n_kappa: n_kappa(n * kappa),
        }
    }

    /// The index's defining numbers by their bits, for caches keyed on it.
    pub fn key(&self) -> (u64, u64) {
        (self.u0.to_bits(), self.n_kappa.to_bits())
    }

    /// The relative index (n + iκ)/n_v of a metal under a varnish of index
    /// `n_v` (docs/model.md §"Varnished metal"); exactly index-matched when
    /// n = n_v and κ = 0.
    pub fn relative(n: f64, kappa: f64, n_v: f64) -> Self {
        let n_v2 = n_v * n_v;
        FresnelIndex {
            u0: ((n - n_v) * (n + n_v) - kappa * kappa) / n_v2,
            n_kappa: n_kappa(n * kappa / n_v2),
        }
    }
}

/// Unpolarised Fresnel reflectance F(χ) = (R⊥ + R∥)/2 at incidence cos χ
/// ∈ [0, 1] on an interface of relative index `index`.
///
/// With c = cos χ, s = sin²χ, u = (n−1)(n+1) − κ² + c² (= n² − κ² − s),
/// r = sqrt(u² + 4n²κ²), a = sqrt((r + u)/2), b = nκ/a (the stable branch:
/// b first, a = nκ/b, when u < 0), and
/// a − c = ((n−1)(n+1) − κ² + b²)/(a + c) where a ≈ c:
///
/// * R⊥ = ((a − c)² + b²)/((a + c)² + b²)
/// * R∥ = R⊥ · ((a c − s)² + b² c²)/((a c + s)² + b² c²), i.e. Eq. (14)'s
///   factor with its terms multiplied by cos²χ so that it is finite at 90°.
///
/// Returns a value in [0, 1]; F(90°) = 1 except for an index-matched
/// interface (n = 1, κ = 0), which reflects nothing at any angle.
///
/// ```
/// use glint::model::fresnel::{fresnel, FresnelIndex};
/// // Glass at normal incidence reflects ((n − 1)/(n + 1))² = 4 %.
/// assert!((fresnel(1.0, FresnelIndex::new(1.5, 0.0)) - 0.04).abs() < 1e-15);
/// // Every interface but an index-matched one reflects all at grazing incidence.
/// assert_eq!(fresnel(0.0, FresnelIndex::new(2.29, 3.37)), 1.0);
/// ```
pub fn fresnel(cos_chi: f64, index: FresnelIndex) -> f64 {
    let facet = FacetAngle::new(cos_chi);
    fresnel_at::<false>(&facet, index.u0, index.n_kappa)
}

/// The facet-angle terms of F that do not depend on the index: c, c², s.
#[derive(Debug, Clone, Copy)]
struct FacetAngle {
    c: f64,
    c2: f64,
    s: f64,
}

impl FacetAngle {
    #[inline(always)]
    fn new(cos_chi: f64) -> Self {
        let c = cos_chi.clamp(0.0, 1.0);
        FacetAngle {
            c,
            c2: c * c,
            s: (1.0 - c) * (1.0 + c),
        }
    }
}

/// `if condition { yes } else { no }`. With `BLEND` it is the bit-mask
/// blend [`Real::select`], which computes both sides and emits no branch, so
/// that the loop over wavelengths vectorises; without, the compiler may
/// branch and skip the unused side, which is faster for a single value. The
/// result is the same.
#[inline(always)]
fn select<const BLEND: bool>(condition: bool, yes: f64, no: f64) -> f64 {
    if BLEND {
        Real::select(condition, yes, no)
    } else if condition {
        yes
    } else {
        no
    }
}

/// F of [`fresnel`], written without branches (every case is a select) so
/// that the loop over wavelengths in [`accumulate_fresnel`] vectorises and
/// the one-wavelength case does not mispredict. The three stages are
/// separate functions so that that loop can pipeline them; composed, they
/// are one formula.
#[inline(always)]
fn fresnel_at<const BLEND: bool>(facet: &FacetAngle, u0: f64, n_kappa: f64) -> f64 {
    let r = modulus(facet, u0, n_kappa);
    fresnel_from_root::<BLEND>(facet, u0, n_kappa, larger_root(facet, u0, r))
}

/// F's first square root: r = |N² − sin²χ| = sqrt(u² + 4n²κ²).
#[inline(always)]
fn modulus(facet: &FacetAngle, u0: f64, n_kappa: f64) -> f64 {
    let u = u0 + facet.c2;
    let two_nk = 2.0 * n_kappa;
    (u * u + two_nk * two_nk).sqrt()
}

/// F's second square root: the larger of a and b from the
/// cancellation-free sum, L = sqrt((r + |u|)/2) (the smaller is nκ/L).
#[inline(always)]
fn larger_root(facet: &FacetAngle, u0: f64, r: f64) -> f64 {
    let u = u0 + facet.c2;
    (0.5 * (r + u.abs())).sqrt()
}

/// F from L = [`larger_root`]: the rest of the formula, with its one
/// division.
#[inline(always)]
fn fresnel_from_root<const BLEND: bool>(
    facet: &FacetAngle,
    u0: f64,
    n_kappa: f64,
    large: f64,
) -> f64 {
    let FacetAngle { c, c2, s } = *facet;
    let u = u0 + c2;
    // Instead of dividing by L for the smaller root, everything below is
    // scaled by L (A = aL, B = bL, C = cL; R⊥ and R∥'s factor are ratios of
    // forms of equal degree, so the scale cancels), which leaves one
    // division for the whole of F — the divider is what bounds the loop over
    // wavelengths. L = 0 only when nκ = 0 and u = 0, where a = b = 0 and the
    // scale is 1; nκ is 0 or at least [`NEGLIGIBLE_N_KAPPA`], so where u = 0
    // L is 0 or at least 1e-30 and the products below do not underflow.
    let scale = select::<BLEND>(large > 0.0, large, 1.0);
    let large2 = large * large;
    let u_positive = u >= 0.0;
    let big_a = select::<BLEND>(u_positive, large2, n_kappa);
    let big_b = select::<BLEND>(u_positive, n_kappa, large2);
    let big_c = c * scale;
    let b2 = big_b * big_b;
    let a_plus_c = big_a + big_c;
    // A − C cancels when a ≈ c (n ≈ 1, κ ≈ 0): there (a² − c²)/(a + c) with
    // a² − c² = u0 + b², i.e. A − C = (scale²·u0 + B²)/(A + C), kept as a
    // numerator over (A + C)² so as not to divide.
    let use_formula = big_a < 2.0 * big_c;
    let formula = (scale * scale).mul_add(u0, b2);
    let a_minus_c2 = select::<BLEND>(
        use_formula,
        formula * formula,
        (big_a - big_c) * (big_a - big_c),
    );
    let amc_den = select::<BLEND>(use_formula, a_plus_c * a_plus_c, 1.0);
    let perp_num = b2.mul_add(amc_den, a_minus_c2);
    let perp_den = a_plus_c * a_plus_c + b2;
    let ac = big_a * c;
    let ss = s * scale;
    let b2c2 = b2 * c2;
    // F = R⊥ (1 + R∥/R⊥)/2 with one division. par_den = 0 needs c = 1 and
    // a = 0 (normal incidence, zero real part), where R∥ = R⊥ (the factor
    // is 1); perp_den = 0 is the index-matched interface at 90°, which
    // reflects nothing.
    let par_den = (ac + ss) * (ac + ss) + b2c2;
    let has_par = par_den > 0.0;
    let par_num = select::<BLEND>(has_par, (ac - ss) * (ac - ss) + b2c2, 1.0);
    let par_den = select::<BLEND>(has_par, par_den, 1.0);
    let has_perp = perp_den > 0.0;
    let f = 0.5 * perp_num * (par_den + par_num)
        / (amc_den * select::<BLEND>(has_perp, perp_den, 1.0) * par_den);
    let f = select::<BLEND>(has_perp, f, 0.0);
    debug_assert!((0.0..=1.0 + 1e-12).contains(&f), "F = {f} out of [0, 1]");
    f.min(1.0)
}

/// Wavelengths per group of [`FresnelSpectrum`]: a 512-bit vector of f64
/// (two 256-bit ones with AVX2).
const GROUP: usize = 8;

/// [`GROUP`] wavelengths' values of one index part, aligned so that a
/// 512-bit load never spans two cache lines.
#[derive(Debug, Clone, Copy, Default, PartialEq)]
#[repr(C, align(64))]
struct Group([f64; GROUP]);

/// Per-wavelength indices in structure-of-arrays form, for
/// [`accumulate_fresnel`]: in groups of eight wavelengths (a 512-bit
/// vector), the last group padded with copies of the last wavelength
/// (finite values the loop computes and discards, so that every group is a
/// whole vector).
#[derive(Debug, Clone, Default, PartialEq)]
pub struct FresnelSpectrum {
    u0: Vec<Group>,
    n_kappa: Vec<Group>,
    len: usize,
}

impl FresnelSpectrum {
    /// The spectrum of `indices`, in order.
    pub fn new(indices: impl IntoIterator<Item = FresnelIndex>) -> Self {
        let indices: Vec<FresnelIndex> = indices.into_iter().collect();
        let groups = |part: fn(&FresnelIndex) -> f64| -> Vec<Group> {
            indices
                .chunks(GROUP)
                .map(|chunk| {
                    Group(std::array::from_fn(|j| {
                        part(&chunk[j.min(chunk.len() - 1)])
                    }))
                })
                .collect()
        };
        FresnelSpectrum {
            u0: groups(|i| i.u0),
            n_kappa: groups(|i| i.n_kappa),
            len: indices.len(),
        }
    }

    /// The number of wavelengths.
    pub fn len(&self) -> usize {
        self.len
    }

    /// True for a spectrum of no wavelengths.
    pub fn is_empty(&self) -> bool {
        self.len == 0
    }

    /// The index of wavelength `i`.
    pub fn index(&self, i: usize) -> FresnelIndex {
        assert!(i < self.len, "wavelength {i} of {}", self.len);
        FresnelIndex {
            u0: self.u0[i / GROUP].0[i % GROUP],
            n_kappa: self.n_kappa[i / GROUP].0[i % GROUP],
        }
    }
}

/// `out[i] += scale · F(cos χ, index i)` for the first min(`out.len()`,
/// `spectrum.len()`) wavelengths: the one per-wavelength loop of a BRDF,
/// compiled for AVX-512 and AVX2 as well as the baseline and chosen at run
/// time. Identical, bit for bit, to calling [`fresnel`] per wavelength.
pub fn accumulate_fresnel(cos_chi: f64, spectrum: &FresnelSpectrum, scale: f64, out: &mut [f64]) {
    let out = wavelengths_of(spectrum, out);
    if accumulate_one_wavelength(cos_chi, spectrum, scale, out) {
        return;
    }
    accumulate_fresnel_dispatch(
        FacetAngle::new(cos_chi),
        &spectrum.u0,
        &spectrum.n_kappa,
        scale,
        out,
    )
}

/// [`accumulate_fresnel`] without its run-time dispatch, for a caller that
/// is itself compiled for the run-time instruction set (it is inlined into
/// it, and its loop vectorised there): the same operations, so the same
/// values to the bit.
#[inline(always)]
pub(crate) fn accumulate_fresnel_inline(
    cos_chi: f64,
    spectrum: &FresnelSpectrum,
    scale: f64,
    out: &mut [f64],
) {
    let out = wavelengths_of(spectrum, out);
    if accumulate_one_wavelength(cos_chi, spectrum, scale, out) {
        return;
    }
    fresnel_row(
        FacetAngle::new(cos_chi),
        &spectrum.u0,
        &spectrum.n_kappa,
        scale,
        out,
    )
}

/// The slots of `out` that `spectrum` has wavelengths for.
#[inline(always)]
fn wavelengths_of<'a>(spectrum: &FresnelSpectrum, out: &'a mut [f64]) -> &'a mut [f64] {
    let n = spectrum.len.min(out.len());
    &mut out[..n]
}

/// One wavelength: no loop to vectorise, no dispatch to pay for. Adds its
/// term and returns true, or does nothing and returns false for more
/// wavelengths.
#[inline(always)]
fn accumulate_one_wavelength(
    cos_chi: f64,
    spectrum: &FresnelSpectrum,
    scale: f64,
    out: &mut [f64],
) -> bool {
    if let [slot] = out {
        let index = spectrum.index(0);
        *slot += scale * fresnel_at::<false>(&FacetAngle::new(cos_chi), index.u0, index.n_kappa);
        return true;
    }
    false
}

/// The loop over wavelengths of [`accumulate_fresnel`], a group of
/// [`GROUP`] wavelengths at a time and software-pipelined: F's two square
/// roots and its division are a chain of long latencies, and written as one
/// loop body the processor holds too few groups in flight to keep its
/// divider busy. Here each step computes the first root of group g + 2,
/// the second of group g + 1 and the rest of F for group g, three
/// independent chains. The operations on each wavelength are those of
/// [`fresnel_at`], so the values are the same to the bit.
/// (BENCHMARKS.md, "The exact spectrum pipelined".)
#[inline(always)]
fn fresnel_row(facet: FacetAngle, u0: &[Group], n_kappa: &[Group], scale: f64, out: &mut [f64]) {
    let groups = out.len().div_ceil(GROUP);
    let (u0, n_kappa) = (&u0[..groups], &n_kappa[..groups]);
    if groups == 0 {
        return;
    }
    let mut r = if groups > 1 {
        first_roots(&facet, &u0[1], &n_kappa[1])
    } else {
        [0.0; GROUP]
    };
    let mut large = second_roots(&facet, &u0[0], &first_roots(&facet, &u0[0], &n_kappa[0]));
    let (whole, tail) = out.as_chunks_mut::<GROUP>();
    for g in 0..groups {
        let r_next = if g + 2 < groups {
            first_roots(&facet, &u0[g + 2], &n_kappa[g + 2])
        } else {
            [0.0; GROUP]
        };
        let large_next = if g + 1 < groups {
            second_roots(&facet, &u0[g + 1], &r)
        } else {
            [0.0; GROUP]
        };
        let (u0, n_kappa) = (&u0[g].0, &n_kappa[g].0);
        let mut f = [0.0; GROUP];
        for (((f, &u0), &n_kappa), &large) in f.iter_mut().zip(u0).zip(n_kappa).zip(&large) {
            *f = scale * fresnel_from_root::<true>(&facet, u0, n_kappa, large);
        }
        match whole.get_mut(g) {
            Some(slots) => {
                for (slot, f) in slots.iter_mut().zip(f) {
                    *slot += f;
                }
            }
            None => {
                for (slot, f) in tail.iter_mut().zip(f) {
                    *slot += f;
                }
            }
        }
        large = large_next;
        r = r_next;
    }
}

/// [`modulus`] of a group.
#[inline(always)]
fn first_roots(facet: &FacetAngle, u0: &Group, n_kappa: &Group) -> [f64; GROUP] {
    let mut r = [0.0; GROUP];
    for ((r, &u0), &n_kappa) in r.iter_mut().zip(&u0.0).zip(&n_kappa.0) {
        *r = modulus(facet, u0, n_kappa);
    }
    r
}

/// [`larger_root`] of a group.
#[inline(always)]
fn second_roots(facet: &FacetAngle, u0: &Group, r: &[f64; GROUP]) -> [f64; GROUP] {
    let mut large = [0.0; GROUP];
    for ((large, &u0), &r) in large.iter_mut().zip(&u0.0).zip(r) {
        *large = larger_root(facet, u0, r);
    }
    large
}

#[multiversion::multiversion(targets(
    "x86_64+avx512f+avx512dq+avx512vl+avx2+fma",
    "x86_64+avx2+fma",
    "aarch64+neon"
))]
fn accumulate_fresnel_dispatch(
    facet: FacetAngle,
    u0: &[Group],
    n_kappa: &[Group],
    scale: f64,
    out: &mut [f64],
) {
    fresnel_row(facet, u0, n_kappa, scale, out)
}

/// `out[i] += scale[i] · F(cos_chi[i], index)`: one wavelength over many
/// geometries (the batch path of [`super::batch`]), vectorised like
/// [`accumulate_fresnel`] and equal to [`fresnel`] bit for bit.
pub fn accumulate_fresnel_batch(
    cos_chi: &[f64],
    index: FresnelIndex,
    scale: &[f64],
    out: &mut [f64],
) {
    accumulate_fresnel_batch_dispatch(cos_chi, index.u0, index.n_kappa, scale, out)
}

#[multiversion::multiversion(targets(
    "x86_64+avx512f+avx512dq+avx512vl+avx2+fma",
    "x86_64+avx2+fma",
    "aarch64+neon"
))]
fn accumulate_fresnel_batch_dispatch(
    cos_chi: &[f64],
    u0: f64,
    n_kappa: f64,
    scale: &[f64],
    out: &mut [f64],
) {
    for ((slot, &c), &s) in out.iter_mut().zip(cos_chi).zip(scale) {
        *slot += s * fresnel_at::<true>(&FacetAngle::new(c), u0, n_kappa);
    }
}

/// Reflectance R_s(χ) = F(χ, n_v) of the air→varnish interface (Eq. 22).
pub fn dielectric_reflectance(cos_chi: f64, n_v: f64) -> f64 {
    fresnel(cos_chi, FresnelIndex::new(n_v, 0.0))
}

#[cfg(test)]
mod tests {
    use super::*;
    use num_complex::Complex64;

    /// Independent reference: the textbook complex-amplitude Fresnel
    /// equations with the complex Snell law, as pbrt's `FrComplex` writes
    /// them.
    fn fresnel_complex(cos_chi: f64, index: Complex64) -> f64 {
        let cos_i = Complex64::new(cos_chi, 0.0);
        let sin2_i = 1.0 - cos_chi * cos_chi;
        let sin2_t = sin2_i / (index * index);
        let cos_t = (1.0 - sin2_t).sqrt();
        let r_parl = (index * cos_i - cos_t) / (index * cos_i + cos_t);
        let r_perp = (cos_i - index * cos_t) / (cos_i + index * cos_t);
        (r_parl.norm_sqr() + r_perp.norm_sqr()) / 2.0
    }

    #[test]
    fn normal_incidence_is_the_textbook_value() {
        for &(n, k) in &[
            (2.29, 3.37),
            (0.2, 3.0),
            (1.5, 0.0),
            (1.0, 0.5),
            (0.05, 8.0),
        ] {
            let expected = ((n - 1.0) * (n - 1.0) + k * k) / ((n + 1.0) * (n + 1.0) + k * k);
            let f = fresnel(1.0, FresnelIndex::new(n, k));
            assert!(
                (f - expected).abs() < 1e-15,
                "n={n} k={k}: {f} vs {expected}"
            );
        }
    }

    #[test]
    fn agrees_with_complex_amplitudes_at_all_angles() {
        for &(n, k) in &[(2.29, 3.37), (0.2, 3.0), (1.5, 0.0), (2.0, 0.1), (0.9, 0.0)] {
            for i in 0..=89 {
                let c = (i as f64).to_radians().cos();
                let a = fresnel(c, FresnelIndex::new(n, k));
                let b = fresnel_complex(c, Complex64::new(n, k));
                assert!((a - b).abs() < 1e-13, "n={n} k={k} χ={i}°: {a} vs {b}");
            }
        }
    }

    #[test]
    fn varnish_values_quoted_in_the_paper() {
        // n_v = 1.5: R_s(0°) = 0.04, R_s(60°) = 0.0892, R_s(90°) = 1.
        assert!((dielectric_reflectance(1.0, 1.5) - 0.04).abs() < 1e-15);
        let r60 = dielectric_reflectance(0.5, 1.5);
        assert!((r60 - 0.0892).abs() < 5e-5, "{r60}");
        assert_eq!(dielectric_reflectance(0.0, 1.5), 1.0);
        // Limit angle of total internal reflection, Eq. (24): 41.8°.
        let inside = FresnelIndex::new(1.0 / 1.5, 0.0);
        let theta_lim = (1.0f64 / 1.5).asin().to_degrees();
        assert!((theta_lim - 41.81).abs() < 0.01);
        assert_eq!(fresnel((theta_lim + 0.01).to_radians().cos(), inside), 1.0);
        assert!(fresnel((theta_lim - 0.5).to_radians().cos(), inside) < 1.0);
        // R_i at normal incidence from inside equals R_s: 0.04.
        assert!((fresnel(1.0, inside) - 0.04).abs() < 1e-15);
    }

    #[test]
    fn the_spectral_loop_equals_the_scalar_function_bit_for_bit() {
        // Every case of the formula (κ = 0 and u < 0, u ≥ 0, a ≈ c, the
        // index-matched interface) at every length up to five groups, so
        // every tail of the last group and every depth of the pipeline.
        let indices: Vec<FresnelIndex> = (0..37)
            .map(|i| {
                FresnelIndex::new(
                    0.05 + 0.3 * i as f64,
                    if i % 5 == 0 { 0.0 } else { 0.2 * i as f64 },
                )
            })
            .chain([FresnelIndex::new(1.0, 0.0), FresnelIndex::new(0.6, 0.0)])
            .collect();
        for len in 0..=indices.len() {
            let spectrum = FresnelSpectrum::new(indices[..len].iter().copied());
            assert_eq!(spectrum.len(), len);
            for c in [0.0, 1e-9, 0.3, 0.65, 0.99, 1.0] {
                // A longer output: only the spectrum's wavelengths are added to.
                let mut out = vec![0.5; len + 3];
                accumulate_fresnel(c, &spectrum, 2.0, &mut out);
                for (i, o) in out.iter().enumerate() {
                    let expected = match indices[..len].get(i) {
                        Some(index) => 0.5 + 2.0 * fresnel(c, *index),
                        None => 0.5,
                    };
                    assert_eq!(*o, expected, "length {len}, wavelength {i}, cos χ {c}");
                }
                // The loop as compiled for the baseline, not the run-time
                // instruction set: the same values.
                let mut baseline = vec![0.5; len + 3];
                fresnel_row(
                    FacetAngle::new(c),
                    &spectrum.u0,
                    &spectrum.n_kappa,
                    2.0,
                    &mut baseline[..len],
                );
                assert_eq!(baseline, out);
                // A shorter one: its first wavelengths only.
                let mut out = vec![0.5; len / 2];
                accumulate_fresnel(c, &spectrum, 2.0, &mut out);
                for (o, index) in out.iter().zip(&indices) {
                    assert_eq!(*o, 0.5 + 2.0 * fresnel(c, *index));
                }
            }
        }
    }

    #[test]
    fn a_spectrum_returns_the_indices_it_was_built_from() {
        let indices: Vec<FresnelIndex> = (0..19)
            .map(|i| FresnelIndex::new(0.1 + 0.2 * i as f64, 0.5 * i as f64))
            .collect();
        let spectrum = FresnelSpectrum::new(indices.iter().copied());
        for (i, index) in indices.iter().enumerate() {
            assert_eq!(spectrum.index(i), *index);
        }
        assert_eq!(spectrum.len(), 19);
        assert!(!spectrum.is_empty());
        assert!(FresnelSpectrum::new([]).is_empty());
    }

    #[test]
    fn grazing_incidence_reflects_everything() {
        for &(n, k) in &[(2.29, 3.37), (0.2, 3.0), (1.5, 0.0), (0.5, 0.0)] {
            assert_eq!(fresnel(0.0, FresnelIndex::new(n, k)), 1.0);
        }
    }

    /// The branch where the scale L of the a/b form vanishes (nκ = 0 and
    /// u = 0): a vanishing index, the limit of a perfect reflector, at normal
    /// incidence, where a = b = 0 and R⊥ = R∥ = (0 − 1)²/(0 + 1)² = 1.
    #[test]
    fn a_vanishing_index_reflects_everything_at_normal_incidence() {
        assert_eq!(fresnel(1.0, FresnelIndex::new(0.0, 0.0)), 1.0);
    }

    /// Indices whose nκ is tiny but not 0 and whose n² is lost in u0, so that
    /// u = 0 at normal incidence and L = sqrt(nκ) (schemathesis found both):
    /// F was 0/0. n → 0 reflects everything, F = 1 − 4n to first order.
    #[test]
    fn a_tiny_absorbing_index_reflects_everything_at_normal_incidence() {
        for (n, k) in [
            (1.401298464324817e-45, 1.019279634521667e-103),
            (4.729782893914026e-28, 7.746840387434642e-84),
            (1e-20, 1e-300),
        ] {
            for index in [FresnelIndex::new(n, k), FresnelIndex::relative(n, k, 1.5)] {
                assert_eq!(fresnel(1.0, index), 1.0, "n={n} k={k}");
                let f = fresnel(0.5, index);
                assert!((0.0..=1.0).contains(&f), "n={n} k={k}: {f}");
            }
        }
        // Just above the threshold, L = sqrt(nκ) ≥ 1e-30 and nothing
        // underflows.
        let f = fresnel(
            1.0,
            FresnelIndex::new(1e-20, 2.0 * NEGLIGIBLE_N_KAPPA / 1e-20),
        );
        assert!((f - 1.0).abs() < 1e-15, "{f}");
        // The threshold itself is kept (only products below it are 0): the
        // index a cache keys on is the one given.
        let at = FresnelIndex::new(1.0, NEGLIGIBLE_N_KAPPA);
        assert_eq!(at.key().1, NEGLIGIBLE_N_KAPPA.to_bits());
        let below = FresnelIndex::new(1.0, NEGLIGIBLE_N_KAPPA / 2.0);
        assert_eq!(below.key().1, 0f64.to_bits());
    }

    #[test]
    fn index_matched_interface_reflects_nothing() {
        for c in [0.0, 1e-12, 0.3, 1.0] {
            assert_eq!(fresnel(c, FresnelIndex::new(1.0, 0.0)), 0.0);
            assert_eq!(fresnel(c, FresnelIndex::relative(1.5, 0.0, 1.5)), 0.0);
        }
    }

    #[test]
    fn transmittance_is_one_minus_reflectance() {
        use crate::model::varnish::dielectric_transmittance;
        for n_v in [1.0 + 1e-9, 1.2, 1.5, 2.0, 3.0] {
            for i in 0..=90 {
                let c = super::super::geometry::sin_cos_polar_deg(i as f64).1;
                let t = dielectric_transmittance(c, n_v);
                let r = dielectric_reflectance(c, n_v);
                assert!((t + r - 1.0).abs() < 1e-14, "n_v={n_v} χ={i}: {t} + {r}");
            }
        }
    }

    #[test]
    fn stokes_relation_exit_equals_entrance() {
        // 1 − R_i(θ_v) = 1 − R_s(θ) with sin θ = n_v sin θ_v.
        let n_v = 1.5;
        for i in 0..90 {
            let theta = (i as f64).to_radians();
            let cos_theta_v = (1.0 - (theta.sin() / n_v).powi(2)).sqrt();
            let r_i = fresnel(cos_theta_v, FresnelIndex::new(1.0 / n_v, 0.0));
            let t_s = crate::model::varnish::dielectric_transmittance(theta.cos(), n_v);
            assert!((1.0 - r_i - t_s).abs() < 1e-13, "θ={i}°");
        }
    }
}
