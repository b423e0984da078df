//! The BRDF of many geometries at once: the same equations as
//! [`super::brdf::lobe`] and [`super::fresnel::fresnel`], written without
//! branches over structure-of-arrays inputs so that the loops vectorise
//! (AVX-512 / AVX2 chosen at run time). Used for requests with few
//! wavelengths, where vectorising over wavelengths has nothing to work on.
//!
//! Every early return of the scalar path is a select here; the exponential is
//! a vectorisable Cody–Waite reduction with a degree-13 Taylor polynomial,
//! accurate to a few ulp, so the batch path meets the same 1e-10 bound
//! against the double-double reference as the scalar one (tests/stability.rs
//! checks both).

use std::f64::consts::{LN_2, PI};

use super::brdf::Model;
use super::distribution::{Roughness, MAX_EXPONENT};
use super::fresnel::{accumulate_fresnel_batch, dielectric_transmittance_over_cos, FresnelIndex};
use super::geometry::Pair;

#[inline(always)]
fn select(condition: bool, yes: f64, no: f64) -> f64 {
    let mask = (condition as u64).wrapping_neg();
    f64::from_bits((yes.to_bits() & mask) | (no.to_bits() & !mask))
}

/// e^(−x) for x ∈ [0, MAX_EXPONENT] without branches: x = k ln 2 + r with
/// |r| ≤ ln 2 / 2, e^(−r) by Horner on its Taylor series to r¹³ (remainder
/// < 2e-18), and 2^(−k) assembled from its exponent bits.
#[inline(always)]
fn exp_neg(x: f64) -> f64 {
    // ln 2 split so that k·LN_2_HI is exact for k < 2²⁰ (fdlibm's constants).
    const LN_2_HI: f64 = 6.931_471_803_691_238e-1;
    const LN_2_LO: f64 = 1.908_214_929_270_587_7e-10;
    let x = x.clamp(0.0, MAX_EXPONENT);
    // Round x/ln 2 to the nearest integer with the 1.5·2⁵² trick.
    const SHIFTER: f64 = 6_755_399_441_055_744.0;
    let k = (x * (1.0 / LN_2) + SHIFTER) - SHIFTER;
    let r = (k * LN_2_HI - x) + k * LN_2_LO; // −x + k ln 2, in [−ln2/2, ln2/2]
    let mut p = 1.0 / 6_227_020_800.0; // 1/13!
    for c in [
        1.0 / 479_001_600.0,
        1.0 / 39_916_800.0,
        1.0 / 3_628_800.0,
        1.0 / 362_880.0,
        1.0 / 40_320.0,
        1.0 / 5_040.0,
        1.0 / 720.0,
        1.0 / 120.0,
        1.0 / 24.0,
        1.0 / 6.0,
        0.5,
        1.0,
        1.0,
    ] {
        p = p * r + c;
    }
    // 2^(−k), k ∈ [0, 1010]: exponent field 1023 − k ≥ 13, a normal number.
    let two_to_minus_k = f64::from_bits(((1023 - k as i64) as u64) << 52);
    p * two_to_minus_k
}

/// λ-independent parts of many BRDF values: for each pair,
/// BRDF(λ) = `scale[i]` · F(`cos_chi[i]`, N(λ)), and `scale[i]` = 0 where
/// the scalar [`super::brdf::lobe`] returns `None`.
pub struct Lobes {
    /// Everything but F, sr⁻¹.
    pub scale: Vec<f64>,
    /// cos of the facet incidence.
    pub cos_chi: Vec<f64>,
}

/// The lobes of `pairs` (directions in air) for bare metal or a varnish of
/// constant index `n_v` (`None` or `Some(1.0)`: bare).
pub fn lobes(pairs: &[Pair], roughness: &Roughness, model: Model, n_v: Option<f64>) -> Lobes {
    let mut out = Lobes {
        scale: vec![0.0; pairs.len()],
        cos_chi: vec![0.0; pairs.len()],
    };
    let params = LobeParams::new(roughness, model, n_v.filter(|&n| n != 1.0));
    lobes_dispatch(&params, pairs, &mut out.scale, &mut out.cos_chi);
    out
}

/// Constants of a batch.
#[derive(Clone, Copy)]
struct LobeParams {
    physical: bool,
    isotropic: bool,
    cos_sigma: f64,
    sin_sigma: f64,
    inv_m_par: f64,
    inv_m_perp: f64,
    /// 1/(π m∥ m⊥) for the physical D; 1 for the paper's.
    d_norm: f64,
    /// 1/4 or 1/(4π), times 1/n_v² for the physical varnish.
    prefactor: f64,
    /// n_v > 1, or 0 for bare metal.
    n_v: f64,
}

