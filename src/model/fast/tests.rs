use super::*;
use crate::model::geometry::uniform_pairs;

/// The whole scene on the calling thread; the number recomputed.
fn evaluate(scene: &FastScene, pairs: &[Pair], out: &mut [f64]) -> usize {
    let never = AtomicBool::new(false);
    scene
        .evaluate(Executor::Sequential, pairs, out, &never)
        .expect("not cancelled")
}

/// Directions uniform over the hemisphere, plus grazing and mirror pairs.
fn pairs(count: usize, seed: u64) -> Vec<Pair> {
    let mut out = uniform_pairs(count, seed);
    for psi in [0.0, 1e-6, 30.0, 60.0, 89.0, 90.0 - 1e-6, 90.0] {
        for theta in [0.0, 30.0, 60.0, 89.9, 90.0] {
            for phi in [0.0, 1e-7, 90.0, 180.0] {
                out.push(Pair::in_plane_deg(psi, theta, phi));
            }
        }
    }
    out
}

/// The promise of the module documentation, checked value by value.
fn assert_within_promise(fast: &[f64], exact: &[f64], what: &str) {
    let largest = exact.iter().copied().fold(0.0, f64::max);
    for (i, (&f, &e)) in fast.iter().zip(exact).enumerate() {
        assert!(f.is_finite() && f >= 0.0, "{what}: value {i} = {f}");
        let allowed = REL_ERROR
            * if e >= NEGLIGIBLE * largest {
                e
            } else {
                largest
            };
        assert!(
            (f - e).abs() <= allowed,
            "{what}: value {i}: fast {f:e}, exact {e:e} (largest {largest:e})"
        );
    }
}

#[test]
fn fast_is_within_its_promise_of_exact() {
    // 4240 pairs: the last block of 144 ends in a partial tile (144 = 2·SUB + 16).
    let ps = pairs(4100, 0x2545_F491_4F6C_DD1D);
    assert_eq!(ps.len() % BLOCK, 2 * SUB + 16);
    let spectra: [&[(f64, f64)]; 4] = [
        &[(0.2, 3.0)],
        &[(0.49, 4.86), (1.5, 1.9), (0.05, 2.0)],
        // A near-lossless wavelength, evaluated exactly, beside a metal:
        // first, and between two (its column is then not the row's start).
        &[(1.0, 0.0), (2.29, 3.37)],
        &[(2.29, 3.37), (1.0, 0.0), (0.2, 3.0)],
    ];
    for model in [Model::Physical, Model::Paper] {
        for n_v in [None, Some(1.5)] {
            for r in [
                Roughness::anisotropic(0.2, 0.3, 0.0).unwrap(),
                Roughness::anisotropic(0.05, 0.4, 30.0).unwrap(),
                Roughness::isotropic(1e-3).unwrap(),
                Roughness::isotropic(1.0).unwrap(),
            ] {
                for spectrum in spectra {
                    let indices: Vec<FresnelIndex> = spectrum
                        .iter()
                        .map(|&(n, k)| FresnelIndex::relative(n, k, n_v.unwrap_or(1.0)))
                        .collect();
                    let scene = FastScene::new(&r, model, n_v, &indices);
                    let nl = indices.len();
                    let mut fast = vec![0.0; ps.len() * nl];
                    evaluate(&scene, &ps, &mut fast);
                    let mut exact = vec![0.0; ps.len() * nl];
                    for (p, row) in ps.iter().zip(exact.chunks_mut(nl)) {
                        scene.exact_row(p, row);
                    }
                    assert_within_promise(
                        &fast,
                        &exact,
                        &format!("{model:?} {n_v:?} {r:?} {spectrum:?}"),
                    );
                }
            }
        }
    }
}

