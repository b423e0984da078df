//! The HTTP shell (openapi/glint.yaml): routes, shared state, the layers
//! every answer passes through. Handlers only read the body, validate it
//! into core types ([`request`]), run the engine on a blocking thread
//! ([`mod@compute`]), and serialise the result.
//!
//! Routes: `GET /healthz`, `GET /readyz`, `GET /metrics`, `GET /v1/metals`,
//! `GET /v1/metals/{id}`, `POST /v1/brdf`, `POST /v1/color`,
//! `POST /v1/multiangle`, `POST /v1/difference`, `GET /openapi.yaml`, and
//! the web page over them: `GET /`, `GET /page.js`, `GET /page.css`
//! ([`page`]).
//!
//! Layers, outermost first ([`with_layers`]): a request id (the client's
//! `x-request-id`, or a new UUID) returned on the answer; one trace line per
//! request in a span that carries the id; CORS; negotiated compression;
//! `X-Content-Type-Options: nosniff`; the request metrics; panics caught
//! into a JSON 500; the API keys of `/v1/*` ([`auth`], when configured).

pub mod auth;
pub mod coating;
pub mod color;
pub mod compute;
pub mod difference;
pub mod error;
pub mod fit;
pub mod jobs;
pub mod json;
pub mod limits;
pub mod metrics;
mod negotiate;
pub mod page;
pub mod render;
pub mod request;
pub mod response;

use std::convert::Infallible;
use std::future::Future;
use std::pin::Pin;
use std::sync::atomic::AtomicBool;
use std::sync::Arc;
use std::task::{Context, Poll};
use std::time::Duration;

use axum::body::Body;
use axum::extract::{FromRequestParts, MatchedPath, Path, Request};
use axum::http::{header, HeaderName, HeaderValue, Method, StatusCode};
use axum::response::{IntoResponse, Response};
use axum::routing::{delete_service, get, get_service, post_service, MethodRouter};
use axum::{Json, Router};
use tower::ServiceBuilder;
use tower_http::catch_panic::CatchPanicLayer;
use tower_http::compression::CompressionLayer;
use tower_http::cors::{AllowOrigin, CorsLayer};
use tower_http::request_id::{MakeRequestUuid, PropagateRequestIdLayer, SetRequestIdLayer};
use tower_http::set_header::SetResponseHeaderLayer;
use tower_http::trace::TraceLayer;
use tower_http::validate_request::ValidateRequestHeaderLayer;

use tower_service::Service;

use crate::engine::FitCache;
use crate::spectral::Database;
use compute::{compute, read_body, Lane, Lanes, Lifecycle};
pub use error::ApiError;
pub use limits::Limits;
use negotiate::{negotiate, wants_npy};

/// The OpenAPI document, served at `/openapi.yaml`.
pub const OPENAPI_YAML: &str = include_str!("../../openapi/glint.yaml");

/// The request-id header, honoured when a client sends one.
static X_REQUEST_ID: HeaderName = HeaderName::from_static("x-request-id");

/// Which origins a browser may call the API from (CORS).
#[derive(Debug, Clone, PartialEq, Eq, Default)]
pub enum CorsOrigins {
    /// Any origin (`Access-Control-Allow-Origin: *`): the API takes no
    /// cookies or credentials, so a page on any origin can do no more than
    /// a client outside a browser can.
    #[default]
    Any,
    /// Only these origins (`scheme://host[:port]`).
    List(Vec<HeaderValue>),
    /// No CORS headers: browsers refuse cross-origin calls.
    None,
}

