//! `glint bench`: measures the performance targets on the machine it runs on
//! (issue "Fast and accurate"), as a table or one JSON object. A sample is
//! one geometry at one wavelength. The 1-λ scenes are bare metal
//! n = 0.2, κ = 3.0, m∥ = 0.2, m⊥ = 0.3, physical model, with light and view
//! directions drawn uniformly over the hemisphere.

use std::sync::atomic::AtomicBool;
use std::time::{Duration, Instant};

use rayon::prelude::*;
use serde_json::{json, Value};

use crate::api::color::{color_response_cached, ColorCache, Format};
use crate::api::Limits;
use crate::engine::FitCache;
use crate::model::fast::{self, FastPairs, FastScene};
use crate::model::fresnel::FresnelIndex;
use crate::model::geometry::uniform_pairs;
use crate::model::{batch, IndexSamples, Model, Pair, Roughness, SpectralTerms, Surface};
use crate::parallel::Executor;
use crate::spectral::Database;

/// The bench's directions: uniform over the hemisphere, reproducible.
pub fn random_pairs(count: usize, seed: u64) -> Vec<Pair> {
    uniform_pairs(count, seed)
}

/// The bench scene.
fn surface() -> Surface {
    Surface {
        roughness: Roughness::anisotropic(0.2, 0.3, 0.0).unwrap(),
        varnish: None,
        model: Model::Physical,
    }
}

fn terms(wavelengths: usize) -> SpectralTerms {
    SpectralTerms::new(
        &IndexSamples::new(
            (0..wavelengths).map(|i| 380.0 + 5.0 * i as f64).collect(),
            vec![0.2; wavelengths],
            vec![3.0; wavelengths],
        )
        .unwrap(),
        None,
    )
}

/// Runs `round` repeatedly for at least `duration`; returns rounds per second.
fn rate(duration: Duration, mut round: impl FnMut()) -> f64 {
    round(); // warm up
    let started = Instant::now();
    let mut rounds = 0u64;
    while started.elapsed() < duration {
        round();
        rounds += 1;
    }
    rounds as f64 / started.elapsed().as_secs_f64()
}

/// BRDF samples per second over `threads` for `wavelengths` per geometry.
fn brdf_samples_per_s(pairs: &[Pair], wavelengths: usize, duration: Duration) -> f64 {
    let terms = terms(wavelengths);
    let s = surface();
    let chunk = 4096;
    // The engine's two paths: few wavelengths go through the batch path
    // (vectorised over geometries), many through the per-geometry one
    // (vectorised over wavelengths).
    let (n_v, indices) = terms.batch_parts().expect("bare metal");
    let rounds = rate(duration, || {
        pairs.par_chunks(chunk).for_each(|block| {
            if wavelengths == 1 {
                let mut out = vec![0.0; block.len()];
                batch::accumulate_one_wavelength(
                    block,
                    &s.roughness,
                    s.model,
                    n_v,
                    indices[0],
                    &mut out,
                );
                std::hint::black_box(&out);
            } else {
                let mut out = vec![0.0; wavelengths];
                for p in block {
                    terms.accumulate(p, &s.roughness, s.model, 1.0, &mut out);
                }
                std::hint::black_box(&out);
            }
        });
    });
    rounds * (pairs.len() * wavelengths) as f64
}