#[test]
fn dispersive_varnish_is_within_the_promise_and_matches_the_exact_path() {
    use crate::model::{IndexSamples, SpectralTerms, Varnish, VarnishIndex};
    let ps = pairs(3000, 0x5DEE_CE66_D1CE_4E5B);
    let varnish = Varnish::new(VarnishIndex::Cauchy {
        a: 1.5,
        b_um2: 0.01,
    })
    .unwrap();
    let samples = IndexSamples::new(
        vec![400.0, 550.0, 700.0],
        vec![0.49, 0.96, 1.83],
        vec![4.86, 6.69, 8.31],
    )
    .unwrap();
    let terms = SpectralTerms::new(&samples, Some(&varnish));
    assert_eq!(
        terms.varnish_kind(),
        crate::model::brdf::VarnishKind::Dispersive
    );
    let (n_v, indices) = terms.per_wavelength();
    for model in [Model::Physical, Model::Paper] {
        let r = Roughness::anisotropic(0.1, 0.3, 20.0).unwrap();
        let fits = indices.iter().map(|&i| FresnelFit::new(i)).collect();
        let scene = FastScene::with_varnish(&r, model, n_v.clone(), &indices, fits);
        let mut fast = vec![0.0; ps.len() * 3];
        evaluate(&scene, &ps, &mut fast);
        let mut exact = vec![0.0; ps.len() * 3];
        for (p, row) in ps.iter().zip(exact.chunks_mut(3)) {
            scene.exact_row(p, row);
            // exact_row is the exact path's value.
            let mut want = [0.0; 3];
            terms.accumulate(p, &r, model, 1.0, &mut want);
            assert_eq!(row, &want[..]);
        }
        assert_within_promise(&fast, &exact, &format!("dispersive {model:?}"));
    }
}

/// Under a print the fast rows are the overlay applied to the lanes'
/// metal values: within the promise of the exact printed path, where the
/// metal shows through (a transparent ink and a partial opaque white) and
/// where a full opaque white hides it (every row the white's alone).
#[test]
fn a_printed_scene_is_within_the_promise_of_the_exact_printed_path() {
    use crate::model::print::{Ink, InkLayer, Print};
    use crate::model::{IndexSamples, SpectralTerms, Varnish, VarnishIndex};
    let ps = pairs(3000, 0x9E37_79B9_7F4A_7C15);
    let samples = IndexSamples::new(
        vec![450.0, 550.0, 650.0],
        vec![1.38, 0.43, 0.17],
        vec![1.9, 2.45, 3.6],
    )
    .unwrap();
    let varnish = Varnish::new(VarnishIndex::Constant(1.5)).unwrap();
    let ink = |name: &str, coverage: f64, layer: InkLayer| Ink {
        name: name.into(),
        coverage,
        layer,
    };
    let white = || InkLayer::Opaque(vec![0.8, 0.85, 0.9]);
    let prints = [
        vec![
            ink("y", 0.6, InkLayer::Transparent(vec![0.1, 0.8, 0.05])),
            ink("w", 0.3, white()),
        ],
        vec![ink("w", 1.0, white())],
    ];
    let r = Roughness::anisotropic(0.1, 0.3, 20.0).unwrap();
    for inks in prints {
        let print = Print::new(inks).unwrap();
        let overlay = Overlay::new(&[1.5; 3], None, Some(&print));
        let terms = SpectralTerms::new(&samples, Some(&varnish)).with_overlay(overlay);
        let (n_v, indices) = terms.per_wavelength();
        for model in [Model::Physical, Model::Paper] {
            let fits = indices.iter().map(|&i| FresnelFit::new(i)).collect();
            let scene = FastScene::with_varnish(&r, model, n_v.clone(), &indices, fits)
                .with_overlay(terms.overlay().cloned());
            let mut fast = vec![0.0; ps.len() * 3];
            evaluate(&scene, &ps, &mut fast);
            let mut exact = vec![0.0; ps.len() * 3];
            for (p, row) in ps.iter().zip(exact.chunks_mut(3)) {
                terms.accumulate(p, &r, model, 1.0, row);
            }
            assert!(exact.iter().any(|&v| v > 0.0));
            assert_within_promise(&fast, &exact, &format!("{print:?} {model:?}"));
        }
    }
}

