//! Printed areas (docs/model.md §"Printed areas"): halftone inks printed on
//! the metal under the varnish, mixed by area.
//!
//! k inks of coverages c_1 … c_k printed as independent screens leave each of
//! the 2^k overprints S (a set of inks) on the fraction
//!
//! a_S = Π_{i∈S} c_i · Π_{i∉S} (1 − c_i)   (Demichel),
//!
//! and the area's BRDF is f = Σ_S a_S f_S, f_S being the BRDF of what S
//! leaves on top: the metal under the optical depths of S's transparent inks
//! (a spectral Neugebauer model whose primaries come from the physics), or an
//! opaque ink, a Lambertian layer of albedo ρ seen through the varnish with
//! Saunderson's correction ([`saunderson`]) and attenuated by the
//! transparent inks printed over it. Inks are printed in the order given:
//! an opaque ink hides what was printed before it.

use std::sync::{Mutex, OnceLock};

use foldhash::HashMap;

use super::quadrature;
use super::varnish::dielectric_transmittance;
use super::ModelError;

/// Most inks of one print: 2⁸ = 256 overprints.
pub const MAX_INKS: usize = 8;

/// What an ink is, sampled on a request's wavelengths.
#[derive(Debug, Clone, PartialEq)]
pub enum InkLayer {
    /// A transparent ink: its optical depth τ(λ) ≥ 0.
    Transparent(Vec<f64>),
    /// An opaque, Lambertian ink (an opaque white): its albedo ρ(λ) ∈ [0, 1].
    Opaque(Vec<f64>),
}

/// One ink of a print.
#[derive(Debug, Clone, PartialEq)]
pub struct Ink {
    /// Its name, as the request gave it (the plan lists overprints by name).
    pub name: String,
    /// The fraction of the area it covers, c ∈ [0, 1].
    pub coverage: f64,
    /// Transparent or opaque, with its spectrum.
    pub layer: InkLayer,
}

/// The inks of a printed area, in the order they are printed (checked by
/// [`Print::new`]).
#[derive(Debug, Clone, PartialEq)]
pub struct Print {
    inks: Vec<Ink>,
}

/// One overprint with a non-zero area: which inks (bit i for ink i) and the
/// fraction of the area it covers.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Overprint {
    /// Bit i set when ink i is printed here.
    pub inks: u32,
    /// a_S, Demichel's area fraction.
    pub area: f64,
}

impl Print {
    /// The print of `inks`: at most [`MAX_INKS`], each with a coverage in
    /// [0, 1] and, at every wavelength, τ ≥ 0 (finite) or ρ ∈ [0, 1]; every
    /// spectrum as long as the first.
    pub fn new(inks: Vec<Ink>) -> Result<Self, ModelError> {
        if inks.len() > MAX_INKS {
            return Err(ModelError::Inks(inks.len()));
        }
        let samples = inks.first().map(|i| i.layer.values().len());
        for (at, ink) in inks.iter().enumerate() {
            if !(0.0..=1.0).contains(&ink.coverage) {
                return Err(ModelError::Coverage {
                    at,
                    value: ink.coverage,
                });
            }
            let values = ink.layer.values();
            if Some(values.len()) != samples {
                return Err(ModelError::InkSamples {
                    at,
                    got: values.len(),
                    expected: samples.unwrap_or(0),
                });
            }
            let allowed = |v: f64| match ink.layer {
                InkLayer::Transparent(_) => v >= 0.0 && v.is_finite(),
                InkLayer::Opaque(_) => (0.0..=1.0).contains(&v),
            };
            if let Some(&value) = values.iter().find(|&&v| !allowed(v)) {
                return Err(ModelError::InkValue { at, value });
            }
        }
        Ok(Print { inks })
    }

    /// The inks, in printing order.
    pub fn inks(&self) -> &[Ink] {
        &self.inks
    }

    /// Whether an opaque ink covers part of the area.
    pub fn has_opaque(&self) -> bool {
        self.inks
            .iter()
            .any(|i| matches!(i.layer, InkLayer::Opaque(_)) && i.coverage > 0.0)
    }

