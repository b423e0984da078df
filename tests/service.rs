//! The service as an operator runs it: the layers every answer passes
//! through (request ids, CORS, compression, nosniff, caught panics,
//! metrics), readiness, body and connection limits, cancellation when a
//! client goes away, and a graceful shutdown on SIGTERM.
//!
//! The layer tests call the router in process (`oneshot`); those about
//! connections keep a real socket, and the shutdown tests run the binary.

mod common;

use std::io::{BufRead, BufReader, Read as _};
use std::process::{Child, Command, Stdio};
use std::time::{Duration, Instant};

use axum::routing::get;
use axum::Router;
use common::{app, app_with, Client};
use glint::api::{self, AppOptions, AppState, Limits};
use glint::server::{self, ServerOptions};
use glint::spectral::Database;
use serde_json::{json, Value};
use tokio::io::{AsyncReadExt, AsyncWriteExt};
use tokio::net::TcpStream;

/// A server on an ephemeral loopback port with `options`; its address and
/// state.
async fn serve_with(limits: Limits, options: ServerOptions) -> (String, AppState) {
    let listener = tokio::net::TcpListener::bind("127.0.0.1:0").await.unwrap();
    let addr = listener.local_addr().unwrap().to_string();
    let state = AppState::new(Database::embedded(), limits);
    tokio::spawn(server::serve(
        listener,
        state.clone(),
        options,
        std::future::pending(),
    ));
    (addr, state)
}

/// Sends `raw` on a new connection and reads until the server closes it
/// or `wait` passes: what came back.
async fn exchange(addr: &str, raw: &[u8], wait: Duration) -> String {
    let mut stream = TcpStream::connect(addr).await.unwrap();
    stream.write_all(raw).await.unwrap();
    let mut out = Vec::new();
    let _ = tokio::time::timeout(wait, stream.read_to_end(&mut out)).await;
    String::from_utf8_lossy(&out).into_owned()
}

/// The value of the sample `name{labels}` in a Prometheus text exposition
/// (0 when absent: a counter not yet moved).
fn sample(text: &str, name: &str, labels: &str) -> f64 {
    let key = if labels.is_empty() {
        name.to_string()
    } else {
        format!("{name}{{{labels}}}")
    };
    text.lines()
        .filter(|l| !l.starts_with('#'))
        .find_map(|l| {
            let (k, v) = l.rsplit_once(' ')?;
            (k == key).then(|| v.parse::<f64>().unwrap())
        })
        .unwrap_or(0.0)
}

/// A scan that takes tens of seconds in a debug build (and well under the
/// 60 s time limit): 177 two-dimensional point-source integrals at 41
/// wavelengths.
fn long_scan() -> Value {
    json!({
        "material": {"metal": "fe"}, "roughness": {"m": 0.1},
        "light": {"type": "point", "distance": 100, "sample_radius": 30},
        "geometry": {"incidence_deg": 30, "observation_deg": {"start": 0, "stop": 88, "step": 0.5}},
        "wavelengths_nm": {"start": 380, "stop": 780, "step": 10}
    })
}

#[tokio::test]
async fn every_answer_carries_a_request_id_and_nosniff() {
    let a = app();
    let r = a.request("GET", "/healthz", &[], "").await;
    let id = r.header("x-request-id");
    // A UUID: 36 characters, four hyphens.
    assert_eq!(id.len(), 36, "{id}");
    assert_eq!(id.matches('-').count(), 4, "{id}");
    assert_eq!(r.header("x-content-type-options"), "nosniff");
    // Another request, another id; a client's own id is kept.
    let again = a.request("GET", "/healthz", &[], "").await;
    assert_ne!(again.header("x-request-id"), id);
    let own = a
        .request(
            "GET",
            "/v1/nothing",
            &[("x-request-id", "print-job-42")],
            "",
        )
        .await;
    assert_eq!(own.status, 404);
    assert_eq!(own.header("x-request-id"), "print-job-42");
    assert_eq!(own.header("x-content-type-options"), "nosniff");
}

#[tokio::test]
async fn a_browser_preflight_is_answered_and_the_origin_allowed() {
    let a = app();
    let r = a
        .request(
            "OPTIONS",
            "/v1/color",
            &[
                ("origin", "https://proof.example.com"),
                ("access-control-request-method", "POST"),
                ("access-control-request-headers", "content-type"),
            ],
            "",
        )
        .await;
    assert_eq!(r.status, 200, "{}", r.text());
    assert_eq!(r.header("access-control-allow-origin"), "*");
    assert!(r.header("access-control-allow-methods").contains("POST"));
    assert!(r
        .header("access-control-allow-headers")
        .contains("content-type"));
    // A simple request gets the header too, and may read the request id.
    let r = a
        .request(
            "GET",
            "/v1/metals",
            &[("origin", "https://proof.example.com")],
            "",
        )
        .await;
    assert_eq!(r.header("access-control-allow-origin"), "*");
    assert!(r
        .header("access-control-expose-headers")
        .contains("x-request-id"));
}

