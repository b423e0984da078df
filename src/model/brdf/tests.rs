//! Tests of the BRDF assembly, beside the maths of brdf.rs.

use super::*;
use crate::model::distribution::Roughness;
use crate::model::geometry::Direction;
use crate::model::varnish::VarnishIndex;
use std::f64::consts::PI;

fn single(n: f64, kappa: f64) -> IndexSamples {
    IndexSamples::new(vec![650.0], vec![n], vec![kappa]).unwrap()
}

fn eval(pair: &Pair, surface: &Surface, n: f64, kappa: f64) -> f64 {
    let terms = SpectralTerms::new(&single(n, kappa), surface.varnish.as_ref());
    let mut out = [0.0];
    terms.accumulate(pair, &surface.roughness, surface.model, 1.0, &mut out);
    out[0]
}

fn surface(roughness: Roughness, n_v: Option<f64>, model: Model) -> Surface {
    Surface {
        roughness,
        varnish: n_v.map(|n_v| Varnish::new(VarnishIndex::Constant(n_v)).unwrap()),
        model,
    }
}

/// The batch path's parts: the one varnish index (none for bare metal)
/// and the relative index N/n_v per wavelength, or nothing when the
/// varnish disperses.
#[test]
fn batch_parts_are_the_constant_index_and_the_relative_indices() {
    let index = IndexSamples::new(vec![500.0, 600.0], vec![0.5, 1.0], vec![3.0, 4.0]).unwrap();
    let bare = SpectralTerms::new(&index, None);
    let (n_v, indices) = bare.batch_parts().unwrap();
    assert_eq!(n_v, None);
    assert_eq!(
        indices,
        [FresnelIndex::new(0.5, 3.0), FresnelIndex::new(1.0, 4.0)]
    );
    let varnish = Varnish::constant(1.5).unwrap();
    let (n_v, indices) = SpectralTerms::new(&index, Some(&varnish))
        .batch_parts()
        .unwrap();
    assert_eq!(n_v, Some(1.5));
    assert_eq!(indices[1], FresnelIndex::relative(1.0, 4.0, 1.5));
    // n_v = 1 is bare metal.
    let one = Varnish::constant(1.0).unwrap();
    assert_eq!(
        SpectralTerms::new(&index, Some(&one))
            .batch_parts()
            .unwrap()
            .0,
        None
    );
    let cauchy = Varnish::new(VarnishIndex::Cauchy {
        a: 1.5,
        b_um2: 0.004,
    })
    .unwrap();
    assert!(SpectralTerms::new(&index, Some(&cauchy))
        .batch_parts()
        .is_none());
    assert!(!bare.is_empty() && bare.len() == 2);
    let none = IndexSamples::new(vec![], vec![], vec![]).unwrap();
    assert!(SpectralTerms::new(&none, None).is_empty());
}

#[test]
fn a_models_name_is_the_apis() {
    // The names the API takes ("model") and writes (the plan's "model").
    for (model, name) in [(Model::Paper, "paper"), (Model::Physical, "physical")] {
        assert_eq!(model.as_str(), name);
        assert_eq!(serde_json::to_value(model).unwrap(), name);
    }
}

#[test]
fn index_samples_refuse_what_the_physics_forbids() {
    let ok = IndexSamples::new(vec![500.0], vec![0.2], vec![3.0]).unwrap();
    assert_eq!(
        (ok.wavelengths_nm(), ok.n(), ok.kappa()),
        (&[500.0][..], &[0.2][..], &[3.0][..])
    );
    assert!(matches!(
        IndexSamples::new(vec![500.0, 600.0], vec![0.2], vec![3.0, 3.0]),
        Err(ModelError::IndexLengths {
            wavelengths: 2,
            n: 1,
            kappa: 2
        })
    ));
    for (w, n, k, what) in [
        (0.0, 0.2, 3.0, "wavelength"),
        (500.0, -0.1, 3.0, "n"),
        (500.0, 0.2, f64::NAN, "κ"),
        (500.0, f64::INFINITY, 3.0, "n"),
    ] {
        assert!(
            matches!(IndexSamples::new(vec![w], vec![n], vec![k]), Err(ModelError::Index { what: got, at: 0, .. }) if got == what),
            "{w} {n} {k}"
        );
    }
}

