//! Property tests over the whole valid domain, edges included: angles at 0°
//! and 90°, m from 1e-4 to 5, κ = 0 with total internal reflection, n_v up
//! to 3, both model variants, isotropic and brushed roughness. Each case
//! must be finite and non-negative, F must lie in [0, 1], the BRDF must be
//! reciprocal, `precision: "fast"` must keep its promise against exact, and
//! the physical model's directional albedo must not exceed 1.
//!
//! 10⁴ cases per property in CI (32 albedos, each a 2-D quadrature); the
//! ignored `long_run` repeats them with 10⁵ cases (10⁴ albedos):
//! `cargo test --release --test properties -- --ignored` (about 3 minutes).

use glint::model::fast::{FastScene, NEGLIGIBLE, REL_ERROR};
use glint::model::fresnel::{fresnel, FresnelIndex};
use glint::model::fresnel_fit::FresnelFit;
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
        // ChaCha, the default generator, is most of an unoptimised run's time.
        rng_algorithm: proptest::test_runner::RngAlgorithm::XorShift,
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

proptest! {
    #![proptest_config(config())]

    /// `glint::model::fast`'s promise on a random request (any varnish,
    /// dispersive included): every value within REL_ERROR of exact, or of
    /// the request's largest for values below NEGLIGIBLE of it.
    #[test]
    fn fast_is_within_its_bound_of_exact(
        r in roughness(), v in varnish(), model in model(),
        nk in prop::collection::vec(index(), 1..4),
        geometries in prop::collection::vec((angle(), angle(), azimuth()), 1..40),
    ) {
        let samples = IndexSamples {
            wavelengths_nm: (0..nk.len()).map(|i| 400.0 + 150.0 * i as f64).collect(),
            n: nk.iter().map(|x| x.0).collect(),
            kappa: nk.iter().map(|x| x.1).collect(),
        };
        let terms = SpectralTerms::new(&samples, v.as_ref());
        let (n_v, indices) = terms.per_wavelength();
        let fits = indices.iter().map(|&i| FresnelFit::new(i)).collect();
        let scene = FastScene::with_varnish(&r, model, n_v, &indices, fits);
        let pairs: Vec<Pair> = geometries
            .iter()
            .map(|&(psi, theta, phi)| Pair::in_plane_deg(psi, theta, phi))
            .collect();
        let nl = indices.len();
        let mut fast = vec![0.0; pairs.len() * nl];
        scene.evaluate(&pairs, &mut fast);
        let mut exact = vec![0.0; pairs.len() * nl];
        for (p, row) in pairs.iter().zip(exact.chunks_mut(nl)) {
            scene.exact_row(p, row);
            // exact_row is the exact path's value.
            let mut want = vec![0.0; nl];
            terms.accumulate(p, &r, model, 1.0, &mut want);
            prop_assert_eq!(&row[..], &want[..]);
        }
        let largest = exact.iter().copied().fold(0.0, f64::max);
        for (i, (&f, &e)) in fast.iter().zip(&exact).enumerate() {
            prop_assert!(f.is_finite() && f >= 0.0, "value {}: {}", i, f);
            let scale = if e >= NEGLIGIBLE * largest { e } else { largest };
            prop_assert!(
                (f - e).abs() <= REL_ERROR * scale,
                "value {}: fast {:e}, exact {:e}, largest {:e}", i, f, e, largest
            );
        }
    }
}