#[tokio::test]
async fn cors_can_be_limited_to_listed_origins_or_turned_off() {
    use glint::api::CorsOrigins;
    let listed = CorsOrigins::List(vec!["https://proof.example.com".parse().unwrap()]);
    let router = api::app(AppState::with_options(
        Database::embedded(),
        Limits::default(),
        AppOptions {
            cors: listed,
            ..AppOptions::default()
        },
    ));
    let origin_of = |router: Router, origin: &'static str| async move {
        use tower::ServiceExt;
        let request = axum::http::Request::get("/v1/metals")
            .header("origin", origin)
            .body(axum::body::Body::empty())
            .unwrap();
        let r = router.oneshot(request).await.unwrap();
        r.headers()
            .get("access-control-allow-origin")
            .map(|v| v.to_str().unwrap().to_string())
    };
    assert_eq!(
        origin_of(router.clone(), "https://proof.example.com").await,
        Some("https://proof.example.com".to_string())
    );
    assert_eq!(origin_of(router, "https://evil.example.com").await, None);
    let off = api::app(AppState::with_options(
        Database::embedded(),
        Limits::default(),
        AppOptions {
            cors: CorsOrigins::None,
            ..AppOptions::default()
        },
    ));
    assert_eq!(origin_of(off, "https://proof.example.com").await, None);
}

#[tokio::test]
async fn answers_are_compressed_when_the_client_asks() {
    let a = app();
    let scan = json!({
        "material": {"metal": "au"}, "roughness": {"m": 0.2},
        "geometry": {"incidence_deg": 45, "observation_deg": {"start": 0, "stop": 89, "step": 1}},
        "wavelengths_nm": {"start": 400, "stop": 700, "step": 10}
    })
    .to_string();
    let plain = a.request("POST", "/v1/brdf", &[], scan.clone()).await;
    assert_eq!(plain.status, 200);
    assert_eq!(plain.header("content-encoding"), "");
    for encoding in ["gzip", "br", "zstd"] {
        let packed = a
            .request(
                "POST",
                "/v1/brdf",
                &[("accept-encoding", encoding)],
                scan.clone(),
            )
            .await;
        assert_eq!(packed.status, 200);
        assert_eq!(packed.header("content-encoding"), encoding);
        // Shortest round-trip decimals are dense text: about 2.3× for gzip.
        assert!(
            packed.body.len() * 2 < plain.body.len(),
            "{encoding}: {} bytes against {}",
            packed.body.len(),
            plain.body.len()
        );
    }
    // gzip decodes to the same document (up to the plan's timing).
    let packed = a
        .request("POST", "/v1/brdf", &[("accept-encoding", "gzip")], scan)
        .await;
    let mut text = String::new();
    flate2::read::GzDecoder::new(&packed.body[..])
        .read_to_string(&mut text)
        .unwrap();
    let (mut x, mut y): (Value, Value) = (
        serde_json::from_str(&text).unwrap(),
        serde_json::from_slice(&plain.body).unwrap(),
    );
    x["plan"]["compute_ms"] = json!(0);
    y["plan"]["compute_ms"] = json!(0);
    assert_eq!(x, y);
}

/// A handler with a defect.
async fn boom() -> &'static str {
    panic!("provoked by the test")
}

#[tokio::test]
async fn a_panic_is_a_json_500_and_the_connection_survives() {
    let state = AppState::new(Database::embedded(), Limits::default());
    let router = api::with_layers(Router::new().route("/boom", get(boom)), &state);
    let listener = tokio::net::TcpListener::bind("127.0.0.1:0").await.unwrap();
    let addr = listener.local_addr().unwrap();
    tokio::spawn(server::serve_router(
        listener,
        router,
        state.clone(),
        ServerOptions::default(),
        std::future::pending(),
    ));
    // One keep-alive connection for both requests.
    let client = reqwest::Client::builder()
        .pool_max_idle_per_host(1)
        .build()
        .unwrap();
    for id in ["boom-1", "boom-2"] {
        let r = client
            .get(format!("http://{addr}/boom"))
            .header("x-request-id", id)
            .send()
            .await
            .unwrap();
        assert_eq!(r.status(), 500);
        assert_eq!(r.headers()["x-request-id"], id);
        let body: Value = r.json().await.unwrap();
        assert_eq!(body["error"]["code"], "internal");
    }
    // The server still answers.
    let r = client
        .get(format!("http://{addr}/boom"))
        .send()
        .await
        .unwrap();
    assert_eq!(r.status(), 500);
    let metrics = state.metrics().encode();
    assert_eq!(
        sample(
            &metrics,
            "glint_http_requests_total",
            r#"method="GET",route="/boom",status="500""#
        ),
        3.0,
        "{metrics}"
    );
}

