//! Property tests over the whole valid domain, edges included: angles at 0°
//! and 90°, m from 1e-4 to 5, κ = 0 with total internal reflection, n_v up
//! to 3, both model variants, isotropic and brushed roughness. Each case
//! must be finite and non-negative, F must lie in [0, 1], and the BRDF must
//! be reciprocal.

use glint::model::fresnel::{fresnel, FresnelIndex};
use glint::model::{
    Direction, IndexSamples, Model, Pair, Roughness, SpectralTerms, Surface, Varnish, VarnishIndex,
};
use proptest::prelude::*;

fn angle() -> impl Strategy<Value = f64> {
    prop_oneof![
        1 => Just(0.0),
        1 => Just(90.0),
        1 => Just(90.0 - 1e-6),
        1 => Just(1e-6),
        6 => 0.0..=90.0f64,
    ]
}

fn azimuth() -> impl Strategy<Value = f64> {
    prop_oneof![
        1 => Just(0.0),
        1 => Just(180.0),
        1 => Just(-90.0),
        4 => -180.0..=180.0f64,
    ]
}

fn slope() -> impl Strategy<Value = f64> {
    prop_oneof![
        1 => Just(1e-4),
        1 => Just(5.0),
        6 => (-4.0..0.7f64).prop_map(|e| 10f64.powf(e)),
    ]
}

fn index() -> impl Strategy<Value = (f64, f64)> {
    prop_oneof![
        // Metals.
        4 => (0.02..10.0f64, 0.0..12.0f64),
        // Dielectrics with n < 1: total internal reflection.
        1 => (0.05..1.0f64, Just(0.0)),
        // Index-matched and near it.
        1 => Just((1.0, 0.0)),
        1 => (0.999..1.001f64, 0.0..1e-3f64),
        // Very absorbing.
        1 => (0.01..5.0f64, 50.0..100.0f64),
    ]
}

fn roughness() -> impl Strategy<Value = Roughness> {
    prop_oneof![
        slope().prop_map(Roughness::isotropic),
        (slope(), slope(), -180.0..180.0f64).prop_map(|(a, b, s)| Roughness::anisotropic(a, b, s)),
    ]
}

fn varnish() -> impl Strategy<Value = Option<Varnish>> {
    prop_oneof![
        1 => Just(None),
        1 => Just(Some(Varnish { index: VarnishIndex::Constant(1.0) })),
        1 => Just(Some(Varnish { index: VarnishIndex::Constant(3.0) })),
        3 => (1.0..3.0f64).prop_map(|n| Some(Varnish { index: VarnishIndex::Constant(n) })),
        1 => (1.3..1.7f64, 0.0..0.01f64).prop_map(|(a, b)| Some(Varnish { index: VarnishIndex::Cauchy { a, b_um2: b } })),
    ]
}

fn model() -> impl Strategy<Value = Model> {
    prop_oneof![Just(Model::Physical), Just(Model::Paper)]
}

fn brdf(pair: &Pair, surface: &Surface, (n, k): (f64, f64)) -> f64 {
    let terms = SpectralTerms::new(
        &IndexSamples {
            wavelengths_nm: vec![550.0],
            n: vec![n],
            kappa: vec![k],
        },
        surface.varnish.as_ref(),
    );
    let mut out = [0.0];
    terms.accumulate(pair, &surface.roughness, surface.model, 1.0, &mut out);
    out[0]
}

/// Cases per property: 10⁴ in CI; `PROPTEST_CASES=100000 cargo test --release
/// --test properties` for the long run.
fn config() -> ProptestConfig {
    let cases = std::env::var("PROPTEST_CASES")
        .ok()
        .and_then(|c| c.parse().ok())
        .unwrap_or(10_000);
    ProptestConfig {
        cases,
        ..ProptestConfig::default()
    }
}

proptest! {
    #![proptest_config(config())]

    #[test]
    fn fresnel_is_a_reflectance(cos_chi in 0.0..=1.0f64, (n, k) in index(), n_v in 1.0..3.0f64) {
        for idx in [FresnelIndex::new(n, k), FresnelIndex::relative(n, k, n_v)] {
            let f = fresnel(cos_chi, idx);
            prop_assert!(f.is_finite() && (0.0..=1.0).contains(&f), "F = {}", f);
        }
    }

    #[test]
    fn brdf_is_finite_non_negative_and_reciprocal(
        psi in angle(), theta in angle(), phi in azimuth(),
        r in roughness(), v in varnish(), model in model(), nk in index(),
    ) {
        let surface = Surface { roughness: r, varnish: v, model };
        let value = brdf(&Pair::in_plane_deg(psi, theta, phi), &surface, nk);
        prop_assert!(value.is_finite() && value >= 0.0, "BRDF = {}", value);

        // Swap light and view: L = (−sin ψ, 0, cos ψ) is the direction of
        // polar angle ψ at azimuth 180°.
        let l = Direction::from_polar_deg(psi, 180.0);
        let e = Direction::from_polar_deg(theta, phi);
        let forward = brdf(&Pair::from_directions(l, e), &surface, nk);
        let backward = brdf(&Pair::from_directions(e, l), &surface, nk);
        prop_assert!(forward.is_finite() && backward.is_finite());
        let scale = forward.abs().max(backward.abs());
        prop_assert!((forward - backward).abs() <= 1e-9 * scale, "{} vs {}", forward, backward);
    }
}
