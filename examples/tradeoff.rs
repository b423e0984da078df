//! Run time against error for every knob of the light integrals: the
//! quadrature tolerance of the extended source (`shift` and `exact`) and of
//! the point source, and `shift` against `exact` itself. Each setting is timed
//! on the paper's cases (m = 0.03, n_v = 1.5, 2.29 + 3.37i; ψ_c = 17°, 44°, 63°
//! with the paper's incidence ranges; a point source at d = 500 over discs of
//! radius 20, 5, 2) over an in-plane scan of the lobe, and compared with a
//! converged reference (tolerance 1e-11). The colour-grid knob (wavelength
//! step, E308 weights) is swept by `examples/color_grid_sweep.rs`.
//!
//! `precision: "fast"` against `"exact"`, and the degree of its Chebyshev
//! series for F (the "Fresnel tabulation resolution"), are timed on the
//! `glint bench` scene (bare 0.2 + 3i, m∥ = 0.2, m⊥ = 0.3, 65 536 random
//! directions, one wavelength, one thread) and their error measured as the
//! fast promise measures it: relative, or relative to the largest value for
//! values below 1e-6 of it. A forced low degree fails its bound, so the
//! certification sends its lanes to the exact path: slower, never wrong.
//! The same again at 81 wavelengths per geometry, timed per spectrum.
//!
//! Run: `cargo run --release --example tradeoff` — prints a Markdown table and
//! writes `docs/tradeoff.svg` (time against error, Pareto front marked).

use std::time::Instant;

use glint::bench::{promise_error, random_pairs};
use glint::model::fast::FastScene;
use glint::model::fresnel::FresnelIndex;
use glint::model::light::evaluate;
use glint::model::{
    batch, ExtendedMethod, ExtendedSource, Geometry, IndexSamples, Light, Model, Pair, PointSource,
    QuadratureLimits, Roughness, SpectralTerms, Surface, Varnish, VarnishIndex, Weighting,
};
use glint::parallel::Executor;

/// The light of a family at incidence ψ_c.
type LightOf = Box<dyn Fn(f64) -> Light>;

struct Setting {
    family: &'static str,
    label: String,
    seconds_per_geometry: f64,
    /// Largest |value − reference| relative to the reference, over values
    /// above 1e-6 of the scan's largest; below that, relative to 1e-6 of it.
    max_rel_error: f64,
}

fn surface() -> Surface {
    Surface {
        roughness: Roughness::isotropic(0.03).unwrap(),
        varnish: Some(Varnish::new(VarnishIndex::Constant(1.5)).unwrap()),
        model: Model::Physical,
    }
}

fn scans() -> Vec<Vec<Geometry>> {
    [17.0, 44.0, 63.0]
        .iter()
        .map(|&psi: &f64| {
            (0..81)
                .map(|i| {
                    Geometry::new(psi, (psi - 10.0 + 0.25 * i as f64).clamp(0.0, 89.9), 0.0)
                        .unwrap()
                })
                .collect()
        })
        .collect()
}

fn extended(psi: f64, method: ExtendedMethod) -> Light {
    let range = match psi as i32 {
        17 => [14.2, 19.8],
        44 => [43.4, 44.7],
        _ => [62.8, 63.2],
    };
    Light::Extended(ExtendedSource::new(range, [0.0, 0.0], Weighting::Uniform, method).unwrap())
}

fn point(psi: f64) -> Light {
    let sample_radius = match psi as i32 {
        17 => 20.0,
        44 => 5.0,
        _ => 2.0,
    };
    Light::Point(PointSource::new(500.0, sample_radius).unwrap())
}

/// Values of `light_of(ψ_c)` over the scans at `tol`, and seconds per geometry.
fn run(light_of: &dyn Fn(f64) -> Light, tol: f64) -> (Vec<f64>, f64) {
    let s = surface();
    let terms = SpectralTerms::new(
        &IndexSamples::new(vec![650.0], vec![2.29], vec![3.37]).unwrap(),
        s.varnish.as_ref(),
    );
    let limits = QuadratureLimits::default();
    let mut values = Vec::new();
    let mut count = 0;
    let started = Instant::now();
    let mut reps = 0;
    while reps == 0 || started.elapsed().as_secs_f64() < 0.3 {
        values.clear();
        for scan in scans() {
            let light = light_of(scan[0].incidence_deg());
            for g in &scan {
                let mut out = [0.0];
                evaluate(&light, g, &s, &terms, tol, &limits, &mut out);
                values.push(out[0]);
                count += 1;
            }
        }
        reps += 1;
    }
    (values, started.elapsed().as_secs_f64() / count as f64)
}

