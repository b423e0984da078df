//! `POST /v1/fit` end to end: measurements synthesised with the service
//! itself from known parameters (what /v1/color and /v1/multiangle answer
//! for a scene), some with noise of known size added here, fitted back;
//! the parameters must return within their stated uncertainty, and the
//! fitted scene, posted again, must give what the fit predicted. CGATS
//! input in Glint's own layout and in an instrument's; and the refusals.

mod common;

use common::{app, App, Client};
use serde_json::{json, Value};

/// The six aspecular angles of a multi-angle instrument at 45°.
const ASPECULAR: [f64; 6] = [-15.0, 15.0, 25.0, 45.0, 75.0, 110.0];

/// Gold, m = 0.12, under a 1.5 varnish: the scene the measurements come from.
fn gold(m: f64) -> Value {
    json!({"material": {"metal": "au"}, "roughness": {"m": m}, "varnish": {"index": 1.5}})
}

/// The observation (θ, φ) of aspecular γ at incidence 45°.
fn observation(gamma: f64) -> (f64, f64) {
    let s = 45.0 - gamma;
    (s.abs(), if s >= 0.0 { 0.0 } else { 180.0 })
}

/// The /v1/color geometries of 45°/γ for each aspecular angle γ.
fn geometries(gammas: &[f64]) -> Value {
    gammas
        .iter()
        .map(|&g| {
            let (t, p) = observation(g);
            json!({"incidence_deg": 45, "observation_deg": t, "azimuth_deg": p})
        })
        .collect()
}

/// L*a*b* of `scene` at 45°/γ in a plane at azimuth 0 (via /v1/color).
async fn lab_of(app: &App, scene: &Value, gammas: &[f64]) -> Vec<[f64; 3]> {
    let mut body = scene.clone();
    body["geometry"] = geometries(gammas);
    let (status, answer) = app.post("/v1/color", &body).await;
    assert_eq!(status, 200, "{answer}");
    answer["results"]
        .as_array()
        .unwrap()
        .iter()
        .map(|r| {
            let l = &r["lab"];
            [
                l[0].as_f64().unwrap(),
                l[1].as_f64().unwrap(),
                l[2].as_f64().unwrap(),
            ]
        })
        .collect()
}

/// Deterministic normal deviates (a 64-bit LCG, Knuth's MMIX constants,
/// through Box–Muller): the same noise every run.
fn normals(count: usize, seed: u64) -> Vec<f64> {
    let mut state = seed;
    let mut uniform = || {
        state = state
            .wrapping_mul(6_364_136_223_846_793_005)
            .wrapping_add(1_442_695_040_888_963_407);
        ((state >> 11) as f64 + 0.5) / (1u64 << 53) as f64
    };
    (0..count)
        .map(|_| {
            let (u1, u2) = (uniform(), uniform());
            (-2.0 * u1.ln()).sqrt() * (2.0 * std::f64::consts::PI * u2).cos()
        })
        .collect()
}

fn measurements(gammas: &[f64], labs: &[[f64; 3]], azimuth: f64) -> Vec<Value> {
    gammas
        .iter()
        .zip(labs)
        .map(|(g, lab)| json!({"aspecular_deg": g, "azimuth_deg": azimuth, "lab": lab}))
        .collect()
}

async fn fit(app: &App, body: &Value) -> Value {
    let (status, answer) = app.post("/v1/fit", body).await;
    assert_eq!(status, 200, "{answer}");
    answer
}

/// `text` percent-encoded for a query (every byte but ASCII letters and
/// digits).
fn url_encoded(text: &str) -> String {
    text.bytes()
        .map(|b| {
            if b.is_ascii_alphanumeric() {
                (b as char).to_string()
            } else {
                format!("%{b:02X}")
            }
        })
        .collect()
}

fn parameter(answer: &Value, name: &str) -> (f64, f64) {
    let p = &answer["parameters"][name];
    (
        p["value"].as_f64().unwrap(),
        p["uncertainty"].as_f64().unwrap_or(f64::NAN),
    )
}

