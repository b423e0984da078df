//! The lobe: everything of the BRDF but the metal's Fresnel factor, written
//! once for every arithmetic (docs/model.md §"Bare metal", §"Varnished
//! metal"). Every BRDF of the model factors as
//!
//! BRDF(λ) = scale · F(cos χ, N(λ)),
//!
//! where the geometry fixes `scale` — D (Eq. 8 / normalised Beckmann, with
//! m(β) of Eq. 19), G (Eq. 18), the cosines, the varnish transmittances
//! (Eq. 22–25) — and the facet incidence cos χ = cos ψ′ (Eq. 7, 26).
//!
//! The evaluation has two stages:
//!
//! 1. [`LobeSetup::input`], in f64: the pair's half vector rotated into the
//!    stroke frame of the roughness and, under a varnish, the pair refracted
//!    into it with the two transmittances ([`Interface::enter`]);
//! 2. [`lobe`], generic over [`Real`]: D, G and the product, written with
//!    masks instead of early returns, so that the same source is the scalar
//!    exact path (f64, one geometry), the batch path (f64, a vectorised loop
//!    over geometries) and the fast path's lanes (f32, with the error bound
//!    of [`super::fast`] counted for exactly this formulation).
//!
//! [`with_lobe_kind!`] is the one place where a request's variant, varnish
//! and isotropy become the compile-time parameters of [`lobe`].

use std::f64::consts::PI;

use super::brdf::Model;
use super::distribution::{Beckmann, Roughness};
use super::geometry::{HalfVector, Pair};
use super::real::Real;
use super::varnish::Interface;

/// What a request's lobes are: the choices that are the same for every
/// geometry, compiled into [`lobe`] as constants.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub struct LobeKind {
    /// `physical` (normalised D, the 1/4 Jacobian, varnish-internal cosines
    /// and the n² law) or `paper`.
    pub physical: bool,
    /// Under a varnish of index n_v > 1.
    pub varnished: bool,
    /// m∥ = m⊥: no stroke frame.
    pub isotropic: bool,
}

/// Calls `$f::<PHYSICAL, VARNISHED, ISOTROPIC>($args)` for the
/// [`LobeKind`] `$kind`: the one dispatch from a request's variant to the
/// compiled lobe.
#[macro_export]
#[doc(hidden)]
macro_rules! with_lobe_kind {
    ($kind:expr, $f:ident $(::<$($t:ty),+>)? ( $($args:expr),* $(,)? )) => {{
        let kind: $crate::model::lobe::LobeKind = $kind;
        match (kind.physical, kind.varnished, kind.isotropic) {
            (true, true, true) => $f::<$($($t,)+)? true, true, true>($($args),*),
            (true, true, false) => $f::<$($($t,)+)? true, true, false>($($args),*),
            (true, false, true) => $f::<$($($t,)+)? true, false, true>($($args),*),
            (true, false, false) => $f::<$($($t,)+)? true, false, false>($($args),*),
            (false, true, true) => $f::<$($($t,)+)? false, true, true>($($args),*),
            (false, true, false) => $f::<$($($t,)+)? false, true, false>($($args),*),
            (false, false, true) => $f::<$($($t,)+)? false, false, true>($($args),*),
            (false, false, false) => $f::<$($($t,)+)? false, false, false>($($args),*),
        }
    }};
}
pub use with_lobe_kind;

/// One geometry's input to [`lobe`]: the half vector h = L + E with its
/// tangential part in the stroke frame, the cosines of L and E, all inside
/// the varnish when there is one, and the varnish's transmittance factor.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct LobeInput<R> {
    /// h∥ (along the strokes).
    pub h_par: R,
    /// h⊥ (across the strokes).
    pub h_perp: R,
    /// h_z = cos ψ + cos θ.
    pub h_z: R,
    /// cos ψ (cos ψ_v under a varnish).
    pub cos_light: R,
    /// cos θ (cos θ_v under a varnish).
    pub cos_view: R,
    /// Under a varnish: (1 − R_s(ψ))(1 − R_i(θ_v)) for the physical model,
    /// the same over the *air* cosines cos ψ cos θ for the paper's (Eq. 26
    /// keeps the air angles); 1 for bare metal (and unused).
    pub transmit: R,
}