#[test]
fn hand_computed_bare_physical_value() {
    // ψ = 30°, θ = 50°, φ = 0: α = 10°, ψ′ = 40°.
    let (m, n, k) = (0.3f64, 2.29, 3.37);
    let (psi, theta, alpha, psi_p) = (30f64, 50f64, 10f64, 40f64);
    let (psi, theta, alpha, psi_p) = (
        psi.to_radians(),
        theta.to_radians(),
        alpha.to_radians(),
        psi_p.to_radians(),
    );
    let d = (-(alpha.tan() / m).powi(2)).exp() / (PI * m * m * alpha.cos().powi(4));
    let g = 1f64
        .min(2.0 * alpha.cos() * theta.cos() / psi_p.cos())
        .min(2.0 * alpha.cos() * psi.cos() / psi_p.cos());
    let f = fresnel(psi_p.cos(), FresnelIndex::new(n, k));
    let expected = d * g * f / (4.0 * psi.cos() * theta.cos());
    let pair = Pair::in_plane_deg(30.0, 50.0, 0.0);
    let got = eval(
        &pair,
        &surface(Roughness::isotropic(m).unwrap(), None, Model::Physical),
        n,
        k,
    );
    assert!(
        (got - expected).abs() < 1e-13 * expected,
        "{got} vs {expected}"
    );
}

#[test]
fn paper_equals_physical_for_bare_isotropic_metal() {
    for &(psi, theta, phi) in &[(17.0, 20.0, 0.0), (44.0, 40.0, 10.0), (63.0, 89.0, 179.0)] {
        let pair = Pair::in_plane_deg(psi, theta, phi);
        let r = Roughness::isotropic(0.2).unwrap();
        let p = eval(&pair, &surface(r, None, Model::Paper), 2.29, 3.37);
        let q = eval(&pair, &surface(r, None, Model::Physical), 2.29, 3.37);
        assert!((p - q).abs() <= 1e-14 * q, "{p} vs {q}");
    }
}

#[test]
fn unit_varnish_is_bare_metal() {
    let pair = Pair::in_plane_deg(35.0, 30.0, 5.0);
    let r = Roughness::anisotropic(0.1, 0.3, 15.0).unwrap();
    for model in [Model::Paper, Model::Physical] {
        let bare = eval(&pair, &surface(r, None, model), 2.29, 3.37);
        let unit = eval(&pair, &surface(r, Some(1.0), model), 2.29, 3.37);
        assert_eq!(bare, unit);
        // And the varnished formula itself tends to bare as n_v → 1.
        let near = eval(&pair, &surface(r, Some(1.0 + 1e-9), model), 2.29, 3.37);
        assert!(
            (near - bare).abs() < 1e-7 * bare,
            "{model:?}: {near} vs {bare}"
        );
    }
}

#[test]
fn cauchy_varnish_without_dispersion_is_the_constant_varnish() {
    // Regression (found by tests/fuzz_requests.rs): b = 0 once made n_v NaN.
    let pair = Pair::in_plane_deg(40.0, 35.0, 10.0);
    let r = Roughness::isotropic(0.2).unwrap();
    let constant = surface(r, Some(1.5), Model::Physical);
    let flat = Surface {
        varnish: Some(Varnish::new(VarnishIndex::Cauchy { a: 1.5, b_um2: 0.0 }).unwrap()),
        ..constant
    };
    assert_eq!(
        eval(&pair, &flat, 2.29, 3.37),
        eval(&pair, &constant, 2.29, 3.37)
    );
}

#[test]
fn hand_computed_varnished_physical_value() {
    let (psi, theta, n_v, m, n, k) = (40f64, 25f64, 1.5f64, 0.25f64, 2.29, 3.37);
    let psi_v = (psi.to_radians().sin() / n_v).asin();
    let theta_v = (theta.to_radians().sin() / n_v).asin();
    let alpha_v = (theta_v - psi_v) / 2.0;
    let psi_pv = (theta_v + psi_v) / 2.0;
    let d = (-(alpha_v.tan() / m).powi(2)).exp() / (PI * m * m * alpha_v.cos().powi(4));
    let g = 1f64
        .min(2.0 * alpha_v.cos() * theta_v.cos() / psi_pv.cos())
        .min(2.0 * alpha_v.cos() * psi_v.cos() / psi_pv.cos());
    let r_s = crate::model::fresnel::dielectric_reflectance(psi.to_radians().cos(), n_v);
    let r_i = fresnel(theta_v.cos(), FresnelIndex::new(1.0 / n_v, 0.0));
    let f = fresnel(psi_pv.cos(), FresnelIndex::new(n / n_v, k / n_v));
    let expected =
        (1.0 - r_s) * (1.0 - r_i) * d * g * f / (4.0 * psi_v.cos() * theta_v.cos() * n_v * n_v);
    let pair = Pair::in_plane_deg(psi, theta, 0.0);
    let got = eval(
        &pair,
        &surface(Roughness::isotropic(m).unwrap(), Some(n_v), Model::Physical),
        n,
        k,
    );
    assert!(
        (got - expected).abs() < 1e-12 * expected,
        "{got} vs {expected}"
    );

    // Paper: the same ingredients over the air cosines, with D_p = π D_n.
    let expected_paper = (1.0 - r_s) * (1.0 - r_i) * PI * d * g * f
        / (psi.to_radians().cos() * theta.to_radians().cos())
        / (4.0 * PI);
    let got = eval(
        &pair,
        &surface(Roughness::isotropic(m).unwrap(), Some(n_v), Model::Paper),
        n,
        k,
    );
    assert!((got - expected_paper).abs() < 1e-12 * expected_paper);
}