/// Exact measurements come back exactly: m to 1e-6, every ΔE₀₀ ≈ 0, and
/// the fitted scene reposted to /v1/multiangle gives the predicted values.
#[tokio::test]
async fn isotropic_roughness_comes_back_from_exact_measurements() {
    let app = app();
    let labs = lab_of(&app, &gold(0.12), &ASPECULAR).await;
    let answer = fit(
        &app,
        &json!({"scene": gold(0.3), "free": ["m"], "measurements": measurements(&ASPECULAR, &labs, 0.0)}),
    )
    .await;
    let (m, _) = parameter(&answer, "m");
    assert!((m - 0.12).abs() < 1e-6, "m = {m}");
    assert!(
        answer["de2000"]["max"].as_f64().unwrap() < 1e-5,
        "{}",
        answer["de2000"]
    );
    assert_eq!(answer["converged"], true, "{}", answer["termination"]);
    assert_eq!(answer["scene"]["roughness"]["m"].as_f64().unwrap(), m);
    // A null member is absent: a varnish fitted where the scene's is null
    // is written into the fitted scene.
    let mut bare = gold(0.12);
    bare["varnish"] = Value::Null;
    bare["light"] = Value::Null;
    let with_null = fit(
        &app,
        &json!({"scene": bare, "free": ["varnish_index"], "measurements": measurements(&ASPECULAR, &labs, 0.0)}),
    )
    .await;
    let (n_v, _) = parameter(&with_null, "varnish_index");
    assert!((n_v - 1.5).abs() < 1e-6, "{n_v}");
    assert_eq!(with_null["scene"]["varnish"]["index"].as_f64(), Some(n_v));
    assert!(with_null["scene"].get("light").is_none());
    // The fitted scene predicts what the fit says, at all eight angles.
    let predicted = answer["predicted"]["results"].as_array().unwrap();
    assert_eq!(predicted.len(), 8);
    let gammas: Vec<f64> = predicted
        .iter()
        .map(|r| r["aspecular_deg"].as_f64().unwrap())
        .collect();
    assert_eq!(gammas, [-15.0, 5.0, 10.0, 15.0, 25.0, 45.0, 75.0, 110.0]);
    let again = lab_of(&app, &answer["scene"], &gammas).await;
    for (r, lab) in predicted.iter().zip(&again) {
        for k in 0..3 {
            assert!(
                (r["lab"][k].as_f64().unwrap() - lab[k]).abs() < 1e-9,
                "{r} vs {lab:?}"
            );
        }
    }
    // The near-specular angles the instrument cannot measure are brighter
    // than 15° (the lobe peaks at the mirror direction).
    assert!(predicted[1]["lab"][0].as_f64().unwrap() > predicted[3]["lab"][0].as_f64().unwrap());
}

/// Noise of 0.3 in each of L*, a*, b* (a rough gold, whose L* at 110° is
/// well above the noise): m returns within 3 of its stated uncertainty
/// (one standard deviation), which is neither zero nor huge.
#[tokio::test]
async fn noisy_measurements_give_m_within_its_uncertainty() {
    let app = app();
    let labs = lab_of(&app, &gold(0.3), &ASPECULAR).await;
    assert!(labs[5][0] > 5.0, "{:?}", labs[5]);
    for seed in [1, 2, 3] {
        let noise = normals(18, seed);
        let noisy: Vec<[f64; 3]> = labs
            .iter()
            .enumerate()
            .map(|(i, l)| {
                [
                    l[0] + 0.3 * noise[3 * i],
                    l[1] + 0.3 * noise[3 * i + 1],
                    l[2] + 0.3 * noise[3 * i + 2],
                ]
            })
            .collect();
        let answer = fit(
            &app,
            &json!({"scene": gold(0.05), "free": ["m"], "measurements": measurements(&ASPECULAR, &noisy, 0.0)}),
        )
        .await;
        let (m, u) = parameter(&answer, "m");
        assert!(u > 1e-5 && u < 5e-3, "seed {seed}: u = {u}");
        assert!((m - 0.3).abs() < 3.0 * u, "seed {seed}: m = {m} ± {u}");
    }
}