/// Found by the property test: a request whose only value (1.4e-51)
/// underflows f32. Its zero lane must not be certified as a zero by
/// construction; it is recomputed, being the request's largest.
#[test]
fn a_value_below_f32_range_is_recomputed_not_certified_as_zero() {
    use crate::model::{IndexSamples, SpectralTerms, Varnish, VarnishIndex};
    let r = Roughness::anisotropic(5.0, 3.527945080031028e-4, -99.85857129495335).unwrap();
    let varnish = Varnish::new(VarnishIndex::Constant(2.443287573412699)).unwrap();
    let samples = IndexSamples::new(vec![550.0], vec![0.02], vec![9.613255956895113]).unwrap();
    let terms = SpectralTerms::new(&samples, Some(&varnish));
    let (n_v, indices) = terms.per_wavelength();
    let fits = indices.iter().map(|&i| FresnelFit::new(i)).collect();
    let scene = FastScene::with_varnish(&r, Model::Physical, n_v, &indices, fits);
    let ps = [Pair::in_plane_deg(
        89.999999,
        89.999999,
        -10.554963326191043,
    )];
    let mut exact = [0.0];
    scene.exact_row(&ps[0], &mut exact);
    assert!(exact[0] > 0.0 && exact[0] < 1e-45, "exact {:e}", exact[0]);
    let mut fast = [0.0];
    assert_eq!(evaluate(&scene, &ps, &mut fast), 1);
    assert_eq!(fast, exact);
}

/// A lane is certified where its counted bound allows, and never past
/// exp_neg's clamp, where the clamped lobe only bounds the value.
#[test]
fn clamped_exponents_are_not_certified() {
    let r = Roughness::isotropic(0.05).unwrap();
    let index = FresnelIndex::new(0.2, 3.0);
    let scene = FastScene::new(&r, Model::Physical, None, &[index]);
    // tan²θ_h / m² = x: just past the clamp, and well within the bound.
    for (x, certified) in [(64.5, false), (5.0, true)] {
        let theta_h = (x * 0.05f64 * 0.05).sqrt().atan().to_degrees();
        // In the plane, with H tilted by θ_h towards the view.
        let p = Pair::in_plane_deg(30.0 - theta_h, 30.0 + theta_h, 0.0);
        let (mut fast, mut exact) = ([0.0], [0.0]);
        scene.exact_row(&p, &mut exact);
        // A geometry alone in its request is recomputed unless certified.
        assert_eq!(
            evaluate(&scene, &[p], &mut fast),
            usize::from(!certified),
            "x = {x}"
        );
        assert_within_promise(&fast, &exact, &format!("x = {x}"));
    }
    // Beside the mirror, the uncertain lane is provably negligible (its
    // finite upper bound is e^−64.5 of the largest): not recomputed.
    let theta_h = (64.5 * 0.05f64 * 0.05).sqrt().atan().to_degrees();
    let ps = [
        Pair::in_plane_deg(30.0, 30.0, 0.0),
        Pair::in_plane_deg(30.0 - theta_h, 30.0 + theta_h, 0.0),
    ];
    let mut fast = [0.0; 2];
    assert_eq!(evaluate(&scene, &ps, &mut fast), 0);
    let mut exact = [0.0; 2];
    for (p, e) in ps.iter().zip(exact.chunks_mut(1)) {
        scene.exact_row(p, e);
    }
    assert_within_promise(&fast, &exact, "beside the mirror");
}

#[test]
fn float32_keeps_the_promise_only_where_negligible_values_stay_normal() {
    assert!(float32_keeps_promise(0.0));
    assert!(float32_keeps_promise(1.0));
    assert!(float32_keeps_promise(1.2e-32));
    assert!(!float32_keeps_promise(1.1e-32));
    assert!(!float32_keeps_promise(1.4e-51));
    assert!(!float32_keeps_promise(1e39));
}