#[test]
fn reciprocity_for_every_variant() {
    let l = Direction::from_polar_deg(37.0, 180.0 + 12.0);
    let e = Direction::from_polar_deg(52.0, 20.0);
    for model in [Model::Paper, Model::Physical] {
        for n_v in [None, Some(1.5)] {
            for r in [
                Roughness::isotropic(0.3).unwrap(),
                Roughness::anisotropic(0.1, 0.4, 30.0).unwrap(),
            ] {
                let s = surface(r, n_v, model);
                let a = eval(&Pair::from_directions(l, e), &s, 0.2, 3.0);
                let b = eval(&Pair::from_directions(e, l), &s, 0.2, 3.0);
                assert!(a > 0.0);
                assert!((a - b).abs() < 1e-14 * a, "{model:?} {n_v:?}: {a} vs {b}");
            }
        }
    }
}

#[test]
fn finite_at_exactly_ninety_degrees() {
    for model in [Model::Paper, Model::Physical] {
        for n_v in [None, Some(1.5)] {
            let s = surface(Roughness::isotropic(0.5).unwrap(), n_v, model);
            for &(psi, theta) in &[(90.0, 30.0), (30.0, 90.0), (90.0, 90.0)] {
                for phi in [0.0, 90.0, 180.0] {
                    let v = eval(&Pair::in_plane_deg(psi, theta, phi), &s, 2.29, 3.37);
                    assert!(
                        v.is_finite() && v >= 0.0,
                        "{model:?} {n_v:?} {psi} {theta} {phi}: {v}"
                    );
                }
            }
        }
    }
}

#[test]
fn physical_albedo_is_at_most_one_and_near_fresnel_for_smooth_metal() {
    // Directional albedo ∫ f cos θ dω at normal incidence, m = 0.05.
    let (n, k) = (0.2, 3.0);
    let s = surface(Roughness::isotropic(0.05).unwrap(), None, Model::Physical);
    let (n_t, n_p) = (4000, 64);
    let mut albedo = 0.0;
    for i in 0..n_t {
        // The lobe is within ~20° of the normal; integrate θ ∈ [0, 30°].
        let theta = (i as f64 + 0.5) / n_t as f64 * 30.0;
        for j in 0..n_p {
            let phi = (j as f64 + 0.5) / n_p as f64 * 360.0 - 180.0;
            let v = eval(&Pair::in_plane_deg(0.0, theta, phi), &s, n, k);
            let t = theta.to_radians();
            albedo += v * t.cos() * t.sin();
        }
    }
    albedo *= (30f64.to_radians() / n_t as f64) * (2.0 * PI / n_p as f64);
    let f0 = ((n - 1.0) * (n - 1.0) + k * k) / ((n + 1.0) * (n + 1.0) + k * k);
    assert!(albedo <= 1.0);
    assert!(
        (albedo - f0).abs() < 0.01 * f0,
        "albedo {albedo} vs F(0) {f0}"
    );
}

