//! POST /v1/render against what the picture must be: the scale (a white
//! Lambertian surface facing a light of irradiance 1 is the illuminant's
//! white, Y = 100), every pixel equal to /v1/color at the pixel's own
//! geometry times irradiance · cos ψ, brushing that follows the surface,
//! the PNG's pixels, alpha and colour tags, the tone maps, and every
//! refusal with its field.

mod common;

use common::{app, npy_parts, Client};
use serde_json::{json, Value};

/// A render request: `extra` members over a bare plate seen from above by an
/// orthographic camera, lit from above.
fn body(extra: Value) -> Value {
    let mut b = json!({
        "material": {"metal": "al"},
        "roughness": {"m": 0.3},
        "object": {"type": "plate", "width": 100, "height": 100, "normal": [0, 0, 1], "tangent": [1, 0, 0]},
        "camera": {"projection": "orthographic", "position": [0, 0, 100], "look_at": [0, 0, 0],
                   "up": [0, 1, 0], "ortho_height": 50, "width": 16, "height": 12},
        "lights": [{"type": "directional", "direction": [0, 0, 1], "irradiance": 1, "illuminant": "D65"}],
    });
    for (k, v) in extra.as_object().unwrap() {
        b[k] = v.clone();
    }
    b
}

/// POST `body` to /v1/render with `query`: status, content type, plan, bytes.
async fn render(c: &impl Client, body: &Value, query: &str) -> (u16, String, Value, Vec<u8>) {
    let r = c
        .request("POST", &format!("/v1/render{query}"), &[], body.to_string())
        .await;
    let plan = serde_json::from_str(r.header("x-glint-plan")).unwrap_or(Value::Null);
    (
        r.status,
        r.header("content-type").to_string(),
        plan,
        r.body.to_vec(),
    )
}

/// The float32 (or float64) values and shape of a `.npy` answer.
fn npy(bytes: &[u8]) -> (Vec<usize>, Vec<f64>) {
    let (header, data) = npy_parts(bytes);
    let shape: Vec<usize> = header
        .split("'shape': (")
        .nth(1)
        .unwrap()
        .split(')')
        .next()
        .unwrap()
        .split(',')
        .filter_map(|d| d.trim().parse().ok())
        .collect();
    let values = if header.contains("'<f4'") {
        data.chunks_exact(4)
            .map(|b| f32::from_le_bytes(b.try_into().unwrap()) as f64)
            .collect()
    } else {
        data.chunks_exact(8)
            .map(|b| f64::from_le_bytes(b.try_into().unwrap()))
            .collect()
    };
    (shape, values)
}

fn png(bytes: &[u8]) -> (png::OutputInfo, Vec<u8>, Vec<[u8; 4]>) {
    let mut reader = png::Decoder::new(std::io::Cursor::new(bytes))
        .read_info()
        .unwrap();
    let mut buf = vec![0; reader.output_buffer_size().unwrap()];
    let info = reader.next_frame(&mut buf).unwrap();
    buf.truncate(info.buffer_size());
    let mut chunks = Vec::new();
    let mut at = 8;
    while at + 8 <= bytes.len() {
        let len = u32::from_be_bytes(bytes[at..at + 4].try_into().unwrap()) as usize;
        chunks.push(bytes[at + 4..at + 8].try_into().unwrap());
        at += 12 + len;
    }
    (info, buf, chunks)
}

/// D65's white XYZ as /v1/color gives it (on the grid a render with D65
/// lights takes).
async fn d65_white(c: &impl Client) -> Vec<f64> {
    let (_, color) = c
        .post(
            "/v1/color",
            &json!({"material": {"metal": "al"}, "roughness": {"m": 0.3}, "illuminant": "D65",
                    "geometry": [{"incidence_deg": 0, "observation_deg": 0}]}),
        )
        .await;
    (0..3)
        .map(|k| color["white_xyz"][k].as_f64().unwrap())
        .collect()
}