/// An upper bound rounded to f32 stays one, and by at most one f32 step:
/// x between two f32s (nearer the one below, nearer the one above), an
/// f32 itself, just past f32's largest (which rounds to it), past its
/// range.
#[test]
fn a_bound_is_rounded_up_to_f32() {
    let one = 1.0f32;
    for (x, want) in [
        (1.0 + 2f64.powi(-30), one.next_up()),
        (1.0 + 2f64.powi(-23) - 2f64.powi(-30), one.next_up()),
        (1.0, one),
        (0.0, 0.0),
        (f32::MAX as f64, f32::MAX),
        (f32::MAX as f64 * (1.0 + 1e-10), f32::INFINITY),
        (1e39, f32::INFINITY),
    ] {
        let got = f32_at_or_above(x);
        assert_eq!(got, want, "{x:e}");
        assert!(got as f64 >= x, "{x:e}");
    }
}

/// The f32 threshold decides exactly as the f64 comparison it replaces.
#[test]
fn the_f32_threshold_is_the_f64_comparison() {
    for largest in [0.0, 1e-300, 3.0e-33, 1.0, 0.1, 7.3e12, 1e300, f64::INFINITY] {
        let t = NEGLIGIBLE * largest;
        let t32 = negligible_below(largest);
        for u in [
            0.0,
            t32,
            f32::from_bits(t32.to_bits().saturating_add(1)),
            t as f32,
            1e-30,
            1.0,
            f32::INFINITY,
            f32::NAN,
        ] {
            let want = u.is_nan() || u as f64 > t;
            assert_eq!(
                needs_exact(u, largest),
                want,
                "u = {u:e}, largest = {largest:e}"
            );
        }
    }
}

/// A geometry's whole spectrum goes through the series side by side (the
/// rows kernel) exactly when one lobe serves every wavelength and each has
/// a fit: several wavelengths under no varnish or a constant one, not one
/// wavelength, a dispersive varnish (a lobe per wavelength) or a wavelength
/// without a fit. The plan's counts are the fits': wavelengths without one,
/// and the highest degree among those fitted.
#[test]
fn the_spectral_series_serves_one_lobe_of_fitted_wavelengths() {
    let r = Roughness::isotropic(0.2).unwrap();
    let gold = [(0.47, 2.4), (0.27, 2.9), (0.16, 3.9)];
    let indices = |n_v: f64, spectrum: &[(f64, f64)]| -> Vec<FresnelIndex> {
        (spectrum.iter())
            .map(|&(n, k)| FresnelIndex::relative(n, k, n_v))
            .collect()
    };
    let fitted = |indices: &[FresnelIndex]| -> Vec<Option<FresnelFit>> {
        indices.iter().map(|&i| FresnelFit::new(i)).collect()
    };
    let scene = |n_v: Vec<Option<f64>>, indices: &[FresnelIndex]| {
        FastScene::with_varnish(&r, Model::Physical, n_v, indices, fitted(indices))
    };
    let bare = indices(1.0, &gold);
    assert!(scene(vec![None; 3], &bare).series.is_some());
    let varnished = indices(1.5, &gold);
    assert!(scene(vec![Some(1.5); 3], &varnished).series.is_some());
    assert!(scene(vec![None], &bare[..1]).series.is_none());
    let dispersive = vec![Some(1.52), Some(1.5), Some(1.49)];
    assert!(scene(dispersive, &varnished).series.is_none());
    // A lossless wavelength has no fit (it is evaluated exactly).
    let mixed = indices(1.0, &[(0.47, 2.4), (1.0, 0.0), (0.16, 3.9)]);
    let fits = fitted(&mixed);
    assert_eq!(fits.iter().filter(|f| f.is_none()).count(), 1);
    let degrees: Vec<usize> = fits.iter().flatten().map(|f| f.degree()).collect();
    let mixed_scene = scene(vec![None; 3], &mixed);
    assert!(mixed_scene.series.is_none());
    assert_eq!(mixed_scene.exact_wavelengths(), 1);
    assert_eq!(mixed_scene.max_degree(), *degrees.iter().max().unwrap());
    assert!(mixed_scene.max_degree() > 1);
    let all = scene(vec![None; 3], &bare);
    assert_eq!(all.exact_wavelengths(), 0);
}