impl LobeParams {
    fn new(r: &Roughness, model: Model, n_v: Option<f64>) -> Self {
        let (cos_sigma, sin_sigma) = r.stroke_direction();
        let physical = model == Model::Physical;
        let n_v2 = n_v.map_or(1.0, |n| n * n);
        LobeParams {
            physical,
            isotropic: r.is_isotropic(),
            cos_sigma,
            sin_sigma,
            inv_m_par: 1.0 / r.m_par,
            inv_m_perp: 1.0 / r.m_perp,
            d_norm: if physical {
                1.0 / (PI * r.m_par * r.m_perp)
            } else {
                1.0
            },
            prefactor: if physical { 0.25 / n_v2 } else { 0.25 / PI },
            n_v: n_v.unwrap_or(0.0),
        }
    }
}

#[multiversion::multiversion(targets(
    "x86_64+avx512f+avx512dq+avx512vl+avx2+fma",
    "x86_64+avx2+fma",
    "aarch64+neon"
))]
fn lobes_dispatch(p: &LobeParams, pairs: &[Pair], scale: &mut [f64], cos_chi: &mut [f64]) {
    match (p.n_v > 1.0, p.physical, p.isotropic) {
        (true, true, true) => lobes_loop::<true, true, true>(p, pairs, scale, cos_chi),
        (true, true, false) => lobes_loop::<true, true, false>(p, pairs, scale, cos_chi),
        (true, false, true) => lobes_loop::<true, false, true>(p, pairs, scale, cos_chi),
        (true, false, false) => lobes_loop::<true, false, false>(p, pairs, scale, cos_chi),
        (false, true, true) => lobes_loop::<false, true, true>(p, pairs, scale, cos_chi),
        (false, true, false) => lobes_loop::<false, true, false>(p, pairs, scale, cos_chi),
        (false, false, true) => lobes_loop::<false, false, true>(p, pairs, scale, cos_chi),
        (false, false, false) => lobes_loop::<false, false, false>(p, pairs, scale, cos_chi),
    }
}

/// One lobe. The choices that are the same for a whole batch (varnish,
/// model variant, isotropy) are compile-time parameters, so that a batch
/// does no work for the terms it does not need; the data-dependent ones are
/// selects.
#[inline(always)]
fn lobe_at<const VARNISHED: bool, const PHYSICAL: bool, const ISOTROPIC: bool>(
    p: &LobeParams,
    pair: &Pair,
) -> (f64, f64) {
    // Refraction into the varnish (Eq. 20, 21): tangential parts / n_v.
    let (cos_l, cos_v, h_x, h_y, h_z) = if VARNISHED {
        let inv_n = 1.0 / p.n_v;
        let refract =
            |cos: f64| (((p.n_v - 1.0) * (p.n_v + 1.0) + cos * cos).sqrt() * inv_n).min(1.0);
        let (cos_l, cos_v) = (refract(pair.cos_light), refract(pair.cos_view));
        (
            cos_l,
            cos_v,
            pair.h[0] * inv_n,
            pair.h[1] * inv_n,
            cos_l + cos_v,
        )
    } else {
        (
            pair.cos_light,
            pair.cos_view,
            pair.h[0],
            pair.h[1],
            pair.h[2],
        )
    };
    let tangential2 = h_x * h_x + h_y * h_y;
    let norm2 = tangential2 + h_z * h_z;
    let valid = norm2 > 0.0 && h_z > 0.0;
    let h_z2 = h_z * h_z;
    let both = 1.0 / select(valid, h_z2 * norm2, 1.0);
    let (inv_h_z2, inv_norm2) = (norm2 * both, h_z2 * both);
    let tan2 = tangential2 * inv_h_z2;
    let cos_psi_prime = (0.5 * norm2.sqrt()).min(1.0);
    // Beckmann exponent and, for the paper's D, 1/m(β)² (Eq. 19).
    let inv_m2_iso = p.inv_m_par * p.inv_m_par;
    let (exponent, inv_m2_beta) = if ISOTROPIC {
        (tan2 * inv_m2_iso, inv_m2_iso)
    } else {
        let h_par = (h_x * p.cos_sigma + h_y * p.sin_sigma) * p.inv_m_par;
        let h_perp = (-h_x * p.sin_sigma + h_y * p.cos_sigma) * p.inv_m_perp;
        let weighted = h_par * h_par + h_perp * h_perp;
        let inv_m2_beta = if PHYSICAL {
            0.0 // unused by the normalised D
        } else {
            let has_tilt = tangential2 > 0.0;
            let at_normal = p.cos_sigma * p.cos_sigma * inv_m2_iso
                + p.sin_sigma * p.sin_sigma * p.inv_m_perp * p.inv_m_perp;
            select(
                has_tilt,
                weighted / select(has_tilt, tangential2, 1.0),
                at_normal,
            )
        };
        (weighted * inv_h_z2, inv_m2_beta)
    };
    let sec2 = 1.0 + tan2;
    let d = exp_neg(exponent) * sec2 * sec2 * if PHYSICAL { p.d_norm } else { inv_m2_beta };
    // G (Eq. 18) and G/(cos ψ cos θ), both finite at 90°.
    let k = 4.0 * h_z * inv_norm2;
    let g = 1.0f64.min(k * cos_v).min(k * cos_l);
    let g_ratio = || {
        let product = cos_l * cos_v;
        let (inv_l, inv_v) = (1.0 / cos_l, 1.0 / cos_v);
        let limit = (inv_l * inv_v).min(k * inv_l).min(k * inv_v);
        select(
            product > 0.0,
            g / select(product > 0.0, product, 1.0),
            limit,
        )
    };
    let geometric = match (PHYSICAL, VARNISHED) {
        // Physical: T_s T_i D G/(4 cos ψ_v cos θ_v n_v²), the exit factor
        // T(θ) in air by the Stokes relation; bare: D G/(4 cos ψ cos θ).
        (true, true) => {
            dielectric_transmittance_over_cos(pair.cos_light, p.n_v)
                * pair.cos_light
                * dielectric_transmittance_over_cos(pair.cos_view, p.n_v)
                * pair.cos_view
                * g_ratio()
        }
        (true, false) | (false, false) => g_ratio(),
        // Paper: (T_s/cos ψ)(T_i/cos θ) D G_v/(4π), the air cosines.
        (false, true) => {
            dielectric_transmittance_over_cos(pair.cos_light, p.n_v)
                * dielectric_transmittance_over_cos(pair.cos_view, p.n_v)
                * g
        }
    };
    let value = p.prefactor * d * geometric;
    let value = select(valid && exponent <= MAX_EXPONENT, value, 0.0);
    (value, cos_psi_prime)
}