#[tokio::test]
async fn a_white_lambertian_plate_facing_the_light_is_the_illuminants_white_in_one_evaluation() {
    let app = app();
    // Bare opaque white of albedo 1 (f = 1/π): radiance factor 1.
    let white = json!({"print": {"inks": [{"name": "white", "albedo": 1, "coverage": 1}]}});
    let (status, kind, plan, bytes) = render(&app, &body(white.clone()), "?format=npy").await;
    assert_eq!(
        (status, kind.as_str()),
        (200, "application/x-npy"),
        "{}",
        String::from_utf8_lossy(&bytes)
    );
    let (shape, xyz) = npy(&bytes);
    assert_eq!(shape, [12, 16, 3]);
    // The D65 white of /v1/color, on the same grid.
    let d65 = d65_white(&app).await;
    assert!((d65[1] - 100.0).abs() < 1e-9);
    for px in xyz.chunks_exact(3) {
        for (got, want) in px.iter().zip(&d65) {
            assert!((got - want).abs() < 1e-5 * want, "{px:?} vs {d65:?}");
        }
    }
    // Every pixel is the same geometry: one evaluation, shared by the rest.
    assert_eq!(plan["pixels"], 192);
    assert_eq!(plan["precision"], "exact");
    assert!(plan.get("precision_note").is_none());
    assert_eq!(plan["hits"], 192);
    assert_eq!(plan["evaluations"], 1);
    assert_eq!(plan["shared_geometries"], 191);
    // `fast` is asked for in vain at 192 samples, and the plan says so.
    let mut fast = body(white.clone());
    fast["precision"] = json!("fast");
    let (_, _, plan, _) = render(&app, &fast, "?format=npy").await;
    assert_eq!(plan["precision"], "exact");
    assert!(plan["precision_note"].as_str().unwrap().contains("exactly"));
    // Irradiance 2 from 60°: 2 · cos 60° = 1, the same white; from the side
    // (90°) the plate is unlit.
    let mut oblique = body(white.clone());
    oblique["lights"][0]["direction"] = json!([0, 3f64.sqrt(), 1]);
    oblique["lights"][0]["irradiance"] = json!(2);
    let (_, _, _, bytes) = render(&app, &oblique, "?format=npy").await;
    let y = npy(&bytes).1[1];
    assert!((y - 100.0).abs() < 1e-4, "{y}");
    oblique["lights"][0]["direction"] = json!([0, 1, 0]);
    let (_, _, plan, bytes) = render(&app, &oblique, "?format=npy").await;
    assert!(npy(&bytes).1.iter().all(|&v| v == 0.0));
    assert_eq!(plan["lit_samples"], 0);
}

/// A sky of radiance 1/π is irradiance 1 from every direction: a white
/// Lambertian plate of albedo 0.8 under the sky alone is 0.8 of the
/// illuminant's white at every pixel, and a varnished white of albedo 1 the
/// whole white (what the varnish mirrors of the sky, R_s(θ), and what the
/// white sends back through it, (1 − R_s(θ)) by the Stokes relations).
#[tokio::test]
async fn a_sky_of_radiance_one_over_pi_lights_a_white_as_irradiance_one_does() {
    let app = app();
    let sky = |albedo: f64, varnish: Option<f64>| {
        let mut b = body(json!({
            "print": {"inks": [{"name": "white", "albedo": albedo, "coverage": 1}]},
            "lights": [{"type": "directional", "direction": [0, 0, 1], "irradiance": 0}],
            "ambient": {"radiance": 1.0 / std::f64::consts::PI, "illuminant": "D65"},
        }));
        if let Some(n) = varnish {
            b["varnish"] = json!({"index": n});
        }
        // Seen from 60° off the normal, so that R_s(θ) is not small.
        b["camera"]["position"] = json!([0, -100.0 * 3f64.sqrt(), 100]);
        b
    };
    let d65 = d65_white(&app).await;
    for (albedo, varnish) in [(0.8, None), (1.0, Some(1.5))] {
        let (status, _, plan, bytes) = render(&app, &sky(albedo, varnish), "?format=npy").await;
        assert_eq!(status, 200, "{}", String::from_utf8_lossy(&bytes));
        let (_, xyz) = npy(&bytes);
        for px in xyz.chunks_exact(3) {
            for (got, white) in px.iter().zip(&d65) {
                // The table and its integrals to the tolerance, 1e-4.
                let want = albedo * white;
                assert!((got - want).abs() < 2e-4 * want, "{px:?}, albedo {albedo}");
            }
        }
        let table = &plan["ambient"];
        assert!(table["view_nodes"].as_u64().unwrap() >= 9, "{plan}");
        assert_eq!(table["stroke_nodes"], 1);
        assert_eq!(table["converged"], true);
    }
}