#[tokio::test]
async fn metrics_count_requests_and_evaluations() {
    let a = app();
    let before = a.request("GET", "/metrics", &[], "").await;
    assert_eq!(before.status, 200);
    assert!(before
        .header("content-type")
        .starts_with("application/openmetrics-text"));
    let text = before.text();
    for name in [
        "glint_http_requests_in_flight",
        "glint_evaluations_total",
        "glint_cache_lookups_total",
    ] {
        assert!(
            text.contains(&format!("# TYPE {}", name.trim_end_matches("_total"))),
            "{name}: {text}"
        );
    }
    let label = r#"method="POST",route="/v1/brdf",status="200""#;
    assert_eq!(sample(&text, "glint_http_requests_total", label), 0.0);
    // 3 geometries × 2 wavelengths of collimated light: 6 evaluations.
    let body = json!({
        "material": {"metal": "al"}, "roughness": {"m": 0.3},
        "geometry": [
            {"incidence_deg": 10, "observation_deg": 10},
            {"incidence_deg": 20, "observation_deg": 30},
            {"incidence_deg": 40, "observation_deg": 5, "azimuth_deg": 90}
        ],
        "wavelengths_nm": [450, 650]
    });
    for _ in 0..2 {
        assert_eq!(a.post("/v1/brdf", &body).await.0, 200);
    }
    assert_eq!(a.post("/v1/brdf", &json!({})).await.0, 422);
    let text = a.request("GET", "/metrics", &[], "").await.text();
    assert_eq!(sample(&text, "glint_http_requests_total", label), 2.0);
    assert_eq!(
        sample(
            &text,
            "glint_http_requests_total",
            r#"method="POST",route="/v1/brdf",status="422""#
        ),
        1.0
    );
    assert_eq!(sample(&text, "glint_evaluations_total", ""), 12.0);
    assert_eq!(
        sample(
            &text,
            "glint_http_request_duration_seconds_count",
            r#"route="/v1/brdf""#
        ),
        3.0
    );
    // An unknown path is one label, whatever the path.
    a.request("GET", "/no/such/1", &[], "").await;
    a.request("GET", "/no/such/2", &[], "").await;
    let text = a.request("GET", "/metrics", &[], "").await.text();
    assert_eq!(
        sample(
            &text,
            "glint_http_requests_total",
            r#"method="GET",route="unmatched",status="404""#
        ),
        2.0
    );
    // A colour request looks into the colour cache; the second one hits.
    let colour = json!({"material": {"metal": "au"}, "roughness": {"m": 0.3},
        "geometry": [{"incidence_deg": 45, "observation_deg": 0}]});
    assert_eq!(a.post("/v1/color", &colour).await.0, 200);
    let text = a.request("GET", "/metrics", &[], "").await.text();
    let hits = sample(
        &text,
        "glint_cache_lookups_total",
        r#"cache="colour",outcome="hit""#,
    );
    assert_eq!(a.post("/v1/color", &colour).await.0, 200);
    let text = a.request("GET", "/metrics", &[], "").await.text();
    assert!(
        sample(
            &text,
            "glint_cache_lookups_total",
            r#"cache="colour",outcome="hit""#
        ) > hits,
        "{text}"
    );
}

#[tokio::test]
async fn readiness_follows_the_server() {
    // A router that no server runs is not ready.
    let a = app();
    assert_eq!(
        a.get("/readyz").await,
        (503, json!({"status": "not_ready"}))
    );
    assert_eq!(a.get("/healthz").await.0, 200);
    let (addr, _) = serve_with(Limits::default(), ServerOptions::default()).await;
    let r = reqwest::get(format!("http://{addr}/readyz")).await.unwrap();
    assert_eq!(r.status(), 200);
}

#[tokio::test]
async fn a_declared_oversized_body_is_refused_before_it_is_sent() {
    let (addr, _) = serve_with(Limits::default(), ServerOptions::default()).await;
    // `Expect: 100-continue` with 10 GB declared: a 413 at once, never a
    // `100 Continue`.
    let answer = exchange(
        &addr,
        b"POST /v1/brdf HTTP/1.1\r\nhost: x\r\ncontent-type: application/json\r\ncontent-length: 10000000000\r\nexpect: 100-continue\r\n\r\n",
        Duration::from_secs(5),
    )
    .await;
    assert!(answer.starts_with("HTTP/1.1 413"), "{answer}");
    assert!(!answer.contains("100 Continue"), "{answer}");
    assert!(answer.contains("request_too_large"), "{answer}");
}