/// `precision: "fast"` samples per second at one wavelength over `threads`,
/// and the largest error against exact under the promise's rule
/// ([`fast::REL_ERROR`]: relative, or relative to the largest value for
/// values below [`fast::NEGLIGIBLE`] of it).
///
/// The rate is the lanes' from f32 stroke-frame pairs (h∥, h⊥, h_z, cos ψ,
/// cos θ) into f32 values, as an f32 renderer's BRDF is timed from f32
/// directions in its local frame: every per-sample step of the model (the
/// exponent, D, G, F's series, the certification and the scan for values
/// to recompute) is in it. The second
/// rate is from the f64 pairs the exact path starts from, rounding them
/// into those lanes (and the values back to f64) included.
fn fast_samples_per_s(pairs: &[Pair], duration: Duration) -> FastRates {
    let terms = terms(1);
    let s = surface();
    let (n_v, indices) = terms.batch_parts().expect("bare metal");
    let scene = FastScene::new(&s.roughness, s.model, n_v, &indices);
    let chunk = 4096;
    let mut lanes = FastPairs::default();
    scene.extend_lanes(&mut lanes, pairs);
    let mut values = vec![0.0f32; pairs.len()];
    let mut upper = vec![0.0f32; pairs.len()];
    let from_f32 = rate(duration, || {
        values
            .par_chunks_mut(chunk)
            .zip(upper.par_chunks_mut(chunk))
            .enumerate()
            .for_each(|(k, (out, upper))| {
                let lanes = lanes.slice(k * chunk..k * chunk + out.len());
                let lower = scene
                    .evaluate_lanes(lanes, out, upper)
                    .expect("one fitted wavelength, bare metal");
                // The certification consulted, as the engine does.
                let mut uncertain = 0usize;
                fast::for_each_needing_exact(upper, lower as f64, |_| uncertain += 1);
                std::hint::black_box(uncertain);
            });
    });
    let from_f64 = rate(duration, || {
        pairs.par_chunks(chunk).for_each(|block| {
            let mut out = vec![0.0; block.len()];
            scene.evaluate(
                Executor::Sequential,
                block,
                &mut out,
                &AtomicBool::new(false),
            );
            std::hint::black_box(&out);
        });
    });
    let mut fast = vec![0.0; pairs.len()];
    let recomputed = scene
        .evaluate(
            Executor::Sequential,
            pairs,
            &mut fast,
            &AtomicBool::new(false),
        )
        .expect("not cancelled");
    let mut exact = vec![0.0; pairs.len()];
    batch::accumulate_one_wavelength(pairs, &s.roughness, s.model, n_v, indices[0], &mut exact);
    FastRates {
        from_f32: from_f32 * pairs.len() as f64,
        from_f64: from_f64 * pairs.len() as f64,
        max_rel_error: promise_error(&fast, &exact),
        recomputed,
    }
}

/// What [`fast_samples_per_s`] measures.
struct FastRates {
    /// Samples per second from f32 stroke-frame pairs.
    from_f32: f64,
    /// Samples per second from f64 pairs.
    from_f64: f64,
    /// The largest error in units of the promise's scale.
    max_rel_error: f64,
    /// Geometries recomputed exactly.
    recomputed: usize,
}

/// `precision: "fast"` samples (geometry, wavelength) per second at 81
/// wavelengths per geometry over the pool, from the f64 pairs the exact path
/// starts from into row-major f64 spectra (the service's path: the lobe once
/// per geometry in f32 lanes, F's series per wavelength vectorised across
/// the block's geometries), with the largest error against exact by the
/// promise's rule; and the exact path's own at the same pairs.
fn fast_spectral_samples_per_s(pairs: &[Pair], duration: Duration) -> (f64, f64) {
    let wavelengths = 81;
    let terms = terms(wavelengths);
    let s = surface();
    let (n_v, indices) = terms.batch_parts().expect("bare metal");
    let scene = FastScene::new(&s.roughness, s.model, n_v, &indices);
    let chunk = 4096;
    let mut values = vec![0.0; pairs.len() * wavelengths];
    let rounds = rate(duration, || {
        pairs
            .par_chunks(chunk)
            .zip(values.par_chunks_mut(chunk * wavelengths))
            .for_each(|(block, out)| {
                scene.evaluate(Executor::Sequential, block, out, &AtomicBool::new(false));
            });
        std::hint::black_box(&values);
    });
    let mut exact = vec![0.0; values.len()];
    for (p, out) in pairs.iter().zip(exact.chunks_mut(wavelengths)) {
        terms.accumulate(p, &s.roughness, s.model, 1.0, out);
    }
    (
        rounds * (pairs.len() * wavelengths) as f64,
        promise_error(&values, &exact),
    )
}