/// The sky's reflection towards the normal, summed independently through
/// /v1/color: for isotropic roughness and a view along N,
/// XYZ = L_a ∫ XYZ_colour(ψ) cos ψ dω = 2π L_a ∫₀^{π/2} XYZ_colour(ψ, 0, 0) cos ψ sin ψ dψ,
/// XYZ_colour being the XYZ of the radiance factor π f that /v1/color gives
/// at incidence ψ and observation 0 (the midpoint rule over 180 angles).
#[tokio::test]
async fn the_sky_reflected_towards_the_normal_is_colours_hemisphere_sum() {
    let app = app();
    let radiance = 0.25;
    let scene = json!({"material": {"metal": "au"}, "roughness": {"m": 0.3}});
    let mut b = body(json!({
        "material": scene["material"], "roughness": scene["roughness"],
        "lights": [{"type": "directional", "direction": [0, 0, 1], "irradiance": 0}],
        "ambient": {"radiance": radiance, "illuminant": "D65"},
    }));
    b["camera"]["width"] = json!(4);
    b["camera"]["height"] = json!(4);
    let (status, _, _, bytes) = render(&app, &b, "?format=npy").await;
    assert_eq!(status, 200, "{}", String::from_utf8_lossy(&bytes));
    let (_, xyz) = npy(&bytes);
    let n = 180;
    let step = 90.0 / n as f64;
    let geometry: Vec<Value> = (0..n)
        .map(|i| json!({"incidence_deg": (i as f64 + 0.5) * step, "observation_deg": 0}))
        .collect();
    let mut color = scene.clone();
    color["illuminant"] = json!("D65");
    color["geometry"] = json!(geometry);
    let (status, answer) = app.post("/v1/color", &color).await;
    assert_eq!(status, 200, "{answer}");
    let mut want = [0.0; 3];
    for (i, r) in answer["results"].as_array().unwrap().iter().enumerate() {
        let psi = ((i as f64 + 0.5) * step).to_radians();
        let weight =
            2.0 * std::f64::consts::PI * radiance * psi.cos() * psi.sin() * step.to_radians();
        for (w, c) in want.iter_mut().zip(r["xyz"].as_array().unwrap()) {
            *w += weight * c.as_f64().unwrap();
        }
    }
    for px in xyz.chunks_exact(3) {
        for (got, w) in px.iter().zip(want) {
            assert!((got - w).abs() < 1e-3 * w, "{px:?} vs {want:?}");
        }
    }
}

/// A sky adds to the lights: a can under a light and the sky is, pixel by
/// pixel, the can under the light plus the can under the sky. (A brushed
/// sky's table is held to its integrals in `render::ambient`'s tests.)
#[tokio::test]
async fn a_sky_adds_to_the_lights() {
    let app = app();
    let mut both = can(json!({"m": 0.2}), 24);
    both["ambient"] = json!({"radiance": 0.1, "illuminant": "A"});
    let mut light = both.clone();
    light.as_object_mut().unwrap().remove("ambient");
    let mut sky = both.clone();
    sky["lights"][0]["irradiance"] = json!(0);
    let mut images = Vec::new();
    for b in [&both, &light, &sky] {
        let (status, _, plan, bytes) = render(&app, b, "?format=npy").await;
        assert_eq!(status, 200, "{}", String::from_utf8_lossy(&bytes));
        images.push(npy(&bytes).1);
        assert_eq!(
            plan.get("ambient").is_some(),
            b.get("ambient").is_some(),
            "{plan}"
        );
    }
    let lit_by_sky = images[2].iter().filter(|&&v| v > 0.0).count();
    assert!(lit_by_sky > images[2].len() / 4, "{lit_by_sky}");
    for (i, &v) in images[0].iter().enumerate() {
        let sum = images[1][i] + images[2][i];
        assert!(
            (v - sum).abs() <= 1e-6 * sum.max(1.0),
            "value {i}: {v} vs {sum}"
        );
    }
}

/// A can under one directional light, perspective.
fn can(roughness: Value, size: usize) -> Value {
    body(json!({
        "material": {"metal": "au"},
        "roughness": roughness,
        "varnish": {"index": 1.5},
        "object": {"type": "cylinder", "radius": 33, "height": 115, "axis": [0, 0, 1]},
        "camera": {"projection": "perspective", "position": [0, -300, 40], "look_at": [0, 0, 0],
                   "up": [0, 0, 1], "fov_deg": 30, "width": size, "height": size},
        "lights": [{"type": "directional", "direction": [-1, -2, 1], "irradiance": 1.5, "illuminant": "D50"}],
    }))
}