/// Brushed metal measured with the instrument along and across the
/// strokes (plane azimuths 0° and 90°): m∥, m⊥ and σ return. Measurements
/// in a plane at α are /v1/color with the strokes at σ − α.
#[tokio::test]
async fn brushed_roughness_comes_back_from_two_plane_azimuths() {
    let app = app();
    let truth = |sigma: f64| json!({"material": {"metal": "al"}, "roughness": {"m_parallel": 0.06, "m_perpendicular": 0.2, "stroke_azimuth_deg": sigma}});
    let mut all = Vec::new();
    for alpha in [0.0, 90.0] {
        let labs = lab_of(&app, &truth(20.0 - alpha), &ASPECULAR).await;
        all.extend(measurements(&ASPECULAR, &labs, alpha));
    }
    let start = json!({"material": {"metal": "al"}, "roughness": {"m_parallel": 0.1, "m_perpendicular": 0.15, "stroke_azimuth_deg": 0}});
    let answer = fit(
        &app,
        &json!({"scene": start, "free": ["m_parallel", "m_perpendicular", "stroke_azimuth_deg"], "measurements": all}),
    )
    .await;
    let (mp, _) = parameter(&answer, "m_parallel");
    let (mq, _) = parameter(&answer, "m_perpendicular");
    let (s, _) = parameter(&answer, "stroke_azimuth_deg");
    assert!(
        (mp - 0.06).abs() < 1e-5 && (mq - 0.2).abs() < 1e-5,
        "{mp} {mq}"
    );
    assert!((s - 20.0).abs() < 1e-3, "σ = {s}");
    assert!(answer["de2000"]["max"].as_f64().unwrap() < 1e-4);
}

/// The metal among candidates: measured gold is told from silver, copper
/// and aluminium, each tried and reported.
#[tokio::test]
async fn the_metal_is_chosen_among_candidates() {
    let app = app();
    let labs = lab_of(&app, &gold(0.12), &ASPECULAR).await;
    let answer = fit(
        &app,
        &json!({
            "scene": gold(0.3), "free": ["metal", "m"], "metals": ["ag", "au", "cu", "al"],
            "measurements": measurements(&ASPECULAR, &labs, 0.0),
        }),
    )
    .await;
    assert_eq!(answer["parameters"]["metal"]["value"], "au");
    assert_eq!(answer["scene"]["material"]["metal"], "au");
    let tried = answer["metals_tried"].as_array().unwrap();
    assert_eq!(tried.len(), 4);
    let rms = |id: &str| {
        tried.iter().find(|t| t["metal"] == id).unwrap()["rms"]
            .as_f64()
            .unwrap()
    };
    assert!(
        rms("au") < 1e-4 && rms("ag") > 1.0 && rms("cu") > 1.0,
        "{tried:?}"
    );
}