impl LobeInput<f64> {
    /// The input rounded to `R` (once per component).
    #[inline(always)]
    pub fn rounded<R: Real>(&self) -> LobeInput<R> {
        LobeInput {
            h_par: R::from_f64(self.h_par),
            h_perp: R::from_f64(self.h_perp),
            h_z: R::from_f64(self.h_z),
            cos_light: R::from_f64(self.cos_light),
            cos_view: R::from_f64(self.cos_view),
            transmit: R::from_f64(self.transmit),
        }
    }
}

/// The lobe at one geometry: BRDF(λ) = `scale` · F(`cos_chi`, N(λ)).
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct LobeValue<R> {
    /// Everything but F, sr⁻¹; 0 where `valid` is false. Computed with the
    /// Beckmann exponent clamped to [`Real::MAX_EXPONENT`].
    pub scale: R,
    /// cos ψ′ (cos ψ′_v under a varnish), the facet incidence of F.
    pub cos_chi: R,
    /// The Beckmann exponent x = tan²α/m(β)².
    pub exponent: R,
    /// h_z > 0: otherwise the BRDF vanishes by construction.
    pub valid: bool,
}

/// The constants of [`lobe`] in its arithmetic.
#[derive(Debug, Clone, Copy)]
pub struct LobeConsts<R> {
    beckmann: Beckmann<R>,
    /// 1/4 (physical, bare), 1/(4 n_v²) (physical, varnished: radiance over
    /// n² is what crosses the interface) or 1/(4π) (paper: its D omits 1/π
    /// and its denominator the 4, docs/model.md §"Units").
    prefactor: R,
}

/// The lobe of one surface, prepared once: the roughness, the model
/// variant, and the varnish interface at one index.
#[derive(Debug, Clone, Copy)]
pub struct LobeSetup {
    kind: LobeKind,
    roughness: Roughness,
    /// The interface when varnished (n_v > 1); an index of 1 is no
    /// interface at all, so that bare metal is exactly n_v = 1.
    interface: Interface,
    prefactor: f64,
}

impl LobeSetup {
    /// The lobe of `roughness` in `model` under a varnish of index `n_v`
    /// (`None` or 1: bare metal).
    #[inline]
    pub fn new(roughness: &Roughness, model: Model, n_v: Option<f64>) -> Self {
        Self::with_interface(
            roughness,
            model,
            n_v.filter(|&n| n != 1.0).map(Interface::new),
        )
    }

    /// [`Self::new`] with the interface prepared (`None`: bare metal).
    #[inline(always)]
    pub fn with_interface(
        roughness: &Roughness,
        model: Model,
        interface: Option<Interface>,
    ) -> Self {
        let physical = model == Model::Physical;
        let prefactor = match (physical, interface) {
            (true, Some(i)) => 0.25 * (i.inv_n_v * i.inv_n_v),
            (true, None) => 0.25,
            (false, _) => 0.25 / PI,
        };
        LobeSetup {
            kind: LobeKind {
                physical,
                varnished: interface.is_some(),
                isotropic: roughness.is_isotropic(),
            },
            roughness: *roughness,
            interface: interface.unwrap_or(Interface::NONE),
            prefactor,
        }
    }

    /// The compile-time choices of this lobe.
    pub fn kind(&self) -> LobeKind {
        self.kind
    }

    /// The constants of [`lobe`] in `R`.
    #[inline(always)]
    pub fn consts<R: Real>(&self) -> LobeConsts<R> {
        LobeConsts {
            beckmann: Beckmann::new(&self.roughness),
            prefactor: R::from_f64(self.prefactor),
        }
    }

    /// Stage 1 of the lobe in f64, for any lobe kind.
    #[inline(always)]
    pub fn input(&self, pair: &Pair) -> LobeInput<f64> {
        if self.kind.varnished {
            self.input_of::<true>(pair)
        } else {
            self.input_of::<false>(pair)
        }
    }