    /// The overprints whose area is not zero, in the order of their ink
    /// sets, with their Demichel areas (which sum to 1).
    pub fn overprints(&self) -> Vec<Overprint> {
        let coverages: Vec<f64> = self.inks.iter().map(|i| i.coverage).collect();
        (0..1u32 << coverages.len())
            .map(|inks| Overprint {
                inks,
                area: demichel_area(&coverages, inks),
            })
            .filter(|o| o.area > 0.0)
            .collect()
    }
}

impl InkLayer {
    /// τ(λ) or ρ(λ).
    pub fn values(&self) -> &[f64] {
        match self {
            InkLayer::Transparent(v) | InkLayer::Opaque(v) => v,
        }
    }
}

/// Demichel's area of the overprint `inks` (bit i: ink i printed) for inks
/// of `coverages`: Π_{i∈S} c_i · Π_{i∉S} (1 − c_i).
pub fn demichel_area(coverages: &[f64], inks: u32) -> f64 {
    coverages
        .iter()
        .enumerate()
        .map(|(i, &c)| if inks >> i & 1 == 1 { c } else { 1.0 - c })
        .product()
}

/// The varnish's internal reflectance for diffuse light going up,
/// r_i = ∫₀¹ R_i(μ) 2μ dμ (μ = cos θ_v, R_i = 1 past the critical angle),
/// to 10⁻¹⁰ and better. By the Stokes relations and sin θ = n_v sin θ_v,
/// 1 − r_i = (1/n_v²) ∫₀¹ T(μ) 2μ dμ with T the transmittance from air at
/// μ = cos θ — a smooth integrand, integrated by adaptive Gauss–Kronrod to
/// 10⁻¹³ relative — so r_i = 1 − ∫₀¹ T 2μ dμ / n_v². 0 for n_v = 1 (no
/// interface). Cached per index: a request with a dispersive varnish asks
/// once per wavelength, and requests repeat their varnish.
pub fn internal_diffuse_reflectance(n_v: f64) -> f64 {
    if n_v == 1.0 {
        return 0.0;
    }
    const CACHED: usize = 4096;
    static CACHE: OnceLock<Mutex<HashMap<u64, f64>>> = OnceLock::new();
    let cache = CACHE.get_or_init(Default::default);
    let key = n_v.to_bits();
    if let Some(&r) = cache.lock().unwrap_or_else(|e| e.into_inner()).get(&key) {
        return r;
    }
    let mut integral = [0.0];
    quadrature::integrate(
        |mu, out| {
            out[0] += dielectric_transmittance(mu, n_v) * 2.0 * mu;
            quadrature::QuadratureReport {
                evaluations: 1,
                ..Default::default()
            }
        },
        0.0,
        1.0,
        2,
        1e-13,
        256,
        &mut integral,
    );
    let r = 1.0 - integral[0] / (n_v * n_v);
    let mut cache = cache.lock().unwrap_or_else(|e| e.into_inner());
    if cache.len() >= CACHED {
        cache.clear();
    }
    cache.insert(key, r);
    r
}

/// The BRDF of an opaque Lambertian ink of albedo ρ under a varnish of
/// index n_v, with Saunderson's correction for the light the varnish sends
/// back down: f = T(ψ) T(θ) ρ / (π n_v² (1 − ρ r_i)), T = 1 − R_s the
/// transmittances of the incident and the observed direction in air, r_i
/// from [`internal_diffuse_reflectance`]. Bare (n_v = 1, T = 1, r_i = 0):
/// ρ/π.
#[inline]
pub fn saunderson(transmit_light: f64, transmit_view: f64, albedo: f64, n_v: f64, r_i: f64) -> f64 {
    transmit_light * transmit_view * albedo
        / (std::f64::consts::PI * (n_v * n_v) * (1.0 - albedo * r_i))
}

#[cfg(test)]
mod tests {
    use super::*;
    use std::f64::consts::PI;

    fn transparent(name: &str, coverage: f64, tau: f64) -> Ink {
        Ink {
            name: name.into(),
            coverage,
            layer: InkLayer::Transparent(vec![tau]),
        }
    }

