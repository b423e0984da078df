//! Fresnel reflectance F for unpolarised light, Eq. (13), (14), (17), in the
//! real a/b form and the stable formulation of MODEL.md §"Fresnel F" and
//! §"Numerics", and the closed-form transmittance of a clear dielectric
//! (the varnish's 1 − R_s and 1 − R_i).
//!
//! References: the paper, Eq. (13)–(17); K. D. Möller, *Optics* (1988) for the
//! a/b decomposition; MODEL.md for the cancellation-free rewrites.

use num_complex::Complex64;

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

impl FresnelIndex {
    /// The index n + iκ of a metal in air.
    pub fn new(n: f64, kappa: f64) -> Self {
        FresnelIndex {
            u0: (n - 1.0) * (n + 1.0) - kappa * kappa,
            n_kappa: n * kappa,
        }
    }

    /// The relative index (n + iκ)/n_v of a metal under a varnish of index
    /// `n_v` (MODEL.md §"Varnished metal"); exactly index-matched when
    /// n = n_v and κ = 0.
    pub fn relative(n: f64, kappa: f64, n_v: f64) -> Self {
        let n_v2 = n_v * n_v;
        FresnelIndex {
            u0: ((n - n_v) * (n + n_v) - kappa * kappa) / n_v2,
            n_kappa: n * kappa / n_v2,
        }
    }

    /// The same index as a complex number, for checks.
    pub fn from_complex(index: Complex64) -> Self {
        Self::new(index.re, index.im)
    }
}

/// Unpolarised Fresnel reflectance F(χ) = (R⊥ + R∥)/2 at incidence cos χ
/// ∈ [0, 1] on an interface of relative index `index`.
///
/// With c = cos χ, s = sin²χ, u = (n−1)(n+1) − κ² + c² (= n² − κ² − s),
/// r = sqrt(u² + 4n²κ²), a = sqrt((r + u)/2), b = nκ/a (the stable branch:
/// b first, a = nκ/b, when u < 0), and
/// a − c = ((n−1)(n+1) − κ² + b²)/(a + c):
///
/// * R⊥ = ((a − c)² + b²)/((a + c)² + b²)
/// * R∥ = R⊥ · ((a c − s)² + b² c²)/((a c + s)² + b² c²), i.e. Eq. (14)'s
///   factor with its terms multiplied by cos²χ so that it is finite at 90°.
///
/// Returns a value in [0, 1]; F(90°) = 1 except for an index-matched
/// interface (n = 1, κ = 0), which reflects nothing at any angle.
pub fn fresnel(cos_chi: f64, index: FresnelIndex) -> f64 {
    let c = cos_chi.clamp(0.0, 1.0);
    let s = (1.0 - c) * (1.0 + c);
    let u = index.u0 + c * c;
    let r = u.hypot(2.0 * index.n_kappa);
    let (a, b) = if u >= 0.0 {
        let a = (0.5 * (r + u)).sqrt();
        (a, if a > 0.0 { index.n_kappa / a } else { 0.0 })
    } else {
        let b = (0.5 * (r - u)).sqrt();
        (index.n_kappa / b, b)
    };
    let b2 = b * b;
    let a_plus_c = a + c;
    // a − c cancels when a ≈ c (n ≈ 1, κ ≈ 0): there use
    // (a² − c²)/(a + c) with a² − c² = u0 + b². a = c = 0 only for a lossless
    // interface at grazing incidence, where a − c = 0.
    let a_minus_c = if a >= 2.0 * c {
        a - c
    } else if a_plus_c > 0.0 {
        (index.u0 + b2) / a_plus_c
    } else {
        0.0
    };
    let perp_den = a_plus_c * a_plus_c + b2;
    if perp_den == 0.0 {
        // n = 1, κ = 0 at χ = 90°: an index-matched interface.
        return 0.0;
    }
    let r_perp = (a_minus_c * a_minus_c + b2) / perp_den;
    let ac = a * c;
    let b2c2 = b2 * c * c;
    let par_num = (ac - s) * (ac - s) + b2c2;
    let par_den = (ac + s) * (ac + s) + b2c2;
    let r_par = if par_den > 0.0 {
        r_perp * (par_num / par_den)
    } else {
        // s = 0 and a c = 0 cannot both hold unless c = 1 and a = 0, which
        // needs u = 1 + u0 ≤ 0 and nκ = 0: normal incidence with a zero real
        // part, where both polarisations are the same.
        r_perp
    };
    let f = 0.5 * (r_perp + r_par);
    debug_assert!((0.0..=1.0 + 1e-12).contains(&f), "F = {f} out of [0, 1]");
    f.min(1.0)
}