/// The lanes alone (what `glint bench` times against f32 peers): one fitted
/// wavelength on bare metal gives the values and bounds of the whole path,
/// rounded to f32, and the largest certified lower bound, which lies at or
/// below the largest value and within the lanes' budget of it; with two
/// wavelengths or anything over the metal there is no such single loop.
#[test]
fn the_lanes_alone_are_the_one_wavelength_path_in_f32() {
    let ps = pairs(600, 0x9E37_79B9_7F4A_7C15);
    let r = Roughness::anisotropic(0.1, 0.3, 20.0).unwrap();
    let gold = FresnelIndex::new(0.47, 2.4);
    let scene = FastScene::new(&r, Model::Physical, None, &[gold]);
    let mut lanes = FastPairs::default();
    scene.extend_lanes(&mut lanes, &ps);
    let (mut out, mut upper) = (vec![0.0f32; ps.len()], vec![0.0f32; ps.len()]);
    let lower = scene
        .evaluate_lanes(lanes.slice(0..ps.len()), &mut out, &mut upper)
        .expect("one fitted wavelength on bare metal");
    let mut exact = vec![0.0; ps.len()];
    for (p, row) in ps.iter().zip(exact.chunks_mut(1)) {
        scene.exact_row(p, row);
    }
    // The lower bound is the largest certified value's, less the budget.
    let certified = (out.iter().zip(&upper))
        .filter(|(_, &u)| u == 0.0)
        .map(|(&v, _)| v)
        .fold(0.0f32, f32::max);
    assert!(lower > 0.0 && lower <= certified, "{lower} {certified}");
    assert!(
        lower as f64 >= (1.0 - REL_ERROR) * certified as f64,
        "{lower} {certified}"
    );
    // With the uncertain lanes recomputed, as the whole path does, the
    // values keep the promise.
    let mut as_f64: Vec<f64> = out.iter().map(|&v| v as f64).collect();
    let mut recomputed = 0;
    for_each_needing_exact(&upper, lower as f64, |i| {
        as_f64[i] = exact[i];
        recomputed += 1;
    });
    assert!(recomputed < ps.len() / 10, "{recomputed}");
    assert_within_promise(&as_f64, &exact, "lanes");
    let two = FastScene::new(&r, Model::Physical, None, &[gold, gold]);
    let none = two.evaluate_lanes(lanes.slice(0..ps.len()), &mut out, &mut upper);
    assert_eq!(none, None);
    let print = crate::model::print::Print::new(vec![crate::model::print::Ink {
        name: "y".into(),
        coverage: 0.5,
        layer: crate::model::print::InkLayer::Transparent(vec![0.3]),
    }])
    .unwrap();
    let printed = FastScene::new(&r, Model::Physical, None, &[gold]).with_overlay(Overlay::new(
        &[1.0],
        None,
        Some(&print),
    ));
    let none = printed.evaluate_lanes(lanes.slice(0..ps.len()), &mut out, &mut upper);
    assert_eq!(none, None);
}

/// Every lane above the threshold is reported, at its index: two in one
/// chunk of 64 (an exclusive or of the chunk's tests would see none), one
/// in the second chunk, an infinite bound; a bound at the threshold itself
/// or below it is negligible.
#[test]
fn every_lane_above_the_negligible_threshold_is_reported() {
    let mut upper = vec![0.0f32; 200];
    let threshold = negligible_below(1.0);
    upper[3] = 1.0;
    upper[5] = 2.0 * threshold;
    upper[70] = f32::INFINITY;
    upper[130] = threshold;
    upper[131] = 0.5 * threshold;
    let mut reported = Vec::new();
    for_each_needing_exact(&upper, 1.0, |i| reported.push(i));
    assert_eq!(reported, [3, 5, 70]);
    assert!((threshold as f64) <= NEGLIGIBLE && threshold.next_up() as f64 > NEGLIGIBLE);
}