fn error(values: &[f64], reference: &[f64]) -> f64 {
    let floor = 1e-6 * reference.iter().cloned().fold(0.0, f64::max);
    values
        .iter()
        .zip(reference)
        .map(|(v, r)| (v - r).abs() / r.max(floor))
        .fold(0.0, f64::max)
}

fn main() {
    let tolerances = [1e-1, 1e-2, 1e-3, 1e-4, 1e-5, 1e-6, 1e-8];
    let mut settings = Vec::new();
    let families: [(&str, LightOf); 3] = [
        (
            "extended, shift",
            Box::new(|p| extended(p, ExtendedMethod::Shift)),
        ),
        (
            "extended, exact",
            Box::new(|p| extended(p, ExtendedMethod::Exact)),
        ),
        ("point source", Box::new(point)),
    ];
    for (family, light_of) in &families {
        let (reference, _) = run(light_of.as_ref(), 1e-11);
        for &tol in &tolerances {
            let (values, t) = run(light_of.as_ref(), tol);
            settings.push(Setting {
                family,
                label: format!("tolerance {tol:e}"),
                seconds_per_geometry: t,
                max_rel_error: error(&values, &reference),
            });
        }
    }
    // shift against exact: the paper's approximation measured against the
    // full integral (a model error, not a numerical one).
    let (exact, _) = run(&|p| extended(p, ExtendedMethod::Exact), 1e-11);
    let (shift, t) = run(&|p| extended(p, ExtendedMethod::Shift), 1e-4);
    settings.push(Setting {
        family: "shift vs exact",
        label: "shift at 1e-4 against exact".into(),
        seconds_per_geometry: t,
        max_rel_error: error(&shift, &exact),
    });

    settings.extend(precision_settings());
    settings.extend(spectral_precision_settings());

    println!("| knob | setting | time per geometry | max rel. error vs converged | on the Pareto front |");
    println!("|---|---|---|---|---|");
    let front = pareto(&settings);
    for (i, s) in settings.iter().enumerate() {
        let t = s.seconds_per_geometry;
        println!(
            "| {} | {} | {} | {:.1e} | {} |",
            s.family,
            s.label,
            if t < 1e-6 {
                format!("{:.2} ns", t * 1e9)
            } else {
                format!("{:.2} µs", t * 1e6)
            },
            s.max_rel_error,
            if front[i] { "yes" } else { "" }
        );
    }
    let svg = plot(&settings, &front);
    let path = std::path::Path::new(env!("CARGO_MANIFEST_DIR")).join("docs/tradeoff.svg");
    std::fs::create_dir_all(path.parent().unwrap()).unwrap();
    std::fs::write(&path, svg).unwrap();
    eprintln!("wrote {}", path.display());
}

/// Seconds per call of `f`, over at least 0.3 s.
fn seconds(mut f: impl FnMut()) -> f64 {
    f();
    let started = Instant::now();
    let mut reps = 0;
    while started.elapsed().as_secs_f64() < 0.3 {
        f();
        reps += 1;
    }
    started.elapsed().as_secs_f64() / reps as f64
}

/// Fast at its automatic degree (`scene_of(None)`) and at each forced
/// degree of F's series, timed on `pairs` and measured against `exact` by
/// the promise's rule; time per geometry.
fn fast_settings(
    family: &'static str,
    pairs: &[Pair],
    exact: &[f64],
    scene_of: impl Fn(Option<usize>) -> FastScene,
) -> Vec<Setting> {
    let degrees = std::iter::once(None).chain(glint::model::fresnel_fit::DEGREES.map(Some));
    degrees
        .map(|degree| {
            let scene = scene_of(degree);
            let mut fast = vec![0.0; exact.len()];
            let t = seconds(|| {
                scene.evaluate(
                    Executor::Sequential,
                    pairs,
                    &mut fast,
                    &std::sync::atomic::AtomicBool::new(false),
                );
            });
            let label = match degree {
                None => "fast, automatic degree".to_string(),
                Some(d) => format!("fast, degree {d}"),
            };
            Setting {
                family,
                label: format!("{label} (series degree {})", scene.max_degree()),
                seconds_per_geometry: t / pairs.len() as f64,
                max_rel_error: promise_error(&fast, exact),
            }
        })
        .collect()
}