/// The bench's render: a 330 ml can (66 mm × 115 mm) of brushed gold under
/// a varnish, 512 × 512 pixels at one sample each, one directional D50
/// light, the default grid (the page's scene, seen closer).
pub const RENDER_REQUEST: &str = r#"{"material": {"metal": "au"}, "roughness": {"m_parallel": 0.15, "m_perpendicular": 0.4, "stroke_azimuth_deg": 30}, "varnish": {"index": 1.5}, "object": {"type": "cylinder", "radius": 33, "height": 115, "axis": [0, 0, 1]}, "camera": {"projection": "perspective", "position": [0, -300, 40], "look_at": [0, 0, 0], "up": [0, 0, 1], "fov_deg": 30, "width": 512, "height": 512}, "lights": [{"type": "directional", "direction": [-1, -2, 1], "irradiance": 1.5, "illuminant": "D50"}]}"#;

/// What [`render_seconds`] measures.
struct RenderTimes {
    /// Seconds per render (parse, the picture's XYZ), exact and fast.
    exact: f64,
    fast: f64,
    /// The fast picture's largest relative error against the exact one
    /// over pixels above 1e-3 of the brightest value.
    max_rel_error: f64,
    /// Distinct geometries evaluated.
    evaluations: usize,
}

/// Seconds per [`RENDER_REQUEST`] render, exact and `fast` (one fit cache
/// across rounds, as a server keeps: the fits are made once).
fn render_seconds(db: &Database, duration: Duration) -> RenderTimes {
    let limits = Limits::default();
    let fits = FitCache::new();
    let cancel = AtomicBool::new(false);
    let fast_body = RENDER_REQUEST.replace("\"varnish\"", "\"precision\": \"fast\", \"varnish\"");
    let picture = |body: &str| {
        let request = crate::api::render::parse_render(
            body.as_bytes(),
            db,
            &limits,
            crate::api::render::Answer::Xyz,
            &cancel,
        )
        .expect("the bench render is valid");
        request.job().run(&fits, &cancel).expect("not cancelled")
    };
    let (exact, fast) = (picture(RENDER_REQUEST), picture(&fast_body));
    assert_eq!(fast.plan.precision, crate::engine::Precision::Fast);
    let brightest = exact.xyz.iter().copied().fold(0.0, f64::max);
    let max_rel_error = exact
        .xyz
        .iter()
        .zip(&fast.xyz)
        .filter(|(e, _)| **e >= 1e-3 * brightest)
        .map(|(e, f)| (f - e).abs() / e)
        .fold(0.0, f64::max);
    let per_s = |body: &str| {
        rate(duration, || {
            std::hint::black_box(picture(body));
        })
    };
    RenderTimes {
        exact: 1.0 / per_s(RENDER_REQUEST),
        fast: 1.0 / per_s(&fast_body),
        max_rel_error,
        evaluations: exact.plan.evaluations,
    }
}

/// µs to prepare the fast path per wavelength (fitting F), over a spread of
/// metal indices.
fn fast_setup_us(duration: Duration) -> f64 {
    let s = surface();
    let indices: Vec<FresnelIndex> = (0..64)
        .map(|i| FresnelIndex::new(0.1 + 0.05 * i as f64, 1.0 + 0.1 * i as f64))
        .collect();
    let rounds = rate(duration, || {
        std::hint::black_box(FastScene::new(&s.roughness, s.model, None, &indices));
    });
    1e6 / (rounds * indices.len() as f64)
}

/// The largest error of `fast` against `exact` in units of the promise's
/// scale: |f − e|/e, or |f − e|/M for e below NEGLIGIBLE · M.
pub fn promise_error(fast: &[f64], exact: &[f64]) -> f64 {
    let largest = exact.iter().copied().fold(0.0, f64::max);
    fast.iter()
        .zip(exact)
        .map(|(&f, &e)| {
            let scale = if e >= fast::NEGLIGIBLE * largest {
                e
            } else {
                largest
            };
            if scale > 0.0 {
                (f - e).abs() / scale
            } else {
                (f - e).abs()
            }
        })
        .fold(0.0, f64::max)
}

/// The one-geometry `/v1/color` request of `color_default` (also the body
/// of the HTTP load scripts' wrk request, `benches/serve.sh`).
pub const COLOR_REQUEST: &str = r#"{"material": {"metal": "al"}, "roughness": {"m_parallel": 0.1, "m_perpendicular": 0.2}, "varnish": {"index": 1.5}, "geometry": [{"incidence_deg": 45, "observation_deg": 40}]}"#;