    /// Stage 1 of the lobe in f64: h rotated into the stroke frame
    /// ([`Roughness::to_stroke_frame`]) and, when `VARNISHED`, both
    /// directions refracted into the varnish (Eq. 20, 21: the tangential
    /// parts, and so h's, scale by 1/n_v, φ is unchanged) with the
    /// transmittance factor of [`LobeInput::transmit`]. 1 − R_i(θ_v) is
    /// taken as 1 − R_s(θ) (Stokes), in closed form.
    #[inline(always)]
    pub fn input_of<const VARNISHED: bool>(&self, pair: &Pair) -> LobeInput<f64> {
        let (h_par, h_perp) = self.roughness.to_stroke_frame(pair.h[0], pair.h[1]);
        if !VARNISHED {
            return LobeInput {
                h_par,
                h_perp,
                h_z: pair.h[2],
                cos_light: pair.cos_light,
                cos_view: pair.cos_view,
                transmit: 1.0,
            };
        }
        let i = &self.interface;
        let (cos_light, t_light) = i.enter(pair.cos_light);
        let (cos_view, t_view) = i.enter(pair.cos_view);
        LobeInput {
            h_par: h_par * i.inv_n_v,
            h_perp: h_perp * i.inv_n_v,
            h_z: cos_light + cos_view,
            cos_light,
            cos_view,
            transmit: if self.kind.physical {
                t_light * pair.cos_light * (t_view * pair.cos_view)
            } else {
                t_light * t_view
            },
        }
    }

    /// The exact (f64) lobe of `pair`, or `None` where the BRDF is
    /// identically zero: |L + E| = 0 or cos α ≤ 0, or D below e^−700 of its
    /// peak (taken as 0, which also spares F).
    #[inline]
    pub fn exact(&self, pair: &Pair) -> Option<LobeValue<f64>> {
        let value = exact_dispatch(self, pair);
        (value.scale > 0.0 && value.exponent <= f64::MAX_EXPONENT).then_some(value)
    }

    /// [`Self::exact`] without its run-time dispatch, for a caller that is
    /// itself compiled for the run-time instruction set (it is inlined into
    /// it): the same operations, so the same values.
    #[inline(always)]
    pub(crate) fn exact_inline(&self, pair: &Pair) -> Option<LobeValue<f64>> {
        let value = self.exact_value(pair);
        (value.scale > 0.0 && value.exponent <= f64::MAX_EXPONENT).then_some(value)
    }

    /// The exact lobe of `pair` for this lobe's kind.
    #[inline(always)]
    fn exact_value(&self, pair: &Pair) -> LobeValue<f64> {
        let consts = self.consts::<f64>();
        let input = self.input(pair);
        with_lobe_kind!(self.kind, exact_lobe(&consts, input))
    }
}

/// [`LobeSetup::exact`]'s lobe, compiled for the instruction sets chosen at
/// run time like the vectorised paths, so that its fused multiply-adds are
/// the processor's own (the values are the same either way: a fused
/// multiply-add rounds once wherever it is computed).
#[multiversion::multiversion(targets(
    "x86_64+avx512f+avx512dq+avx512vl+avx2+fma",
    "x86_64+avx2+fma",
    "aarch64+neon"
))]
fn exact_dispatch(setup: &LobeSetup, pair: &Pair) -> LobeValue<f64> {
    setup.exact_value(pair)
}

/// [`lobe`] for one geometry in f64, returning as soon as the exponent says
/// D is zero (the far tails of a smooth lobe, most of a scan at small m),
/// before e^−x: the same operations, so the same values, as the masked form.
#[inline(always)]
fn exact_lobe<const PHYSICAL: bool, const VARNISHED: bool, const ISOTROPIC: bool>(
    consts: &LobeConsts<f64>,
    input: LobeInput<f64>,
) -> LobeValue<f64> {
    let h = HalfVector::new(input.h_par, input.h_perp, input.h_z);
    let (exponent, factor) = consts.beckmann.exponent::<PHYSICAL, ISOTROPIC>(&h);
    if !(h.valid && exponent <= f64::MAX_EXPONENT) {
        return LobeValue {
            scale: 0.0,
            cos_chi: 0.0,
            exponent,
            valid: h.valid,
        };
    }
    let d = consts.beckmann.d_at(&h, exponent, factor);
    shade::<f64, PHYSICAL, VARNISHED>(consts, &input, &h, d, exponent)
}