    #[test]
    fn demichel_areas_are_the_products_of_coverages_and_sum_to_one() {
        let c = [0.3, 0.5, 0.9];
        // Worked by hand: ∅ = 0.7·0.5·0.1, {0} = 0.3·0.5·0.1, {0,2} = 0.3·0.5·0.9.
        assert!((demichel_area(&c, 0b000) - 0.035).abs() < 1e-16);
        assert!((demichel_area(&c, 0b001) - 0.015).abs() < 1e-16);
        assert!((demichel_area(&c, 0b101) - 0.135).abs() < 1e-16);
        for k in 0..=MAX_INKS {
            let coverages: Vec<f64> = (0..k).map(|i| (i as f64 * 0.37 + 0.1) % 1.0).collect();
            let sum: f64 = (0..1u32 << k).map(|s| demichel_area(&coverages, s)).sum();
            assert!((sum - 1.0).abs() < 1e-15, "{k}: {sum}");
        }
    }

    /// An opaque ink counts only where it covers something.
    #[test]
    fn a_print_has_an_opaque_ink_only_at_a_coverage_above_zero() {
        let opaque = |coverage| Ink {
            name: "white".into(),
            coverage,
            layer: InkLayer::Opaque(vec![0.85]),
        };
        let y = || transparent("y", 1.0, 0.5);
        assert!(Print::new(vec![y(), opaque(0.2)]).unwrap().has_opaque());
        assert!(!Print::new(vec![y(), opaque(0.0)]).unwrap().has_opaque());
        assert!(!Print::new(vec![y()]).unwrap().has_opaque());
    }

    #[test]
    fn only_overprints_of_nonzero_area_are_listed() {
        // c = 1 and c = 0: one overprint, the one with the first ink only.
        let print =
            Print::new(vec![transparent("y", 1.0, 0.5), transparent("m", 0.0, 0.2)]).unwrap();
        assert_eq!(
            print.overprints(),
            vec![Overprint {
                inks: 0b01,
                area: 1.0
            }]
        );
        let print =
            Print::new(vec![transparent("y", 0.4, 0.5), transparent("m", 1.0, 0.2)]).unwrap();
        let o = print.overprints();
        assert_eq!(o.iter().map(|o| o.inks).collect::<Vec<_>>(), [0b10, 0b11]);
        assert!((o[0].area - 0.6).abs() < 1e-16 && (o[1].area - 0.4).abs() < 1e-16);
        assert!(Print::new(vec![]).unwrap().overprints() == vec![Overprint { inks: 0, area: 1.0 }]);
    }

    #[test]
    fn a_print_refuses_what_the_model_cannot_mean() {
        let nine = (0..9)
            .map(|i| transparent(&i.to_string(), 0.5, 0.1))
            .collect();
        assert_eq!(Print::new(nine), Err(ModelError::Inks(9)));
        for c in [-0.01, 1.01, f64::NAN] {
            assert!(matches!(
                Print::new(vec![transparent("a", c, 0.1)]),
                Err(ModelError::Coverage { at: 0, .. })
            ));
        }
        for tau in [-1e-9, f64::INFINITY, f64::NAN] {
            assert!(matches!(
                Print::new(vec![transparent("a", 0.5, tau)]),
                Err(ModelError::InkValue { at: 0, .. })
            ));
        }
        let white = |rho: f64| Ink {
            name: "w".into(),
            coverage: 1.0,
            layer: InkLayer::Opaque(vec![rho]),
        };
        assert!(Print::new(vec![white(1.0), white(0.0)]).is_ok());
        assert!(matches!(
            Print::new(vec![transparent("a", 0.5, 0.1), white(1.2)]),
            Err(ModelError::InkValue { at: 1, value }) if value == 1.2
        ));
        let two = Ink {
            layer: InkLayer::Transparent(vec![0.1, 0.2]),
            ..transparent("b", 0.5, 0.0)
        };
        assert_eq!(
            Print::new(vec![transparent("a", 0.5, 0.1), two]),
            Err(ModelError::InkSamples {
                at: 1,
                got: 2,
                expected: 1
            })
        );
    }

    /// The closed form of the hemispherical (diffuse) reflectance of a
    /// dielectric interface seen from air, unpolarised light, index n
    /// (Judd 1942, J. Res. NBS 29, 329), written independently of the quadrature.
    fn external_diffuse_reflectance(n: f64) -> f64 {
        let n2 = n * n;
        let n4 = n2 * n2;
        0.5 + (n - 1.0) * (3.0 * n + 1.0) / (6.0 * (n + 1.0) * (n + 1.0))
            + n2 * (n2 - 1.0).powi(2) / (n2 + 1.0).powi(3) * ((n - 1.0) / (n + 1.0)).ln()
            - 2.0 * n * n2 * (n2 + 2.0 * n - 1.0) / ((n2 + 1.0) * (n4 - 1.0))
            + 8.0 * n4 * (n4 + 1.0) / ((n2 + 1.0) * (n4 - 1.0).powi(2)) * n.ln()
    }

