//! `glint serve [--bind ADDR] [--data DIR]` runs the service;
//! `glint eval brdf < request.json` answers one request on standard output.

use clap::Parser;
use tracing_subscriber::EnvFilter;

fn main() {
    tracing_subscriber::fmt()
        .with_env_filter(
            EnvFilter::try_from_default_env().unwrap_or_else(|_| EnvFilter::new("info")),
        )
        .with_writer(std::io::stderr)
        .init();
    std::process::exit(glint::cli::run(glint::cli::Cli::parse()));
}