#[tokio::test]
async fn each_pixel_is_the_model_at_its_own_geometry_as_colour_gives_it() {
    let app = app();
    let roughness = json!({"m_parallel": 0.15, "m_perpendicular": 0.4, "stroke_azimuth_deg": 30});
    let request = can(roughness.clone(), 24);
    let (status, _, plan, xyz) = render(&app, &request, "?format=npy").await;
    assert_eq!(status, 200);
    let (_, xyz) = npy(&xyz);
    let (status, _, _, geometry) = render(&app, &request, "?format=npy&aov=geometry").await;
    assert_eq!(status, 200);
    let (shape, geometry) = npy(&geometry);
    assert_eq!(shape, [24, 24, 4]);
    assert!(plan["evaluations"].as_u64().unwrap() > 100);
    let mut checked = 0;
    for (p, g) in geometry.chunks_exact(4).enumerate() {
        // Hit, lit and seen: on the can's side (not where the centre is off
        // the can, −1, nor where the light is behind, ψ ≥ 90°).
        if g[0] < 0.0 || g[0] >= 89.0 || g[1] >= 89.0 || p % 7 != 0 {
            continue;
        }
        // Supersampling is off: the pixel's one sample is its centre.
        let mut r = roughness.clone();
        r["stroke_azimuth_deg"] = json!(g[3]);
        let (status, answer) = app
            .post(
                "/v1/color",
                &json!({"material": {"metal": "au"}, "roughness": r, "varnish": {"index": 1.5},
                        "illuminant": "D50", "include_spectrum": true,
                        "geometry": [{"incidence_deg": g[0], "observation_deg": g[1], "azimuth_deg": g[2]}]}),
            )
            .await;
        assert_eq!(status, 200, "{answer}");
        let scale = 1.5 * g[0].to_radians().cos();
        for k in 0..3 {
            let want = scale * answer["results"][0]["xyz"][k].as_f64().unwrap();
            let got = xyz[p * 3 + k];
            // The AOV's angles are float32: 1e-4 of the value covers their
            // rounding at these roughnesses.
            assert!(
                (got - want).abs() <= 1e-4 * want.abs() + 1e-9,
                "pixel {p} {g:?}: {got} vs {want}"
            );
        }
        checked += 1;
    }
    assert!(checked >= 10, "{checked}");
}

/// Rows and columns that hold a pixel brighter than half the brightest.
fn highlight_extent(xyz: &[f64], size: usize) -> (usize, usize) {
    let peak = xyz.chunks_exact(3).map(|p| p[1]).fold(0.0, f64::max);
    let (mut rows, mut cols) = (vec![false; size], vec![false; size]);
    for (p, px) in xyz.chunks_exact(3).enumerate() {
        if px[1] > peak / 2.0 {
            rows[p / size] = true;
            cols[p % size] = true;
        }
    }
    (
        rows.iter().filter(|r| **r).count(),
        cols.iter().filter(|c| **c).count(),
    )
}

#[tokio::test]
async fn brushing_follows_the_can_axial_strokes_spread_the_highlight_around_it() {
    // Strokes along the axis (σ = 0) are smooth along it and rough around
    // it: the highlight spreads around the can (across the picture). Strokes
    // around it (σ = 90°) spread it along the axis (down the picture).
    let app = app();
    let size = 48;
    let extent = |sigma: f64| {
        let body = can(
            json!({"m_parallel": 0.03, "m_perpendicular": 0.3, "stroke_azimuth_deg": sigma}),
            size,
        );
        let app = &app;
        async move {
            let (status, _, _, bytes) = render(app, &body, "?format=npy").await;
            assert_eq!(status, 200);
            highlight_extent(&npy(&bytes).1, size)
        }
    };
    let (axial_rows, axial_cols) = extent(0.0).await;
    let (round_rows, round_cols) = extent(90.0).await;
    assert!(
        axial_cols > round_cols && round_rows > axial_rows,
        "axial {axial_rows}×{axial_cols}, circumferential {round_rows}×{round_cols}"
    );
}

