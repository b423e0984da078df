//! Tests of the light sources: limits, convergence and the skip rule.

use super::*;
use crate::model::brdf::{IndexSamples, Model};
use crate::model::varnish::{Varnish, VarnishIndex};
use crate::model::ModelError;

fn paper_surface(model: Model) -> Surface {
    Surface {
        roughness: Roughness::isotropic(0.03).unwrap(),
        varnish: Some(Varnish::new(VarnishIndex::Constant(1.5)).unwrap()),
        model,
    }
}

fn iron_650() -> SpectralTerms {
    SpectralTerms::new(
        &IndexSamples::new(vec![650.0], vec![2.29], vec![3.37]).unwrap(),
        Some(&Varnish::new(VarnishIndex::Constant(1.5)).unwrap()),
    )
}

fn run(light: &Light, g: Geometry, surface: &Surface, tol: f64) -> (f64, LightReport) {
    let terms = iron_650();
    let mut out = [0.0];
    let rep = evaluate(
        light,
        &g,
        surface,
        &terms,
        tol,
        &QuadratureLimits::default(),
        &mut out,
    );
    (out[0], rep)
}

fn g(psi: f64, theta: f64, phi: f64) -> Geometry {
    Geometry::new(psi, theta, phi).unwrap()
}

/// The extended source's ranges: ends accepted, each way out refused.
#[test]
fn extended_source_new_accepts_ordered_ranges_within_the_hemisphere() {
    let new = |psi: [f64; 2], phi: [f64; 2]| {
        ExtendedSource::new(psi, phi, Weighting::Uniform, ExtendedMethod::Shift)
    };
    for (psi, phi) in [
        ([0.0, 90.0], [-180.0, 180.0]),
        ([17.0, 17.0], [0.0, 0.0]),
        ([14.2, 19.8], [-1.0, 0.0]),
    ] {
        let source = new(psi, phi).unwrap();
        assert_eq!(source.incidence_range_deg(), psi);
        assert_eq!(source.azimuth_range_deg(), phi);
        assert_eq!(source.weighting(), Weighting::Uniform);
        assert_eq!(source.method(), ExtendedMethod::Shift);
    }
    for psi in [
        [35.0, 25.0],
        [-0.0001, 10.0],
        [10.0, 90.0001],
        [f64::NAN, 10.0],
        [10.0, f64::NAN],
        [f64::NEG_INFINITY, 10.0],
    ] {
        assert!(
            matches!(new(psi, [0.0, 0.0]), Err(ModelError::IncidenceRange(r)) if r[0].to_bits() == psi[0].to_bits()),
            "{psi:?}"
        );
    }
    for phi in [
        [0.5, 1.0],
        [-1.0, -0.5],
        [-180.0001, 0.0],
        [0.0, 180.0001],
        [f64::NAN, 0.0],
        [0.0, f64::INFINITY],
    ] {
        assert!(
            matches!(new([10.0, 20.0], phi), Err(ModelError::AzimuthRange(_))),
            "{phi:?}"
        );
    }
    assert_eq!(
        new([35.0, 25.0], [0.0, 0.0]).unwrap_err().to_string(),
        "the incidence range [35.0, 25.0] must satisfy 0 ≤ ψ1 ≤ ψ2 ≤ 90 degrees"
    );
    let source = new([14.2, 19.8], [0.0, 0.0]).unwrap();
    for (psi_c, inside) in [
        (14.2, true),
        (19.8, true),
        (17.0, true),
        (14.19, false),
        (19.81, false),
    ] {
        assert_eq!(source.contains_incidence(psi_c), inside, "{psi_c}");
    }
}

