//! The command line: `glint serve` and `glint eval brdf`.

use std::io::{Read, Write};
use std::net::SocketAddr;
use std::path::PathBuf;
use std::sync::atomic::AtomicBool;
use std::time::Duration;

use axum::http::HeaderValue;
use clap::{Args, Parser, Subcommand, ValueEnum};

use crate::api::auth::ApiKeys;
use crate::api::{self, AppOptions, AppState, CorsOrigins, Limits};
use crate::server::{self, ServerOptions};
use crate::spectral::Database;

/// Glint: spectral reflectance of varnished, brushed metal.
#[derive(Debug, Parser)]
#[command(name = "glint", version, about)]
pub struct Cli {
    /// How log lines are written to standard error: `text` (coloured only
    /// on a terminal) or `json` (one object a line, for log collectors).
    #[arg(long, global = true, env = "GLINT_LOG_FORMAT", default_value = "text")]
    pub log_format: LogFormat,
    /// What to do.
    #[command(subcommand)]
    pub command: Command,
}

/// Log line formats.
#[derive(Debug, Clone, Copy, PartialEq, Eq, ValueEnum)]
pub enum LogFormat {
    /// Human-readable lines.
    Text,
    /// One JSON object a line.
    Json,
}

/// Starts the log subscriber: `RUST_LOG` filters (default `info`).
pub fn init_logging(format: LogFormat) {
    use std::io::IsTerminal;
    use tracing_subscriber::EnvFilter;
    let filter = EnvFilter::try_from_default_env().unwrap_or_else(|_| EnvFilter::new("info"));
    let builder = tracing_subscriber::fmt()
        .with_env_filter(filter)
        .with_writer(std::io::stderr);
    match format {
        LogFormat::Text => builder.with_ansi(std::io::stderr().is_terminal()).init(),
        LogFormat::Json => builder.json().with_current_span(true).init(),
    }
}

/// Subcommands.
#[derive(Debug, Subcommand)]
pub enum Command {
    /// Run the HTTP service.
    Serve(ServeArgs),
    /// Answer one request body from standard input on standard output,
    /// with the same JSON (and errors) as the HTTP endpoint, e.g.
    /// `glint eval brdf < request.json`.
    Eval {
        /// Which endpoint's request the body is.
        endpoint: Endpoint,
        /// Directory of extra metal tables, as for `serve`.
        #[arg(long)]
        data: Option<PathBuf>,
    },
    /// Measure the performance targets on this machine (BENCHMARKS.md).
    Bench {
        /// Print one JSON object instead of a table.
        #[arg(long)]
        json: bool,
        /// Size of the worker pool (default: all cores).
        #[arg(long)]
        threads: Option<usize>,
        /// Seconds per measurement.
        #[arg(long, default_value_t = 2.0)]
        seconds: f64,
        /// Only these measurements (comma-separated; default: all).
        #[arg(long, value_delimiter = ',', value_parser = clap::builder::PossibleValuesParser::new(crate::bench::MEASUREMENTS))]
        only: Vec<String>,
    },
    /// GET a running service's URL and exit 0 if it answers 200, 1
    /// otherwise with the reason on one line: the container's health check
    /// (the image has no curl). Waits at most 2 s.
    Health {
        /// Plain `http://HOST:PORT/PATH` to GET (no https).
        #[arg(
            long,
            env = "GLINT_HEALTH_URL",
            default_value = "http://127.0.0.1:8080/healthz"
        )]
        url: crate::health::HttpUrl,
    },
}