    #[test]
    fn the_internal_diffuse_reflectance_is_the_published_one() {
        // r_i(1.5) = 0.5963 (MODEL.md); r_e(1.5) = 0.0918 (Judd).
        let r = internal_diffuse_reflectance(1.5);
        assert!((r - 0.5963).abs() < 5e-5, "{r}");
        for n in [1.01, 1.2, 1.5, 2.0, 3.0] {
            let r_i = internal_diffuse_reflectance(n);
            let expected = 1.0 - (1.0 - external_diffuse_reflectance(n)) / (n * n);
            assert!((r_i - expected).abs() < 1e-10, "{n}: {r_i} vs {expected}");
            // The cached value is the computed one.
            assert_eq!(internal_diffuse_reflectance(n), r_i);
        }
        assert_eq!(internal_diffuse_reflectance(1.0), 0.0);
    }

    /// A white of albedo 1 conserves energy: with the varnish's mirror peak
    /// R_s(ψ), its directional albedo ∫ f_white cos θ dω is 1 − R_s(ψ)
    /// exactly, and ρ(1 − r_i)/(1 − ρ r_i) of that for ρ < 1 — integrated
    /// here over the hemisphere by Simpson's rule, independently of the
    /// quadrature that gives r_i.
    #[test]
    fn a_perfect_white_under_a_varnish_reflects_all_but_the_mirror_peak() {
        let simpson = |f: &dyn Fn(f64) -> f64, n: usize| {
            let h = (PI / 2.0) / n as f64;
            (0..=n)
                .map(|i| {
                    let w = if i == 0 || i == n {
                        1.0
                    } else if i % 2 == 1 {
                        4.0
                    } else {
                        2.0
                    };
                    w * f(i as f64 * h)
                })
                .sum::<f64>()
                * h
                / 3.0
        };
        for n_v in [1.3, 1.5, 2.0] {
            let r_i = internal_diffuse_reflectance(n_v);
            for psi_deg in [0.0f64, 30.0, 60.0, 85.0] {
                let t_light = dielectric_transmittance(psi_deg.to_radians().cos(), n_v);
                for rho in [1.0, 0.6] {
                    let albedo = simpson(
                        &|theta: f64| {
                            let t_view = dielectric_transmittance(theta.cos(), n_v);
                            saunderson(t_light, t_view, rho, n_v, r_i)
                                * theta.cos()
                                * theta.sin()
                                * 2.0
                                * PI
                        },
                        4000,
                    );
                    let expected = t_light * rho * (1.0 - r_i) / (1.0 - rho * r_i);
                    assert!(
                        (albedo - expected).abs() < 1e-9,
                        "{n_v} {psi_deg} {rho}: {albedo} vs {expected}"
                    );
                }
                let white = |theta: f64| {
                    saunderson(
                        t_light,
                        dielectric_transmittance(theta.cos(), n_v),
                        1.0,
                        n_v,
                        r_i,
                    ) * theta.cos()
                        * theta.sin()
                        * 2.0
                        * PI
                };
                assert!((simpson(&white, 4000) - t_light).abs() < 1e-9);
            }
        }
    }

    #[test]
    fn saunderson_white_by_hand() {
        // Bare: ρ/π.
        assert!((saunderson(1.0, 1.0, 0.85, 1.0, 0.0) - 0.85 / PI).abs() < 1e-16);
        // ρ = 0 is black.
        assert_eq!(saunderson(0.9, 0.9, 0.0, 1.5, 0.5963), 0.0);
        // n_v = 1.5 at normal incidence and observation: T = 1 − 0.04,
        // f = 0.96² · 0.8 / (π · 2.25 · (1 − 0.8 · 0.5963)).
        let f = saunderson(0.96, 0.96, 0.8, 1.5, 0.5963);
        let by_hand = 0.96 * 0.96 * 0.8 / (PI * 2.25 * (1.0 - 0.8 * 0.5963));
        assert!((f - by_hand).abs() < 1e-16, "{f}");
        assert!((f - 0.199_448_87).abs() < 1e-8, "{f}");
    }
}