/// Spectra: the varnish index and a layer's optical depth (four basis
/// coefficients) from six radiance-factor spectra, and n, κ scales of a
/// table from the same kind of data.
#[tokio::test]
async fn varnish_and_layer_come_back_from_spectra() {
    let app = app();
    // τ(λ) = 0.4 B₀ + 0.2 B₁ + 0.05 B₂ + 0 B₃ tabulated as the fit writes it.
    let basis = |k: usize, l: f64| {
        let c = [400.0, 500.0, 600.0, 700.0][k];
        if (k == 0 && l <= c) || (k == 3 && l >= c) {
            1.0
        } else if ((l - c) / 100.0).abs() >= 1.0 {
            0.0
        } else {
            (std::f64::consts::FRAC_PI_2 * (l - c) / 100.0)
                .cos()
                .powi(2)
        }
    };
    let grid: Vec<f64> = (0..=94).map(|i| 360.0 + 5.0 * i as f64).collect();
    let tau: Vec<f64> = grid
        .iter()
        .map(|&l| 0.4 * basis(0, l) + 0.2 * basis(1, l) + 0.05 * basis(2, l))
        .collect();
    let truth = json!({
        "material": {"metal": "ag"}, "roughness": {"m": 0.15},
        "varnish": {"index": 1.55, "layers": [{"optical_depth": {"wavelengths_nm": grid, "values": tau}}]},
    });
    let mut body = truth.clone();
    body["geometry"] = geometries(&ASPECULAR);
    body["include_spectrum"] = json!(true);
    body["wavelengths_nm"] = json!({"start": 400, "stop": 700, "step": 10});
    let (status, color) = app.post("/v1/color", &body).await;
    assert_eq!(status, 200, "{color}");
    let wavelengths = color["wavelengths_nm"].clone();
    let spectra: Vec<Value> = ASPECULAR
        .iter()
        .zip(color["results"].as_array().unwrap())
        .map(|(g, r)| json!({"aspecular_deg": g, "spectrum": {"wavelengths_nm": wavelengths, "values": r["radiance_factor"]}}))
        .collect();
    let start =
        json!({"material": {"metal": "ag"}, "roughness": {"m": 0.15}, "varnish": {"index": 1.45}});
    let answer = fit(
        &app,
        &json!({"scene": start, "free": ["varnish_index", "layer_optical_depth"], "measurements": spectra}),
    )
    .await;
    assert_eq!(answer["objective"], "spectral_rms");
    let (n_v, _) = parameter(&answer, "varnish_index");
    assert!((n_v - 1.55).abs() < 1e-5, "n_v = {n_v}");
    for (name, want) in [
        ("400nm", 0.4),
        ("500nm", 0.2),
        ("600nm", 0.05),
        ("700nm", 0.0),
    ] {
        let (c, _) = parameter(&answer, &format!("layer_optical_depth_{name}"));
        assert!((c - want).abs() < 1e-4, "{name}: {c} vs {want}");
    }
    // The fitted scene carries the layer as a table that /v1/color takes.
    let layers = &answer["scene"]["varnish"]["layers"];
    assert_eq!(layers.as_array().unwrap().len(), 1);
    assert!(answer["spectral_rms"]["max"].as_f64().unwrap() < 1e-6);
}

/// n and κ scales of a database table (one id, its n and κ free by a
/// factor each): the fitted scene is the scaled table.
#[tokio::test]
async fn nk_scales_come_back() {
    let app = app();
    let (_, metal) = app.get("/v1/metals/cu").await;
    let table = &metal;
    let scaled = |key: &str, s: f64| -> Vec<f64> {
        table[key]
            .as_array()
            .unwrap()
            .iter()
            .map(|v| v.as_f64().unwrap() * s)
            .collect()
    };
    let truth = json!({
        "material": {"nk": {"wavelengths_nm": table["wavelengths_nm"], "n": scaled("n", 1.1), "k": scaled("k", 0.95)}},
        "roughness": {"m": 0.1},
    });
    let labs = lab_of(&app, &truth, &ASPECULAR).await;
    let answer = fit(
        &app,
        &json!({"scene": {"material": {"metal": "cu"}, "roughness": {"m": 0.1}}, "free": ["nk_scale"],
                "measurements": measurements(&ASPECULAR, &labs, 0.0)}),
    )
    .await;
    let (sn, _) = parameter(&answer, "n_scale");
    let (sk, _) = parameter(&answer, "k_scale");
    assert!(
        (sn - 1.1).abs() < 1e-4 && (sk - 0.95).abs() < 1e-4,
        "{sn} {sk}"
    );
    assert!(answer["scene"]["material"]["nk"]["n"].is_array());
}

/// CGATS in both directions: /v1/multiangle's own CGATS answer posted back
/// as the body (`application/x-cgats`, the rest of the request in
/// `?request=`) gives back the m it was made with (to the file's six
/// decimals).
#[tokio::test]
async fn glints_own_cgats_fits_back() {
    let app = app();
    let (status, _, cgats) = app
        .post_text("/v1/multiangle?format=cgats", &gold(0.12), None)
        .await;
    assert_eq!(status, 200);
    let request = json!({"scene": gold(0.3), "free": ["m"]}).to_string();
    let query = url_encoded(&request);
    let r = app
        .request(
            "POST",
            &format!("/v1/fit?request={query}"),
            &[("content-type", "application/x-cgats")],
            cgats,
        )
        .await;
    assert_eq!(r.status, 200, "{}", r.text());
    let answer = r.json();
    let (m, _) = parameter(&answer, "m");
    assert!((m - 0.12).abs() < 1e-4, "m = {m}");
    assert_eq!(answer["residuals"].as_array().unwrap().len(), 6);
    assert_eq!(answer["illuminant"], "D50");
}