#[tokio::test]
async fn a_truncated_or_malformed_body_is_a_400_not_a_size_error() {
    let limits = Limits {
        body_timeout_s: 1.0,
        ..Limits::default()
    };
    let (addr, _) = serve_with(limits, ServerOptions::default()).await;
    // A chunked body with a chunk size that is not hexadecimal.
    let answer = exchange(
        &addr,
        b"POST /v1/brdf HTTP/1.1\r\nhost: x\r\ntransfer-encoding: chunked\r\n\r\nzz\r\n{}\r\n0\r\n\r\n",
        Duration::from_secs(5),
    )
    .await;
    assert!(answer.starts_with("HTTP/1.1 400"), "{answer}");
    assert!(answer.contains("invalid_body"), "{answer}");
    assert!(!answer.contains("exceeds"), "{answer}");
    // A body shorter than its declared length, left hanging: 408 once the
    // body time limit passes.
    let answer = exchange(
        &addr,
        b"POST /v1/brdf HTTP/1.1\r\nhost: x\r\ncontent-length: 100\r\n\r\n{\"material\"",
        Duration::from_secs(10),
    )
    .await;
    assert!(answer.starts_with("HTTP/1.1 408"), "{answer}");
    assert!(answer.contains("body_timeout"), "{answer}");
}

#[tokio::test]
async fn a_connection_that_sends_no_head_in_time_is_closed() {
    let options = ServerOptions {
        header_read_timeout: Duration::from_millis(300),
        ..ServerOptions::default()
    };
    let (addr, _) = serve_with(Limits::default(), options).await;
    // Half a request head, then nothing: closed by the server (within the
    // wait, far longer than the timeout) rather than kept.
    let mut stream = TcpStream::connect(&addr).await.unwrap();
    stream
        .write_all(b"GET /healthz HTTP/1.1\r\nho")
        .await
        .unwrap();
    let mut buf = Vec::new();
    let read = tokio::time::timeout(Duration::from_secs(10), stream.read_to_end(&mut buf)).await;
    assert!(read.is_ok(), "the half-sent request was kept open");
    // An idle keep-alive connection is closed the same way.
    let mut stream = TcpStream::connect(&addr).await.unwrap();
    stream
        .write_all(b"GET /healthz HTTP/1.1\r\nhost: x\r\n\r\n")
        .await
        .unwrap();
    let mut buf = Vec::new();
    let read = tokio::time::timeout(Duration::from_secs(10), stream.read_to_end(&mut buf)).await;
    assert!(read.is_ok(), "the idle keep-alive connection was kept open");
    assert!(String::from_utf8_lossy(&buf).starts_with("HTTP/1.1 200"));
}

#[tokio::test(flavor = "multi_thread", worker_threads = 2)]
async fn health_answers_while_hundreds_of_requests_are_half_sent() {
    let (addr, _) = serve_with(Limits::default(), ServerOptions::default()).await;
    let mut slow = Vec::new();
    for _ in 0..300 {
        let mut s = TcpStream::connect(&addr).await.unwrap();
        s.write_all(b"POST /v1/brdf HTTP/1.1\r\nhost: x\r\ncontent-le")
            .await
            .unwrap();
        slow.push(s);
    }
    let client = reqwest::Client::builder()
        .timeout(Duration::from_secs(5))
        .build()
        .unwrap();
    for _ in 0..5 {
        let r = client.get(format!("http://{addr}/healthz")).send().await;
        assert_eq!(r.map(|r| r.status().as_u16()).ok(), Some(200));
    }
    drop(slow);
}

#[tokio::test]
async fn connections_past_the_bound_are_refused_with_a_503() {
    let options = ServerOptions {
        max_connections: 4,
        ..ServerOptions::default()
    };
    let (addr, _) = serve_with(Limits::default(), options).await;
    let mut held = Vec::new();
    for _ in 0..4 {
        held.push(TcpStream::connect(&addr).await.unwrap());
    }
    // Give the server the time to accept them (it takes a slot on accept).
    let client = reqwest::Client::new();
    let mut refused = String::new();
    for _ in 0..50 {
        refused = exchange(
            &addr,
            b"GET /healthz HTTP/1.1\r\nhost: x\r\n\r\n",
            Duration::from_secs(5),
        )
        .await;
        if refused.starts_with("HTTP/1.1 503") {
            break;
        }
        tokio::time::sleep(Duration::from_millis(20)).await;
    }
    assert!(refused.starts_with("HTTP/1.1 503"), "{refused}");
    assert!(refused.contains("\"overloaded\""), "{refused}");
    // A slot freed is a slot for the next client.
    drop(held);
    let mut status = 0;
    for _ in 0..50 {
        if let Ok(r) = client.get(format!("http://{addr}/healthz")).send().await {
            status = r.status().as_u16();
            if status == 200 {
                break;
            }
        }
        tokio::time::sleep(Duration::from_millis(20)).await;
    }
    assert_eq!(status, 200);
}

