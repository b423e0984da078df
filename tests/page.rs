//! The web page at `/` (`src/api/page.rs`), as the router serves it: the
//! HTML and the assets it names load with their media types and under a
//! policy that forbids inline scripts, the HTML holds no inline script for
//! that policy to block, every element the script looks up by id exists,
//! every control of the HTML has a label, the fit's checkboxes name the
//! parameters `/v1/fit` frees, and the page stays open when the API needs a
//! key (it asks for the key itself). `.ci/browser` tests the page in a real
//! browser.

mod common;

use common::{app, Answer, Client};
use glint::api::{self, AppOptions, AppState, Limits};
use glint::spectral::Database;

/// The values of `attr="..."` in `html`, in order.
fn attribute_values<'a>(html: &'a str, attr: &str) -> Vec<&'a str> {
    let needle = format!(" {attr}=\"");
    html.match_indices(&needle)
        .map(|(at, _)| {
            let rest = &html[at + needle.len()..];
            &rest[..rest.find('"').unwrap()]
        })
        .collect()
}

/// The directives of a Content-Security-Policy, as (name, sources).
fn directives(policy: &str) -> Vec<(String, Vec<String>)> {
    policy
        .split(';')
        .filter_map(|d| {
            let mut words = d.split_whitespace();
            let name = words.next()?.to_string();
            Some((name, words.map(str::to_string).collect()))
        })
        .collect()
}

fn assert_served(answer: &Answer, media_type: &str, what: &str) {
    assert_eq!(answer.status, 200, "{what}: {}", answer.text());
    assert_eq!(
        answer.header("content-type"),
        format!("{media_type}; charset=utf-8"),
        "{what}"
    );
    assert!(!answer.body.is_empty(), "{what} is empty");
    assert_eq!(answer.header("cache-control"), "no-cache", "{what}");
}

#[tokio::test]
async fn the_page_and_the_assets_it_names_load_under_a_policy_without_inline_scripts() {
    let s = app();
    let page = s.request("GET", "/", &[], "").await;
    assert_served(&page, "text/html", "/");
    let html = page.text();
    assert!(html.starts_with("<!doctype html>"), "{html:.80}");

    // The policy: scripts from this origin only (no inline, no eval), so
    // that injected markup cannot run; styles likewise; no framing.
    let policy = page.header("content-security-policy");
    let rules = directives(policy);
    let sources = |name: &str| -> &Vec<String> {
        &rules
            .iter()
            .find(|(n, _)| n == name)
            .unwrap_or_else(|| panic!("no {name} in {policy}"))
            .1
    };
    assert_eq!(sources("script-src"), &["'self'"], "{policy}");
    assert_eq!(sources("style-src"), &["'self'"], "{policy}");
    assert_eq!(sources("default-src"), &["'none'"], "{policy}");
    assert_eq!(sources("frame-ancestors"), &["'none'"], "{policy}");

    // Every <script> has a src and no body: the policy would block an
    // inline one, and the page would silently lose it.
    let scripts: Vec<&str> = html.split("<script").skip(1).collect();
    assert!(!scripts.is_empty());
    for script in &scripts {
        let (tag, rest) = script.split_once('>').unwrap();
        assert!(tag.contains(" src=\""), "an inline script: <script{tag}>");
        assert!(rest.starts_with("</script>"), "a script with a body");
    }
    // No inline handlers (onclick=...) or style attributes either.
    for attr in [
        " onclick=",
        " onload=",
        " oninput=",
        " onchange=",
        " style=",
    ] {
        assert!(!html.contains(attr), "{attr} in the page");
    }

    // Each asset the page names (relative, so that a path prefix in front
    // of the service keeps working) loads with its media type.
    let mut assets: Vec<&str> = attribute_values(&html, "src");
    assets.extend(
        attribute_values(&html, "href")
            .into_iter()
            .filter(|h| h.ends_with(".css")),
    );
    assets.sort();
    assert_eq!(assets, ["page.css", "page.js"]);
    for asset in assets {
        let answer = s.request("GET", &format!("/{asset}"), &[], "").await;
        let media_type = if asset.ends_with(".js") {
            "text/javascript"
        } else {
            "text/css"
        };
        assert_served(&answer, media_type, asset);
        assert_eq!(answer.header("content-security-policy"), policy, "{asset}");
        assert_eq!(answer.header("x-content-type-options"), "nosniff");
    }
}

