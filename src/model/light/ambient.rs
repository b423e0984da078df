//! A uniform sky (docs/model.md §"Uniform ambient light"): the
//! directional–hemispherical reflectance of the surface towards a view E,
//!
//! ρ(E; λ) = R_s(θ; λ) + ∫_{H²} f(L, E; λ) cos ψ_L dω_L,
//!
//! so that a sky of uniform radiance L_a is reflected towards E as L_a ρ(E)
//! (R_s, the varnish's own mirror reflection, reflects the sky behind the
//! mirror direction; it is 0 on bare metal).
//!
//! The integral is taken in coordinates centred on the mirror direction
//! R = (−sin θ, 0, cos θ) of E = (sin θ, 0, cos θ), where the lobe is:
//! L = cos t R + sin t (cos β e₁ + sin β e₂), e₁ = (−cos θ, 0, −sin θ)
//! towards the horizon, e₂ = (0, 1, 0), dω = sin t dt dβ. The horizon is at
//! t_h(β) = atan2(cos θ, sin θ cos β), and L_z = r sin(t_h − t) with
//! r = √(cos²θ + sin²θ cos²β) (no cancellation near the horizon). The polar
//! angle is mapped logarithmically on the lobe's width w = 2 m_min,
//! t = w (e^{uℓ} − 1), ℓ = ln(1 + t_h/w), u ∈ [0, 1], so that a lobe of any
//! width takes a fixed share of the range; h = L + E is formed as
//! (2 sin θ sin²(t/2) − sin t cos β cos θ, sin t sin β, L_z + cos θ), free of
//! the cancellation of L + E near the mirror direction.

use super::{integrate_2d, QuadratureLimits};
use crate::model::brdf::{SpectralTerms, Surface};
use crate::model::fresnel_fit::FresnelFit;
use crate::model::geometry::{sin_cos_polar_deg, Pair};
use crate::model::quadrature::QuadratureReport;
use std::f64::consts::PI;
use std::sync::atomic::AtomicBool;

/// Initial panels over the mapped polar angle u ∈ [0, 1]: the lobe's core
/// (t ≤ 3w) lies within u ≤ ln 4/ℓ, a tenth of the range or more.
const POLAR_PANELS: usize = 6;
/// Initial panels over the azimuth β for isotropic roughness (β ∈ [0, π],
/// the integrand even in β).
const AZIMUTH_PANELS: usize = 4;

/// ρ's integral through F's fits, where every wavelength has the same lobe
/// (bare metal or a constant varnish, nothing printed over it) and a fit
/// of F (MODEL.md's F is smooth in c = cos χ: [`FresnelFit`]). With
/// F_λ(c) = a₀ + Σ_k a_k T_k(2c − 1),
/// ρ(λ) − R_s = ∫ s F_λ(c) dω = a₀ M₀ + Σ_k a_k (U_k − 2 M₀),
/// M₀ = ∫ s dω and U_k = ∫ s (2 + T_k) dω, s the lobe's scale: one
/// integral of D + 1 λ-independent moments instead of one of every
/// wavelength, and each U_k between M₀ and 3 M₀, so that a relative
/// tolerance on it is one on M₀. The error that reaches ρ(λ) is then at most
/// the moments' tolerance times (|a₀| + 5 Σ_k |a_k|)/min F_λ (the
/// amplification the moments are integrated under, to half the tolerance),
/// plus the fit's own bound, held to the other half.
struct MomentForm {
    fits: Vec<FresnelFit>,
    degree: usize,
    n_v: Option<f64>,
    amplification: f64,
}