/// Directional albedo ∫ f cos θ dω of the physical model for light at
/// incidence ψ, by quadrature over the facet slopes: with the slopes scaled
/// by m∥, m⊥ to polar (√u, ϕ), D_n cos α dω_h = e^(−u) du dϕ/(2π), and the
/// albedo is ∫ G F cos ψ′/(cos ψ cos α) over that measure (facets whose
/// mirror direction falls below the horizon contribute nothing).
fn albedo(psi_deg: f64, r: (f64, f64, f64), varnish: Option<f64>, (n, k): (f64, f64)) -> f64 {
    let (m_par, m_perp, sigma) = r;
    let (ss, cs) = sigma.to_radians().sin_cos();
    let light = Direction::from_polar_deg(psi_deg, 180.0);
    let l = [light.x, light.y, light.cos];
    let surface = Surface {
        roughness: Roughness::anisotropic(m_par, m_perp, sigma),
        varnish: varnish.map(|n_v| Varnish {
            index: VarnishIndex::Constant(n_v),
        }),
        model: Model::Physical,
    };
    // Gauss–Laguerre would do; a fine midpoint rule in u ∈ [0, 40] and ϕ is
    // enough for the ≤ 1 check and keeps the test plain.
    let (nu, nphi) = (240, 96);
    let mut total = 0.0;
    for i in 0..nu {
        let u = 40.0 * (i as f64 + 0.5) / nu as f64;
        let w_u = (-u).exp() * 40.0 / nu as f64;
        let rho = u.sqrt();
        for j in 0..nphi {
            let phi = 2.0 * std::f64::consts::PI * (j as f64 + 0.5) / nphi as f64;
            // Facet slope in the stroke frame, then rotated to the surface frame.
            let (sp, sq) = (m_par * rho * phi.cos(), m_perp * rho * phi.sin());
            let (sx, sy) = (sp * cs - sq * ss, sp * ss + sq * cs);
            let norm = (sx * sx + sy * sy + 1.0).sqrt();
            let h = [-sx / norm, -sy / norm, 1.0 / norm];
            let l_dot_h = l[0] * h[0] + l[1] * h[1] + l[2] * h[2];
            let e = [
                2.0 * l_dot_h * h[0] - l[0],
                2.0 * l_dot_h * h[1] - l[1],
                2.0 * l_dot_h * h[2] - l[2],
            ];
            if e[2] <= 0.0 || l_dot_h <= 0.0 {
                continue;
            }
            let view = Direction::from_vector(e);
            // f cos θ dω_o = f cos θ · 4 cos ψ′ dω_h, and D_n cos α dω_h = the measure.
            let f = brdf(&Pair::from_directions(light, view), &surface, (n, k));
            let d = glint::model::distribution::d_beckmann_normalised(
                &Pair::from_directions(light, view).half_vector().unwrap(),
                &surface.roughness,
            );
            if d == 0.0 {
                continue;
            }
            total += w_u / (2.0 * std::f64::consts::PI)
                * (2.0 * std::f64::consts::PI / nphi as f64)
                * f
                * view.cos
                * 4.0
                * l_dot_h
                / (d * h[2]);
        }
    }
    total
}

fn energy_config(default_cases: u32) -> ProptestConfig {
    let cases = std::env::var("PROPTEST_ALBEDO_CASES")
        .ok()
        .and_then(|c| c.parse().ok())
        .unwrap_or(default_cases);
    ProptestConfig {
        cases,
        ..ProptestConfig::default()
    }
}

proptest! {
    #![proptest_config(energy_config(32))]

    /// The physical model conserves energy: albedo ≤ 1 for every incidence,
    /// roughness, index and varnish (bare: F ≤ 1 and G ≤ 1; varnished: the
    /// two transmittances are < 1 as well).
    #[test]
    fn physical_model_reflects_at_most_what_it_receives(
        psi in 0.0..89.0f64,
        m_par in 0.02..1.0f64, m_perp in 0.02..1.0f64, sigma in -90.0..90.0f64,
        varnish in prop_oneof![Just(None), (1.0..3.0f64).prop_map(Some)],
        nk in (0.05..5.0f64, 0.0..10.0f64),
    ) {
        let a = albedo(psi, (m_par, m_perp, sigma), varnish, nk);
        prop_assert!(a.is_finite() && a <= 1.0 + 1e-3, "albedo {}", a);
    }
}

#[test]
fn albedo_quadrature_reproduces_fresnel_for_a_smooth_surface() {
    // Check of the check: at normal incidence with m = 0.02, G ≈ 1 and the
    // albedo is F(0) to a fraction of a per cent.
    let (n, k) = (0.2, 3.0);
    let f0 = ((n - 1.0) * (n - 1.0) + k * k) / ((n + 1.0) * (n + 1.0) + k * k);
    let a = albedo(0.0, (0.02, 0.02, 0.0), None, (n, k));
    assert!((a - f0).abs() < 2e-3 * f0, "{a} vs {f0}");
}

#[test]
#[ignore = "long run: 10^5 cases per property; `cargo test --release --test properties -- --ignored`"]
fn long_run() {
    // Re-runs this file's properties with 10⁵ cases (and 10⁴ albedos).
    let status = std::process::Command::new(std::env::current_exe().unwrap())
        .env("PROPTEST_CASES", "100000")
        .env("PROPTEST_ALBEDO_CASES", "10000")
        .args([
            "--exact",
            "fresnel_is_a_reflectance",
            "brdf_is_finite_non_negative_and_reciprocal",
            "fast_is_within_its_bound_of_exact",
            "physical_model_reflects_at_most_what_it_receives",
        ])
        .status()
        .unwrap();
    assert!(status.success());
}