/// The server's state: the metal database, the limits, the compute lanes,
/// the colour cache, the fast path's fits of F, the metrics and the
/// lifecycle. Aligned to a cache line
/// so that the reference count of its [`AppState`] handles, which each
/// request writes, shares no line with the fields that requests on other
/// cores read.
#[repr(align(64))]
pub struct Shared {
    /// Metals (embedded plus `--data`).
    pub db: Database,
    /// Request limits.
    pub limits: Limits,
    /// Bounds the computations running at once, in two lanes, so that heavy
    /// requests queue instead of oversubscribing the CPU pool and cheap
    /// ones do not queue behind them.
    lanes: Lanes,
    /// What repeated colour requests share (weights, needed wavelengths,
    /// a metal's terms), bounded ([`crate::color::cache`]).
    colors: color::ColorCache,
    /// The fast path's fits of F, kept across requests, bounded
    /// ([`crate::engine::FitCache`]).
    fits: FitCache,
    /// What `/metrics` reports.
    metrics: Arc<metrics::Metrics>,
    /// Readiness, and the cancellation at the end of a shutdown.
    pub lifecycle: Lifecycle,
    /// Which origins may call from a browser.
    cors: CorsOrigins,
    /// Computations answered later (`Prefer: respond-async`).
    jobs: jobs::Jobs,
    /// The keys `/v1/*` requires, if any.
    api_keys: Option<auth::ApiKeys>,
}

/// How a server's routes behave beyond its limits.
#[derive(Debug, Clone, Default)]
pub struct AppOptions {
    /// Which origins may call from a browser.
    pub cors: CorsOrigins,
    /// The keys `/v1/*` requires (`None`: open).
    pub api_keys: Option<auth::ApiKeys>,
}

/// A handle to the server's [`Shared`] state, freed with the last handle
/// (tests build many states; none outlives its router). A request makes
/// one copy of it: the router's copy of the route's service.
#[derive(Clone)]
pub struct AppState(Arc<Shared>);

impl AppState {
    /// State over `db` with `limits`, any CORS origin, no API key.
    pub fn new(db: Database, limits: Limits) -> Self {
        Self::with_options(db, limits, AppOptions::default())
    }

    /// State over `db` with `limits` and `options`.
    pub fn with_options(db: Database, limits: Limits, options: AppOptions) -> Self {
        let colors = color::ColorCache::new();
        let fits = FitCache::new();
        let metrics = Arc::new(metrics::Metrics::new(vec![colors.stats(), fits.stats()]));
        AppState(Arc::new(Shared {
            db,
            limits,
            lanes: Lanes::new(),
            colors,
            fits,
            metrics,
            lifecycle: Lifecycle::default(),
            cors: options.cors,
            jobs: jobs::Jobs::new(jobs::JobLimits::default()),
            api_keys: options.api_keys,
        }))
    }

    /// The metrics (also served at `/metrics`).
    pub fn metrics(&self) -> &metrics::Metrics {
        &self.metrics
    }
}

impl std::ops::Deref for AppState {
    type Target = Shared;

    fn deref(&self) -> &Shared {
        &self.0
    }
}

/// A route that needs the state: `async fn(AppState, Request)` with a copy
/// of the state, as a tower service. Axum clones a route's service for each
/// request and calls that copy once; `call` moves its state into the
/// handler instead of cloning it again (as axum's `State` extractor would).
#[derive(Clone)]
struct Endpoint<F> {
    /// `None` once called.
    state: Option<AppState>,
    handler: F,
}

impl<F> Endpoint<F> {
    fn new(state: &AppState, handler: F) -> Self {
        Endpoint {
            state: Some(state.clone()),
            handler,
        }
    }
}

impl<F, Fut, R> Service<Request> for Endpoint<F>
where
    F: FnOnce(AppState, Request) -> Fut + Clone + Send + 'static,
    Fut: Future<Output = R> + Send + 'static,
    R: IntoResponse,
{
    type Response = Response;
    type Error = Infallible;
    type Future = Pin<Box<dyn Future<Output = Result<Response, Infallible>> + Send>>;

    fn poll_ready(&mut self, _: &mut Context<'_>) -> Poll<Result<(), Infallible>> {
        Poll::Ready(Ok(()))
    }

    fn call(&mut self, request: Request) -> Self::Future {
        let (state, handler) = (self.state.take(), self.handler.clone());
        Box::pin(async move {
            Ok(match state {
                Some(state) => handler(state, request).await.into_response(),
                // Axum calls each copy once.
                None => {
                    tracing::error!("a route's service was called twice");
                    ApiError::internal().into_response()
                }
            })
        })
    }
}