/// `precision: "fast"` renders the collimated lights' geometries through
/// the fast path. Its promise is on each geometry's spectrum: within 2e-5
/// of exact, relative, or of the largest value for values below 1e-6 of it.
/// XYZ is a sum of the spectrum with non-negative weights, so a pixel none
/// of whose wavelengths is negligible is within 2e-5 of exact, relative:
/// asserted for every pixel above 1e-3 of the brightest (a metal's spectrum
/// varies far less than 1e3 across the visible), the others within 2e-5 of
/// the brightest. A wrong stroke frame (σ) would miss by far more.
#[tokio::test]
async fn a_fast_render_is_within_the_fast_promise_of_the_exact_one() {
    let app = app();
    let brushed = json!({"m_parallel": 0.08, "m_perpendicular": 0.3, "stroke_azimuth_deg": 70});
    let exact = can(brushed, 72);
    let mut fast = exact.clone();
    fast["precision"] = json!("fast");
    let (_, _, exact_plan, exact_xyz) = render(&app, &exact, "?format=npy").await;
    let (status, _, plan, fast_xyz) = render(&app, &fast, "?format=npy").await;
    assert_eq!(status, 200);
    assert_eq!(exact_plan["precision"], "exact");
    assert_eq!(plan["precision"], "fast", "{plan}");
    assert!(plan.get("precision_note").is_none(), "{plan}");
    assert_eq!(plan["fast"]["rel_error_bound"], 2e-5);
    assert_eq!(plan["evaluations"], exact_plan["evaluations"]);
    let ((_, exact_xyz), (_, fast_xyz)) = (npy(&exact_xyz), npy(&fast_xyz));
    let brightest = exact_xyz.iter().copied().fold(0.0, f64::max);
    assert!(brightest > 1.0, "a highlight: {brightest}");
    let mut relative = 0;
    for (e, f) in exact_xyz.iter().zip(&fast_xyz) {
        // 1e-7: the float32 of the .npy.
        if *e >= 1e-3 * brightest {
            assert!((f - e).abs() <= (2e-5 + 1e-7) * e, "{f} vs {e}");
            relative += 1;
        } else {
            assert!((f - e).abs() <= 2e-5 * brightest, "{f} vs {e}");
        }
    }
    assert!(relative > 1000, "{relative} pixels held relative");
    // A second lamp of 5° is integrated exactly, and the plan says so; the
    // first lamp's geometries still go through the fast path. (A smaller
    // picture: each of its pixels is an integral, and a debug build of the
    // tests took most of the 60 s time limit over 72 × 72 of them.)
    fast["camera"]["width"] = json!(24);
    fast["camera"]["height"] = json!(24);
    fast["lights"].as_array_mut().unwrap().push(
        json!({"type": "directional", "direction": [1, -2, 1], "irradiance": 1, "angular_diameter_deg": 5}),
    );
    let (status, _, plan, _) = render(&app, &fast, "?format=npy").await;
    assert_eq!(status, 200);
    assert_eq!(plan["precision"], "fast");
    assert!(
        plan["precision_note"]
            .as_str()
            .unwrap()
            .contains("angular size are integrated exactly"),
        "{plan}"
    );
}

#[tokio::test]
async fn the_png_is_the_picture_with_coverage_as_alpha_and_its_colour_space_tagged() {
    let app = app();
    let request = can(json!({"m": 0.2}), 32);
    let (status, kind, plan, bytes) = render(&app, &request, "").await;
    assert_eq!((status, kind.as_str()), (200, "image/png"));
    assert_eq!(plan["pixels"], 1024);
    let (info, data, chunks) = png(&bytes);
    assert_eq!(
        (info.width, info.height, info.bit_depth),
        (32, 32, png::BitDepth::Eight)
    );
    assert!(chunks.contains(b"sRGB") && !chunks.contains(b"cICP"));
    // Alpha: 255 on the can, 0 beside it (the corners), as many opaque
    // pixels as the plan's hits.
    let alpha: Vec<u8> = data.chunks_exact(4).map(|p| p[3]).collect();
    assert_eq!(alpha[0], 0);
    assert_eq!(alpha[32 * 16 + 16], 255);
    assert_eq!(
        alpha.iter().filter(|a| **a == 255).count() as u64,
        plan["hits"].as_u64().unwrap()
    );
    // 16-bit Display P3, tagged by cICP (primaries 12, transfer 13).
    let mut p3 = request.clone();
    p3["output"] = json!({"color_space": "display-p3", "bit_depth": 16});
    let (_, _, _, bytes) = render(&app, &p3, "?format=png").await;
    let (info, _, chunks) = png(&bytes);
    assert_eq!(info.bit_depth, png::BitDepth::Sixteen);
    assert!(chunks.contains(b"cICP") && chunks.contains(b"cHRM") && !chunks.contains(b"sRGB"));
    let at = bytes.windows(4).position(|w| w == b"cICP").unwrap();
    assert_eq!(&bytes[at + 4..at + 8], [12, 13, 0, 1]);
}