/// The probe's rule, counted: after [`SHARING_PROBE`] nonzero lobes,
/// sharing goes on only when at least a quarter of them reused a row.
/// Pairs of equal ψ + θ in the plane of incidence share ψ′ (χ is half
/// the angle between L and E); the probe is made of distinct ones and
/// repeats, then 100 repeats follow.
#[test]
fn sharing_stops_after_the_probe_unless_a_quarter_reused() {
    let index = IndexSamples::new(vec![500.0, 600.0], vec![1.2, 0.5], vec![2.0, 4.0]).unwrap();
    let terms = SpectralTerms::new(&index, None);
    let roughness = Roughness::isotropic(0.3).unwrap();
    let distinct = |k: usize| Pair::in_plane_deg(10.0, 0.05 * k as f64, 0.0);
    let count = |pairs: Vec<Pair>| {
        let mut out = vec![0.0; pairs.len() * 2];
        terms.accumulate_sharing_fresnel(pairs, &roughness, Model::Physical, &mut out)
    };
    let tail = || std::iter::repeat_n(distinct(0), 100);
    // No reuse in the probe: the 100 repeats are evaluated directly.
    let none: Vec<Pair> = (0..SHARING_PROBE).map(distinct).chain(tail()).collect();
    assert_eq!(count(none), 0);
    // Exactly a quarter reused in the probe: sharing goes on.
    let quarter = SHARING_PROBE / 4;
    let probe = (0..SHARING_PROBE - quarter)
        .map(distinct)
        .chain((0..quarter).map(distinct));
    assert_eq!(count(probe.clone().chain(tail()).collect()), quarter + 100);
    // One fewer: it stops.
    let short = (0..SHARING_PROBE - quarter + 1)
        .map(distinct)
        .chain((0..quarter - 1).map(distinct));
    assert_eq!(count(short.chain(tail()).collect()), quarter - 1);
}

/// Under layers, `accumulate` says whether it added anything and adds
/// weight · A · f_metal, A = exp(−τ(1/cos ψ + 1/cos θ)) without a
/// varnish (docs/model.md §4.1): at the mirror direction a value, where D
/// underflows (m = 0.01, 60° off) nothing, `out` left as it was — unless
/// an opaque white is printed, whose diffuse term is there everywhere.
#[test]
fn an_overlaid_accumulate_adds_the_attenuated_lobe_and_says_so() {
    use crate::model::print::{Ink, InkLayer, Print};
    let index = IndexSamples::new(vec![500.0, 600.0], vec![1.2, 0.5], vec![2.0, 4.0]).unwrap();
    let tau = [0.1, 0.2];
    let layers = crate::model::layers::Layers {
        count: 1,
        optical_depth: tau.to_vec(),
    };
    let overlay = crate::model::overlay::Overlay::new(&[1.0, 1.0], Some(layers), None);
    let bare = SpectralTerms::new(&index, None);
    let terms = bare.clone().with_overlay(overlay);
    let r = Roughness::isotropic(0.01).unwrap();
    let mirror = Pair::in_plane_deg(30.0, 30.0, 0.0);
    let mut metal = [0.0; 2];
    assert!(bare.accumulate(&mirror, &r, Model::Physical, 0.5, &mut metal));
    let mut out = [0.0; 2];
    assert!(terms.accumulate(&mirror, &r, Model::Physical, 0.5, &mut out));
    let path = 2.0 / 30f64.to_radians().cos();
    for j in 0..2 {
        let want = metal[j] * (-tau[j] * path).exp();
        assert!(
            want > 0.0 && (out[j] - want).abs() <= 1e-14 * want,
            "{j}: {out:?} vs {want}"
        );
    }
    let far = Pair::in_plane_deg(30.0, 30.0, 180.0);
    let mut untouched = [7.0; 2];
    assert!(!terms.accumulate(&far, &r, Model::Physical, 1.0, &mut untouched));
    assert_eq!(untouched, [7.0; 2]);
    let white = Print::new(vec![Ink {
        name: "white".into(),
        coverage: 1.0,
        layer: InkLayer::Opaque(vec![0.8, 0.8]),
    }])
    .unwrap();
    let printed = crate::model::overlay::Overlay::new(&[1.0, 1.0], None, Some(&white));
    let terms = bare.clone().with_overlay(printed);
    let mut diffuse = [0.0; 2];
    assert!(terms.accumulate(&far, &r, Model::Physical, 1.0, &mut diffuse));
    assert!(diffuse.iter().all(|v| *v > 0.0), "{diffuse:?}");
    // A black opaque ink (albedo 0) over all of it, where the lobe is zero:
    // its diffuse term is 0 (Saunderson's sum of a zero albedo), so nothing
    // is added, and the answer says so.
    let black = Print::new(vec![Ink {
        name: "black".into(),
        coverage: 1.0,
        layer: InkLayer::Opaque(vec![0.0, 0.0]),
    }])
    .unwrap();
    let blacked = crate::model::overlay::Overlay::new(&[1.0, 1.0], None, Some(&black));
    let terms = bare.with_overlay(blacked);
    let mut dark = [7.0; 2];
    assert!(!terms.accumulate(&far, &r, Model::Physical, 1.0, &mut dark));
    assert_eq!(dark, [7.0; 2]);
}