#[tokio::test(flavor = "multi_thread", worker_threads = 2)]
async fn a_computation_stops_when_its_client_goes_away() {
    let (addr, state) = serve_with(Limits::default(), ServerOptions::default()).await;
    let body = long_scan().to_string();
    let mut stream = TcpStream::connect(&addr).await.unwrap();
    let head = format!(
        "POST /v1/brdf HTTP/1.1\r\nhost: x\r\ncontent-type: application/json\r\ncontent-length: {}\r\n\r\n",
        body.len()
    );
    stream.write_all(head.as_bytes()).await.unwrap();
    stream.write_all(body.as_bytes()).await.unwrap();
    let computing = |state: &AppState| {
        sample(
            &state.metrics().encode(),
            "glint_computations_in_flight",
            r#"lane="heavy""#,
        )
    };
    let deadline = Instant::now() + Duration::from_secs(60);
    while computing(&state) < 1.0 {
        assert!(Instant::now() < deadline, "the scan never started");
        tokio::time::sleep(Duration::from_millis(10)).await;
    }
    drop(stream);
    // The computation ends long before it would have (its cancel flag is
    // read at every geometry), and is counted as abandoned.
    while computing(&state) > 0.0 {
        assert!(Instant::now() < deadline, "the abandoned scan ran on");
        tokio::time::sleep(Duration::from_millis(10)).await;
    }
    let text = state.metrics().encode();
    assert_eq!(
        sample(
            &text,
            "glint_computations_cancelled_total",
            r#"reason="abandoned""#
        ),
        1.0,
        "{text}"
    );
}

/// `glint serve` on an ephemeral port with `args`; the child and its
/// address (read from its first log line).
fn spawn_server(args: &[&str]) -> (Child, String) {
    let mut child = Command::new(env!("CARGO_BIN_EXE_glint"))
        .args(["serve", "--bind", "127.0.0.1:0"])
        .args(args)
        .env("RUST_LOG", "info")
        .stderr(Stdio::piped())
        .stdout(Stdio::null())
        .spawn()
        .unwrap();
    let mut lines = BufReader::new(child.stderr.take().unwrap()).lines();
    let addr = loop {
        let line = lines.next().expect("the server exited").unwrap();
        assert!(
            !line.contains('\u{1b}'),
            "ANSI codes in a piped log: {line}"
        );
        if let Some(rest) = line.split("address=").nth(1) {
            break rest.split_whitespace().next().unwrap().to_string();
        }
    };
    // Keep draining the log so that the server never blocks on it.
    std::thread::spawn(move || for _ in lines {});
    (child, addr)
}

/// Waits for `child` to exit, at most `limit`: its exit code.
fn wait_exit(child: &mut Child, limit: Duration) -> Option<i32> {
    let deadline = Instant::now() + limit;
    while Instant::now() < deadline {
        if let Some(status) = child.try_wait().unwrap() {
            return status.code();
        }
        std::thread::sleep(Duration::from_millis(20));
    }
    let _ = child.kill();
    None
}

fn sigterm(child: &Child) {
    let status = Command::new("kill")
        .args(["-TERM", &child.id().to_string()])
        .status()
        .unwrap();
    assert!(status.success());
}

/// Polls `/metrics` of `addr` until a heavy computation runs.
async fn until_computing(client: &reqwest::Client, addr: &str) {
    let deadline = Instant::now() + Duration::from_secs(60);
    loop {
        let text = client
            .get(format!("http://{addr}/metrics"))
            .send()
            .await
            .unwrap()
            .text()
            .await
            .unwrap();
        if sample(&text, "glint_computations_in_flight", r#"lane="heavy""#) >= 1.0 {
            return;
        }
        assert!(Instant::now() < deadline, "the scan never started");
        tokio::time::sleep(Duration::from_millis(10)).await;
    }
}

/// POSTs [`long_scan`] to the server at `addr`: its status and body.
async fn send_long_scan(client: reqwest::Client, addr: String) -> (u16, String) {
    let r = client
        .post(format!("http://{addr}/v1/brdf"))
        .body(long_scan().to_string())
        .send()
        .await
        .unwrap();
    (r.status().as_u16(), r.text().await.unwrap())
}