/// One block of `ps` through `scene`, its bounds held against `exact` (a
/// pair's exact row): each uncertain row's bound is above its exact
/// values, and the lower bound returned is at or below the certified rows'
/// largest exact value and within the budget of it. Returns the bounds.
fn assert_block_bounds(
    scene: &FastScene,
    ps: &[Pair],
    exact: impl Fn(&Pair, &mut [f64]),
) -> Vec<f32> {
    let nl = scene.indices.len();
    let mut lanes = FastPairs::default();
    scene.extend_lanes(&mut lanes, ps);
    let (mut out, mut upper) = (vec![0.0; ps.len() * nl], vec![0.0f32; ps.len()]);
    let mut scratch = Scratch::default();
    let lower = scene.evaluate_block(
        ps,
        lanes.slice(0..ps.len()),
        &mut out,
        &mut upper,
        &mut scratch,
    );
    let mut largest_certified = 0.0f64;
    let mut row = vec![0.0; nl];
    for (i, p) in ps.iter().enumerate() {
        row.fill(0.0);
        exact(p, &mut row);
        if upper[i] == 0.0 {
            largest_certified = row.iter().copied().fold(largest_certified, f64::max);
        } else {
            for &e in &row {
                assert!(
                    e <= upper[i] as f64,
                    "pair {i}: {e} above its bound {}",
                    upper[i]
                );
            }
        }
    }
    assert!(largest_certified > 0.0);
    assert!(lower <= largest_certified, "{lower} vs {largest_certified}");
    assert!(
        lower >= (1.0 - REL_ERROR) * largest_certified,
        "{lower} vs {largest_certified}"
    );
    upper
}

/// The bounds of a block on bare and varnished metal, for each way the
/// fast scene evaluates one: a single fitted wavelength (one fused loop),
/// every wavelength fitted (the series side by side), one lossless
/// wavelength among fitted ones (a column per fitted wavelength and the
/// lossless one exactly), and a dispersive varnish (a lobe per wavelength).
#[test]
fn a_blocks_bounds_hold_against_the_exact_values_on_every_path() {
    use crate::model::{IndexSamples, SpectralTerms, Varnish, VarnishIndex};
    let ps: Vec<Pair> = pairs(400, 7).into_iter().take(BLOCK).collect();
    let r = Roughness::anisotropic(0.02, 0.1, 30.0).unwrap();
    let metals: [&[(f64, f64, f64)]; 3] = [
        &[(550.0, 0.47, 2.4)],
        &[(450.0, 1.38, 1.9), (550.0, 0.43, 2.45), (650.0, 0.17, 3.6)],
        &[(450.0, 1.38, 1.9), (550.0, 1.0, 0.0), (650.0, 0.17, 3.6)],
    ];
    let varnishes = [
        None,
        Some(VarnishIndex::Constant(1.5)),
        Some(VarnishIndex::Cauchy {
            a: 1.5,
            b_um2: 0.01,
        }),
    ];
    for metal in metals {
        let samples = IndexSamples::new(
            metal.iter().map(|m| m.0).collect(),
            metal.iter().map(|m| m.1).collect(),
            metal.iter().map(|m| m.2).collect(),
        )
        .unwrap();
        for index in varnishes {
            let varnish = index.map(|i| Varnish::new(i).unwrap());
            let terms = SpectralTerms::new(&samples, varnish.as_ref());
            let (n_v, indices) = terms.per_wavelength();
            for model in [Model::Physical, Model::Paper] {
                let fits = indices.iter().map(|&i| FresnelFit::new(i)).collect();
                let scene = FastScene::with_varnish(&r, model, n_v.clone(), &indices, fits);
                assert_block_bounds(&scene, &ps, |p, row| {
                    terms.accumulate(p, &r, model, 1.0, row);
                });
            }
        }
    }
}