/// Every route the service answers, as (method, path template). The router
/// is built from this table, so it is also the list the OpenAPI document is
/// checked against.
pub const ROUTES: [(&str, &str); 18] = [
    ("GET", "/"),
    ("GET", "/page.js"),
    ("GET", "/page.css"),
    ("GET", "/healthz"),
    ("GET", "/readyz"),
    ("GET", "/metrics"),
    ("GET", "/openapi.yaml"),
    ("GET", "/v1/metals"),
    ("GET", "/v1/metals/{id}"),
    ("POST", "/v1/brdf"),
    ("POST", "/v1/color"),
    ("POST", "/v1/multiangle"),
    ("POST", "/v1/difference"),
    ("POST", "/v1/render"),
    ("POST", "/v1/fit"),
    ("GET", "/v1/jobs/{id}"),
    ("DELETE", "/v1/jobs/{id}"),
    ("GET", "/v1/jobs/{id}/result"),
];

/// The route of `method` and `path`.
fn handler(method: &str, path: &str, state: &AppState) -> MethodRouter {
    match (method, path) {
        ("GET", "/") => get(page::index),
        ("GET", "/page.js") => get(page::script),
        ("GET", "/page.css") => get(page::style),
        ("GET", "/healthz") => get(healthz),
        ("GET", "/readyz") => get_service(Endpoint::new(state, readyz)),
        ("GET", "/metrics") => get_service(Endpoint::new(state, metrics::metrics)),
        ("GET", "/openapi.yaml") => get(openapi),
        ("GET", "/v1/metals") => get_service(Endpoint::new(state, list_metals)),
        ("GET", "/v1/metals/{id}") => get_service(Endpoint::new(state, get_metal)),
        ("POST", "/v1/brdf") => post_service(Endpoint::new(state, brdf)),
        ("POST", "/v1/color") => post_service(Endpoint::new(state, color)),
        ("POST", "/v1/multiangle") => post_service(Endpoint::new(state, multiangle)),
        ("POST", "/v1/difference") => post_service(Endpoint::new(state, difference)),
        ("POST", "/v1/render") => post_service(Endpoint::new(state, render)),
        ("POST", "/v1/fit") => post_service(Endpoint::new(state, fit_route)),
        ("GET", "/v1/jobs/{id}") => get_service(Endpoint::new(state, jobs::status)),
        ("DELETE", "/v1/jobs/{id}") => delete_service(Endpoint::new(state, jobs::delete)),
        ("GET", "/v1/jobs/{id}/result") => get_service(Endpoint::new(state, jobs::result)),
        _ => unreachable!("ROUTES lists {method} {path} without a handler"),
    }
}

/// The application router, with its layers.
pub fn app(state: AppState) -> Router {
    let routes = ROUTES
        .iter()
        .fold(Router::new(), |router, &(method, path)| {
            router.route(path, handler(method, path, &state))
        })
        .fallback(not_found)
        .method_not_allowed_fallback(method_not_allowed);
    with_layers(routes, &state)
}

/// `router` under the layers every answer of the service passes through
/// (see the module documentation). Tests use it to put a route of their
/// own under the same layers.
pub fn with_layers(router: Router, state: &AppState) -> Router {
    let trace = TraceLayer::new_for_http()
        .make_span_with(|request: &Request| {
            let route = request
                .extensions()
                .get::<MatchedPath>()
                .map_or("unmatched", |p| p.as_str());
            let id = request
                .headers()
                .get(&X_REQUEST_ID)
                .and_then(|v| v.to_str().ok())
                .unwrap_or("");
            tracing::info_span!("request", method = %request.method(), route, request_id = id)
        })
        .on_request(())
        .on_response(log_answer)
        .on_body_chunk(())
        .on_eos(())
        .on_failure(());
    let layers = ServiceBuilder::new()
        .layer(SetRequestIdLayer::new(
            X_REQUEST_ID.clone(),
            MakeRequestUuid,
        ))
        .layer(PropagateRequestIdLayer::new(X_REQUEST_ID.clone()))
        .layer(trace)
        .option_layer(cors_layer(&state.cors))
        .layer(CompressionLayer::new())
        .layer(SetResponseHeaderLayer::if_not_present(
            header::X_CONTENT_TYPE_OPTIONS,
            HeaderValue::from_static("nosniff"),
        ))
        .layer(axum::middleware::from_fn_with_state(
            state.metrics.clone(),
            metrics::record,
        ))
        .layer(CatchPanicLayer::custom(panicked));
    // Innermost, on the routes themselves.
    let router = match &state.api_keys {
        Some(keys) => router.layer(ValidateRequestHeaderLayer::custom(keys.clone())),
        None => router,
    };
    router.layer(layers)
}