/// One-geometry `/v1/color` requests per second (parse, validate, evaluate,
/// colour, JSON; no HTTP), at the default grid, across the pool, with one
/// colour cache and one fit cache as a server's state has.
fn colors_per_s(db: &Database, duration: Duration) -> f64 {
    let body = COLOR_REQUEST.as_bytes();
    let per_round = 256;
    let limits = Limits::default();
    let (cache, fits) = (ColorCache::new(), FitCache::new());
    let rounds = rate(duration, || {
        (0..per_round).into_par_iter().for_each(|_| {
            let cancel = AtomicBool::new(false);
            let out =
                color_response_cached(&cache, &fits, body, db, &limits, Format::Json, &cancel);
            std::hint::black_box(out.expect("the bench request is valid"));
        });
    });
    rounds * per_round as f64
}

/// The measurements, by the names of their results (`glint bench --only`).
pub const MEASUREMENTS: [&str; 6] = [
    "brdf_exact_1lambda",
    "brdf_fast_1lambda",
    "brdf_exact_81lambda",
    "brdf_fast_81lambda",
    "color_default",
    "render_512",
];

/// Measures the named [`MEASUREMENTS`] (every one when `only` is empty);
/// `seconds` per measurement. Runs on a worker of the pool, so that a
/// round's parallel loop does not first have to wake the pool from outside
/// (which costs tens of µs a round with one thread).
pub fn run(seconds: f64, only: &[String]) -> Value {
    rayon::scope(|_| measure(seconds, only))
}

fn measure(seconds: f64, only: &[String]) -> Value {
    let duration = Duration::from_secs_f64(seconds);
    let wanted = |name: &str| only.is_empty() || only.iter().any(|o| o == name);
    let pairs = random_pairs(1 << 16, 0x9E37_79B9_7F4A_7C15);
    let mut results = serde_json::Map::new();
    if wanted("brdf_exact_1lambda") {
        let one = brdf_samples_per_s(&pairs, 1, duration);
        results.insert("brdf_exact_1lambda".into(), json!({"samples_per_s": one}));
    }
    if wanted("brdf_fast_1lambda") {
        let fast_rates = fast_samples_per_s(&pairs, duration);
        let setup = fast_setup_us(duration / 4);
        results.insert(
            "brdf_fast_1lambda".into(),
            json!({
                "samples_per_s": fast_rates.from_f32,
                "samples_per_s_from_f64_pairs": fast_rates.from_f64,
                "max_rel_error": fast_rates.max_rel_error,
                "error_bound": fast::REL_ERROR,
                "recomputed_exactly": fast_rates.recomputed as f64 / pairs.len() as f64,
                "setup_us_per_wavelength": setup,
            }),
        );
    }
    if wanted("brdf_exact_81lambda") {
        let spectral = brdf_samples_per_s(&pairs[..1 << 13], 81, duration);
        results.insert(
            "brdf_exact_81lambda".into(),
            json!({"samples_per_s": spectral, "ns_per_81_wavelength_spectrum": 81e9 / spectral}),
        );
    }
    if wanted("brdf_fast_81lambda") {
        let (fast_spectral, fast_spectral_error) =
            fast_spectral_samples_per_s(&pairs[..1 << 13], duration);
        results.insert(
            "brdf_fast_81lambda".into(),
            json!({
                "samples_per_s": fast_spectral,
                "ns_per_81_wavelength_spectrum": 81e9 / fast_spectral,
                "max_rel_error": fast_spectral_error,
                "error_bound": fast::REL_ERROR,
            }),
        );
    }
    let db = (wanted("color_default") || wanted("render_512")).then(Database::embedded);
    if let (true, Some(db)) = (wanted("color_default"), &db) {
        let colors = colors_per_s(db, duration);
        results.insert("color_default".into(), json!({"colors_per_s": colors}));
    }
    if let (true, Some(db)) = (wanted("render_512"), &db) {
        let render = render_seconds(db, duration);
        results.insert(
            "render_512".into(),
            json!({
                "exact_s": render.exact,
                "fast_s": render.fast,
                "fast_max_rel_error": render.max_rel_error,
                "evaluations": render.evaluations,
            }),
        );
    }
    let threads = rayon::current_num_threads();
    json!({
        "threads": threads,
        "figures": figures_note(threads),
        "results": results,
    })
}