/// The overlay a scene's terms carry, and the varnish index per
/// wavelength that the coating's overlay is built on.
#[test]
fn varnish_indices_and_the_overlay_kept() {
    let index = IndexSamples::new(
        vec![400.0, 500.0, 600.0],
        vec![1.2, 0.9, 0.5],
        vec![2.0, 3.0, 4.0],
    )
    .unwrap();
    let bare = SpectralTerms::new(&index, None);
    assert_eq!(bare.varnish_indices(), [1.0, 1.0, 1.0]);
    assert!(bare.overlay().is_none());
    let constant = Varnish::constant(1.5).unwrap();
    assert_eq!(
        SpectralTerms::new(&index, Some(&constant)).varnish_indices(),
        [1.5, 1.5, 1.5]
    );
    let cauchy = Varnish::new(VarnishIndex::Cauchy {
        a: 1.5,
        b_um2: 0.004,
    })
    .unwrap();
    let want: Vec<f64> = [0.4f64, 0.5, 0.6]
        .iter()
        .map(|l| 1.5 + 0.004 / (l * l))
        .collect();
    let got = SpectralTerms::new(&index, Some(&cauchy)).varnish_indices();
    assert!(
        got.iter().zip(&want).all(|(g, w)| (g - w).abs() < 1e-15),
        "{got:?}"
    );
    let layers = crate::model::layers::Layers {
        count: 1,
        optical_depth: vec![0.5, 0.5, 0.5],
    };
    let overlay = crate::model::overlay::Overlay::new(&[1.0, 1.0, 1.0], Some(layers), None);
    assert!(overlay.is_some());
    let with = SpectralTerms::new(&index, None).with_overlay(overlay);
    assert!(with.overlay().is_some());
}

/// Sharing F between equal facet incidences gives what
/// [`SpectralTerms::accumulate`] gives, to the bit, whether or not the
/// pairs repeat ψ′ (an in-plane scan does along every ψ + θ; random
/// directions do not, and stop sharing after the probe).
#[test]
fn sharing_fresnel_is_bit_for_bit_the_per_pair_spectrum() {
    let index = IndexSamples::new(
        vec![400.0, 500.0, 600.0, 700.0, 800.0, 900.0],
        vec![1.2, 0.9, 0.5, 0.2, 0.25, 0.3],
        vec![2.0, 3.1, 4.0, 5.2, 6.0, 7.1],
    )
    .unwrap();
    let roughness = Roughness::anisotropic(0.2, 0.3, 20.0).unwrap();
    let scan: Vec<Pair> = (0..=30)
        .flat_map(|i| (0..=30).map(move |j| (3.0 * i as f64, 3.0 * j as f64)))
        .flat_map(|(psi, theta)| [-180.0, 0.0, 45.0].map(|phi| Pair::in_plane_deg(psi, theta, phi)))
        .collect();
    let random = crate::model::geometry::uniform_pairs(2000, 11);
    for n_v in [None, Some(1.5)] {
        let s = surface(roughness, n_v, Model::Physical);
        let terms = SpectralTerms::new(&index, s.varnish.as_ref());
        for model in [Model::Physical, Model::Paper] {
            for (pairs, repeats) in [(&scan, true), (&random, false)] {
                let nl = terms.len();
                let mut shared = vec![0.0; pairs.len() * nl];
                let reused = terms.accumulate_sharing_fresnel(
                    pairs.iter().copied(),
                    &roughness,
                    model,
                    &mut shared,
                );
                let mut each = vec![0.0; pairs.len() * nl];
                for (pair, row) in pairs.iter().zip(each.chunks_mut(nl)) {
                    terms.accumulate(pair, &roughness, model, 1.0, row);
                }
                assert!(
                    shared
                        .iter()
                        .zip(&each)
                        .all(|(a, b)| a.to_bits() == b.to_bits()),
                    "{n_v:?} {model:?} repeats {repeats}"
                );
                if repeats {
                    assert!(reused > pairs.len() / 4, "{n_v:?} {model:?}: {reused}");
                } else {
                    assert!(reused < SHARING_PROBE / 4, "{n_v:?} {model:?}: {reused}");
                }
            }
        }
    }
}