/// The request's one log line, in its span (method, route, request id):
/// the status and the latency to the answer's head, in µs.
fn log_answer<B>(response: &axum::http::Response<B>, latency: Duration, _: &tracing::Span) {
    let status = response.status().as_u16();
    let latency_us = latency.as_micros() as u64;
    if response.status().is_server_error() {
        tracing::error!(status, latency_us, "answered");
    } else {
        tracing::info!(status, latency_us, "answered");
    }
}

/// The CORS layer of `origins` (none for [`CorsOrigins::None`]).
fn cors_layer(origins: &CorsOrigins) -> Option<CorsLayer> {
    let allow = match origins {
        CorsOrigins::Any => AllowOrigin::any(),
        CorsOrigins::List(list) => AllowOrigin::list(list.iter().cloned()),
        CorsOrigins::None => return None,
    };
    Some(
        CorsLayer::new()
            .allow_origin(allow)
            .allow_methods([Method::GET, Method::POST, Method::DELETE])
            .allow_headers([
                header::CONTENT_TYPE,
                header::ACCEPT,
                header::AUTHORIZATION,
                X_REQUEST_ID.clone(),
                HeaderName::from_static("prefer"),
            ])
            .expose_headers([
                X_REQUEST_ID.clone(),
                header::LOCATION,
                header::RETRY_AFTER,
                HeaderName::from_static("x-glint-wavelengths-nm"),
                HeaderName::from_static("x-glint-plan"),
            ])
            .max_age(Duration::from_secs(3600)),
    )
}

/// A panic in a handler: logged (in the request's span, so with its id)
/// and answered as a JSON 500.
fn panicked(cause: Box<dyn std::any::Any + Send + 'static>) -> Response {
    let message = cause
        .downcast_ref::<&str>()
        .map(|s| s.to_string())
        .or_else(|| cause.downcast_ref::<String>().cloned())
        .unwrap_or_else(|| "a panic without a message".to_string());
    tracing::error!(cause = message, "handler panicked");
    ApiError::internal().into_response()
}

async fn healthz() -> Json<serde_json::Value> {
    Json(serde_json::json!({"status": "ok"}))
}

/// Ready while the server accepts traffic; 503 while starting and draining.
async fn readyz(state: AppState, _: Request) -> Response {
    if state.lifecycle.is_ready() {
        Json(serde_json::json!({"status": "ready"})).into_response()
    } else {
        (
            StatusCode::SERVICE_UNAVAILABLE,
            Json(serde_json::json!({"status": "not_ready"})),
        )
            .into_response()
    }
}

async fn openapi() -> Response {
    ([(header::CONTENT_TYPE, "application/yaml")], OPENAPI_YAML).into_response()
}

async fn not_found(request: Request) -> ApiError {
    ApiError::not_found(format!(
        "no route for {} {}; see /openapi.yaml for the routes",
        request.method(),
        request.uri().path()
    ))
}

async fn method_not_allowed(request: Request) -> ApiError {
    ApiError {
        status: StatusCode::METHOD_NOT_ALLOWED,
        code: "method_not_allowed",
        message: format!(
            "{} is not allowed on {}",
            request.method(),
            request.uri().path()
        ),
        field: None,
    }
}

async fn list_metals(state: AppState, _: Request) -> Json<serde_json::Value> {
    let metals: Vec<_> = state
        .db
        .iter()
        .map(|t| response::metal_summary(t))
        .collect();
    Json(serde_json::json!({ "metals": metals }))
}

async fn get_metal(state: AppState, request: Request) -> Result<Response, ApiError> {
    let (mut parts, _) = request.into_parts();
    let id = match Path::<String>::from_request_parts(&mut parts, &state).await {
        Ok(Path(id)) => id,
        Err(rejection) => return Ok(rejection.into_response()),
    };
    let table = state.db.get(&id).ok_or_else(|| ApiError {
        status: StatusCode::NOT_FOUND,
        code: "unknown_metal",
        message: format!(
            "unknown metal '{id}'; known ids: {}",
            state.db.ids().collect::<Vec<_>>().join(", ")
        ),
        field: None,
    })?;
    Ok(Json(response::metal_detail(table)).into_response())
}