#[tokio::test]
async fn hue_preserving_keeps_a_gold_highlight_gold_where_clip_whitens_it() {
    let app = app();
    let mut request = can(json!({"m": 0.08}), 40);
    request["output"] = json!({"exposure": 2});
    let brightest = |bytes: &[u8]| -> [u8; 3] {
        let (_, data, _) = png(bytes);
        let px = data
            .chunks_exact(4)
            .max_by_key(|p| p[0] as u32 + p[1] as u32 + p[2] as u32)
            .unwrap();
        [px[0], px[1], px[2]]
    };
    let (_, _, _, clipped) = render(&app, &request, "").await;
    request["output"]["tone_map"] = json!("hue-preserving");
    let (_, _, _, kept) = render(&app, &request, "").await;
    let (c, k) = (brightest(&clipped), brightest(&kept));
    // Clipped, the highlight's red and green are cut at 255 and its blue
    // catches up; compressed, blue stays well below red.
    assert!(c[0] == 255 && c[1] == 255, "{c:?}");
    assert!(
        (k[0] as i32 - k[2] as i32) > (c[0] as i32 - c[2] as i32) + 20,
        "clip {c:?}, hue-preserving {k:?}"
    );
}

#[tokio::test]
async fn bad_renders_are_refused_with_the_field_at_fault() {
    let app = app();
    let cases = [
        (json!({"camera": {"width": 0}}), "camera.width"),
        (json!({"camera": {"width": 2049}}), "camera.width"),
        (json!({"camera": {"width": 10.5}}), "camera.width"),
        (
            json!({"camera": {"samples_per_pixel": 65}}),
            "camera.samples_per_pixel",
        ),
        (
            json!({"camera": {"position": [0, 0, 0], "look_at": [0, 0, 0]}}),
            "camera",
        ),
        (json!({"camera": {"fov_deg": 180}}), "camera.fov_deg"),
        (json!({"camera": {"position": [0, 0]}}), "camera.position"),
        (json!({"object": {"type": "cone"}}), "object.type"),
        (
            json!({"object": {"type": "sphere", "radius": -1}}),
            "object.radius",
        ),
        (
            json!({"object": {"type": "plate", "width": 1, "height": 1, "normal": [0, 0, 1], "tangent": [0, 0, 3]}}),
            "object.tangent",
        ),
        (
            json!({"object": {"type": "cylinder", "radius": 1, "height": 1, "axis": [0, 0, 0]}}),
            "object.axis",
        ),
        (json!({"lights": []}), "lights"),
        (
            json!({"lights": [{"type": "directional"}]}),
            "lights[0].direction",
        ),
        (
            json!({"lights": [{"type": "directional", "direction": [0, 0, 1], "angular_diameter_deg": 100}]}),
            "lights[0].angular_diameter_deg",
        ),
        (
            json!({"lights": [{"type": "point", "position": [0, 0, 10], "intensity": -1}]}),
            "lights[0].intensity",
        ),
        (
            json!({"lights": [{"type": "directional", "direction": [0, 0, 1], "illuminant": "D99"}]}),
            "lights[0].illuminant",
        ),
        (
            json!({"light": {"type": "point", "distance": 10, "sample_radius": 1}}),
            "light",
        ),
        (json!({"output": {"bit_depth": 12}}), "output.bit_depth"),
        (json!({"output": {"tone_map": "filmic"}}), "output.tone_map"),
        (json!({"ambient": {"radiance": -0.5}}), "ambient.radiance"),
        (
            json!({"ambient": {"radiance": "bright"}}),
            "ambient.radiance",
        ),
        (json!({"ambient": {"radiance": 1e10}}), "ambient.radiance"),
        (
            json!({"ambient": {"radiance": 0.3, "illuminant": "D99"}}),
            "ambient.illuminant",
        ),
        (
            json!({"ambient": {"radiance": 0.3, "sky": 1}}),
            "ambient.sky",
        ),
        (json!({"ambient": 0.3}), "ambient"),
        (json!({"artwork": {"yellow": "iVBORw0KGgo="}}), "artwork"),
        (json!({"geometry": []}), "geometry"),
    ];
    for (extra, field) in cases {
        let (status, _, _, bytes) = render(&app, &body(extra.clone()), "").await;
        let answer: Value = serde_json::from_slice(&bytes).unwrap_or(Value::Null);
        assert_eq!(status, 422, "{extra}: {answer}");
        assert_eq!(answer["error"]["field"], field, "{extra}: {answer}");
    }
    // The work limit counts distinct geometries: 64 × 64 pixels × 9 samples
    // (keyed at 8 units each: 2.9e5) and × 101 wavelengths (3.7e6), against a
    // limit of 1e6, is refused before any evaluation for a can, whose
    // samples are nearly all distinct (half the picture: 1.9e6), and
    // accepted for the orthographic plate, whose samples are one geometry.
    let small = common::app_with(glint::api::Limits {
        max_work: 1e6,
        ..Default::default()
    });
    let camera = json!({"width": 64, "height": 64, "samples_per_pixel": 9});
    let mut big_can = can(json!({"m": 0.2}), 64);
    big_can["camera"]["samples_per_pixel"] = json!(9);
    let (status, _, _, bytes) = render(&small, &big_can, "").await;
    assert_eq!(status, 413, "{}", String::from_utf8_lossy(&bytes));
    let mut plate = body(json!({}));
    for (k, v) in camera.as_object().unwrap() {
        plate["camera"][k] = v.clone();
    }
    let (status, _, plan, _) = render(&small, &plate, "").await;
    assert_eq!((status, plan["evaluations"].as_u64()), (200, Some(1)));
    let (status, _, _, bytes) = render(&app, &body(json!({})), "?aov=normals").await;
    assert_eq!(status, 422, "{}", String::from_utf8_lossy(&bytes));
    let (status, _, _, _) = render(&app, &body(json!({})), "?format=tiff").await;
    assert_eq!(status, 422);
}