#[tokio::test(flavor = "multi_thread", worker_threads = 2)]
async fn sigterm_lets_the_scan_in_flight_finish_then_exits_0() {
    let (mut child, addr) = spawn_server(&["--shutdown-grace", "120"]);
    let client = reqwest::Client::new();
    let scan = tokio::spawn(send_long_scan(client.clone(), addr.clone()));
    until_computing(&client, &addr).await;
    sigterm(&child);
    // The listener closes at once: new connections are refused.
    let deadline = Instant::now() + Duration::from_secs(10);
    while TcpStream::connect(&addr).await.is_ok() {
        assert!(Instant::now() < deadline, "still accepting after SIGTERM");
        tokio::time::sleep(Duration::from_millis(10)).await;
    }
    let (status, body) = scan.await.unwrap();
    assert_eq!(status, 200, "{body}");
    let code = tokio::task::spawn_blocking(move || wait_exit(&mut child, Duration::from_secs(30)))
        .await
        .unwrap();
    assert_eq!(code, Some(0));
}

#[tokio::test(flavor = "multi_thread", worker_threads = 2)]
async fn past_the_grace_the_scan_is_cancelled_with_a_503_and_the_process_exits_0() {
    let (mut child, addr) = spawn_server(&["--shutdown-grace", "0.2"]);
    let client = reqwest::Client::new();
    let scan = tokio::spawn(send_long_scan(client.clone(), addr.clone()));
    until_computing(&client, &addr).await;
    sigterm(&child);
    let (status, body) = scan.await.unwrap();
    let body: Value = serde_json::from_str(&body).unwrap();
    assert_eq!(status, 503, "{body}");
    assert_eq!(body["error"]["code"], "shutting_down");
    // Within the grace and the few seconds the cancelled answers have.
    let code = tokio::task::spawn_blocking(move || wait_exit(&mut child, Duration::from_secs(10)))
        .await
        .unwrap();
    assert_eq!(code, Some(0));
}

#[tokio::test]
async fn the_work_limit_is_what_finishes_within_the_time_limit() {
    // 1e6 evaluations allowed: a request estimated above is refused up
    // front, and the message says why.
    let a = app_with(Limits {
        max_work: 1e6,
        ..Limits::default()
    });
    let (status, body) = a
        .post(
            "/v1/brdf",
            &json!({
                "material": {"metal": "al"}, "roughness": {"m": 0.3},
                "geometry": {"incidence_deg": {"start": 0, "stop": 80, "step": 1}, "observation_deg": {"start": 0, "stop": 80, "step": 1}},
                "wavelengths_nm": {"start": 380, "stop": 780, "step": 1}
            }),
        )
        .await;
    assert_eq!(status, 413, "{body}");
    assert!(
        body["error"]["message"]
            .as_str()
            .unwrap()
            .contains("time limit"),
        "{body}"
    );
    let default = Limits::default();
    let threads = std::thread::available_parallelism().unwrap().get() as f64;
    assert_eq!(
        default.max_work,
        glint::api::limits::WORK_PER_THREAD_SECOND * threads * default.timeout_s
    );
}

/// Polls job `href` until it is no longer running: its last status, and
/// every progress seen (non-decreasing, in [0, 1]).
async fn until_finished(a: &impl Client, href: &str) -> (Value, Vec<f64>) {
    let deadline = Instant::now() + Duration::from_secs(120);
    let mut seen = Vec::new();
    loop {
        let (status, body) = a.get(href).await;
        assert_eq!(status, 200, "{body}");
        seen.push(body["progress"].as_f64().unwrap());
        if body["state"] != "running" {
            return (body, seen);
        }
        assert!(Instant::now() < deadline, "the job never finished");
        tokio::time::sleep(Duration::from_millis(20)).await;
    }
}

fn without_timing(mut v: Value) -> Value {
    v["plan"]["compute_ms"] = json!(0);
    v
}

#[tokio::test(flavor = "multi_thread", worker_threads = 2)]
async fn a_job_answers_202_then_its_state_then_the_same_answer() {
    let a = app();
    let scan = json!({
        "material": {"metal": "cu"}, "roughness": {"m": 0.15},
        "light": {"type": "point", "distance": 100, "sample_radius": 20},
        "geometry": {"incidence_deg": 30, "observation_deg": {"start": 0, "stop": 80, "step": 2}},
        "wavelengths_nm": [450, 550, 650]
    });
    let r = a
        .request(
            "POST",
            "/v1/brdf",
            &[("prefer", "respond-async")],
            scan.to_string(),
        )
        .await;
    assert_eq!(r.status, 202, "{}", r.text());
    assert_eq!(r.header("preference-applied"), "respond-async");
    let href = r.header("location").to_string();
    assert_eq!(r.json()["href"], href);
    assert!(href.starts_with("/v1/jobs/"), "{href}");
    let (status, seen) = until_finished(&a, &href).await;
    assert_eq!(status["state"], "succeeded", "{status}");
    assert_eq!(status["route"], "/v1/brdf");
    assert_eq!(status["progress"], 1.0);
    assert!(seen.windows(2).all(|w| w[0] <= w[1]), "{seen:?}");
    assert!(seen.iter().all(|p| (0.0..=1.0).contains(p)), "{seen:?}");
    let result = a.get(status["result"].as_str().unwrap()).await;
    assert_eq!(result.0, 200);
    assert_eq!(
        without_timing(result.1),
        without_timing(a.brdf(&scan).await)
    );
    // The format is the one the request negotiated.
    let r = a
        .request(
            "POST",
            "/v1/brdf?format=npy",
            &[("prefer", "respond-async")],
            scan.to_string(),
        )
        .await;
    let href = r.header("location").to_string();
    let (status, _) = until_finished(&a, &href).await;
    let npy = a
        .request("GET", status["result"].as_str().unwrap(), &[], "")
        .await;
    assert_eq!(npy.header("content-type"), "application/x-npy");
    assert!(npy.body.starts_with(b"\x93NUMPY"));
    assert!(!npy.header("x-glint-plan").is_empty());
}