/// Stage 2: the lobe of one geometry from its [`LobeInput`], in `R`.
///
/// * D from [`Beckmann::eval`] (normalised for `PHYSICAL`, the paper's
///   Eq. 8 with m(β) otherwise);
/// * physical, or bare metal: D G/(cos ψ cos θ), with the ratio form of G
///   ([`HalfVector::g_over_cosines`]) that stays finite at 90°; physical
///   under a varnish the cosines are the internal ones and the factor
///   T_s T_i/n_v² comes with the input and the prefactor
///   (f = T_s T_i D_n G_v/(4 cos ψ_v cos θ_v n_v²));
/// * paper under a varnish: (T_s/cos ψ)(T_i/cos θ) D_p G_v/(4π), G itself
///   ([`HalfVector::g`]) with the air cosines in the input's factor.
///
/// No branch depends on the data: where h_z ≤ 0 the scale is 0 by a mask.
#[inline(always)]
pub fn lobe<R: Real, const PHYSICAL: bool, const VARNISHED: bool, const ISOTROPIC: bool>(
    consts: &LobeConsts<R>,
    input: LobeInput<R>,
) -> LobeValue<R> {
    let (h, d, exponent) = facet::<R, PHYSICAL, ISOTROPIC>(consts, &input);
    shade::<R, PHYSICAL, VARNISHED>(consts, &input, &h, d, exponent)
}

/// The first half of [`lobe`]: the half vector and D with its exponent.
#[inline(always)]
fn facet<R: Real, const PHYSICAL: bool, const ISOTROPIC: bool>(
    consts: &LobeConsts<R>,
    input: &LobeInput<R>,
) -> (HalfVector<R>, R, R) {
    let h = HalfVector::new(input.h_par, input.h_perp, input.h_z);
    let (d, exponent) = consts.beckmann.eval::<PHYSICAL, ISOTROPIC>(&h);
    (h, d, exponent)
}