/// Transmittance 1 − F(χ) of a clear dielectric of index `n_v` ≥ 1 entered
/// from air (MODEL.md §"Numerics"): with a = sqrt((n_v − 1)(n_v + 1) + cos²χ),
/// T⊥ = 4a cos χ/(a + cos χ)² and T∥ = 4n_v² a cos χ/(n_v² cos χ + a)²,
/// averaged. Computed directly, not as 1 minus a number near 1.
///
/// By the Stokes relations this is also the exit transmittance 1 − R_i(θ_v)
/// for the ray that leaves the varnish at θ in air.
pub fn dielectric_transmittance(cos_chi: f64, n_v: f64) -> f64 {
    let c = cos_chi.clamp(0.0, 1.0);
    let n_v2 = n_v * n_v;
    let a = ((n_v - 1.0) * (n_v + 1.0) + c * c).sqrt();
    let t_perp_den = (a + c) * (a + c);
    if t_perp_den == 0.0 {
        // n_v = 1 at grazing incidence: no interface at all.
        return 1.0;
    }
    let t_perp = 4.0 * a * c / t_perp_den;
    let t_par = 4.0 * n_v2 * a * c / ((n_v2 * c + a) * (n_v2 * c + a));
    0.5 * (t_perp + t_par)
}

/// The transmittance divided by the cosine, T(χ)/cos χ, of a dielectric of
/// index `n_v` > 1 in closed form: (4a/(a + cos χ)² + 4n_v² a/(n_v² cos χ + a)²)/2.
/// Finite at χ = 90° (where it tends to 2(1 + n_v²)/a), which the `paper`
/// variant needs because it divides the varnish transmittances by the *air*
/// cosines (Eq. 26). Requires n_v > 1 (for n_v = 1 it is 1/cos χ).
pub fn dielectric_transmittance_over_cos(cos_chi: f64, n_v: f64) -> f64 {
    let c = cos_chi.clamp(0.0, 1.0);
    let n_v2 = n_v * n_v;
    let a = ((n_v - 1.0) * (n_v + 1.0) + c * c).sqrt();
    0.5 * (4.0 * a / ((a + c) * (a + c)) + 4.0 * n_v2 * a / ((n_v2 * c + a) * (n_v2 * c + a)))
}

/// Reflectance R_s(χ) = F(χ, n_v) of the air→varnish interface (Eq. 22).
pub fn dielectric_reflectance(cos_chi: f64, n_v: f64) -> f64 {
    fresnel(cos_chi, FresnelIndex::new(n_v, 0.0))
}

#[cfg(test)]
mod tests {
    use super::*;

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
    fn grazing_incidence_reflects_everything() {
        for &(n, k) in &[(2.29, 3.37), (0.2, 3.0), (1.5, 0.0), (0.5, 0.0)] {
            assert_eq!(fresnel(0.0, FresnelIndex::new(n, k)), 1.0);
        }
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
        for n_v in [1.0, 1.2, 1.5, 2.0, 3.0] {
            for i in 0..=90 {
                let c = super::super::geometry::sin_cos_polar_deg(i as f64).1;
                let t = dielectric_transmittance(c, n_v);
                let r = dielectric_reflectance(c, n_v);
                assert!((t + r - 1.0).abs() < 1e-14, "n_v={n_v} χ={i}: {t} + {r}");
            }
        }
    }

    #[test]
    fn transmittance_over_cos_is_the_ratio_and_has_the_grazing_limit() {
        for n_v in [1.2, 1.5, 3.0] {
            for c in [1.0, 0.7, 0.2, 1e-3] {
                let ratio = dielectric_transmittance(c, n_v) / c;
                let closed = dielectric_transmittance_over_cos(c, n_v);
                assert!((ratio - closed).abs() < 1e-13 * closed);
            }
            let a = (n_v * n_v - 1.0f64).sqrt();
            let limit = 2.0 * (1.0 + n_v * n_v) / a;
            assert!((dielectric_transmittance_over_cos(0.0, n_v) - limit).abs() < 1e-14 * limit);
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
            let t_s = dielectric_transmittance(theta.cos(), n_v);
            assert!((1.0 - r_i - t_s).abs() < 1e-13, "θ={i}°");
        }
    }
}