/// The point source: 0 < d < ∞ and 0 ≤ R < d, R = d refused.
#[test]
fn point_source_new_accepts_a_source_outside_the_sample() {
    for (d, r) in [(500.0, 20.0), (1.0, 0.0), (10.0, 9.999_999)] {
        let source = PointSource::new(d, r).unwrap();
        assert_eq!((source.distance(), source.sample_radius()), (d, r));
    }
    for d in [0.0, -1.0, f64::NAN, f64::INFINITY] {
        assert!(
            matches!(PointSource::new(d, 0.0), Err(ModelError::Distance(v)) if v.to_bits() == d.to_bits()),
            "{d}"
        );
    }
    for r in [10.0, 10.000_001, -1e-12, f64::NAN, f64::INFINITY] {
        assert!(
            matches!(PointSource::new(10.0, r), Err(ModelError::SampleRadius { distance, .. }) if distance == 10.0),
            "{r}"
        );
    }
}

#[test]
fn zero_width_extended_source_equals_collimated() {
    let s = paper_surface(Model::Physical);
    for method in [ExtendedMethod::Shift, ExtendedMethod::Exact] {
        let light = Light::Extended(
            ExtendedSource::new([17.0, 17.0], [0.0, 0.0], Weighting::Uniform, method).unwrap(),
        );
        for theta in [10.0, 17.0, 18.5, 30.0] {
            let (a, rep) = run(&light, g(17.0, theta, 0.0), &s, 1e-4);
            let (b, _) = run(&Light::Collimated, g(17.0, theta, 0.0), &s, 1e-4);
            assert_eq!(a, b);
            assert!(matches!(rep, LightReport::Skipped { .. }));
        }
    }
}

#[test]
fn extended_shift_is_a_mean_over_the_range() {
    // Against a brute-force midpoint rule of the same definition.
    let s = paper_surface(Model::Physical);
    let light = Light::Extended(
        ExtendedSource::new(
            [14.2, 19.8],
            [0.0, 0.0],
            Weighting::Cauchy,
            ExtendedMethod::Shift,
        )
        .unwrap(),
    );
    for theta in [12.0, 17.0, 21.0] {
        let (got, rep) = run(&light, g(17.0, theta, 0.0), &s, 1e-8);
        let n = 200_000;
        let (mut num, mut den) = (0.0, 0.0);
        for i in 0..n {
            let psi = 14.2 + 5.6 * (i as f64 + 0.5) / n as f64;
            let w = psi.to_radians().cos().powi(2);
            let (b, _) = run(
                &Light::Collimated,
                g(17.0, theta + 17.0 - psi, 0.0),
                &s,
                1e-4,
            );
            num += w * b;
            den += w;
        }
        let expected = num / den;
        assert!(
            (got - expected).abs() < 1e-6 * expected,
            "θ={theta}: {got} vs {expected}"
        );
        assert!(matches!(rep, LightReport::Integrated(r) if r.converged));
    }
}

#[test]
fn exact_and_shift_agree_for_narrow_sources_in_plane() {
    // For a 0.4° source the two methods differ only at second order.
    let s = paper_surface(Model::Physical);
    let mk = |method| {
        Light::Extended(
            ExtendedSource::new([62.8, 63.2], [0.0, 0.0], Weighting::Uniform, method).unwrap(),
        )
    };
    let (a, _) = run(&mk(ExtendedMethod::Shift), g(63.0, 63.0, 0.0), &s, 1e-8);
    let (b, _) = run(&mk(ExtendedMethod::Exact), g(63.0, 63.0, 0.0), &s, 1e-8);
    assert!((a - b).abs() < 0.02 * a, "{a} vs {b}");
}

#[test]
fn two_dimensional_range_with_symmetric_azimuths_is_symmetric_in_phi() {
    let s = paper_surface(Model::Physical);
    let light = Light::Extended(
        ExtendedSource::new(
            [40.0, 48.0],
            [-3.0, 3.0],
            Weighting::Uniform,
            ExtendedMethod::Exact,
        )
        .unwrap(),
    );
    let (a, ra) = run(&light, g(44.0, 44.0, 2.0), &s, 1e-6);
    let (b, _) = run(&light, g(44.0, 44.0, -2.0), &s, 1e-6);
    assert!((a - b).abs() < 1e-5 * a, "{a} vs {b}");
    assert!(matches!(ra, LightReport::Integrated(r) if r.converged));
}