/// `glint serve`'s options; each can also be set by its environment variable.
#[derive(Debug, Args)]
pub struct ServeArgs {
    /// Address to listen on.
    #[arg(long, env = "GLINT_BIND", default_value = "127.0.0.1:8080")]
    pub bind: SocketAddr,
    /// Directory with `index.csv` and `<id>.csv` tables that add to or
    /// override the compiled-in metals.
    #[arg(long, env = "GLINT_DATA")]
    pub data: Option<PathBuf>,
    /// Seconds requests in flight have to finish after SIGTERM or SIGINT;
    /// computations still running then are cancelled (503 `shutting_down`).
    #[arg(long, env = "GLINT_SHUTDOWN_GRACE", default_value_t = 25.0, value_parser = seconds)]
    pub shutdown_grace: f64,
    /// Seconds a client has to send a request head, and most seconds a
    /// keep-alive connection may stay idle.
    #[arg(long, env = "GLINT_HEADER_TIMEOUT", default_value_t = 10.0, value_parser = seconds)]
    pub header_timeout: f64,
    /// Seconds a write to a client that stopped reading may wait before the
    /// connection is closed.
    #[arg(long, env = "GLINT_WRITE_TIMEOUT", default_value_t = 30.0, value_parser = seconds)]
    pub write_timeout: f64,
    /// Most connections open at once; past it a connection gets a 503 and
    /// is closed. Kept below the open-file limit.
    #[arg(long, env = "GLINT_MAX_CONNECTIONS", default_value_t = 1024)]
    pub max_connections: usize,
    /// Origins a browser may call from: `*` (any; the API takes no
    /// credentials), `none`, or a comma-separated list like
    /// `https://proof.example.com,http://localhost:3000`.
    #[arg(long, env = "GLINT_CORS_ORIGIN", default_value = "*")]
    pub cors_origin: String,
    /// File of API keys, one a line (`#` comments): `/v1/*` then needs
    /// `Authorization: Bearer <key>`; probes, /metrics and /openapi.yaml
    /// stay open. Without it the API is open.
    #[arg(long, env = "GLINT_API_KEY_FILE")]
    pub api_key_file: Option<PathBuf>,
    /// Evaluations (geometry × wavelength × quadrature point, or a render's
    /// sample × light × wavelength) one thread does in a second on the
    /// slowest path: the work limit of a request is this × the threads ×
    /// its 60 s time limit, so that what is admitted finishes. 1e7 fits the
    /// release build on the development machine; lower it for a slower
    /// machine or a debug build.
    #[arg(long, env = "GLINT_WORK_PER_THREAD_SECOND", default_value_t = api::limits::WORK_PER_THREAD_SECOND, value_parser = work_rate)]
    pub work_per_thread_second: f64,
}

/// A positive, finite rate.
fn work_rate(text: &str) -> Result<f64, String> {
    let r: f64 = text
        .parse()
        .map_err(|_| format!("'{text}' is not a number"))?;
    if r > 0.0 && r.is_finite() {
        Ok(r)
    } else {
        Err(format!("{r} must be positive and finite"))
    }
}

/// A number of seconds in (0, 3600].
fn seconds(text: &str) -> Result<f64, String> {
    let s: f64 = text
        .parse()
        .map_err(|_| format!("'{text}' is not a number of seconds"))?;
    if s > 0.0 && s <= 3600.0 {
        Ok(s)
    } else {
        Err(format!("{s} s is outside (0, 3600] seconds"))
    }
}

/// The CORS origins of `--cors-origin`.
pub fn parse_cors(text: &str) -> Result<CorsOrigins, String> {
    match text.trim() {
        "*" => Ok(CorsOrigins::Any),
        "none" => Ok(CorsOrigins::None),
        list => list
            .split(',')
            .map(|origin| {
                let origin = origin.trim();
                let host = origin
                    .strip_prefix("https://")
                    .or_else(|| origin.strip_prefix("http://"));
                if host.is_none_or(|h| h.is_empty() || h.contains(['/', ' '])) {
                    return Err(format!(
                        "--cors-origin: '{origin}' is not an origin like https://host[:port] (or use * or none)"
                    ));
                }
                HeaderValue::from_str(origin).map_err(|_| {
                    format!("--cors-origin: '{origin}' has characters a header cannot carry")
                })
            })
            .collect::<Result<Vec<_>, _>>()
            .map(CorsOrigins::List),
    }
}

/// Endpoints `glint eval` can answer.
#[derive(Debug, Clone, Copy, ValueEnum)]
pub enum Endpoint {
    /// POST /v1/brdf.
    Brdf,
    /// POST /v1/color.
    Color,
    /// POST /v1/multiangle.
    Multiangle,
    /// POST /v1/difference.
    Difference,
    /// POST /v1/fit (a JSON body).
    Fit,
}

/// The embedded database, extended by `--data DIR` when given.
pub fn load_database(data: Option<&PathBuf>) -> Result<Database, String> {
    let db = Database::embedded();
    match data {
        None => Ok(db),
        Some(dir) => {
            let extra =
                Database::from_dir(dir).map_err(|e| format!("--data {}: {e}", dir.display()))?;
            Ok(db.merged_with(extra))
        }
    }
}

