//! Content negotiation: `?format=NAME`, or the `Accept` header by quality.

use axum::http::{header, HeaderMap, Uri};

use super::{color, ApiError};

/// The response format a request asks for: `?format=NAME` wins; otherwise
/// the `Accept` header decides by quality (RFC 9110 §12.5.1: the most
/// specific range matching each media type gives its q; the highest q > 0
/// wins, `default` on ties); otherwise, and when nothing offered is
/// acceptable, `default` (JSON). An unknown `format` value is a 422 that
/// lists the allowed names.
pub(super) fn requested_format<F: Copy>(
    headers: &HeaderMap,
    uri: &Uri,
    default: (&str, F),
    others: &[(&str, &str, F)],
) -> Result<F, ApiError> {
    requested_format_of(headers, uri, ("application/json", default), others)
}

/// [`requested_format`] whose default has the media type `default.0`.
fn requested_format_of<F: Copy>(
    headers: &HeaderMap,
    uri: &Uri,
    (default_mime, default): (&str, (&str, F)),
    others: &[(&str, &str, F)],
) -> Result<F, ApiError> {
    for pair in uri.query().unwrap_or("").split('&') {
        if let Some(value) = pair.strip_prefix("format=") {
            if value == default.0 {
                return Ok(default.1);
            }
            return others
                .iter()
                .find(|(name, _, _)| *name == value)
                .map(|o| o.2)
                .ok_or_else(|| {
                    let names: Vec<&str> = std::iter::once(default.0)
                        .chain(others.iter().map(|o| o.0))
                        .collect();
                    ApiError::invalid(
                        "format",
                        format!(
                            "unknown format '{value}' for {}; allowed: {}",
                            uri.path(),
                            names.join(", ")
                        ),
                    )
                });
        }
    }
    let Some(accept) = headers.get(header::ACCEPT).and_then(|v| v.to_str().ok()) else {
        return Ok(default.1);
    };
    let mut best = (accept_quality(accept, default_mime), default.1);
    for &(_, mime, format) in others {
        let q = accept_quality(accept, mime);
        if q > best.0 {
            best = (q, format);
        }
    }
    Ok(best.1)
}

/// The quality an `Accept` header gives `mime` (`type/subtype`, lower
/// case): the q of the most specific matching range (`type/subtype`, then
/// `type/*`, then `*/*`), 0 when none matches. Ranges with a malformed q
/// are ignored.
fn accept_quality(accept: &str, mime: &str) -> f32 {
    let (kind, _) = mime.split_once('/').unwrap_or((mime, ""));
    let mut best: Option<(u8, f32)> = None;
    for range in accept.split(',') {
        let mut parts = range.split(';');
        let media = parts.next().unwrap_or("").trim();
        let specificity = if media.eq_ignore_ascii_case(mime) {
            3
        } else if media
            .strip_suffix("/*")
            .is_some_and(|k| k.eq_ignore_ascii_case(kind))
        {
            2
        } else if media == "*/*" {
            1
        } else {
            continue;
        };
        let mut q = Some(1.0f32);
        for param in parts {
            if let Some((name, value)) = param.split_once('=') {
                if name.trim().eq_ignore_ascii_case("q") {
                    q = value
                        .trim()
                        .parse()
                        .ok()
                        .filter(|q| (0.0..=1.0).contains(q));
                }
            }
        }
        if let Some(q) = q {
            if best.is_none_or(|(s, _)| specificity > s) {
                best = Some((specificity, q));
            }
        }
    }
    best.map_or(0.0, |(_, q)| q)
}

/// `?format=npy` or `Accept: application/x-npy` for /v1/brdf.
pub(super) fn wants_npy(headers: &HeaderMap, uri: &Uri) -> Result<bool, ApiError> {
    requested_format(
        headers,
        uri,
        ("json", false),
        &[("npy", "application/x-npy", true)],
    )
}

/// What /v1/render answers.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub(super) enum RenderFormat {
    /// The tone-mapped picture.
    Png,
    /// Linear XYZ (or the geometry AOV) as float32 `.npy`.
    Npy,
}

/// `?format=npy` or `Accept: application/x-npy` for /v1/render; PNG by
/// default.
pub(super) fn render_format(headers: &HeaderMap, uri: &Uri) -> Result<RenderFormat, ApiError> {
    requested_format_of(
        headers,
        uri,
        ("image/png", ("png", RenderFormat::Png)),
        &[("npy", "application/x-npy", RenderFormat::Npy)],
    )
}

/// `?format=cgats` or `Accept: application/x-cgats`, `?format=cxf` or
/// `Accept: application/xml` (CxF3) for the colour routes.
pub(super) fn negotiate(headers: &HeaderMap, uri: &Uri) -> Result<color::Format, ApiError> {
    requested_format(
        headers,
        uri,
        ("json", color::Format::Json),
        &[
            ("cgats", "application/x-cgats", color::Format::Cgats),
            ("cxf", "application/xml", color::Format::Cxf),
        ],
    )
}

#[cfg(test)]
mod tests {
    use super::*;

    fn npy(accept: Option<&str>, uri: &str) -> bool {
        let mut headers = HeaderMap::new();
        if let Some(a) = accept {
            headers.insert(header::ACCEPT, a.parse().unwrap());
        }
        wants_npy(&headers, &uri.parse().unwrap()).unwrap()
    }

    #[test]
    fn accept_is_negotiated_by_quality() {
        assert!(!npy(None, "/v1/brdf"));
        assert!(npy(Some("application/x-npy"), "/v1/brdf"));
        assert!(npy(
            Some("application/json;q=0.9, application/x-npy"),
            "/v1/brdf"
        ));
        assert!(!npy(
            Some("application/x-npy;q=0.5, application/json"),
            "/v1/brdf"
        ));
        assert!(!npy(Some("application/x-npy;q=0"), "/v1/brdf"));
        assert!(npy(Some("application/x-npy, */*;q=0.1"), "/v1/brdf"));
        assert!(npy(Some("APPLICATION/X-NPY ; q=1.0"), "/v1/brdf"));
        // Ties go to JSON: */*, application/*, nothing acceptable.
        assert!(!npy(Some("*/*"), "/v1/brdf"));
        assert!(!npy(Some("application/*"), "/v1/brdf"));
        assert!(!npy(Some("text/html"), "/v1/brdf"));
        // The most specific range decides: npy excluded, the rest welcome.
        assert!(!npy(Some("application/x-npy;q=0, */*"), "/v1/brdf"));
        assert!(npy(Some("application/json;q=0, */*"), "/v1/brdf"));
        // A malformed q drops its range.
        assert!(!npy(Some("application/x-npy;q=2"), "/v1/brdf"));
        // ?format wins over Accept.
        assert!(!npy(Some("application/x-npy"), "/v1/brdf?format=json"));
        assert!(npy(Some("application/json"), "/v1/brdf?format=npy"));
    }
}