#[test]
fn two_dimensional_scans_converge_and_report_their_inner_errors() {
    // Regression: the outer integral once overwrote the inner integrals'
    // error estimates, and slices in the tails chased their own relative
    // accuracy until the budget ran out.
    let s = paper_surface(Model::Physical);
    let light = Light::Extended(
        ExtendedSource::new(
            [40.0, 50.0],
            [-5.0, 5.0],
            Weighting::Uniform,
            ExtendedMethod::Exact,
        )
        .unwrap(),
    );
    for theta in (0..=90).step_by(10) {
        let (v, rep) = run(&light, g(45.0, theta as f64, 0.0), &s, 1e-4);
        let LightReport::Integrated(r) = rep else {
            panic!("θ = {theta}: {rep:?}");
        };
        assert!(
            r.converged && r.estimated_rel_error <= 1e-4,
            "θ = {theta}: {r:?}"
        );
        assert!(v.is_finite() && v >= 0.0);
    }
    // A cancelled integral stops at once, unconverged.
    let cancel = AtomicBool::new(true);
    let mut out = [0.0];
    let rep = evaluate_until(
        &light,
        &g(45.0, 45.0, 0.0),
        &s,
        &iron_650(),
        1e-4,
        &QuadratureLimits::default(),
        &cancel,
        &mut out,
    );
    assert!(matches!(rep, LightReport::Integrated(r) if !r.converged && r.evaluations < 20_000));
}

#[test]
fn a_skipped_integral_is_within_the_tolerance_of_the_integral() {
    // The skip rule replaces a narrow source by its central ray; forcing
    // the integral (a tolerance the probes cannot meet) must agree with
    // it to the tolerance the skip was granted at.
    let s = Surface {
        roughness: Roughness::isotropic(0.3).unwrap(),
        ..paper_surface(Model::Physical)
    };
    let light = Light::Extended(
        ExtendedSource::new(
            [44.9999, 45.0001],
            [0.0, 0.0],
            Weighting::Uniform,
            ExtendedMethod::Exact,
        )
        .unwrap(),
    );
    let mut skips = 0;
    for theta in [0.0, 20.0, 40.0, 45.0, 60.0, 85.0] {
        let (value, rep) = run(&light, g(45.0, theta, 0.0), &s, 1e-4);
        if !matches!(rep, LightReport::Skipped { .. }) {
            continue; // the probes disagreed: integrated, nothing to check
        }
        skips += 1;
        let (integrated, rep) = run(&light, g(45.0, theta, 0.0), &s, 1e-12);
        assert!(matches!(rep, LightReport::Integrated(_)));
        assert!(
            (value - integrated).abs() <= 1e-4 * integrated,
            "θ = {theta}: {value} vs {integrated}"
        );
    }
    assert!(skips >= 4, "only {skips} of 6 geometries skipped");
}

/// Gauss–Legendre nodes and weights on [−1, 1] (Newton on P_n from the
/// Chebyshev guesses): the tests' own quadrature, independent of
/// [`super::super::quadrature`].
fn gauss_legendre(n: usize) -> Vec<(f64, f64)> {
    (0..n)
        .map(|i| {
            let mut x = (std::f64::consts::PI * (i as f64 + 0.75) / (n as f64 + 0.5)).cos();
            loop {
                let (mut p0, mut p1) = (1.0, x);
                for k in 2..=n {
                    let k = k as f64;
                    (p0, p1) = (p1, ((2.0 * k - 1.0) * x * p1 - (k - 1.0) * p0) / k);
                }
                let dp = n as f64 * (x * p1 - p0) / (x * x - 1.0);
                let dx = p1 / dp;
                x -= dx;
                if dx.abs() < 1e-15 {
                    let w = 2.0 / ((1.0 - x * x) * dp * dp);
                    break (x, w);
                }
            }
        })
        .collect()
}

/// ∫ f over [a, b] by `panels` equal panels of 12-point Gauss–Legendre.
fn composite(f: &mut dyn FnMut(f64) -> f64, (a, b): (f64, f64), panels: usize) -> f64 {
    let nodes = gauss_legendre(12);
    let h = (b - a) / panels as f64;
    let mut sum = 0.0;
    for p in 0..panels {
        let mid = a + (p as f64 + 0.5) * h;
        for &(x, w) in &nodes {
            sum += 0.5 * h * w * f(mid + 0.5 * h * x);
        }
    }
    sum
}