/// A file in a multi-angle instrument's layout (tests/data): CRLF lines, a
/// comment, D65 and the 10° observer in its keywords, the geometry as
/// `45as15` in the sample names. Without `?request=` the metal and m are
/// free among every database metal, under the file's own viewing.
#[tokio::test]
async fn an_instrument_export_fits_with_its_own_viewing() {
    let app = app();
    let text = std::fs::read_to_string(concat!(
        env!("CARGO_MANIFEST_DIR"),
        "/tests/data/multi-angle-export.cgats"
    ))
    .unwrap();
    let r = app
        .request(
            "POST",
            "/v1/fit",
            &[("content-type", "application/x-cgats")],
            text,
        )
        .await;
    assert_eq!(r.status, 200, "{}", r.text());
    let answer = r.json();
    assert_eq!(answer["illuminant"], "D65");
    assert_eq!(answer["observer"], "CIE1964_10");
    assert_eq!(answer["residuals"].as_array().unwrap().len(), 6);
    assert_eq!(answer["residuals"][0]["name"], "Gold ink 45as-15");
    assert!(answer["metals_tried"].as_array().unwrap().len() > 10);
    // The file holds gold at m = 0.35 under D65/10° (made with /v1/color and
    // rounded to two decimals): the fit finds it.
    assert!(
        answer["parameters"]["metal"]["value"]
            .as_str()
            .unwrap()
            .starts_with("au"),
        "{}",
        answer["parameters"]
    );
    assert!(
        answer["de2000"]["max"].as_f64().unwrap() < 0.05,
        "{}",
        answer["de2000"]
    );
}

/// Every refusal names its field and says what is allowed.
#[tokio::test]
async fn refusals_name_the_field() {
    let app = app();
    let labs = lab_of(&app, &gold(0.12), &ASPECULAR).await;
    let good = json!({"scene": gold(0.3), "free": ["m"], "measurements": measurements(&ASPECULAR, &labs, 0.0)});
    let with = |pointer: &str, value: Value| {
        let mut b = good.clone();
        // A member `good` lacks is added to its parent.
        let (parent, key) = pointer.rsplit_once('/').unwrap();
        match b.pointer_mut(pointer) {
            Some(slot) => *slot = value,
            None => b.pointer_mut(parent).unwrap()[key] = value,
        }
        b
    };
    let one_geometry = json!({"scene": gold(0.3), "free": ["m"], "measurements": [
        {"aspecular_deg": 15, "lab": labs[1]}, {"aspecular_deg": 15, "lab": labs[1]}]});
    let brushed = json!({"material": {"metal": "au"}, "roughness": {"m_parallel": 0.1, "m_perpendicular": 0.2}});
    let cases = [
        (
            with("/free", json!(["roughness"])),
            "free[0]",
            "allowed: \"m\"",
        ),
        (with("/free", json!([])), "free", "at least one"),
        (with("/free", json!(["m", "m"])), "free[1]", "twice"),
        (with("/scene", brushed), "free", "brushed"),
        (
            with("/free", json!(["stroke_azimuth_deg"])),
            "free",
            "brushed roughness",
        ),
        (
            with("/free", json!(["metal", "nk_scale"])),
            "free",
            "cannot both",
        ),
        (
            json!({"scene": {"material": {"metal": "au"}, "roughness": {"m": 0.3}}, "free": ["layer_optical_depth"],
                   "measurements": measurements(&ASPECULAR, &labs, 0.0)}),
            "free",
            "has none",
        ),
        (one_geometry, "measurements", "one geometry"),
        (
            with("/measurements", json!([])),
            "measurements",
            "no measurements",
        ),
        (
            with("/measurements/0/aspecular_deg", json!(150)),
            "measurements[0].aspecular_deg",
            "within 90°",
        ),
        (
            with("/measurements/2/lab", json!([50, 0])),
            "measurements[2].lab",
            "three numbers",
        ),
        (
            with("/measurements/3/weight", json!(0)),
            "measurements[3].weight",
            "> 0",
        ),
        (
            with("/measurements/1", json!({"aspecular_deg": 15})),
            "measurements[1]",
            "lab, xyz or spectrum",
        ),
        (
            with("/objective", json!("spectral_rms")),
            "objective",
            "spectrum in every",
        ),
        (
            with("/max_evaluations", json!(5)),
            "max_evaluations",
            "between 100",
        ),
        (with("/metals", json!(["au"])), "metals", "add \"metal\""),
        (
            with("/measurements", json!({"cgats": "not a CGATS file"})),
            "measurements.cgats",
            "cannot be read",
        ),
        (
            with("/measurements", json!("text")),
            "measurements",
            "must be",
        ),
        (
            with("/scene/roughness/m", json!(-1)),
            "scene.roughness.m",
            "m must be > 0",
        ),
        (
            with(
                "/scene/light",
                json!({"type": "extended", "incidence_range_deg": [20, 30]}),
            ),
            "measurements[0].incidence_deg",
            "within light.incidence_range_deg",
        ),
    ];
    for (body, field, words) in cases {
        let (status, answer) = app.post("/v1/fit", &body).await;
        assert_eq!(status, 422, "{field}: {answer}");
        assert_eq!(answer["error"]["field"], field, "{answer}");
        let message = answer["error"]["message"].as_str().unwrap();
        assert!(message.contains(words), "{field}: {message}");
    }
    // Eight free parameters from two Lab measurements (six values).
    let few = json!({"scene": {"material": {"metal": "au"}, "roughness": {"m": 0.1}, "varnish": {"index": 1.5}},
        "free": ["m", "varnish_index", "layer_optical_depth", "nk_scale"], "measurements": measurements(&ASPECULAR[..2], &labs[..2], 0.0)});
    let (status, answer) = app.post("/v1/fit", &few).await;
    assert_eq!(
        (status, answer["error"]["field"].as_str()),
        (422, Some("free")),
        "{answer}"
    );
    // A query parameter that is not JSON, with a CGATS body.
    let r = app
        .request(
            "POST",
            "/v1/fit?request=%7Bnot",
            &[("content-type", "application/x-cgats")],
            "CGATS.17\n",
        )
        .await;
    assert_eq!(r.status, 422);
    assert_eq!(r.json()["error"]["field"], "request");
}