/// A `$("id")` in the script whose element the HTML lacks is a page that
/// breaks at that line: every literal id must exist.
#[tokio::test]
async fn every_element_the_script_looks_up_exists_in_the_page() {
    let s = app();
    let html = s.request("GET", "/", &[], "").await.text();
    let script = s.request("GET", "/page.js", &[], "").await.text();
    let ids = attribute_values(&html, "id");
    let mut looked_up = 0;
    for (at, _) in script.match_indices("$(\"") {
        let rest = &script[at + 3..];
        let id = &rest[..rest.find('"').unwrap()];
        assert!(
            ids.contains(&id),
            "page.js looks up #{id}, which the page lacks"
        );
        looked_up += 1;
    }
    assert!(looked_up > 20, "only {looked_up} lookups found");
    // Each `${view}-card` / `-status` the script builds from a view name.
    for view in ["render", "brdf", "color", "multiangle", "fit"] {
        for suffix in ["card", "status"] {
            let id = format!("{view}-{suffix}");
            assert!(ids.contains(&id.as_str()), "#{id} missing");
        }
    }
    // Ids are unique.
    let mut sorted = ids.clone();
    sorted.sort();
    sorted.dedup();
    assert_eq!(sorted.len(), ids.len(), "an id given twice");
}

/// The tags `<name ...>` in `html`, each as the text between `<name` and `>`.
fn tags<'a>(html: &'a str, name: &str) -> Vec<&'a str> {
    let open = format!("<{name} ");
    html.match_indices(&open)
        .map(|(at, _)| {
            let rest = &html[at + open.len()..];
            &rest[..rest.find('>').unwrap()]
        })
        .collect()
}

/// Every input and select of the HTML has a `<label for>` (the controls the
/// script adds, the browser test checks): one unlabelled is a control a
/// screen reader cannot name.
#[tokio::test]
async fn every_control_in_the_page_has_a_label() {
    let html = app().request("GET", "/", &[], "").await.text();
    let labelled = attribute_values(&html, "for");
    let mut controls = 0;
    for tag in ["input", "select"] {
        for attributes in tags(&html, tag) {
            let spaced = format!(" {attributes}");
            let id = attribute_values(&spaced, "id");
            assert_eq!(id.len(), 1, "<{tag} {attributes}> has no id");
            assert!(labelled.contains(&id[0]), "no <label for=\"{}\">", id[0]);
            controls += 1;
        }
    }
    assert!(controls > 30, "only {controls} controls found");
}

/// The fit's checkboxes (`#fit-free`) send their `value` in `free`: each one
/// a name /v1/fit takes (openapi/glint.yaml, FitRequest.free), every name
/// offered, and the defaults the metal and m.
#[tokio::test]
async fn the_fit_offers_each_free_parameter_of_the_api() {
    let html = app().request("GET", "/", &[], "").await.text();
    let group = &html[html.find("id=\"fit-free\"").unwrap()..];
    let group = &group[..group.find("id=\"fit-run\"").unwrap()];
    let boxes: Vec<&str> = tags(group, "input")
        .into_iter()
        .filter(|t| t.contains("type=\"checkbox\""))
        .collect();
    let value = |t: &str| attribute_values(&format!(" {t}"), "value")[0].to_string();
    let mut offered: Vec<String> = boxes.iter().map(|t| value(t)).collect();
    let checked: Vec<String> = boxes
        .iter()
        .filter(|t| t.ends_with(" checked"))
        .map(|t| value(t))
        .collect();
    // m for isotropic roughness, m∥ and m⊥ for brushed (the page shows the
    // choices of the scene's kind), and the metal.
    assert_eq!(checked, ["m", "m_parallel", "m_perpendicular", "metal"]);

    let spec = std::fs::read_to_string(concat!(env!("CARGO_MANIFEST_DIR"), "/openapi/glint.yaml"))
        .unwrap();
    let request = &spec[spec.find("    FitRequest:").unwrap()..];
    let free = &request[request.find("        free:").unwrap()..];
    let list = &free[free.find("enum: [").unwrap() + 7..];
    let mut names: Vec<String> = list[..list.find(']').unwrap()]
        .split(',')
        .map(|n| n.trim().to_string())
        .collect();
    offered.sort();
    names.sort();
    assert_eq!(offered, names);
}

/// With API keys the page still loads (it is not under `/v1`): the user
/// types the key into it.
#[tokio::test]
async fn the_page_loads_without_a_key_when_the_api_needs_one() {
    use glint::api::auth::ApiKeys;
    use tower::ServiceExt;
    let keys = ApiKeys::parse("print-room-key-0001\n").unwrap();
    let router = api::app(AppState::with_options(
        Database::embedded(),
        Limits::default(),
        AppOptions {
            api_keys: Some(keys),
            ..AppOptions::default()
        },
    ));
    for (path, want) in [
        ("/", 200),
        ("/page.js", 200),
        ("/page.css", 200),
        ("/v1/metals", 401),
    ] {
        let request = axum::http::Request::get(path)
            .body(axum::body::Body::empty())
            .unwrap();
        let r = router.clone().oneshot(request).await.unwrap();
        assert_eq!(r.status(), want, "{path}");
    }
}