#[test]
fn the_tests_gauss_legendre_rule_is_exact_for_polynomials() {
    // 12 points integrate degree 23 exactly: ∫₀¹ x²³ dx = 1/24.
    let v = composite(&mut |x| x.powi(23), (0.0, 1.0), 1);
    assert!((v - 1.0 / 24.0).abs() < 1e-14, "{v}");
}

/// The BRDF of `surface` (iron at 650 nm, the paper's case) for light
/// from (ψ, Φ) observed at `g`, one collimated evaluation.
fn ray_brdf(surface: &Surface, g: Geometry, psi: f64, big_phi: f64) -> f64 {
    let light = Direction::from_polar_deg(psi, 180.0 + big_phi);
    let view = Direction::from_polar_deg(g.observation_deg(), g.azimuth_deg());
    let mut f = [0.0];
    iron_650().accumulate(
        &Pair::from_directions(light, view),
        &surface.roughness,
        surface.model,
        1.0,
        &mut f,
    );
    f[0]
}

fn no_skip() -> QuadratureLimits {
    QuadratureLimits {
        skip_negligible_sources: false,
        ..QuadratureLimits::default()
    }
}

fn run_with(
    light: &Light,
    g: Geometry,
    surface: &Surface,
    tol: f64,
    limits: &QuadratureLimits,
) -> (f64, LightReport) {
    let mut out = [0.0];
    let rep = evaluate(light, &g, surface, &iron_650(), tol, limits, &mut out);
    (out[0], rep)
}

/// An extended source tends to collimated light as its width shrinks,
/// integrated (the skip rule off): over a symmetric range ±w the mean of
/// a smooth lobe is f + f″w²/6 + O(w⁴), so halving w quarters the
/// difference.
#[test]
fn extended_source_tends_to_collimated_as_its_width_shrinks() {
    let s = Surface {
        roughness: Roughness::isotropic(0.2).unwrap(),
        ..paper_surface(Model::Physical)
    };
    for method in [ExtendedMethod::Shift, ExtendedMethod::Exact] {
        let geo = g(30.0, 42.0, 0.0);
        let (c, _) = run(&Light::Collimated, geo, &s, 1e-4);
        let differences: Vec<f64> = [0.8, 0.4, 0.2]
            .iter()
            .map(|&w| {
                let light = Light::Extended(
                    ExtendedSource::new(
                        [30.0 - w, 30.0 + w],
                        [0.0, 0.0],
                        Weighting::Uniform,
                        method,
                    )
                    .unwrap(),
                );
                let (v, rep) = run_with(&light, geo, &s, 1e-12, &no_skip());
                assert!(
                    matches!(rep, LightReport::Integrated(r) if r.converged),
                    "{method:?} w = {w}: {rep:?}"
                );
                (v - c) / c
            })
            .collect();
        for pair in differences.windows(2) {
            let ratio = pair[0] / pair[1];
            assert!(
                (3.8..4.2).contains(&ratio),
                "{method:?}: {differences:?} (ratio {ratio})"
            );
        }
        assert!(differences[2].abs() < 1e-3, "{method:?}: {differences:?}");
    }
}

/// A point source tends to collimated light as its distance grows,
/// integrated over the disc (the skip rule off): the directions and the
/// irradiance vary linearly across the disc, whose symmetry cancels the
/// first order, so the difference falls as (R/d)².
#[test]
fn point_source_tends_to_collimated_as_it_recedes() {
    let s = Surface {
        roughness: Roughness::isotropic(0.2).unwrap(),
        ..paper_surface(Model::Physical)
    };
    let geo = g(30.0, 38.0, 0.0);
    let (c, _) = run(&Light::Collimated, geo, &s, 1e-4);
    let differences: Vec<f64> = [400.0, 4000.0, 40000.0]
        .iter()
        .map(|&distance| {
            let light = Light::Point(PointSource::new(distance, 20.0).unwrap());
            let (v, rep) = run_with(&light, geo, &s, 1e-11, &no_skip());
            assert!(
                matches!(rep, LightReport::Integrated(r) if r.converged),
                "d = {distance}: {rep:?}"
            );
            (v - c) / c
        })
        .collect();
    for pair in differences.windows(2) {
        let ratio = pair[0] / pair[1];
        assert!((90.0..110.0).contains(&ratio), "{differences:?}");
    }
    assert!(differences[0].abs() > 1e-4, "{differences:?}");
}