/// A printed block's bounds, against the exact printed values: an uncertain
/// row's bound is above each of its exact values, the lower bound is at or
/// below the largest exact value of the certified rows and within the
/// budget of it, and where a full opaque white hides the metal every row is
/// certified (its value is the white's alone, whatever the lanes gave).
#[test]
fn a_printed_blocks_bounds_hold_against_the_exact_printed_values() {
    use crate::model::print::{Ink, InkLayer, Print};
    use crate::model::{IndexSamples, SpectralTerms};
    // Grazing and mirror pairs make uncertain lanes; no varnish, so the
    // lobe has its sharpest peaks.
    let ps: Vec<Pair> = pairs(0, 1).into_iter().take(BLOCK).collect();
    let samples = IndexSamples::new(vec![450.0, 650.0], vec![1.38, 0.17], vec![1.9, 3.6]).unwrap();
    let ink = |name: &str, coverage: f64, layer: InkLayer| Ink {
        name: name.into(),
        coverage,
        layer,
    };
    let r = Roughness::isotropic(1e-3).unwrap();
    let mut uncertain_seen = 0;
    for (inks, hidden) in [
        (
            vec![
                ink("y", 0.6, InkLayer::Transparent(vec![0.1, 0.8])),
                ink("w", 0.3, InkLayer::Opaque(vec![0.8, 0.9])),
            ],
            false,
        ),
        (vec![ink("w", 1.0, InkLayer::Opaque(vec![0.8, 0.9]))], true),
    ] {
        let print = Print::new(inks).unwrap();
        let terms = SpectralTerms::new(&samples, None).with_overlay(Overlay::new(
            &[1.0; 2],
            None,
            Some(&print),
        ));
        let (n_v, indices) = terms.per_wavelength();
        let fits = indices.iter().map(|&i| FresnelFit::new(i)).collect();
        let scene = FastScene::with_varnish(&r, Model::Physical, n_v, &indices, fits)
            .with_overlay(terms.overlay().cloned());
        let upper = assert_block_bounds(&scene, &ps, |p, row| {
            terms.accumulate(p, &r, Model::Physical, 1.0, row);
        });
        uncertain_seen += upper.iter().filter(|&&u| u != 0.0).count();
        if hidden {
            assert!(
                upper.iter().all(|&u| u == 0.0),
                "a hidden metal is certified"
            );
        }
    }
    assert!(
        uncertain_seen > 0,
        "the mixed print must have uncertain rows"
    );
}

/// Lanes appended in two runs are those of the pairs appended at once:
/// the second run lengthens the columns after the first, which it keeps;
/// cleared, they are empty.
#[test]
fn lanes_appended_twice_are_the_lanes_of_both_runs() {
    let ps = pairs(300, 11);
    let (a, b) = ps.split_at(100);
    let scene = FastScene::new(
        &Roughness::isotropic(0.2).unwrap(),
        Model::Physical,
        None,
        &[FresnelIndex::new(0.47, 2.4)],
    );
    let values = |lanes: &FastPairs| {
        let (mut out, mut upper) = (vec![0.0f32; ps.len()], vec![0.0f32; ps.len()]);
        scene.evaluate_lanes(lanes.slice(0..ps.len()), &mut out, &mut upper);
        (out, upper)
    };
    let mut once = FastPairs::default();
    scene.extend_lanes(&mut once, &ps);
    let mut twice = FastPairs::default();
    scene.extend_lanes(&mut twice, a);
    scene.extend_lanes(&mut twice, b);
    assert_eq!((twice.len(), twice.is_empty()), (ps.len(), false));
    assert_eq!(values(&twice), values(&once));
    twice.clear();
    assert_eq!((twice.len(), twice.is_empty()), (0, true));
}