/// What the figures count: every rate is the whole pool's, all threads
/// together; per core only with one thread.
fn figures_note(threads: usize) -> String {
    if threads == 1 {
        "per core: one thread".to_string()
    } else {
        format!(
            "for all {threads} threads together, not per core (--threads 1 gives per-core figures)"
        )
    }
}

/// The human-readable table of `run`'s result: a row per measurement made.
pub fn table(result: &Value) -> String {
    let r = &result["results"];
    let m = |v: &Value| v.as_f64().map_or("—".to_string(), |x| format!("{:.3e}", x));
    let f = |v: &Value| v.as_f64().unwrap_or(f64::NAN);
    let mut out = format!(
        "glint bench ({} threads; figures {})\n| measurement | value |\n|---|---|\n",
        result["threads"],
        result["figures"].as_str().unwrap_or("for all threads"),
    );
    for name in MEASUREMENTS {
        let v = &r[name];
        if v.is_null() {
            continue;
        }
        let value = match name {
            "brdf_exact_1lambda" => format!("{} samples/s", m(&v["samples_per_s"])),
            "brdf_exact_81lambda" => format!(
                "{} samples/s ({:.0} ns per 81-λ spectrum)",
                m(&v["samples_per_s"]),
                f(&v["ns_per_81_wavelength_spectrum"])
            ),
            "brdf_fast_1lambda" => format!(
                "{} samples/s from f32 pairs, {} from f64 pairs; max error {} (bound {:e}), {:.2} % recomputed exactly",
                m(&v["samples_per_s"]),
                m(&v["samples_per_s_from_f64_pairs"]),
                m(&v["max_rel_error"]),
                fast::REL_ERROR,
                100.0 * f(&v["recomputed_exactly"])
            ),
            "brdf_fast_81lambda" => format!(
                "{} samples/s ({:.0} ns per 81-λ spectrum); max error {}",
                m(&v["samples_per_s"]),
                f(&v["ns_per_81_wavelength_spectrum"]),
                m(&v["max_rel_error"])
            ),
            "color_default" => format!("{} colours/s", m(&v["colors_per_s"])),
            "render_512" => format!(
                "exact {:.3} s, fast {:.3} s (max error {} above 1e-3 of the brightest; {} geometries)",
                f(&v["exact_s"]),
                f(&v["fast_s"]),
                m(&v["fast_max_rel_error"]),
                v["evaluations"]
            ),
            _ => v.to_string(),
        };
        out.push_str(&format!("| {name} | {value} |\n"));
    }
    out
}

#[cfg(test)]
mod tests {
    use super::*;

    /// `--only` measures what it names and nothing else, and the table has
    /// a row for each measurement made.
    #[test]
    fn only_the_named_measurements_are_made() {
        let result = run(0.01, &["brdf_exact_1lambda".to_string()]);
        let results = result["results"].as_object().unwrap();
        assert_eq!(results.keys().collect::<Vec<_>>(), ["brdf_exact_1lambda"]);
        assert!(
            results["brdf_exact_1lambda"]["samples_per_s"]
                .as_f64()
                .unwrap()
                > 0.0
        );
        let table = table(&result);
        assert!(table.contains("| brdf_exact_1lambda | "), "{table}");
        assert_eq!(table.matches("lambda |").count(), 1, "{table}");
    }

    #[test]
    fn random_directions_are_unit_and_above_the_surface() {
        for p in random_pairs(1000, 7) {
            assert!(p.cos_light >= 0.0 && p.cos_light <= 1.0 && p.cos_view >= 0.0);
            let h2 = p.h.iter().map(|x| x * x).sum::<f64>();
            assert!(h2 <= 4.0 + 1e-12);
        }
    }

    #[test]
    fn the_load_scripts_post_the_bench_request() {
        let script = include_str!("../benches/serve.sh");
        let body = format!("wrk.body = '{COLOR_REQUEST}'");
        assert!(
            script.contains(&body),
            "benches/serve.sh posts another body"
        );
    }
}