/// Exact against fast, and fast at each forced series degree.
fn precision_settings() -> Vec<Setting> {
    let pairs: Vec<Pair> = random_pairs(1 << 16, 0x9E37_79B9_7F4A_7C15);
    let roughness = Roughness::anisotropic(0.2, 0.3, 0.0).unwrap();
    let index = FresnelIndex::new(0.2, 3.0);
    let per_geometry = 1.0 / pairs.len() as f64;
    let mut exact = vec![0.0; pairs.len()];
    let t_exact = seconds(|| {
        exact.iter_mut().for_each(|v| *v = 0.0);
        batch::accumulate_one_wavelength(
            &pairs,
            &roughness,
            Model::Physical,
            None,
            index,
            &mut exact,
        );
    });
    let mut out = vec![Setting {
        family: "precision (1 λ)",
        label: "exact (f64)".into(),
        seconds_per_geometry: t_exact * per_geometry,
        max_rel_error: 0.0,
    }];
    out.extend(fast_settings(
        "precision (1 λ)",
        &pairs,
        &exact,
        |degree| match degree {
            None => FastScene::new(&roughness, Model::Physical, None, &[index]),
            Some(d) => {
                FastScene::with_fresnel_degree(&roughness, Model::Physical, None, &[index], d)
            }
        },
    ));
    out
}

/// The same at 81 wavelengths per geometry (380–780 nm every 5 nm, the index
/// drifting from 0.2 + 3i to 0.28 + 3.4i across them), 8192 of the
/// directions: the time of a whole spectrum. Exact is the per-geometry path
/// (vectorised over wavelengths); fast computes the lobe once per geometry in
/// f32 and every wavelength's series side by side.
fn spectral_precision_settings() -> Vec<Setting> {
    let pairs: Vec<Pair> = random_pairs(1 << 13, 0x9E37_79B9_7F4A_7C15);
    let roughness = Roughness::anisotropic(0.2, 0.3, 0.0).unwrap();
    let nl = 81;
    let index = IndexSamples::new(
        (0..nl).map(|j| 380.0 + 5.0 * j as f64).collect(),
        (0..nl).map(|j| 0.2 + 0.001 * j as f64).collect(),
        (0..nl).map(|j| 3.0 + 0.005 * j as f64).collect(),
    )
    .unwrap();
    let terms = SpectralTerms::new(&index, None);
    let (n_v, indices) = terms.batch_parts().expect("bare metal");
    let per_geometry = 1.0 / pairs.len() as f64;
    let mut exact = vec![0.0; pairs.len() * nl];
    let t_exact = seconds(|| {
        exact.iter_mut().for_each(|v| *v = 0.0);
        for (p, row) in pairs.iter().zip(exact.chunks_mut(nl)) {
            terms.accumulate(p, &roughness, Model::Physical, 1.0, row);
        }
    });
    let family = "precision (81 λ, per spectrum)";
    let mut out = vec![Setting {
        family,
        label: "exact (f64)".into(),
        seconds_per_geometry: t_exact * per_geometry,
        max_rel_error: 0.0,
    }];
    out.extend(fast_settings(
        family,
        &pairs,
        &exact,
        |degree| match degree {
            None => FastScene::new(&roughness, Model::Physical, n_v, &indices),
            Some(d) => {
                FastScene::with_fresnel_degree(&roughness, Model::Physical, n_v, &indices, d)
            }
        },
    ));
    out
}

/// Per family, the settings no other setting of the family beats in both
/// time and error.
fn pareto(settings: &[Setting]) -> Vec<bool> {
    settings
        .iter()
        .map(|s| {
            !settings.iter().any(|o| {
                o.family == s.family
                    && o.seconds_per_geometry <= s.seconds_per_geometry
                    && o.max_rel_error <= s.max_rel_error
                    && (o.seconds_per_geometry < s.seconds_per_geometry
                        || o.max_rel_error < s.max_rel_error)
            })
        })
        .collect()
}