/// The body of a request under the state's limits ([`read_body`]).
async fn body_of(
    state: &AppState,
    headers: &axum::http::HeaderMap,
    body: Body,
) -> Result<axum::body::Bytes, ApiError> {
    read_body(
        headers,
        body,
        state.limits.max_body_bytes,
        state.limits.body_timeout_s,
    )
    .await
}

// The handlers take the whole request: the `HeaderMap` and `Uri`
// extractors would clone them.
async fn brdf(state: AppState, request: Request) -> Result<Response, ApiError> {
    let (parts, body) = request.into_parts();
    let npy = wants_npy(&parts.headers, &parts.uri)?;
    let bytes = body_of(&state, &parts.headers, body).await?;
    if jobs::prefers_async(&parts.headers) {
        return jobs::submit_brdf(state, bytes, npy).await;
    }
    let metrics = state.metrics.clone();
    // A small body is parsed here, to learn its lane; a large one on the
    // heavy lane, off the runtime.
    let answer = if bytes.len() <= INLINE_BODY_BYTES {
        let prepared = response::prepare_brdf(&bytes, &state.db, &state.limits, npy)?;
        let lane = Lane::of_work(prepared.work());
        let limit_s = state.limits.timeout_s;
        compute(state, lane, "/v1/brdf", limit_s, move |s, cancel| {
            prepared.answer(&s.fits, &s.limits, cancel)
        })
        .await?
    } else {
        let limit_s = state.limits.timeout_s;
        compute(state, Lane::Heavy, "/v1/brdf", limit_s, move |s, cancel| {
            response::brdf_answer(&s.fits, &bytes, &s.db, &s.limits, npy, cancel)
        })
        .await?
    };
    metrics.evaluated(answer.evaluations());
    let headers = brdf_headers(&answer);
    // Small answers in one piece (with a length); large ones streamed, each
    // chunk serialised as the client takes it, so that the text of a scan
    // is never built whole.
    let body = if answer.is_small() {
        Body::from(answer.into_bytes())
    } else {
        let chunks = answer
            .into_chunks()
            .map(|c| Ok::<_, std::convert::Infallible>(axum::body::Bytes::from(c)));
        Body::from_stream(futures_util::stream::iter(chunks))
    };
    let mut response = body.into_response();
    response.headers_mut().extend(headers);
    Ok(response)
}

/// The headers of a /v1/brdf answer: its content type and, for `.npy`, the
/// wavelengths and the plan.
fn brdf_headers(answer: &response::BrdfDocument) -> Vec<(HeaderName, HeaderValue)> {
    if !answer.is_npy() {
        return vec![(
            header::CONTENT_TYPE,
            HeaderValue::from_static("application/json"),
        )];
    }
    let wavelengths = answer
        .wavelengths_nm()
        .iter()
        .map(f64::to_string)
        .collect::<Vec<_>>()
        .join(",");
    let plan = serde_json::to_string(answer.plan()).unwrap_or_default();
    let mut headers = vec![(
        header::CONTENT_TYPE,
        HeaderValue::from_static("application/x-npy"),
    )];
    // Numbers, and JSON with every non-ASCII character escaped: both are
    // visible ASCII, which a header value always accepts.
    for (name, value) in [
        ("x-glint-wavelengths-nm", wavelengths),
        ("x-glint-plan", ascii_json(&plan)),
    ] {
        match HeaderValue::from_str(&value) {
            Ok(v) => headers.push((HeaderName::from_static(name), v)),
            Err(e) => tracing::error!(cause = %e, name, "npy response header"),
        }
    }
    headers
}

/// JSON text with every non-ASCII character as a `\\uXXXX` escape (still
/// the same JSON value).
fn ascii_json(json: &str) -> String {
    let mut out = String::with_capacity(json.len());
    for c in json.chars() {
        if c.is_ascii() {
            out.push(c);
        } else {
            let mut units = [0u16; 2];
            for unit in c.encode_utf16(&mut units) {
                out.push_str(&format!("\\u{unit:04x}"));
            }
        }
    }
    out
}