#[tokio::test]
async fn a_colour_job_keeps_its_cgats_format() {
    let a = app();
    let body = json!({"material": {"metal": "au"}, "roughness": {"m": 0.3},
        "geometry": [{"incidence_deg": 45, "observation_deg": 0}]});
    let r = a
        .request(
            "POST",
            "/v1/color",
            &[
                ("prefer", "respond-async"),
                ("accept", "application/x-cgats"),
            ],
            body.to_string(),
        )
        .await;
    assert_eq!(r.status, 202);
    let (status, _) = until_finished(&a, r.header("location")).await;
    let result = a
        .request("GET", status["result"].as_str().unwrap(), &[], "")
        .await;
    assert!(result
        .header("content-type")
        .starts_with("application/x-cgats"));
    let direct = a
        .post_text("/v1/color", &body, Some("application/x-cgats"))
        .await;
    // The same document but for its CREATED time, which is the second each
    // was written in.
    let undated = |text: &str| -> Vec<String> {
        assert!(text.lines().any(|l| l.starts_with("CREATED")), "{text}");
        text.lines()
            .filter(|l| !l.starts_with("CREATED"))
            .map(str::to_string)
            .collect()
    };
    assert_eq!(undated(&result.text()), undated(&direct.2));
}

#[tokio::test]
async fn an_invalid_job_is_refused_at_once_and_unknown_jobs_are_404() {
    let a = app();
    let r = a
        .request(
            "POST",
            "/v1/brdf",
            &[("prefer", "respond-async")],
            json!({"material": {"metal": "zz"}}).to_string(),
        )
        .await;
    assert_eq!(r.status, 422, "{}", r.text());
    let (status, body) = a.get(&format!("/v1/jobs/{}", "0".repeat(32))).await;
    assert_eq!(status, 404);
    assert_eq!(body["error"]["code"], "unknown_job");
    // Not an id at all: the path parameter is invalid.
    let (status, body) = a.get("/v1/jobs/not-an-id").await;
    assert_eq!(status, 422, "{body}");
    assert_eq!(body["error"]["field"], "id");
    let r = a
        .request("DELETE", &format!("/v1/jobs/{}", "f".repeat(32)), &[], "")
        .await;
    assert_eq!(r.status, 404);
}

#[tokio::test(flavor = "multi_thread", worker_threads = 2)]
async fn a_deleted_job_stops_computing_and_is_gone() {
    let (addr, state) = serve_with(Limits::default(), ServerOptions::default()).await;
    let client = reqwest::Client::new();
    let r = client
        .post(format!("http://{addr}/v1/brdf"))
        .header("prefer", "respond-async")
        .body(long_scan().to_string())
        .send()
        .await
        .unwrap();
    assert_eq!(r.status(), 202);
    let href = r.headers()["location"].to_str().unwrap().to_string();
    until_computing(&client, &addr).await;
    let early = client
        .get(format!("http://{addr}{href}/result"))
        .send()
        .await
        .unwrap();
    assert_eq!(early.status(), 409);
    let body: Value = early.json().await.unwrap();
    assert_eq!(body["error"]["code"], "job_running");
    let gone = client
        .delete(format!("http://{addr}{href}"))
        .send()
        .await
        .unwrap();
    assert_eq!(gone.status(), 204);
    let after = client
        .get(format!("http://{addr}{href}"))
        .send()
        .await
        .unwrap();
    assert_eq!(after.status(), 404);
    // The computation ends long before it would have.
    let deadline = Instant::now() + Duration::from_secs(60);
    loop {
        let text = state.metrics().encode();
        if sample(&text, "glint_computations_in_flight", r#"lane="heavy""#) == 0.0 {
            assert_eq!(
                sample(
                    &text,
                    "glint_computations_cancelled_total",
                    r#"reason="abandoned""#
                ),
                1.0
            );
            break;
        }
        assert!(Instant::now() < deadline, "the deleted job ran on");
        tokio::time::sleep(Duration::from_millis(10)).await;
    }
}