/// Every kind of integral meets the request's tolerance, 1e-4 relative,
/// against the tests' own Gauss–Legendre rule on the definition of
/// docs/model.md ("Light that is not collimated"), converged far below it.
#[test]
fn light_integrals_converge_to_the_requested_tolerance() {
    let tol = 1e-4;
    let paper = paper_surface(Model::Paper);
    let physical = paper_surface(Model::Physical);
    let rough = Surface {
        roughness: Roughness::anisotropic(0.08, 0.2, 30.0).unwrap(),
        ..physical
    };
    let check = |what: &str, light: &Light, s: &Surface, geo: Geometry, want: f64| {
        let (got, rep) = run_with(light, geo, s, tol, &no_skip());
        let LightReport::Integrated(r) = rep else {
            panic!("{what}: {rep:?}");
        };
        assert!(r.converged && r.estimated_rel_error <= tol, "{what}: {r:?}");
        assert!(
            (got - want).abs() <= tol * want,
            "{what}: {got} vs {want} ({:e})",
            (got - want) / want
        );
    };
    // 1-D, the paper's case: ψ over [14.2°, 19.8°] around ψ_c = 17°.
    for (method, weighting) in [
        (ExtendedMethod::Shift, Weighting::Uniform),
        (ExtendedMethod::Shift, Weighting::Cauchy),
        (ExtendedMethod::Exact, Weighting::Cauchy),
    ] {
        let light = Light::Extended(
            ExtendedSource::new([14.2, 19.8], [0.0, 0.0], weighting, method).unwrap(),
        );
        let w = |psi: f64| match weighting {
            Weighting::Uniform => 1.0,
            Weighting::Cauchy => psi.to_radians().cos().powi(2),
        };
        for theta in [12.0, 17.0, 18.3, 25.0] {
            let geo = g(17.0, theta, 0.0);
            let mut num = |psi: f64| {
                let b = match method {
                    // Eq. (31): the central lobe seen at θ + ψ_c − ψ.
                    ExtendedMethod::Shift => {
                        ray_brdf(&paper, g(17.0, theta + 17.0 - psi, 0.0), 17.0, 0.0)
                    }
                    ExtendedMethod::Exact => ray_brdf(&paper, geo, psi, 0.0),
                };
                w(psi) * b
            };
            let want = composite(&mut num, (14.2, 19.8), 400)
                / composite(&mut |psi| w(psi), (14.2, 19.8), 4);
            check(
                &format!("{method:?} {weighting:?} θ = {theta}"),
                &light,
                &paper,
                geo,
                want,
            );
        }
    }
    // 2-D: a rectangle of incidences and azimuths, exact rays, brushed.
    let light = Light::Extended(
        ExtendedSource::new(
            [40.0, 50.0],
            [-5.0, 5.0],
            Weighting::Uniform,
            ExtendedMethod::Exact,
        )
        .unwrap(),
    );
    for (theta, phi) in [(45.0, 0.0), (50.0, 3.0), (30.0, -10.0)] {
        let geo = g(45.0, theta, phi);
        let want = composite(
            &mut |psi| {
                composite(
                    &mut |big_phi| ray_brdf(&rough, geo, psi, big_phi),
                    (-5.0, 5.0),
                    12,
                )
            },
            (40.0, 50.0),
            12,
        ) / (10.0 * 10.0);
        check(
            &format!("2-D θ = {theta} φ = {phi}"),
            &light,
            &rough,
            geo,
            want,
        );
    }
    // Point source: ∫ f W dA / ∫ W dA over the disc, W = cos ψ(P)/|S − P|²,
    // in polar coordinates (dA = r dr dϕ), not the service's mapping.
    let (d, radius) = (500.0, 20.0);
    let light = Light::Point(PointSource::new(d, radius).unwrap());
    for theta in [17.0, 17.5, 22.0] {
        let geo = g(17.0, theta, 0.0);
        let psi = 17f64.to_radians();
        let source = [-d * psi.sin(), 0.0, d * psi.cos()];
        let view = Direction::from_polar_deg(theta, 0.0);
        let at = |r: f64, az: f64| {
            let (x, y) = (r * az.cos(), r * az.sin());
            let v = [source[0] - x, source[1] - y, source[2]];
            let dist = (v[0] * v[0] + v[1] * v[1] + v[2] * v[2]).sqrt();
            let weight = source[2] / dist.powi(3) * r;
            let mut f = [0.0];
            iron_650().accumulate(
                &Pair::from_directions(Direction::from_vector(v), view),
                &physical.roughness,
                physical.model,
                1.0,
                &mut f,
            );
            (weight * f[0], weight)
        };
        let two_pi = 2.0 * std::f64::consts::PI;
        let num = composite(
            &mut |r| composite(&mut |az| at(r, az).0, (0.0, two_pi), 16),
            (0.0, radius),
            16,
        );
        let den = composite(
            &mut |r| composite(&mut |az| at(r, az).1, (0.0, two_pi), 4),
            (0.0, radius),
            4,
        );
        check(
            &format!("point θ = {theta}"),
            &light,
            &physical,
            geo,
            num / den,
        );
    }
}