/// The media type of a colour answer in `format`.
fn content_type(format: color::Format) -> &'static str {
    match format {
        color::Format::Json => "application/json",
        color::Format::Cgats => "application/x-cgats; charset=utf-8",
        color::Format::Cxf => "application/xml; charset=utf-8",
    }
}

fn formatted(body: Vec<u8>, format: color::Format) -> Response {
    ([(header::CONTENT_TYPE, content_type(format))], body).into_response()
}

/// Requests whose body is at most this long are parsed on the async runtime
/// (a few tens of µs at most) to learn their size.
const INLINE_BODY_BYTES: usize = 16 << 10;
/// Requests needing at most this many evaluations (geometries × wavelengths ×
/// quadrature points; about 0.2 ms) are answered right there: handing them to
/// the blocking pool costs more than computing them. Anything larger runs off
/// the runtime.
const INLINE_WORK: f64 = 2e4;

/// Prepares a colour request (`/v1/color` or `/v1/multiangle`).
type PrepareColor = fn(
    &[u8],
    &Database,
    &Limits,
    color::Format,
    &color::ColorCache,
) -> Result<color::PreparedColor, ApiError>;

async fn color_like(
    state: AppState,
    request: Request,
    prepare: PrepareColor,
    route: &'static str,
) -> Result<Response, ApiError> {
    let (parts, body) = request.into_parts();
    let format = negotiate(&parts.headers, &parts.uri)?;
    let bytes = body_of(&state, &parts.headers, body).await?;
    if jobs::prefers_async(&parts.headers) {
        return jobs::submit_color(state, bytes, format, prepare, route).await;
    }
    let (out, format) = if bytes.len() <= INLINE_BODY_BYTES {
        let prepared = prepare(&bytes, &state.db, &state.limits, format, &state.colors)?;
        let work = prepared.work(&state.limits);
        if work <= INLINE_WORK {
            prepared.answer(
                &state.colors,
                &state.fits,
                &state.limits,
                &AtomicBool::new(false),
            )?
        } else {
            let limit_s = state.limits.timeout_s;
            compute(
                state,
                Lane::of_work(work),
                route,
                limit_s,
                move |s, cancel| prepared.answer(&s.colors, &s.fits, &s.limits, cancel),
            )
            .await?
        }
    } else {
        let limit_s = state.limits.timeout_s;
        compute(state, Lane::Heavy, route, limit_s, move |s, cancel| {
            prepare(&bytes, &s.db, &s.limits, format, &s.colors)?
                .answer(&s.colors, &s.fits, &s.limits, cancel)
        })
        .await?
    };
    Ok(formatted(out, format))
}

async fn color(state: AppState, request: Request) -> Result<Response, ApiError> {
    color_like(state, request, color::prepare_color, "/v1/color").await
}

async fn multiangle(state: AppState, request: Request) -> Result<Response, ApiError> {
    color_like(state, request, color::prepare_multiangle, "/v1/multiangle").await
}

async fn difference(state: AppState, request: Request) -> Result<Response, ApiError> {
    let (parts, body) = request.into_parts();
    let bytes = body_of(&state, &parts.headers, body).await?;
    // A pair costs well under a microsecond: always cheap.
    let limit_s = state.limits.timeout_s;
    let out = compute(
        state,
        Lane::Light,
        "/v1/difference",
        limit_s,
        move |_, _| difference::difference_response(&bytes),
    )
    .await?;
    Ok(formatted(out, color::Format::Json))
}