impl MomentForm {
    fn of(terms: &SpectralTerms, rel_tol: f64) -> Option<Self> {
        if terms.overlay().is_some() {
            return None;
        }
        let (n_v, indices) = terms.batch_parts()?;
        let fits = indices
            .iter()
            .map(|&i| FresnelFit::new(i).filter(|f| f.rel_error_bound <= rel_tol / 2.0))
            .collect::<Option<Vec<_>>>()?;
        let degree = fits.iter().map(FresnelFit::degree).max()?;
        let mut amplification = 1.0f64;
        for fit in &fits {
            let a = fit.coefficients();
            let tail: f64 = a[1..].iter().map(|&c| (c as f64).abs()).sum();
            let least = (0..=64)
                .map(|i| fit.eval(i as f32 / 64.0) as f64)
                .fold(f64::INFINITY, f64::min);
            if least.is_nan() || least <= 0.0 {
                return None;
            }
            amplification = amplification.max(((a[0] as f64).abs() + 5.0 * tail) / least);
        }
        Some(MomentForm {
            fits,
            degree,
            n_v,
            amplification,
        })
    }

    /// Adds s · (1, 2 + T₁(t), …, 2 + T_D(t)), t = 2c − 1, into `out`.
    fn add(&self, s: f64, cos_chi: f64, out: &mut [f64]) {
        let t = 2.0 * cos_chi - 1.0;
        out[0] += s;
        let (mut previous, mut current) = (1.0, t);
        for o in &mut out[1..=self.degree] {
            *o += s * (2.0 + current);
            let next = 2.0 * t * current - previous;
            previous = current;
            current = next;
        }
    }

    /// ρ(λ) − R_s of each wavelength from the moments.
    fn reflectances(&self, moments: &[f64], out: &mut [f64]) {
        let m0 = moments[0];
        for (o, fit) in out.iter_mut().zip(&self.fits) {
            let a = fit.coefficients();
            *o = a[0] as f64 * m0
                + (1..=self.degree)
                    .map(|k| a[k] as f64 * (moments[k] - 2.0 * m0))
                    .sum::<f64>();
        }
    }
}

/// Views closer to the horizon are taken at it: ρ there is within 10⁻⁶ of
/// its limit (gold under m = 0.05 moves by 4·10⁻⁷ from 89.99999° to
/// 89.999999°), where exactly at it the BRDF's 1/cos θ is not a number
/// (bare metal's lobe is then 0, but a print's zero weight times it is not).
const HORIZON_DEG: f64 = 90.0 - 1e-6;

/// Writes ρ(E; λ) into `out` (one slot per wavelength of `terms`) for the
/// view at observation `observation_deg` ∈ [0°, 90°] and azimuth 0, the
/// strokes of `surface.roughness` at their azimuth relative to the view; the
/// integral converged to `rel_tol` within `limits.max_panels_2d` panels per
/// dimension, stopping (unconverged) when `cancel` is set. For many views,
/// [`Hemisphere`] makes F's fits once.
pub fn hemispherical_reflectance(
    observation_deg: f64,
    surface: &Surface,
    terms: &SpectralTerms,
    rel_tol: f64,
    limits: &QuadratureLimits,
    cancel: &AtomicBool,
    out: &mut [f64],
) -> QuadratureReport {
    Hemisphere::new(terms, rel_tol, limits).reflectance(observation_deg, surface, cancel, out)
}

/// [`hemispherical_reflectance`] prepared for `terms` at a tolerance: F's
/// moments' form, where it applies, made once for every view.
pub struct Hemisphere<'a> {
    terms: &'a SpectralTerms,
    rel_tol: f64,
    limits: QuadratureLimits,
    moments: Option<MomentForm>,
}

impl<'a> Hemisphere<'a> {
    /// The integral over `terms` to `rel_tol` within `limits`.
    pub fn new(terms: &'a SpectralTerms, rel_tol: f64, limits: &QuadratureLimits) -> Self {
        Hemisphere {
            terms,
            rel_tol,
            limits: *limits,
            moments: MomentForm::of(terms, rel_tol),
        }
    }

    /// The wavelengths of its terms, the slots of [`Self::reflectance`]'s
    /// `out`.
    pub fn wavelengths(&self) -> usize {
        self.terms.len()
    }