/// The plan's quadrature points add up these counts: one for collimated
/// light, the probe's for a skipped integral, the rule's for an integral.
#[test]
fn a_report_counts_the_evaluations_it_spent() {
    assert_eq!(LightReport::Collimated.evaluations(), 1);
    let skipped = LightReport::Skipped {
        spread_deg: 0.1,
        lobe_width_deg: 2.0,
        evaluations: 5,
    };
    assert_eq!(skipped.evaluations(), 5);
    let integrated = LightReport::Integrated(crate::model::quadrature::QuadratureReport {
        evaluations: 345,
        estimated_rel_error: 1e-6,
        converged: true,
    });
    assert_eq!(integrated.evaluations(), 345);
}

/// The nested rule itself (`integrate_2d`) meets its tolerance where only
/// the inner integral needs refining: a narrow Gaussian ridge in y,
/// exp(−(y − c(x))²/(2σ²)) with c(x) = 0.3(x − 0.5), σ = 0.02, over
/// [0, 1] × [−1, 1], starting from one panel each way. Its integral is
/// σ√(2π) to far below 1e-300 (the ridge is 40σ from the edges at least),
/// and every slice holds the same mass, so the inner tolerance and the
/// floor (a quarter of the tolerance times the largest slice) both bind.
#[test]
fn the_nested_rule_refines_the_inner_integral_to_the_tolerance() {
    let sigma = 0.02;
    let exact = sigma * (2.0 * std::f64::consts::PI).sqrt();
    for tol in [1e-4, 1e-7] {
        let mut out = [0.0];
        let report = integrate_2d(
            |x, y, o: &mut [f64]| {
                let c = 0.3 * (x - 0.5);
                o[0] = (-(y - c).powi(2) / (2.0 * sigma * sigma)).exp();
            },
            (0.0, 1.0, 1),
            (-1.0, 1.0, 1),
            tol,
            100_000,
            &AtomicBool::new(false),
            &mut out,
        );
        assert!(report.converged, "{tol}: {report:?}");
        assert!(
            (out[0] - exact).abs() <= tol * exact,
            "{tol}: {} vs {exact} ({:e})",
            out[0],
            (out[0] / exact - 1.0).abs()
        );
    }
}