/// A greyscale PNG of `levels` (row-major, `width` across), 8 or 16 bits,
/// base64.
fn grey_png(levels: &[u16], width: usize, sixteen: bool) -> String {
    use base64::Engine as _;
    let mut out = Vec::new();
    let mut encoder = png::Encoder::new(&mut out, width as u32, (levels.len() / width) as u32);
    encoder.set_color(png::ColorType::Grayscale);
    encoder.set_depth(if sixteen {
        png::BitDepth::Sixteen
    } else {
        png::BitDepth::Eight
    });
    let data: Vec<u8> = if sixteen {
        levels.iter().flat_map(|l| l.to_be_bytes()).collect()
    } else {
        levels.iter().map(|&l| l as u8).collect()
    };
    let mut writer = encoder.write_header().unwrap();
    writer.write_image_data(&data).unwrap();
    writer.finish().unwrap();
    base64::engine::general_purpose::STANDARD.encode(out)
}

#[tokio::test]
async fn an_artworks_coverage_maps_mix_each_pixels_overprints() {
    let app = app();
    // A transparent ink of τ = 0.5 and an opaque white over a brushed plate.
    // The ink's map: the plate's left half black (full ink), its right half
    // white (none); the white's map, 16 bits: the top half at level 49151
    // of 65535 (coverage 1 − 49151/65535 ≈ 1/4), the bottom half none.
    let mut request = body(json!({
        "varnish": {"index": 1.5},
        "print": {"inks": [{"name": "cyan", "optical_depth": 0.5, "coverage": 0.3},
                           {"name": "white", "albedo": 0.8, "coverage": 0.0}]},
    }));
    // The camera sees exactly the plate (ortho height 100, aspect 1).
    request["camera"] = json!({"projection": "orthographic", "position": [0, 0, 100], "look_at": [0, 0, 0],
                               "up": [0, 1, 0], "ortho_height": 100, "width": 8, "height": 8});
    request["artwork"] = json!({
        "cyan": grey_png(&[0, 255], 2, false),
        "white": format!("data:image/png;base64,{}", grey_png(&[49151, 65535], 1, true)),
    });
    // Without a sky, then with one: its tables, one per overprint of the
    // mapped inks, mixed by each pixel's areas, against the sky over the
    // same coverages given as constants (each table to its tolerance).
    for sky in [None, Some(0.1)] {
        let mut request = request.clone();
        if let Some(radiance) = sky {
            // Eight tables in all (four here, one a constant below): at a
            // tolerance of 1e-3, for the test's time.
            request["ambient"] = json!({"radiance": radiance});
            request["tolerance"] = json!(1e-3);
        }
        let (status, _, plan, bytes) = render(&app, &request, "?format=npy").await;
        assert_eq!(status, 200, "{}", String::from_utf8_lossy(&bytes));
        let (_, xyz) = npy(&bytes);
        // Four quadrants, four combinations, one geometry: four evaluations.
        assert_eq!(plan["coverage_combinations"], 4);
        assert_eq!(plan["evaluations"], 4);
        assert_eq!(plan["ambient"]["tables"].as_u64(), sky.map(|_| 4));
        let y = |row: usize, col: usize| xyz[(row * 8 + col) * 3 + 1];
        // The same pixels with each quadrant's coverages given as constants.
        let constant = |cyan: f64, white: f64| {
            let mut r = request.clone();
            r.as_object_mut().unwrap().remove("artwork");
            r["print"]["inks"][0]["coverage"] = json!(cyan);
            r["print"]["inks"][1]["coverage"] = json!(white);
            let app = &app;
            async move {
                let (_, _, _, bytes) = render(app, &r, "?format=npy").await;
                npy(&bytes).1[1]
            }
        };
        // Top of the picture is the plate's top (v = 1, the map's row 0); left
        // is the plate's −tangent side (u = 0).
        let quarter = 1.0 - 49151.0 / 65535.0;
        for (row, col, cyan, white) in [
            (1, 1, 1.0, quarter),
            (1, 6, 0.0, quarter),
            (6, 1, 1.0, 0.0),
            (6, 6, 0.0, 0.0),
        ] {
            let expected = constant(cyan, white).await;
            let got = y(row, col);
            let allowed = if sky.is_some() { 1e-3 } else { 1e-6 };
            assert!(
                (got - expected).abs() <= allowed * expected,
                "({row}, {col}), sky {sky:?}: {got} vs {expected}"
            );
        }
        assert!(y(6, 1) < y(6, 6), "the ink darkens the metal");
    }
    // Refusals: an unknown ink, not base64, not greyscale, no print.
    for (artwork, field) in [
        (
            json!({"magenta": grey_png(&[0], 1, false)}),
            "artwork.magenta",
        ),
        (json!({"cyan": "not base64!"}), "artwork.cyan"),
        (json!({"cyan": 7}), "artwork.cyan"),
        (json!({"cyan": "aGVsbG8="}), "artwork.cyan"),
    ] {
        let mut r = request.clone();
        r["artwork"] = artwork.clone();
        let (status, _, _, bytes) = render(&app, &r, "").await;
        let answer: Value = serde_json::from_slice(&bytes).unwrap();
        assert_eq!(
            (status, answer["error"]["field"].as_str()),
            (422, Some(field)),
            "{artwork}: {answer}"
        );
    }
    let mut rgb = Vec::new();
    {
        let mut e = png::Encoder::new(&mut rgb, 1, 1);
        e.set_color(png::ColorType::Rgb);
        let mut w = e.write_header().unwrap();
        w.write_image_data(&[1, 2, 3]).unwrap();
    }
    use base64::Engine as _;
    let mut r = request.clone();
    r["artwork"] = json!({"cyan": base64::engine::general_purpose::STANDARD.encode(&rgb)});
    let (status, _, _, bytes) = render(&app, &r, "").await;
    assert_eq!(status, 422, "{}", String::from_utf8_lossy(&bytes));
    let mut r = body(json!({}));
    r["artwork"] = json!({"cyan": grey_png(&[0], 1, false)});
    let (status, _, _, _) = render(&app, &r, "").await;
    assert_eq!(status, 422);
}