#[inline(always)]
fn lobes_loop<const VARNISHED: bool, const PHYSICAL: bool, const ISOTROPIC: bool>(
    p: &LobeParams,
    pairs: &[Pair],
    scale: &mut [f64],
    cos_chi: &mut [f64],
) {
    for ((pair, s), c) in pairs.iter().zip(scale.iter_mut()).zip(cos_chi.iter_mut()) {
        let (value, chi) = lobe_at::<VARNISHED, PHYSICAL, ISOTROPIC>(p, pair);
        *s = value;
        *c = chi;
    }
}

/// `out[i] += BRDF(pairs[i], λ)` for one wavelength whose relative index the
/// metal's F sees is `index`, for bare metal or a constant varnish `n_v`.
pub fn accumulate_one_wavelength(
    pairs: &[Pair],
    roughness: &Roughness,
    model: Model,
    n_v: Option<f64>,
    index: FresnelIndex,
    out: &mut [f64],
) {
    let lobes = lobes(pairs, roughness, model, n_v);
    accumulate_fresnel_batch(&lobes.cos_chi, index, &lobes.scale, out);
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::model::brdf::lobe;
    use crate::model::fresnel::fresnel;
    use crate::model::geometry::Direction;

    #[test]
    fn exp_neg_is_accurate_to_a_few_ulp() {
        for i in 0..=70_000 {
            let x = i as f64 * 0.01;
            let want = (-x).exp();
            let got = exp_neg(x);
            assert!(
                (got - want).abs() <= 4e-16 * want,
                "x = {x}: {got} vs {want}"
            );
        }
        assert_eq!(exp_neg(0.0), 1.0);
    }

    fn pairs() -> Vec<Pair> {
        let mut out = Vec::new();
        let angles = [
            0.0,
            1e-6,
            10.0,
            30.0,
            45.0,
            60.0,
            80.0,
            89.9,
            90.0 - 1e-6,
            90.0,
        ];
        for &psi in &angles {
            for &theta in &angles {
                for phi in [0.0, 30.0, 90.0, 180.0, -100.0] {
                    out.push(Pair::in_plane_deg(psi, theta, phi));
                }
            }
        }
        out.push(Pair::from_directions(
            Direction::from_polar_deg(40.0, 170.0),
            Direction::from_polar_deg(20.0, 15.0),
        ));
        out
    }

    #[test]
    fn batch_equals_the_scalar_path() {
        let ps = pairs();
        for model in [Model::Physical, Model::Paper] {
            for n_v in [None, Some(1.0), Some(1.5), Some(3.0)] {
                for r in [
                    Roughness::isotropic(0.2),
                    Roughness::isotropic(1e-3),
                    Roughness::anisotropic(0.1, 0.4, 30.0),
                ] {
                    let batch = lobes(&ps, &r, model, n_v);
                    for (i, p) in ps.iter().enumerate() {
                        let index = FresnelIndex::new(2.29, 3.37);
                        let want = lobe(p, &r, model, n_v)
                            .map_or(0.0, |l| l.scale * fresnel(l.cos_chi, index));
                        let got = batch.scale[i] * fresnel(batch.cos_chi[i], index);
                        assert!(got.is_finite() && got >= 0.0);
                        // Rounding of the exponent scales with its size (≤ 700).
                        assert!(
                            (got - want).abs() <= 1e-11 * want.abs() + 1e-300,
                            "{model:?} {n_v:?} {r:?} pair {i}: {got} vs {want}"
                        );
                    }
                }
            }
        }
    }
}