    /// Whether it integrates F's moments (one integral of D + 1 moments for
    /// every wavelength) rather than each wavelength.
    pub fn takes_moments(&self) -> bool {
        self.moments.is_some()
    }

    /// [`hemispherical_reflectance`] towards `observation_deg`.
    pub fn reflectance(
        &self,
        observation_deg: f64,
        surface: &Surface,
        cancel: &AtomicBool,
        out: &mut [f64],
    ) -> QuadratureReport {
        let (terms, rel_tol, limits) = (self.terms, self.rel_tol, &self.limits);
        let observation_deg = observation_deg.min(HORIZON_DEG);
        out.iter_mut().for_each(|v| *v = 0.0);
        let (sin_theta, cos_theta) = sin_cos_polar_deg(observation_deg);
        let roughness = &surface.roughness;
        let w = (2.0 * roughness.m_min()).clamp(1e-12, 1.0);
        // What depends on β alone, kept for the inner integral's points
        // (all at the outer point's β).
        let at_beta = std::cell::Cell::new((f64::NAN, [0.0; 5]));
        // The light at (β, u) as the pair it makes with E, and its weight
        // cos ψ dω/(dβ du); `None` where it is at the horizon.
        let light = |beta: f64, u: f64| -> Option<(Pair, f64)> {
            let (last, kept) = at_beta.get();
            let [sin_beta, cos_beta, t_h, l, r] = if last.to_bits() == beta.to_bits() {
                kept
            } else {
                let (sin_beta, cos_beta) = beta.sin_cos();
                let b = sin_theta * cos_beta;
                let t_h = cos_theta.atan2(b);
                let terms = [
                    sin_beta,
                    cos_beta,
                    t_h,
                    (t_h / w).ln_1p(),
                    cos_theta.hypot(b),
                ];
                at_beta.set((beta, terms));
                terms
            };
            let t = w * (u * l).exp_m1();
            let sin_t = t.sin();
            let half = (0.5 * t).sin();
            let cos_light = (r * (t_h - t).sin()).max(0.0);
            let pair = Pair {
                h: [
                    2.0 * sin_theta * half * half - sin_t * cos_beta * cos_theta,
                    sin_t * sin_beta,
                    cos_light + cos_theta,
                ],
                cos_light,
                cos_view: cos_theta,
            };
            // dω = sin t dt dβ, dt = ℓ (t + w) du; the cosine of the light.
            let weight = cos_light * sin_t * l * (t + w);
            (weight > 0.0).then_some((pair, weight))
        };
        // Isotropic roughness is symmetric about the plane of E and N: half the
        // azimuths, twice. Brushed: the whole circle, in as many panels as the
        // lobe is elongated (its azimuthal width is about m_min/m_max radians;
        // 15 points a panel then see it, and the adaptivity resolves it).
        let (beta0, symmetric_factor, beta_panels) = if roughness.is_isotropic() {
            (0.0, 2.0, AZIMUTH_PANELS)
        } else {
            let ratio = roughness.m_par().max(roughness.m_perp()) / roughness.m_min();
            let panels = ratio.ceil().min(limits.max_panels_2d as f64) as usize;
            (-PI, 1.0, panels.max(2 * AZIMUTH_PANELS))
        };
        let integrate = |f: &dyn Fn(f64, f64, &mut [f64]), tol: f64, o: &mut [f64]| {
            integrate_2d(
                f,
                (beta0, PI, beta_panels),
                (0.0, 1.0, POLAR_PANELS),
                tol,
                limits.max_panels_2d,
                cancel,
                o,
            )
        };
        let report = match &self.moments {
            // One lobe per geometry: F's Chebyshev moments of the lobe, for
            // every wavelength at once.
            Some(form) => {
                let mut moments = vec![0.0; form.degree + 1];
                let report = integrate(
                    &|beta, u, o| {
                        if let Some((pair, weight)) = light(beta, u) {
                            if let Some(lobe) =
                                crate::model::lobe(&pair, roughness, surface.model, form.n_v)
                            {
                                form.add(weight * lobe.scale, lobe.cos_chi, o);
                            }
                        }
                    },
                    rel_tol / (2.0 * form.amplification),
                    &mut moments,
                );
                form.reflectances(&moments, out);
                QuadratureReport {
                    estimated_rel_error: 2.0 * report.estimated_rel_error * form.amplification,
                    ..report
                }
            }
            None => integrate(
                &|beta, u, o| {
                    if let Some((pair, weight)) = light(beta, u) {
                        terms.accumulate(&pair, roughness, surface.model, weight, o);
                    }
                },
                rel_tol,
                out,
            ),
        };
        out.iter_mut().for_each(|v| *v *= symmetric_factor);
        if let Some(varnish) = &surface.varnish {
            for (o, &lambda) in out.iter_mut().zip(&terms.wavelengths_nm) {
                *o += varnish.specular_reflectance(cos_theta, lambda);
            }
        }
        report
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::model::brdf::{IndexSamples, Model};
    use crate::model::distribution::Roughness;
    use crate::model::fresnel::{fresnel, FresnelIndex};
    use crate::model::geometry::Direction;
    use crate::model::overlay::Overlay;
    use crate::model::print::{Ink, InkLayer, Print};
    use crate::model::varnish::{Varnish, VarnishIndex};

    const GOLD: (f64, f64) = (0.47, 2.4);

    fn metal(n_v: Option<f64>) -> SpectralTerms {
        let varnish = n_v.map(|n| Varnish::new(VarnishIndex::Constant(n)).unwrap());
        SpectralTerms::new(
            &IndexSamples::new(vec![550.0], vec![GOLD.0], vec![GOLD.1]).unwrap(),
            varnish.as_ref(),
        )
    }

    fn surface(roughness: Roughness, n_v: Option<f64>) -> Surface {
        Surface {
            roughness,
            varnish: n_v.map(|n| Varnish::new(VarnishIndex::Constant(n)).unwrap()),
            model: Model::Physical,
        }
    }

    /// ρ at one wavelength, asserting that the integral converged.
    fn rho(theta: f64, surface: &Surface, terms: &SpectralTerms, tol: f64) -> f64 {
        let mut out = [0.0];
        let never = AtomicBool::new(false);
        let report = hemispherical_reflectance(
            theta,
            surface,
            terms,
            tol,
            &QuadratureLimits::default(),
            &never,
            &mut out,
        );
        assert!(report.converged, "θ = {theta}: {report:?}");
        out[0]
    }

    /// An opaque white ink of albedo ρ everywhere over `terms`' metal.
    fn white_over(terms: SpectralTerms, albedo: f64, n_v: f64) -> SpectralTerms {
        let print = Print::new(vec![Ink {
            name: "white".into(),
            coverage: 1.0,
            layer: InkLayer::Opaque(vec![albedo]),
        }])
        .unwrap();
        terms.with_overlay(Overlay::new(&[n_v], None, Some(&print)))
    }

    /// A Lambertian f = ρ/π reflects ∫ ρ/π cos ψ dω = ρ of a uniform sky,
    /// at every view, the horizon included (where the metal the white
    /// hides has 1/cos θ = ∞).
    #[test]
    fn a_bare_white_reflects_its_albedo_of_the_sky() {
        let s = surface(Roughness::isotropic(0.05).unwrap(), None);
        let terms = white_over(metal(None), 0.8, 1.0);
        for theta in [0.0, 30.0, 60.0, 85.0, 89.9, 90.0] {
            let r = rho(theta, &s, &terms, 1e-6);
            assert!((r - 0.8).abs() <= 1e-6 * 0.8, "θ = {theta}: {r}");
        }
    }

    /// Under a varnish, a white of albedo 1 sends back all of the sky: what
    /// the varnish reflects (R_s(θ)) plus what enters, is scattered and
    /// leaves, (1 − R_s(θ)) (1 − r_e)/(n_v² (1 − r_i)) with
    /// 1 − r_e = n_v² (1 − r_i) (the Stokes relations integrated over the
    /// hemisphere): 1. With albedo ρ < 1 the same terms give
    /// R_s + (1 − R_s) ρ (1 − r_i)/(1 − ρ r_i), with r_i = 0.596 for 1.5.
    #[test]
    fn a_varnished_white_of_albedo_one_reflects_the_whole_sky() {
        let s = surface(Roughness::isotropic(0.05).unwrap(), Some(1.5));
        let terms = white_over(metal(Some(1.5)), 1.0, 1.5);
        for theta in [0.0, 45.0, 80.0, 89.0] {
            let r = rho(theta, &s, &terms, 1e-6);
            assert!((r - 1.0).abs() <= 2e-5, "θ = {theta}: {r}");
        }
        // ρ = 1/2 at normal view: R_s(0) = 0.04, r_i from its own integral
        // ∫₀¹ R_i(μ) 2μ dμ, summed here by the midpoint rule.
        let n = 1.5f64;
        let r_i: f64 = (0..200_000)
            .map(|k| {
                let mu = (k as f64 + 0.5) / 200_000.0;
                let sin2 = n * n * (1.0 - mu * mu);
                let r = if sin2 >= 1.0 {
                    1.0
                } else {
                    let c = (1.0 - sin2).sqrt();
                    let rs = ((n * mu - c) / (n * mu + c)).powi(2);
                    let rp = ((n * c - mu) / (n * c + mu)).powi(2);
                    0.5 * (rs + rp)
                };
                r * 2.0 * mu / 200_000.0
            })
            .sum();
        assert!((r_i - 0.596).abs() < 1e-3, "{r_i}");
        let half = white_over(metal(Some(1.5)), 0.5, 1.5);
        let want = 0.04 + 0.96 * 0.5 * (1.0 - r_i) / (1.0 - 0.5 * r_i);
        let r = rho(0.0, &s, &half, 1e-6);
        assert!((r - want).abs() <= 1e-5, "{r} {want}");
    }

    /// As m → 0 the lobe becomes the metal's mirror: ρ → F(θ), the loss to
    /// shadowing shrinking with m.
    #[test]
    fn a_smooth_metal_reflects_the_sky_as_its_mirror() {
        let index = FresnelIndex::new(GOLD.0, GOLD.1);
        for theta in [0.0, 40.0, 70.0] {
            let f = fresnel(sin_cos_polar_deg(theta).1, index);
            let mut last = f64::INFINITY;
            for m in [1e-2, 1e-3, 1e-4] {
                let s = surface(Roughness::isotropic(m).unwrap(), None);
                // Below the fits' bounds: F itself at each point.
                let r = rho(theta, &s, &metal(None), 1e-7);
                let gap = (r - f).abs() / f;
                assert!(
                    gap <= 3.0 * m && gap < last,
                    "θ = {theta}, m = {m}: {r} vs F {f}"
                );
                last = gap;
            }
        }
    }

    /// The same integral summed independently: the midpoint rule over the
    /// light's own polar angle and azimuth, ∫∫ f cos ψ sin ψ dψ dΦ, for lobes
    /// wide enough that 600 × 1200 cells resolve them.
    #[test]
    fn the_mirror_centred_integral_is_the_plain_hemisphere_sum() {
        let cases = [
            (Roughness::isotropic(0.3).unwrap(), None, 50.0),
            (Roughness::anisotropic(0.15, 0.4, 30.0).unwrap(), None, 50.0),
            (
                Roughness::anisotropic(0.4, 0.2, -70.0).unwrap(),
                Some(1.5),
                20.0,
            ),
        ];
        for (roughness, n_v, theta) in cases {
            let s = surface(roughness, n_v);
            let terms = metal(n_v);
            let view = Direction::from_polar_deg(theta, 0.0);
            let (np, na) = (600, 1200);
            let mut sum = [0.0];
            for i in 0..np {
                let psi = (i as f64 + 0.5) / np as f64 * PI / 2.0;
                for j in 0..na {
                    let phi = (j as f64 + 0.5) / na as f64 * 2.0 * PI;
                    let light = Direction::from_vector([
                        psi.sin() * phi.cos(),
                        psi.sin() * phi.sin(),
                        psi.cos(),
                    ]);
                    let cell = (PI / 2.0 / np as f64) * (2.0 * PI / na as f64);
                    let weight = psi.cos() * psi.sin() * cell;
                    let pair = Pair::from_directions(light, view);
                    terms.accumulate(&pair, &roughness, Model::Physical, weight, &mut sum);
                }
            }
            let specular = n_v.map_or(0.0, |_| {
                s.varnish
                    .unwrap()
                    .specular_reflectance(sin_cos_polar_deg(theta).1, 550.0)
            });
            let r = rho(theta, &s, &terms, 1e-7);
            let want = sum[0] + specular;
            assert!(
                (r - want).abs() <= 2e-5 * want,
                "{roughness:?} θ {theta}: {r} vs {want}"
            );
        }
    }

    /// The moments' form (one integral for every wavelength, through F's
    /// fits) against each wavelength's own integral (at a tolerance below
    /// the fits' bounds, where the form is not taken), bare and under a
    /// constant varnish, isotropic and brushed, gold's n, κ at 450, 550 and
    /// 650 nm.
    #[test]
    fn the_lobes_moments_give_every_wavelengths_integral() {
        let index = IndexSamples::new(
            vec![450.0, 550.0, 650.0],
            vec![1.4, 0.47, 0.17],
            vec![1.9, 2.4, 3.6],
        )
        .unwrap();
        for (roughness, n_v) in [
            (Roughness::isotropic(0.1).unwrap(), None),
            (Roughness::anisotropic(0.05, 0.2, 40.0).unwrap(), Some(1.5)),
        ] {
            let varnish = n_v.map(|n| Varnish::new(VarnishIndex::Constant(n)).unwrap());
            let terms = SpectralTerms::new(&index, varnish.as_ref());
            let s = surface(roughness, n_v);
            let limits = QuadratureLimits::default();
            assert!(Hemisphere::new(&terms, 1e-5, &limits).takes_moments());
            assert!(!Hemisphere::new(&terms, 1e-7, &limits).takes_moments());
            // The fits take at most half the tolerance.
            let (_, indices) = terms.batch_parts().unwrap();
            let worst = indices
                .iter()
                .map(|&i| FresnelFit::new(i).unwrap().rel_error_bound)
                .fold(0.0, f64::max);
            assert!(MomentForm::of(&terms, 1.9 * worst).is_none());
            assert!(MomentForm::of(&terms, 2.0 * worst).is_some());
            // The amplification, by its formula from each fit's coefficients
            // and F's least value on [0, 1] (the exact F on 1001 points).
            let want = indices
                .iter()
                .map(|&i| {
                    let a = FresnelFit::new(i).unwrap().coefficients().map(f64::from);
                    let least = (0..=1000)
                        .map(|j| fresnel(j as f64 / 1000.0, i))
                        .fold(f64::INFINITY, f64::min);
                    (a[0].abs() + 5.0 * a[1..].iter().map(|c| c.abs()).sum::<f64>()) / least
                })
                .fold(1.0, f64::max);
            let got = MomentForm::of(&terms, 1e-5).unwrap().amplification;
            assert!((got - want).abs() <= 1e-3 * want, "{got} {want}");
            let never = AtomicBool::new(false);
            for theta in [10.0, 70.0] {
                let (mut by_moments, mut each) = ([0.0; 3], [0.0; 3]);
                let r = hemispherical_reflectance(
                    theta,
                    &s,
                    &terms,
                    1e-5,
                    &limits,
                    &never,
                    &mut by_moments,
                );
                assert!(r.converged);
                hemispherical_reflectance(theta, &s, &terms, 1e-7, &limits, &never, &mut each);
                for (m, e) in by_moments.iter().zip(&each) {
                    assert!(
                        (m - e).abs() <= 1e-5 * e,
                        "θ {theta}: {by_moments:?} vs {each:?}"
                    );
                }
            }
        }
        // A print over the metal has no single lobe: each wavelength's own.
        let terms = white_over(metal(None), 0.5, 1.0);
        assert!(!Hemisphere::new(&terms, 1e-4, &QuadratureLimits::default()).takes_moments());
    }

    /// The first pass of a brushed integral has as many azimuth panels as
    /// the lobe is elongated, and at least 8 (for isotropic roughness 4 over
    /// half the circle), each of 15 points times 6 polar panels of 15: at a
    /// tolerance the first pass meets, exactly that many evaluations.
    #[test]
    fn the_first_pass_resolves_the_lobes_azimuthal_width() {
        let terms = metal(None);
        let never = AtomicBool::new(false);
        let limits = QuadratureLimits::default();
        for (roughness, panels) in [
            (Roughness::isotropic(0.3).unwrap(), 4),
            (Roughness::anisotropic(0.2, 0.4, 10.0).unwrap(), 8),
            (Roughness::anisotropic(0.3, 0.02, 10.0).unwrap(), 15),
        ] {
            let s = surface(roughness, None);
            let mut out = [0.0];
            let r = hemispherical_reflectance(30.0, &s, &terms, 0.5, &limits, &never, &mut out);
            assert_eq!(
                r.evaluations,
                panels * 15 * POLAR_PANELS * 15,
                "{roughness:?}"
            );
        }
    }

    /// Brushed strokes are an axis: the reflectance is the same with the
    /// strokes mirrored in the view's plane (σ → −σ) or turned by 180°.
    #[test]
    fn the_reflectance_is_even_in_the_stroke_azimuth_and_of_period_180() {
        let terms = metal(None);
        let at = |sigma: f64| {
            let s = surface(Roughness::anisotropic(0.05, 0.3, sigma).unwrap(), None);
            rho(60.0, &s, &terms, 1e-7)
        };
        let base = at(35.0);
        for other in [at(-35.0), at(215.0), at(-145.0)] {
            assert!((other - base).abs() <= 1e-6 * base, "{base} {other}");
        }
        // Along the view's plane or across it: not the same.
        assert!((at(0.0) - at(90.0)).abs() > 1e-3 * base);
    }

    /// For any roughness and view the physical lobe returns at most what
    /// arrives (F ≤ 1, V-cavity G ≤ 1): ρ ≤ 1; a view along the horizon
    /// is the limit of views above it, and under a varnish all mirror
    /// (R_s → 1).
    #[test]
    fn the_lobe_reflects_at_most_the_whole_sky() {
        let terms = metal(None);
        for m in [0.02, 0.3, 1.0, 3.0] {
            for theta in [0.0, 60.0, 89.0, 90.0] {
                let s = surface(Roughness::isotropic(m).unwrap(), None);
                let r = rho(theta, &s, &terms, 1e-6);
                assert!((0.0..=1.0 + 1e-6).contains(&r), "m {m}, θ {theta}: {r}");
            }
        }
        let s = surface(Roughness::isotropic(0.05).unwrap(), None);
        let (at, near) = (rho(90.0, &s, &terms, 1e-6), rho(89.9999, &s, &terms, 1e-6));
        assert!(at > 0.9 && (at - near).abs() < 1e-4, "{at} {near}");
        let s = surface(Roughness::isotropic(0.1).unwrap(), Some(1.5));
        let r = rho(90.0, &s, &metal(Some(1.5)), 1e-6);
        assert!((r - 1.0).abs() < 1e-6, "{r}");
    }
}