/// The second half of [`lobe`]: G, the transmittance factor, the product.
#[inline(always)]
fn shade<R: Real, const PHYSICAL: bool, const VARNISHED: bool>(
    consts: &LobeConsts<R>,
    input: &LobeInput<R>,
    h: &HalfVector<R>,
    d: R,
    exponent: R,
) -> LobeValue<R> {
    let geometric = if VARNISHED {
        let g = if PHYSICAL {
            h.g_over_cosines(input.cos_light, input.cos_view)
        } else {
            h.g(input.cos_light, input.cos_view)
        };
        input.transmit * g
    } else {
        h.g_over_cosines(input.cos_light, input.cos_view)
    };
    LobeValue {
        scale: R::select(h.valid, consts.prefactor * d * geometric, R::ZERO),
        cos_chi: h.cos_psi_prime(),
        exponent,
        valid: h.valid,
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::model::geometry::Direction;

    /// The lobe written the plain way from docs/model.md, with angles and
    /// trigonometry, for directions away from the delicate edges.
    fn reference(l: Direction, e: Direction, r: (f64, f64, f64), physical: bool, n_v: f64) -> f64 {
        let (m_par, m_perp, sigma) = r;
        let refract = |d: Direction| {
            let (x, y) = (d.x / n_v, d.y / n_v);
            [x, y, (1.0 - x * x - y * y).sqrt()]
        };
        let (li, ei) = (refract(l), refract(e));
        let h: Vec<f64> = (0..3).map(|k| li[k] + ei[k]).collect();
        let norm = (h[0] * h[0] + h[1] * h[1] + h[2] * h[2]).sqrt();
        let cos_alpha = h[2] / norm;
        let cos_psi_p = (li[0] * h[0] + li[1] * h[1] + li[2] * h[2]) / norm;
        let alpha = cos_alpha.acos();
        let beta = h[1].atan2(h[0]) - sigma.to_radians();
        let inv_m2_beta =
            beta.cos().powi(2) / (m_par * m_par) + beta.sin().powi(2) / (m_perp * m_perp);
        let e_term = (-alpha.tan().powi(2) * inv_m2_beta).exp() / cos_alpha.powi(4);
        let g = 1f64
            .min(2.0 * cos_alpha * ei[2] / cos_psi_p)
            .min(2.0 * cos_alpha * li[2] / cos_psi_p);
        let transmittance = |c: f64| {
            let s = (1.0 - c * c).sqrt();
            let (chi, chi_v) = (c.acos(), (s / n_v).asin());
            if n_v == 1.0 {
                return 1.0;
            }
            let r_perp = (chi_v - chi).sin() / (chi_v + chi).sin();
            let r_par = (chi - chi_v).tan() / (chi + chi_v).tan();
            1.0 - (r_perp * r_perp + r_par * r_par) / 2.0
        };
        let t = transmittance(l.cos) * transmittance(e.cos);
        if physical {
            let d = e_term / (PI * m_par * m_perp);
            t * d * g / (4.0 * li[2] * ei[2] * n_v * n_v)
        } else {
            let d = e_term * inv_m2_beta;
            t * d * g / (l.cos * e.cos) / (4.0 * PI)
        }
    }

    #[test]
    fn both_arithmetics_match_the_reference_for_every_kind() {
        let mut checked = 0;
        for &(lt, lp, et, ep) in &[
            (30.0, 180.0, 50.0, 0.0),
            (45.0, 170.0, 20.0, 15.0),
            (60.0, 200.0, 75.0, -40.0),
            (10.0, 180.0, 12.0, 120.0),
        ] {
            let (l, e) = (
                Direction::from_polar_deg(lt, lp),
                Direction::from_polar_deg(et, ep),
            );
            let pair = Pair::from_directions(l, e);
            for model in [Model::Physical, Model::Paper] {
                for n_v in [1.0, 1.5] {
                    for r in [(0.3, 0.3, 0.0), (0.1, 0.4, 30.0), (0.4, 0.15, -70.0)] {
                        let roughness = Roughness::anisotropic(r.0, r.1, r.2).unwrap();
                        let setup = LobeSetup::new(&roughness, model, Some(n_v));
                        let want = reference(l, e, r, model == Model::Physical, n_v);
                        let exact = setup.exact(&pair).unwrap();
                        assert!(
                            (exact.scale - want).abs() <= 1e-12 * want,
                            "{model:?} {n_v} {r:?}: {} vs {want}",
                            exact.scale
                        );
                        let input = setup.input(&pair).rounded::<f32>();
                        let consts = setup.consts::<f32>();
                        let lane = with_lobe_kind!(setup.kind(), lobe::<f32>(&consts, input));
                        assert!(
                            (lane.scale as f64 - want).abs() <= 1e-5 * want,
                            "f32 {model:?} {n_v} {r:?}: {} vs {want}",
                            lane.scale
                        );
                        checked += 1;
                    }
                }
            }
        }
        assert_eq!(checked, 48);
    }

    #[test]
    fn below_the_horizon_or_at_a_vanishing_half_vector_the_lobe_is_zero() {
        let r = Roughness::isotropic(0.3).unwrap();
        let setup = LobeSetup::new(&r, Model::Physical, None);
        // L = (−1, 0, 0), E = (1, 0, 0): L + E = 0.
        assert!(setup.exact(&Pair::in_plane_deg(90.0, 90.0, 0.0)).is_none());
        // h_z = 0 with a small Beckmann exponent (h_z² is then taken as 1,
        // so the exponent alone would let the lobe through): both grazing,
        // E across L, h = (−1, 1, 0). Zero whatever the model.
        for model in [Model::Physical, Model::Paper] {
            let setup = LobeSetup::new(&r, model, None);
            assert!(
                setup.exact(&Pair::in_plane_deg(90.0, 90.0, 90.0)).is_none(),
                "{model:?}"
            );
        }
        let input = LobeInput {
            h_par: 0.1,
            h_perp: 0.0,
            h_z: 0.0,
            cos_light: 0.0,
            cos_view: 0.0,
            transmit: 1.0,
        };
        let v = with_lobe_kind!(setup.kind(), lobe::<f64>(&setup.consts::<f64>(), input));
        assert!(!v.valid && v.scale == 0.0);
        // A D past e^−700 of its peak is zero, not a subnormal guess.
        let smooth = LobeSetup::new(&Roughness::isotropic(1e-4).unwrap(), Model::Physical, None);
        assert!(smooth.exact(&Pair::in_plane_deg(0.0, 80.0, 0.0)).is_none());
    }
}