/// Initial panels: no wider than half a lobe, at least one, at most the
/// limit, and the limit itself for a lobe of no width.
#[test]
fn panels_are_half_a_lobe_wide() {
    assert_eq!(panels_for(10.0, 2.0, 100), 10); // 2·10/2
    assert_eq!(panels_for(10.0, 3.0, 100), 7); // ⌈20/3⌉
    assert_eq!(panels_for(0.1, 10.0, 100), 1);
    assert_eq!(panels_for(1e9, 1.0, 64), 64);
    assert_eq!(panels_for(10.0, 0.0, 64), 64);
}

/// What a request's work estimate counts per geometry: 1 for collimated
/// light, K15 points of half-lobe panels over ψ (and, over a range of
/// azimuths, over sin ψ·ΔΦ too), and the square of a point source's
/// panels over the disc's angular size.
#[test]
fn typical_evaluations_count_the_first_pass() {
    let r = Roughness::isotropic(0.1).unwrap();
    let w = (0.2f64).to_degrees(); // 2m in degrees: 11.459°
    let limits = QuadratureLimits::default();
    let at = g(30.0, 20.0, 0.0);
    assert_eq!(typical_evaluations(&Light::Collimated, &at, &r, &limits), 1);
    let psi_only = Light::Extended(
        ExtendedSource::new(
            [25.0, 35.0],
            [0.0, 0.0],
            Weighting::Uniform,
            ExtendedMethod::Exact,
        )
        .unwrap(),
    );
    let n_psi = (2.0 * 10.0 / w).ceil() as usize; // 2
    assert_eq!(
        typical_evaluations(&psi_only, &at, &r, &limits),
        n_psi * POINTS_PER_PANEL
    );
    let both = Light::Extended(
        ExtendedSource::new(
            [25.0, 35.0],
            [-40.0, 40.0],
            Weighting::Uniform,
            ExtendedMethod::Exact,
        )
        .unwrap(),
    );
    let n_phi = (2.0 * 0.5 * 80.0 / w).ceil() as usize; // sin 30° · 80° = 40°: 7
    assert_eq!(
        typical_evaluations(&both, &at, &r, &limits),
        n_psi * POINTS_PER_PANEL * n_phi * POINTS_PER_PANEL
    );
    // A 2-D integral's ψ points are held to its panels per dimension.
    let one_panel = QuadratureLimits {
        max_panels_2d: 1,
        ..QuadratureLimits::default()
    };
    assert_eq!(
        typical_evaluations(&both, &at, &r, &one_panel),
        POINTS_PER_PANEL * POINTS_PER_PANEL
    );
    // A disc of radius 27 at 100: its 54 across, over half a lobe of
    // 0.2 rad · 100, is 5.4 panels, so 6.
    let point = Light::Point(PointSource::new(100.0, 27.0).unwrap());
    let n = (2.0f64 * 54.0 / (0.2 * 100.0)).ceil() as usize;
    assert_eq!(n, 6);
    assert_eq!(
        typical_evaluations(&point, &at, &r, &limits),
        (n * POINTS_PER_PANEL).pow(2)
    );
}