/// Runs the command line; returns the process exit code.
pub fn run(cli: Cli) -> i32 {
    match cli.command {
        Command::Bench {
            json,
            threads,
            seconds,
            only,
        } => {
            if let Some(n) = threads {
                if let Err(e) = rayon::ThreadPoolBuilder::new()
                    .num_threads(n.max(1))
                    .build_global()
                {
                    eprintln!("glint: --threads {n}: {e}");
                    return 2;
                }
            }
            if !(seconds > 0.0 && seconds <= 600.0) {
                eprintln!("glint: --seconds must be between 0 and 600");
                return 2;
            }
            let result = crate::bench::run(seconds, &only);
            if json {
                println!("{result}");
            } else {
                print!("{}", crate::bench::table(&result));
            }
            0
        }
        Command::Serve(args) => serve(&args),
        Command::Eval { endpoint, data } => {
            let db = match load_database(data.as_ref()) {
                Ok(db) => db,
                Err(e) => {
                    eprintln!("glint: {e}");
                    return 2;
                }
            };
            let mut body = Vec::new();
            if let Err(e) = std::io::stdin().read_to_end(&mut body) {
                eprintln!("glint: reading standard input: {e}");
                return 2;
            }
            let limits = Limits::default();
            let cancel = AtomicBool::new(false);
            let json = api::color::Format::Json;
            let result = match endpoint {
                Endpoint::Brdf => brdf_with_progress(&body, &db, &limits),
                Endpoint::Color => {
                    api::color::color_response(&body, &db, &limits, json, &cancel).map(|r| r.0)
                }
                Endpoint::Multiangle => {
                    api::color::multiangle_response(&body, &db, &limits, json, &cancel).map(|r| r.0)
                }
                Endpoint::Difference => api::difference::difference_response(&body),
                Endpoint::Fit => api::fit::fit_response(
                    api::fit::FitBody::Json(&body),
                    &db,
                    &limits,
                    &api::color::ColorCache::new(),
                    &crate::engine::FitCache::new(),
                    &cancel,
                ),
            };
            let mut stdout = std::io::stdout().lock();
            match result {
                Ok(json) => {
                    let _ = stdout.write_all(&json);
                    let _ = stdout.write_all(b"\n");
                    0
                }
                Err(e) => {
                    let _ = writeln!(stdout, "{}", e.body());
                    eprintln!("glint: {e}");
                    1
                }
            }
        }
        Command::Health { url } => match crate::health::check(&url, crate::health::TIMEOUT) {
            Ok(()) => 0,
            Err(e) => {
                eprintln!("glint health: {e}");
                1
            }
        },
    }
}

/// `glint serve`: the server until SIGTERM or SIGINT, then a drain within
/// the grace; exit code 0 after a clean shutdown.
fn serve(args: &ServeArgs) -> i32 {
    let db = match load_database(args.data.as_ref()) {
        Ok(db) => db,
        Err(e) => {
            eprintln!("glint: {e}");
            return 2;
        }
    };
    let cors = match parse_cors(&args.cors_origin) {
        Ok(cors) => cors,
        Err(e) => {
            eprintln!("glint: {e}");
            return 2;
        }
    };
    let api_keys = match &args.api_key_file {
        None => None,
        Some(path) => match std::fs::read_to_string(path)
            .map_err(|e| e.to_string())
            .and_then(|text| ApiKeys::parse(&text))
        {
            Ok(keys) => Some(keys),
            Err(e) => {
                eprintln!("glint: --api-key-file {}: {e}", path.display());
                return 2;
            }
        },
    };
    let options = ServerOptions {
        header_read_timeout: Duration::from_secs_f64(args.header_timeout),
        write_timeout: Duration::from_secs_f64(args.write_timeout),
        max_connections: connection_bound(args.max_connections),
        shutdown_grace: Duration::from_secs_f64(args.shutdown_grace),
    };
    let runtime = match tokio::runtime::Runtime::new() {
        Ok(r) => r,
        Err(e) => {
            eprintln!("glint: cannot start the runtime: {e}");
            return 1;
        }
    };
    runtime.block_on(async move {
        let listener = match tokio::net::TcpListener::bind(args.bind).await {
            Ok(l) => l,
            Err(e) => {
                eprintln!("glint: cannot listen on {}: {e}", args.bind);
                return 2;
            }
        };
        let address = listener.local_addr().map_or(args.bind, |a| a);
        tracing::info!(
            %address,
            metals = db.ids().count(),
            max_connections = options.max_connections,
            "glint listening"
        );
        tracing::info!(
            api_keys = api_keys.is_some(),
            "access to /v1/* {}",
            if api_keys.is_some() {
                "needs an API key"
            } else {
                "is open"
            }
        );
        let default = Limits::default();
        let limits = Limits {
            max_work: default.max_work * args.work_per_thread_second
                / api::limits::WORK_PER_THREAD_SECOND,
            ..default
        };
        let state = AppState::with_options(db, limits, AppOptions { cors, api_keys });
        match server::serve(listener, state, options, shutdown_signal()).await {
            Ok(()) => 0,
            Err(e) => {
                eprintln!("glint: {e}");
                1
            }
        }
    })
}