#[tokio::test]
async fn the_readmes_render_request_is_accepted() {
    // docs/render-can.json, which the README renders, at a test's size.
    let mut request: Value = serde_json::from_str(include_str!("../docs/render-can.json")).unwrap();
    request["camera"]["width"] = json!(24);
    request["camera"]["height"] = json!(24);
    request["camera"]["samples_per_pixel"] = json!(1);
    let (status, kind, plan, bytes) = render(&app(), &request, "").await;
    assert_eq!(
        (status, kind.as_str()),
        (200, "image/png"),
        "{}",
        String::from_utf8_lossy(&bytes)
    );
    assert_eq!(plan["lights"], 3);
    assert!(plan["hits"].as_u64().unwrap() > 100);
}

#[tokio::test]
async fn the_readmes_label_is_two_inks_mapped_round_the_can() {
    // docs/render-label.json at a test's size: its white panel and blue ink
    // make coverage combinations of their own.
    let mut request: Value =
        serde_json::from_str(include_str!("../docs/render-label.json")).unwrap();
    request["camera"]["width"] = json!(32);
    request["camera"]["height"] = json!(32);
    request["camera"]["samples_per_pixel"] = json!(1);
    let (status, kind, plan, bytes) = render(&app(), &request, "").await;
    assert_eq!(
        (status, kind.as_str()),
        (200, "image/png"),
        "{}",
        String::from_utf8_lossy(&bytes)
    );
    assert!(
        plan["coverage_combinations"].as_u64().unwrap() >= 3,
        "{plan}"
    );
    // The plan reports the lacquer and the print as /v1/brdf's does.
    assert_eq!(plan["layers"]["count"], 1);
    assert_eq!(plan["layers"]["optical_depth_range"][1], 1.4);
    assert_eq!(
        plan["print"]["overprints"],
        json!([{"inks": [], "area": 1.0}])
    );
}