/// CxF3 in both directions: /v1/multiangle's CxF3 document posted back as
/// the body (`application/xml`) gives back the m it was made with, by its
/// L*a*b* and by its spectra (the out-of-range ones near the mirror read
/// from Glint's CustomResources block); the viewing is the document's.
#[tokio::test]
async fn glints_own_cxf_fits_back() {
    let app = app();
    let mut scene = gold(0.12);
    scene["illuminant"] = json!("D65");
    scene["wavelengths_nm"] = json!({"start": 380, "stop": 780, "step": 10});
    let (status, _, cxf) = app
        .post_text("/v1/multiangle?format=cxf", &scene, None)
        .await;
    assert_eq!(status, 200, "{cxf}");
    for objective in ["de2000", "spectral_rms"] {
        let mut request = json!({"scene": gold(0.3), "free": ["m"], "objective": objective});
        if objective == "de2000" {
            request["wavelengths_nm"] = json!({"start": 380, "stop": 780, "step": 10});
        }
        let query = url_encoded(&request.to_string());
        let r = app
            .request(
                "POST",
                &format!("/v1/fit?request={query}"),
                &[("content-type", "application/xml")],
                cxf.clone(),
            )
            .await;
        assert_eq!(r.status, 200, "{objective}: {}", r.text());
        let answer = r.json();
        let (m, _) = parameter(&answer, "m");
        assert!((m - 0.12).abs() < 1e-6, "{objective}: m = {m}");
        assert_eq!(answer["illuminant"], "D65");
        assert_eq!(answer["objective"], objective);
        assert_eq!(answer["residuals"].as_array().unwrap().len(), 6);
    }
    // A document that is not CxF3 is refused on the field it came in.
    let (status, answer) = app
        .post(
            "/v1/fit",
            &json!({"scene": gold(0.3), "free": ["m"], "measurements": {"cxf": "<CxF><broken"}}),
        )
        .await;
    assert_eq!(status, 422);
    assert_eq!(answer["error"]["field"], "measurements.cxf");
}