/// A log–log scatter plot: time per geometry against error, one colour per
/// family, Pareto-front points ringed and joined.
fn plot(settings: &[Setting], front: &[bool]) -> String {
    let (w, h, left, right, top, bottom) = (760.0, 480.0, 80.0, 220.0, 40.0, 60.0);
    let floor = 1e-17;
    let err = |s: &Setting| s.max_rel_error.max(floor).log10();
    let time = |s: &Setting| (s.seconds_per_geometry * 1e6).log10();
    let (e0, e1) = (-17.0, 0.0);
    let t0 = settings
        .iter()
        .map(time)
        .fold(f64::INFINITY, f64::min)
        .floor();
    let t1 = settings
        .iter()
        .map(time)
        .fold(f64::NEG_INFINITY, f64::max)
        .ceil()
        .max(t0 + 1.0);
    let x = |v: f64| left + (v - e0) / (e1 - e0) * (w - left - right);
    let y = |v: f64| h - bottom - (v - t0) / (t1 - t0) * (h - top - bottom);
    let colours = [
        "#1f77b4", "#d62728", "#2ca02c", "#9467bd", "#ff7f0e", "#8c564b",
    ];
    let families: Vec<&str> = settings.iter().fold(Vec::new(), |mut acc, s| {
        if !acc.contains(&s.family) {
            acc.push(s.family);
        }
        acc
    });
    let mut out = format!(
        "<svg xmlns=\"http://www.w3.org/2000/svg\" width=\"{w}\" height=\"{h}\" font-family=\"sans-serif\" font-size=\"12\">\n<rect width=\"100%\" height=\"100%\" fill=\"white\"/>\n<text x=\"{}\" y=\"22\" font-size=\"15\" text-anchor=\"middle\">Run time against error: light integrals (paper's cases), fast against exact</text>\n",
        (left + w - right) / 2.0
    );
    out += &format!(
        "<rect x=\"{left}\" y=\"{top}\" width=\"{}\" height=\"{}\" fill=\"none\" stroke=\"black\"/>\n",
        w - left - right,
        h - top - bottom
    );
    for e in (e0 as i32..=e1 as i32).step_by(2) {
        out += &format!(
            "<line x1=\"{0}\" y1=\"{1}\" x2=\"{0}\" y2=\"{2}\" stroke=\"#ddd\"/><text x=\"{0}\" y=\"{3}\" text-anchor=\"middle\">1e{e}</text>\n",
            x(e as f64),
            top,
            h - bottom,
            h - bottom + 16.0
        );
    }
    for t in t0 as i32..=t1 as i32 {
        out += &format!(
            "<line x1=\"{left}\" y1=\"{0}\" x2=\"{1}\" y2=\"{0}\" stroke=\"#ddd\"/><text x=\"{2}\" y=\"{3}\" text-anchor=\"end\">{4} µs</text>\n",
            y(t as f64),
            w - right,
            left - 6.0,
            y(t as f64) + 4.0,
            10f64.powi(t)
        );
    }
    out += &format!(
        "<text x=\"{}\" y=\"{}\" text-anchor=\"middle\">max relative error against the converged value (floor 1e-17)</text>\n",
        (left + w - right) / 2.0,
        h - 18.0
    );
    out += &format!(
        "<text x=\"18\" y=\"{0}\" text-anchor=\"middle\" transform=\"rotate(-90 18 {0})\">time per geometry</text>\n",
        (top + h - bottom) / 2.0
    );
    for (k, fam) in families.iter().enumerate() {
        let colour = colours[k % colours.len()];
        let mut line: Vec<(f64, f64)> = settings
            .iter()
            .zip(front)
            .filter(|(s, f)| s.family == *fam && **f)
            .map(|(s, _)| (x(err(s)), y(time(s))))
            .collect();
        line.sort_by(|a, b| a.0.total_cmp(&b.0));
        if line.len() > 1 {
            let pts: Vec<String> = line.iter().map(|(a, b)| format!("{a:.1},{b:.1}")).collect();
            out += &format!("<polyline points=\"{}\" fill=\"none\" stroke=\"{colour}\" stroke-dasharray=\"4 3\"/>\n", pts.join(" "));
        }
        for (s, f) in settings.iter().zip(front).filter(|(s, _)| s.family == *fam) {
            let (cx, cy) = (x(err(s)), y(time(s)));
            out += &format!("<circle cx=\"{cx:.1}\" cy=\"{cy:.1}\" r=\"4\" fill=\"{colour}\"><title>{}: {}</title></circle>\n", s.family, s.label);
            if *f {
                out += &format!("<circle cx=\"{cx:.1}\" cy=\"{cy:.1}\" r=\"7\" fill=\"none\" stroke=\"{colour}\"/>\n");
            }
        }
        let ly = top + 20.0 + 22.0 * k as f64;
        out += &format!(
            "<circle cx=\"{0}\" cy=\"{ly}\" r=\"4\" fill=\"{colour}\"/><text x=\"{1}\" y=\"{2}\">{fam}</text>\n",
            w - right + 18.0,
            w - right + 28.0,
            ly + 4.0
        );
    }
    out += &format!(
        "<circle cx=\"{0}\" cy=\"{1}\" r=\"7\" fill=\"none\" stroke=\"black\"/><text x=\"{2}\" y=\"{3}\">ringed: Pareto front</text>\n",
        w - right + 18.0,
        top + 20.0 + 22.0 * families.len() as f64,
        w - right + 28.0,
        top + 24.0 + 22.0 * families.len() as f64
    );
    out += "</svg>\n";
    out
}
