//! Absorbing layers (docs/model.md §"Absorbing layers"): a tinted lacquer or
//! a transparent ink, a plane, non-scattering layer of the varnish's index
//! between its surface and the metal. Light crosses it twice, down along the
//! refracted incidence ψ_v and up along the refracted observation θ_v of the
//! mean surface, and is attenuated by
//!
//! A(λ) = exp(−τ(λ) (1/cos ψ_v + 1/cos θ_v)),
//!
//! τ = α d being the layer's optical depth (layers of one index add theirs).
//! A multiplies the BRDF of both variants; the varnish's own mirror
//! reflection R_s happens on top and is unchanged.

/// The absorbing layers of a request, on its wavelengths: how many, and
/// their summed optical depth τ(λ) (layers of one index add theirs).
#[derive(Debug, Clone, PartialEq)]
pub struct Layers {
    /// How many layers the scene has.
    pub count: usize,
    /// Σ τ at each wavelength, ≥ 0 and finite.
    pub optical_depth: Vec<f64>,
}

/// The path-length factor 1/cos ψ_v + 1/cos θ_v of the two crossings, from
/// the refracted cosines ([`super::varnish::Interface::enter`], which is
/// free of cancellation at grazing incidence). ∞ at a grazing direction of
/// bare metal (n_v = 1), where A → 0.
#[inline]
pub fn path_factor(cos_light_v: f64, cos_view_v: f64) -> f64 {
    1.0 / cos_light_v + 1.0 / cos_view_v
}

/// A = exp(−τ · path): exactly 1 where τ = 0, also where the path is
/// infinite (0 · ∞ would be NaN), so that a clear layer is the clear
/// varnish to the bit. Computed from τ, never as a power of a transmittance
/// that may have rounded to 0 or 1.
#[inline]
pub fn absorption(optical_depth: f64, path: f64) -> f64 {
    if optical_depth == 0.0 {
        1.0
    } else {
        (-(optical_depth * path)).exp()
    }
}

/// τ of a layer given by its one-pass normal internal transmittance
/// T ∈ (0, 1]: τ = −ln T, as −ln(1 + (T − 1)) from T = ½ up, so that a T
/// near 1 keeps its digits (T − 1 is exact there, Sterbenz), and as −ln T
/// below, where T − 1 would round to −1 for T under 2⁻⁵³ (and τ to ∞).
#[inline]
pub fn optical_depth_of_transmittance(transmittance: f64) -> f64 {
    if transmittance >= 0.5 {
        -(transmittance - 1.0).ln_1p()
    } else {
        -transmittance.ln()
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    /// τ = −ln T across T's range: near 1 with its digits (T = 1 − δ gives
    /// δ + δ²/2 + …, δ = 1 − T exact), ½ gives ln 2, and T far below 2⁻⁵³
    /// stays finite (10⁻³⁰⁰ gives 300 ln 10, where −ln(1 + (T − 1)) would be
    /// ∞: found by the fuzz test).
    #[test]
    fn the_optical_depth_of_a_transmittance_is_minus_its_logarithm() {
        let t = 1.0 - 1e-12;
        let d = 1.0 - t;
        let near_one = optical_depth_of_transmittance(t);
        let want = d + d * d / 2.0;
        assert!(
            (near_one - want).abs() <= 1e-15 * want,
            "{near_one:e} {want:e}"
        );
        assert_eq!(optical_depth_of_transmittance(1.0), 0.0);
        let half = optical_depth_of_transmittance(0.5);
        assert!((half - std::f64::consts::LN_2).abs() <= 1e-15, "{half}");
        let tiny = optical_depth_of_transmittance(1e-300);
        assert!(
            (tiny - 300.0 * std::f64::consts::LN_10).abs() <= 1e-12,
            "{tiny}"
        );
        let least = optical_depth_of_transmittance(f64::MIN_POSITIVE);
        assert!(least.is_finite() && least < 1000.0, "{least}");
    }

    #[test]
    fn normal_incidence_and_observation_give_e_to_the_minus_two_tau() {
        // cos ψ_v = cos θ_v = 1: the path is 2, A = e^−2τ.
        for tau in [0.01, 0.3, 1.0, 7.5] {
            let a = absorption(tau, path_factor(1.0, 1.0));
            assert_eq!(path_factor(1.0, 1.0), 2.0);
            assert!((a - (-2.0 * tau).exp()).abs() <= 1e-16 * a, "{tau}");
        }
        // cos 60° = 1/2 down and up: path 4, A = e^−4τ.
        assert!((absorption(0.25, path_factor(0.5, 0.5)) - (-1.0f64).exp()).abs() < 1e-16);
    }

    #[test]
    fn a_clear_layer_is_one_even_at_grazing_and_an_absorbing_one_vanishes_there() {
        assert_eq!(absorption(0.0, path_factor(0.0, 1.0)), 1.0);
        assert_eq!(absorption(0.0, 2.0), 1.0);
        assert_eq!(absorption(1e-3, path_factor(0.0, 1.0)), 0.0);
        // Continuously: cos ψ = 10⁻ᵏ gives e^−τ(10ᵏ + 1) (k = 4 underflows).
        let mut previous = 1.0;
        for k in 1..4 {
            let c = 10f64.powi(-k);
            let a = absorption(0.1, path_factor(c, 1.0));
            assert!(a < previous, "{k}");
            assert!((a - (-0.1 * (1.0 / c + 1.0)).exp()).abs() <= 1e-15 * a.max(1e-300));
            previous = a;
        }
    }

    #[test]
    fn large_depths_stay_representable_instead_of_rounding_to_zero() {
        // τ = 50 at normal incidence: e^−100 ≈ 3.72e-44, a normal f64.
        let a = absorption(50.0, 2.0);
        assert!((a / 3.720_075_976_020_836e-44 - 1.0).abs() < 1e-14, "{a:e}");
    }

    #[test]
    fn a_transmittance_is_an_optical_depth_by_its_logarithm() {
        assert_eq!(optical_depth_of_transmittance(1.0), 0.0);
        assert!((optical_depth_of_transmittance(0.5) - std::f64::consts::LN_2).abs() < 1e-16);
        // T = 1 − 10⁻¹² keeps its digits: τ = 10⁻¹² + 10⁻²⁴/2 + …
        let t = 1.0 - 1e-12;
        let tau = optical_depth_of_transmittance(t);
        let x = 1.0 - t; // exact (Sterbenz)
        let exact = x + x * x / 2.0; // −ln(1 − x) = x + x²/2 + …
        assert!((tau - exact).abs() < 1e-27, "{tau:e}");
        // One normal pass through τ is T again.
        assert!(((-optical_depth_of_transmittance(0.8)).exp() - 0.8).abs() < 1e-16);
    }
}