#[tokio::test]
async fn a_job_may_ask_for_more_work_than_a_request() {
    let a = app_with(Limits {
        max_work: 5e3,
        ..Limits::default()
    });
    // 40 × 5 geometries × 41 wavelengths of collimated light: 8 200
    // evaluations, more than a request's 5 000 and less than a job's
    // 30 × 5 000 (a 30-minute limit against 60 s).
    let body = json!({
        "material": {"metal": "al"}, "roughness": {"m": 0.3},
        "geometry": {"incidence_deg": {"start": 0, "stop": 39, "step": 1}, "observation_deg": {"start": 0, "stop": 4, "step": 1}},
        "wavelengths_nm": {"start": 400, "stop": 800, "step": 10}
    });
    assert_eq!(a.post("/v1/brdf", &body).await.0, 413);
    let r = a
        .request(
            "POST",
            "/v1/brdf",
            &[("prefer", "respond-async")],
            body.to_string(),
        )
        .await;
    assert_eq!(r.status, 202, "{}", r.text());
    let (status, _) = until_finished(&a, r.header("location")).await;
    assert_eq!(status["state"], "succeeded", "{status}");
}

#[tokio::test]
async fn with_api_keys_v1_needs_one_and_the_probes_stay_open() {
    use glint::api::auth::ApiKeys;
    let keys = ApiKeys::parse("# ops\nprint-room-key-0001\nproof-station-key-02\n").unwrap();
    let router = api::app(AppState::with_options(
        Database::embedded(),
        Limits::default(),
        AppOptions {
            api_keys: Some(keys),
            ..AppOptions::default()
        },
    ));
    let call = |router: Router,
                method: &'static str,
                path: &'static str,
                auth: Option<&'static str>| async move {
        use tower::ServiceExt;
        let mut r = axum::http::Request::builder().method(method).uri(path);
        if let Some(a) = auth {
            r = r.header("authorization", a);
        }
        if method == "OPTIONS" {
            r = r
                .header("origin", "https://proof.example.com")
                .header("access-control-request-method", "POST");
        }
        router
            .oneshot(r.body(axum::body::Body::empty()).unwrap())
            .await
            .unwrap()
    };
    let r = call(router.clone(), "GET", "/v1/metals", None).await;
    assert_eq!(r.status(), 401);
    assert!(r.headers()["www-authenticate"]
        .to_str()
        .unwrap()
        .starts_with("Bearer"));
    assert!(r.headers().contains_key("x-request-id"));
    let r = call(
        router.clone(),
        "GET",
        "/v1/metals",
        Some("Bearer print-room-key-0002"),
    )
    .await;
    assert_eq!(r.status(), 401);
    for key in ["Bearer print-room-key-0001", "Bearer proof-station-key-02"] {
        let r = call(router.clone(), "GET", "/v1/metals", Some(key)).await;
        assert_eq!(r.status(), 200, "{key}");
    }
    for open in ["/healthz", "/readyz", "/metrics", "/openapi.yaml"] {
        let r = call(router.clone(), "GET", open, None).await;
        assert_ne!(r.status(), 401, "{open}");
    }
    // A browser's preflight carries no credentials: it is answered.
    let r = call(router.clone(), "OPTIONS", "/v1/brdf", None).await;
    assert_eq!(r.status(), 200);
    // The refusals are counted like any answer.
    let r = call(router, "GET", "/metrics", None).await;
    let text = String::from_utf8(
        axum::body::to_bytes(r.into_body(), usize::MAX)
            .await
            .unwrap()
            .to_vec(),
    )
    .unwrap();
    assert_eq!(
        sample(
            &text,
            "glint_http_requests_total",
            r#"method="GET",route="/v1/metals",status="401""#
        ),
        2.0
    );
}

#[test]
fn a_bad_key_file_stops_the_server_with_a_clear_message() {
    let dir = std::env::temp_dir().join(format!("glint-keys-{}", std::process::id()));
    std::fs::create_dir_all(&dir).unwrap();
    let file = dir.join("keys");
    std::fs::write(&file, "# nothing but a comment\n").unwrap();
    let out = Command::new(env!("CARGO_BIN_EXE_glint"))
        .args(["serve", "--bind", "127.0.0.1:0", "--api-key-file"])
        .arg(&file)
        .output()
        .unwrap();
    assert_eq!(out.status.code(), Some(2));
    let stderr = String::from_utf8_lossy(&out.stderr);
    assert!(
        stderr.contains("--api-key-file") && stderr.contains("no key"),
        "{stderr}"
    );
    std::fs::remove_dir_all(&dir).unwrap();
}