/// `POST /v1/render`: the picture as PNG (default), or `?format=npy` linear
/// XYZ, `?format=npy&aov=geometry` the first light's geometry per pixel;
/// the plan in `X-Glint-Plan`.
async fn render(state: AppState, request: Request) -> Result<Response, ApiError> {
    let (parts, body) = request.into_parts();
    let format = negotiate::render_format(&parts.headers, &parts.uri)?;
    let aov = parts
        .uri
        .query()
        .unwrap_or("")
        .split('&')
        .find_map(|p| p.strip_prefix("aov="));
    let answer = match (format, aov) {
        (negotiate::RenderFormat::Png, None) => render::Answer::Png,
        (negotiate::RenderFormat::Npy, None) => render::Answer::Xyz,
        (negotiate::RenderFormat::Npy, Some("geometry")) => render::Answer::Geometry,
        (_, Some(other)) => {
            return Err(ApiError::invalid(
                "aov",
                format!("unknown aov '{other}'; allowed: geometry, with format=npy"),
            ))
        }
    };
    let bytes = body_of(&state, &parts.headers, body).await?;
    let limit_s = state.limits.timeout_s;
    let rendered = compute(
        state,
        Lane::Heavy,
        "/v1/render",
        limit_s,
        move |s, cancel| {
            render::parse_render(&bytes, &s.db, &s.limits, answer, cancel)?.answer(
                &s.fits,
                cancel,
                s.limits.timeout_s,
            )
        },
    )
    .await?;
    let plan = serde_json::to_string(&rendered.plan).unwrap_or_default();
    let mut response = Body::from(rendered.body).into_response();
    let headers = response.headers_mut();
    headers.insert(
        header::CONTENT_TYPE,
        HeaderValue::from_static(rendered.content_type),
    );
    if let Ok(plan) = HeaderValue::from_str(&plan) {
        headers.insert(HeaderName::from_static("x-glint-plan"), plan);
    }
    Ok(response)
}

/// `POST /v1/fit`: a JSON request, or a CGATS (`application/x-cgats`) or
/// CxF3 (`application/xml`, `text/xml`) document of measurements with the
/// rest of the request in `?request=`.
async fn fit_route(state: AppState, request: Request) -> Result<Response, ApiError> {
    let (parts, body) = request.into_parts();
    let media = parts
        .headers
        .get(header::CONTENT_TYPE)
        .and_then(|v| v.to_str().ok())
        .map(|v| {
            v.split(';')
                .next()
                .unwrap_or("")
                .trim()
                .to_ascii_lowercase()
        });
    let document = match media.as_deref() {
        Some("application/x-cgats") => Some("cgats"),
        Some("application/xml" | "text/xml") => Some("cxf"),
        _ => None,
    };
    let query = parts.uri.query().map(str::to_string);
    let bytes = body_of(&state, &parts.headers, body).await?;
    let limit_s = state.limits.timeout_s;
    let out = compute(state, Lane::Heavy, "/v1/fit", limit_s, move |s, cancel| {
        let body = match document {
            Some(format) => fit::FitBody::Document {
                format,
                text: &bytes,
                query: query.as_deref(),
            },
            None => fit::FitBody::Json(&bytes),
        };
        fit::fit_response(body, &s.db, &s.limits, &s.colors, &s.fits, cancel)
    })
    .await?;
    Ok(formatted(out, color::Format::Json))
}

#[cfg(test)]
mod tests {
    use super::*;
    use axum::body::Bytes;
    use tower::ServiceExt;

    /// A request in flight holds copies of the state (its route's), and
    /// none once answered: nothing leaks per request.
    #[tokio::test]
    async fn a_request_holds_the_state_only_while_in_flight() {
        let state = AppState::new(Database::embedded(), Limits::default());
        let router = app(state.clone());
        let idle = Arc::strong_count(&state.0);
        // A body that arrives when the test sends it: until then the
        // handler waits for it, holding its copy.
        let (tx, rx) = tokio::sync::mpsc::channel::<Result<Bytes, std::io::Error>>(1);
        let chunks = futures_util::stream::unfold(rx, |mut rx| async move {
            rx.recv().await.map(|chunk| (chunk, rx))
        });
        let request = Request::post("/v1/difference")
            .body(Body::from_stream(chunks))
            .unwrap();
        let answer = tokio::spawn(router.clone().oneshot(request));
        for _ in 0..1000 {
            if Arc::strong_count(&state.0) > idle {
                break;
            }
            tokio::task::yield_now().await;
        }
        assert!(Arc::strong_count(&state.0) > idle);
        let body = r#"{"pairs": [{"lab1": [50, 0, 0], "lab2": [50, 0, 0]}]}"#;
        tx.send(Ok(Bytes::from(body))).await.unwrap();
        drop(tx);
        let response = answer.await.unwrap().unwrap();
        assert_eq!(response.status(), StatusCode::OK);
        assert_eq!(Arc::strong_count(&state.0), idle);
    }
}