/// Eq. (31)'s shifted lobe, ray by ray: the central lobe at
/// (θ + ψ_c − ψ, φ − Φ), folded through the normal below 0° (θ → −θ,
/// φ → φ + 180°) and zero beyond 90°, times the ray's weight.
#[test]
fn a_shifted_ray_is_the_central_lobe_moved_and_folded() {
    let surface = Surface {
        roughness: Roughness::anisotropic(0.1, 0.3, 25.0).unwrap(),
        varnish: None,
        model: Model::Physical,
    };
    let terms = iron_650();
    let direct = |theta: f64, phi: f64| {
        let mut out = [0.0];
        terms.accumulate(
            &Pair::in_plane_deg(30.0, theta, phi),
            &surface.roughness,
            surface.model,
            1.0,
            &mut out,
        );
        out[0]
    };
    let ray = |theta: f64, phi: f64, psi: f64, big_phi: f64| {
        let mut out = [0.0];
        extended_ray(
            ExtendedMethod::Shift,
            &g(30.0, theta, phi),
            &surface,
            &terms,
            psi,
            big_phi,
            0.5,
            &mut out,
        );
        out[0]
    };
    // θ' = 20 + 30 − 28 = 22, φ' = 10 − 3 = 7.
    let want = 0.5 * direct(22.0, 7.0);
    assert!(want > 0.0 && (ray(20.0, 10.0, 28.0, 3.0) - want).abs() <= 1e-15 * want);
    // θ' = 5 + 30 − 40 = −5: folded to θ = 5, φ = 7 + 180.
    let folded = 0.5 * direct(5.0, 187.0);
    assert!((ray(5.0, 10.0, 40.0, 3.0) - folded).abs() <= 1e-15 * folded);
    assert!(
        (folded - 0.5 * direct(5.0, 7.0)).abs() > 1e-3 * folded,
        "the fold must matter here"
    );
    // θ' = 85 + 30 − 20 = 95: below the horizon, nothing.
    assert_eq!(ray(85.0, 10.0, 20.0, 3.0), 0.0);
    // θ' = 85 + 30 − 25 = 90 exactly: a grazing view reflects nothing,
    // whether the cut takes it or the lobe does (G = 0 there).
    assert_eq!(direct(90.0, 7.0), 0.0);
    assert_eq!(ray(85.0, 10.0, 25.0, 3.0), 0.0);
    // On bare metal nothing else zeroes a view below the horizon (under the
    // varnish its transmittance does): the cut itself must take θ' = 95.
    let bare = SpectralTerms::new(
        &IndexSamples::new(vec![650.0], vec![2.29], vec![3.37]).unwrap(),
        None,
    );
    let mut out = [0.0];
    let below = Pair::in_plane_deg(30.0, 95.0, 7.0);
    assert!(
        bare.accumulate(&below, &surface.roughness, surface.model, 1.0, &mut out) && out[0] > 0.0,
        "the bare lobe alone would let θ = 95° through"
    );
    let mut out = [0.0];
    extended_ray(
        ExtendedMethod::Shift,
        &g(30.0, 85.0, 10.0),
        &surface,
        &bare,
        20.0,
        3.0,
        0.5,
        &mut out,
    );
    assert_eq!(out[0], 0.0);
}

/// The skip rule's two tests, each at its edge: the spread against a
/// quarter of the lobe width (exactly at it, the probes decide), and each
/// probe against half the tolerance times the central value (4, so that
/// "times" and "divided by" differ); the report counts the central ray and
/// the probes.
#[test]
fn the_skip_rule_holds_at_its_edges() {
    let r = Roughness::isotropic(0.1).unwrap();
    let width = lobe_width_deg(&r);
    let tol = 1e-3;
    let skip = |spread: f64, probe_value: f64| {
        let mut out = [0.0];
        let report = try_skip(
            Some(spread),
            &r,
            tol,
            1,
            &mut out,
            |_, v| v[0] = probe_value,
            3,
            |c| c[0] = 4.0,
        );
        (report, out[0])
    };
    let agree = 4.0 * (1.0 + 0.4 * tol); // |v − c| = 0.4·tol·c ≤ 0.5·tol·c
    match skip(SKIP_SPREAD_FRACTION * width, agree) {
        (
            Some(LightReport::Skipped {
                evaluations,
                spread_deg,
                ..
            }),
            c,
        ) => {
            assert_eq!((evaluations, c), (4, 4.0));
            assert_eq!(spread_deg, SKIP_SPREAD_FRACTION * width);
        }
        other => panic!("{other:?}"),
    }
    assert!(matches!(
        skip(0.2 * width, agree),
        (Some(LightReport::Skipped { .. }), _)
    ));
    assert!(matches!(skip(0.3 * width, agree), (None, _)));
    // A probe 0.6·tol·c away disagrees: the integral is needed, `out` cleared.
    assert_eq!(skip(0.1 * width, 4.0 * (1.0 + 0.6 * tol)), (None, 0.0));
    // No spread: the central ray alone.
    let (report, c) = skip(0.0, 99.0);
    assert!(
        matches!(report, Some(LightReport::Skipped { evaluations: 1, .. })),
        "{report:?}"
    );
    assert_eq!(c, 4.0);
}