/// Resolves at the first SIGTERM (what `docker stop` and Kubernetes send)
/// or SIGINT (Ctrl-C).
async fn shutdown_signal() {
    #[cfg(unix)]
    {
        use tokio::signal::unix::{signal, SignalKind};
        match signal(SignalKind::terminate()) {
            Ok(mut term) => {
                tokio::select! {
                    _ = term.recv() => tracing::info!("SIGTERM received"),
                    _ = tokio::signal::ctrl_c() => tracing::info!("SIGINT received"),
                }
            }
            Err(e) => {
                tracing::warn!(error = %e, "cannot listen for SIGTERM; only SIGINT stops the server");
                let _ = tokio::signal::ctrl_c().await;
            }
        }
    }
    #[cfg(not(unix))]
    {
        let _ = tokio::signal::ctrl_c().await;
    }
}

/// Descriptors kept free of connections: the listener, standard streams,
/// the runtime's own and `--data` files.
const RESERVED_DESCRIPTORS: u64 = 64;

/// `wanted` connections, or fewer if the open-file limit (raised first to
/// its hard limit) cannot hold them beside [`RESERVED_DESCRIPTORS`].
fn connection_bound(wanted: usize) -> usize {
    let wanted = wanted.max(1);
    match rlimit::increase_nofile_limit(u64::MAX) {
        Ok(limit) => {
            let room = limit.saturating_sub(RESERVED_DESCRIPTORS).max(1);
            if (wanted as u64) > room {
                tracing::warn!(
                    wanted,
                    open_file_limit = limit,
                    "--max-connections lowered to fit the open-file limit"
                );
                room as usize
            } else {
                wanted
            }
        }
        Err(e) => {
            tracing::warn!(error = %e, "cannot read the open-file limit");
            wanted
        }
    }
}

/// Work from which `glint eval brdf` shows a progress bar (on a terminal):
/// a few seconds.
const PROGRESS_MIN_WORK: f64 = 2e7;

/// `glint eval brdf`: the JSON answer of `body`; with standard error on a
/// terminal and enough work, a progress bar of the geometries done.
fn brdf_with_progress(
    body: &[u8],
    db: &Database,
    limits: &Limits,
) -> Result<Vec<u8>, api::ApiError> {
    use crate::engine::{FitCache, Progress};
    use std::io::IsTerminal;
    let prepared = api::response::prepare_brdf(body, db, limits, false)?;
    let cancel = AtomicBool::new(false);
    let fits = FitCache::new();
    if !std::io::stderr().is_terminal() || prepared.work() < PROGRESS_MIN_WORK {
        return prepared
            .answer(&fits, limits, &cancel)
            .map(|d| d.into_bytes());
    }
    let total = prepared.geometries() as u64;
    let progress = Progress::default();
    let bar = indicatif::ProgressBar::new(total).with_style(
        indicatif::ProgressStyle::with_template(
            "{spinner} {bar:40} {pos}/{len} geometries, {elapsed} elapsed, about {eta} left",
        )
        .unwrap_or_else(|_| indicatif::ProgressStyle::default_bar()),
    );
    let answer = std::thread::scope(|scope| {
        let work = scope.spawn(|| prepared.answer_tracked(&fits, limits, &cancel, &progress));
        while !work.is_finished() {
            bar.set_position(progress.done() as u64);
            std::thread::sleep(std::time::Duration::from_millis(100));
        }
        work.join()
    });
    bar.finish_and_clear();
    match answer {
        Ok(answer) => answer.map(|d| d.into_bytes()),
        Err(_) => Err(api::ApiError::internal()),
    }
}
