//! The Dockerfile and the Kubernetes manifests, proved without Docker or a
//! cluster (the development machine and CI have neither):
//!
//! * the build stage is replayed: exactly the files its COPY lines name are
//!   copied into an empty directory, in order, and its cargo commands run
//!   there, so a file missing from COPY fails here as it would fail
//!   `docker build`;
//! * `.dockerignore` lets in exactly those files;
//! * the runtime stage runs that binary as a numeric non-root user, exposes
//!   the port it binds, starts a subcommand the binary has, checks its health
//!   with `glint health` on that port, and carries the OCI labels of
//!   Cargo.toml;
//! * `deploy/kubernetes/` agrees with the image (user, port, command,
//!   probes, shutdown timing, version).
//!
//! `cargo build` is replayed as `cargo check` with the same arguments. Check
//! reads every file the build reads from the context — build.rs is compiled
//! and run, `include_str!`, `include!` and `mod` are expanded — so it fails on
//! a missing file exactly where the build does; what the build adds is code
//! generation and linking, which read only the builder image's toolchain and
//! system libraries. On the 2-core machine check costs 2–3 minutes the first
//! time and 5 s after (its dependencies are kept in target/tmp/container-check),
//! a release build 6 minutes and 1¼ minutes; CI starts from a fresh clone, so
//! it would pay the 6 minutes on every run. The runtime checks use the test
//! build of the same binary (`CARGO_BIN_EXE_glint`): same subcommands, same
//! shared libraries.

use std::collections::{BTreeMap, BTreeSet};
use std::net::SocketAddr;
use std::path::Path;
use std::process::Command;
use std::time::Duration;

use serde_json::Value;

const REPO: &str = env!("CARGO_MANIFEST_DIR");
const GLINT: &str = env!("CARGO_BIN_EXE_glint");

fn read(path: &str) -> String {
    std::fs::read_to_string(Path::new(REPO).join(path)).unwrap_or_else(|e| panic!("{path}: {e}"))
}

// ---------------------------------------------------------------------------
// The Dockerfile, parsed.

/// One instruction: its keyword in upper case and its arguments, with
/// continuation lines joined.
#[derive(Debug, Clone)]
struct Instruction {
    keyword: String,
    args: String,
}

/// A stage: `FROM base [AS name]` and what follows it.
#[derive(Debug)]
struct Stage {
    base: String,
    name: Option<String>,
    instructions: Vec<Instruction>,
}

impl Stage {
    fn all<'a>(&'a self, keyword: &str) -> impl Iterator<Item = &'a str> + 'a {
        let keyword = keyword.to_string();
        self.instructions
            .iter()
            .filter(move |i| i.keyword == keyword)
            .map(|i| i.args.as_str())
    }

    /// The arguments of the stage's only `keyword` instruction.
    fn one(&self, keyword: &str) -> &str {
        let all: Vec<_> = self.all(keyword).collect();
        assert_eq!(
            all.len(),
            1,
            "stage {:?}: one {keyword} expected",
            self.name
        );
        all[0]
    }

    /// The stage's ENV variables (`ENV K=V K2=V2`).
    fn env(&self) -> BTreeMap<String, String> {
        self.all("ENV").flat_map(key_values).collect()
    }
}

/// The Dockerfile: the ARGs before the first FROM, then the stages.
struct Dockerfile {
    args: BTreeMap<String, String>,
    stages: Vec<Stage>,
}

impl Dockerfile {
    fn parse(text: &str) -> Dockerfile {
        let mut instructions = Vec::new();
        let mut pending = String::new();
        for line in text.lines() {
            let line = line.trim();
            // Comments (and the syntax directive) may also sit between
            // continuation lines; Docker drops them there too.
            if line.is_empty() || line.starts_with('#') {
                continue;
            }
            if let Some(part) = line.strip_suffix('\\') {
                pending.push_str(part);
                pending.push(' ');
                continue;
            }
            pending.push_str(line);
            let (keyword, args) = pending
                .split_once(char::is_whitespace)
                .unwrap_or((&pending, ""));
            instructions.push(Instruction {
                keyword: keyword.to_ascii_uppercase(),
                args: args.trim().to_string(),
            });
            pending.clear();
        }
        assert!(
            pending.is_empty(),
            "the Dockerfile ends inside a continuation"
        );
        let mut file = Dockerfile {
            args: BTreeMap::new(),
            stages: Vec::new(),
        };
        for i in instructions {
            match (i.keyword.as_str(), file.stages.last_mut()) {
                ("FROM", _) => {
                    let words: Vec<&str> = i.args.split_whitespace().collect();
                    let (base, name) = match words[..] {
                        [base] => (base, None),
                        [base, as_, name] if as_.eq_ignore_ascii_case("as") => {
                            (base, Some(name.to_string()))
                        }
                        _ => panic!("FROM {}: expected FROM IMAGE [AS NAME]", i.args),
                    };
                    file.stages.push(Stage {
                        base: base.to_string(),
                        name,
                        instructions: Vec::new(),
                    });
                }
                ("ARG", None) => file.args.extend(key_values(&i.args)),
                (_, None) => panic!("{} before the first FROM", i.keyword),
                (_, Some(stage)) => stage.instructions.push(i),
            }
        }
        file
    }

    fn stage(&self, name: &str) -> &Stage {
        self.stages
            .iter()
            .find(|s| s.name.as_deref() == Some(name))
            .unwrap_or_else(|| panic!("no stage named {name}"))
    }

    /// The image's stage: the last.
    fn runtime(&self) -> &Stage {
        self.stages.last().expect("a stage")
    }
}

/// `K=V K2="V 2"` pairs (ENV, ARG, LABEL); a bare `K` has the value "".
fn key_values(args: &str) -> Vec<(String, String)> {
    let mut pairs = Vec::new();
    let mut rest = args.trim();
    while !rest.is_empty() {
        let end = rest.find(['=', ' ']).unwrap_or(rest.len());
        let key = rest[..end].to_string();
        rest = &rest[end..];
        let value = match rest.strip_prefix('=') {
            None => String::new(),
            Some(after) => {
                let (value, tail) = match after.strip_prefix('"') {
                    Some(quoted) => {
                        let close = quoted.find('"').expect("a closing quote");
                        (&quoted[..close], &quoted[close + 1..])
                    }
                    None => after.split_at(after.find(' ').unwrap_or(after.len())),
                };
                rest = tail;
                value.to_string()
            }
        };
        pairs.push((key, value));
        rest = rest.trim_start();
    }
    pairs
}

/// The `--name=value` flags at the start of `args`, and the words after them.
fn flags_and_rest(args: &str) -> (BTreeMap<String, String>, &str) {
    let mut flags = BTreeMap::new();
    let mut rest = args.trim_start();
    while let Some(flag) = rest.strip_prefix("--") {
        let end = flag.find(char::is_whitespace).unwrap_or(flag.len());
        let (name, value) = flag[..end].split_once('=').unwrap_or((&flag[..end], ""));
        flags.insert(name.to_string(), value.to_string());
        rest = flag[end..].trim_start();
    }
    (flags, rest)
}

/// An exec-form (JSON array) command.
fn exec_form(args: &str) -> Vec<String> {
    serde_json::from_str(args)
        .unwrap_or_else(|_| panic!("{args}: expected the exec form, a JSON array of strings"))
}

/// A COPY: its flags, sources and destination.
struct Copy {
    from: Option<String>,
    sources: Vec<String>,
    dest: String,
}

fn copies(stage: &Stage) -> Vec<Copy> {
    stage
        .all("COPY")
        .map(|args| {
            let (flags, rest) = flags_and_rest(args);
            let mut words: Vec<String> = rest.split_whitespace().map(String::from).collect();
            assert!(
                words.len() >= 2,
                "COPY {args}: expected sources and a destination"
            );
            let dest = words.pop().unwrap();
            Copy {
                from: flags.get("from").cloned(),
                sources: words,
                dest,
            }
        })
        .collect()
}

/// A context path as .dockerignore writes it: no `./`, no trailing `/`.
fn clean(path: &str) -> String {
    path.trim_start_matches("./")
        .trim_end_matches('/')
        .to_string()
}

// ---------------------------------------------------------------------------
// The build stage as a plan, and its replay.

/// One step of the build stage, in order.
enum Step {
    /// Files of the context into the working directory.
    Copy { sources: Vec<String>, dest: String },
    /// A cargo command, run in the working directory.
    Cargo(Vec<String>),
}

/// What the build stage does and what it leaves for the runtime stage.
struct BuildPlan {
    workdir: String,
    env: BTreeMap<String, String>,
    steps: Vec<Step>,
    /// Image path → the path of the built file under the target directory
    /// (`cp target/container/glint /glint` gives "/glint" → "container/glint").
    artifacts: BTreeMap<String, String>,
}

impl BuildPlan {
    fn of(stage: &Stage) -> BuildPlan {
        let mut plan = BuildPlan {
            workdir: String::new(),
            env: stage.env(),
            steps: Vec::new(),
            artifacts: BTreeMap::new(),
        };
        // The output directory of the last `cargo build`, and its binaries.
        let mut built: Option<(String, Vec<String>)> = None;
        for i in &stage.instructions {
            match i.keyword.as_str() {
                "WORKDIR" => plan.workdir = i.args.clone(),
                "ENV" | "ARG" => {}
                "COPY" => {
                    let (flags, rest) = flags_and_rest(&i.args);
                    assert!(
                        flags.is_empty(),
                        "COPY {}: flags in the build stage",
                        i.args
                    );
                    let mut words: Vec<String> =
                        rest.split_whitespace().map(String::from).collect();
                    let dest = words.pop().unwrap();
                    plan.steps.push(Step::Copy {
                        sources: words,
                        dest,
                    });
                }
                "RUN" => {
                    // Cache mounts change where files live, not what is built.
                    let (flags, command) = flags_and_rest(&i.args);
                    assert!(
                        flags.keys().all(|k| k == "mount"),
                        "RUN {}: only --mount is understood",
                        i.args
                    );
                    for part in command.split("&&") {
                        let words: Vec<String> =
                            part.split_whitespace().map(String::from).collect();
                        match words.first().map(String::as_str) {
                            Some("cargo") => {
                                if words.get(1).map(String::as_str) == Some("build") {
                                    built = Some(cargo_output(&words));
                                }
                                plan.steps.push(Step::Cargo(words[1..].to_vec()));
                            }
                            Some("cp") if words.len() == 3 => {
                                let (dir, bins) = built.as_ref().expect("cp before cargo build");
                                let source =
                                    words[1].strip_prefix("target/").unwrap_or_else(|| {
                                        panic!("cp {}: expected a file under target/", words[1])
                                    });
                                let bin = source
                                    .strip_prefix(&format!("{dir}/"))
                                    .filter(|b| bins.iter().any(|x| x == b))
                                    .unwrap_or_else(|| {
                                        panic!(
                                            "cp {}: cargo builds {bins:?} into target/{dir}/",
                                            words[1]
                                        )
                                    });
                                plan.artifacts
                                    .insert(words[2].clone(), format!("{dir}/{bin}"));
                            }
                            _ => panic!(
                                "RUN {part}: the container test replays only cargo and cp; \
                                 teach it the new command"
                            ),
                        }
                    }
                }
                other => panic!("{other} in the build stage: the container test does not know it"),
            }
        }
        assert!(
            plan.workdir.starts_with('/'),
            "the build stage needs an absolute WORKDIR"
        );
        plan
    }

    /// Every context path the stage copies.
    fn sources(&self) -> BTreeSet<String> {
        self.steps
            .iter()
            .flat_map(|s| match s {
                Step::Copy { sources, .. } => sources.iter().map(|p| clean(p)).collect(),
                Step::Cargo(_) => Vec::new(),
            })
            .collect()
    }

    /// Runs the stage in `dir` (the WORKDIR) with `target` as the target
    /// directory: each COPY from the repository, then each cargo command,
    /// `build` as `check`.
    fn replay(&self, dir: &Path, target: &Path) {
        for step in &self.steps {
            match step {
                Step::Copy { sources, dest } => {
                    let dest = match dest.strip_prefix(&self.workdir) {
                        Some(inside) => inside.trim_start_matches('/'),
                        None if dest.starts_with('/') => panic!("COPY to {dest}, outside WORKDIR"),
                        None => dest.as_str(),
                    };
                    let into_dir = sources.len() > 1 || dest.ends_with('/');
                    for source in sources {
                        let from = Path::new(REPO).join(clean(source));
                        assert!(
                            from.exists(),
                            "COPY {source}: no such file in the repository"
                        );
                        let to = dir.join(dest);
                        if from.is_dir() {
                            // Docker copies a directory's contents, not the directory.
                            copy_tree(&from, &to);
                        } else {
                            let to = if into_dir {
                                to.join(from.file_name().unwrap())
                            } else {
                                to
                            };
                            std::fs::create_dir_all(to.parent().unwrap()).unwrap();
                            std::fs::copy(&from, &to).unwrap();
                        }
                    }
                }
                Step::Cargo(args) => {
                    let mut args = args.clone();
                    if args[0] == "build" {
                        args[0] = "check".into();
                    }
                    let mut cargo =
                        Command::new(std::env::var_os("CARGO").unwrap_or_else(|| "cargo".into()));
                    // What would make this build differ from the image's.
                    for (key, _) in std::env::vars_os() {
                        let key = key.to_string_lossy();
                        let builds_differently =
                            ["CARGO_BUILD_", "CARGO_PROFILE_", "CARGO_TARGET_"]
                                .iter()
                                .any(|p| key.starts_with(p))
                                || ["RUSTFLAGS", "CARGO_ENCODED_RUSTFLAGS", "CARGO_INCREMENTAL"]
                                    .contains(&key.as_ref());
                        if builds_differently {
                            cargo.env_remove(key.as_ref());
                        }
                    }
                    let out = cargo
                        .args(&args)
                        .current_dir(dir)
                        .envs(&self.env)
                        .env("CARGO_TARGET_DIR", target)
                        .output()
                        .unwrap();
                    assert!(
                        out.status.success(),
                        "cargo {} in the build stage's context failed:\n{}",
                        args.join(" "),
                        String::from_utf8_lossy(&out.stderr)
                    );
                }
            }
        }
    }
}

/// The output directory under target/ and the binaries of `cargo build ARGS`;
/// a build that may change Cargo.lock is refused.
fn cargo_output(words: &[String]) -> (String, Vec<String>) {
    let value_of = |flag: &str| {
        words
            .iter()
            .position(|w| w == flag)
            .map(|i| words[i + 1].clone())
    };
    assert!(
        words.iter().any(|w| w == "--locked" || w == "--frozen"),
        "{}: the image's build must use Cargo.lock as it is (--locked or --frozen)",
        words.join(" ")
    );
    let dir = match value_of("--profile") {
        Some(p) if p == "dev" => "debug".to_string(),
        Some(p) => p,
        None if words.iter().any(|w| w == "--release") => "release".into(),
        None => "debug".into(),
    };
    let bins: Vec<String> = words
        .iter()
        .enumerate()
        .filter(|(_, w)| *w == "--bin")
        .map(|(i, _)| words[i + 1].clone())
        .collect();
    assert!(
        !bins.is_empty(),
        "{}: name the binary (--bin)",
        words.join(" ")
    );
    (dir, bins)
}

fn copy_tree(from: &Path, to: &Path) {
    std::fs::create_dir_all(to).unwrap();
    for entry in std::fs::read_dir(from).unwrap() {
        let entry = entry.unwrap();
        let target = to.join(entry.file_name());
        if entry.file_type().unwrap().is_dir() {
            copy_tree(&entry.path(), &target);
        } else {
            std::fs::copy(entry.path(), &target).unwrap();
        }
    }
}

fn dockerfile() -> Dockerfile {
    Dockerfile::parse(&read("Dockerfile"))
}

/// The stage the runtime stage copies its binary from, as a plan.
fn build_plan(file: &Dockerfile) -> BuildPlan {
    let from: BTreeSet<String> = copies(file.runtime())
        .into_iter()
        .filter_map(|c| c.from)
        .collect();
    assert_eq!(
        from.len(),
        1,
        "the runtime stage copies from one build stage"
    );
    BuildPlan::of(file.stage(from.first().unwrap()))
}

// ---------------------------------------------------------------------------
// The tests.

#[test]
fn the_build_stage_builds_from_its_copy_lines_alone() {
    let plan = build_plan(&dockerfile());
    // A fresh directory, the same for every run of this checkout (so the
    // target directory keeps one copy of glint's artifacts, not one a run).
    let dir = std::env::temp_dir().join(format!(
        "glint-container-context-{:x}",
        REPO.bytes()
            .fold(0u64, |h, b| h.wrapping_mul(31).wrapping_add(b as u64))
    ));
    let _ = std::fs::remove_dir_all(&dir);
    std::fs::create_dir_all(&dir).unwrap();
    let target = Path::new(env!("CARGO_TARGET_TMPDIR")).join("container-check");
    plan.replay(&dir, &target);
    std::fs::remove_dir_all(&dir).unwrap();
}

#[test]
fn dockerignore_lets_in_exactly_what_copy_names() {
    let file = dockerfile();
    let mut lines = read(".dockerignore")
        .lines()
        .map(str::trim)
        .filter(|l| !l.is_empty() && !l.starts_with('#'))
        .map(String::from)
        .collect::<Vec<_>>()
        .into_iter();
    assert_eq!(
        lines.next().as_deref(),
        Some("*"),
        ".dockerignore starts by leaving all out"
    );
    let let_in: BTreeSet<String> = lines
        .map(|l| {
            let path = l
                .strip_prefix('!')
                .unwrap_or_else(|| panic!("{l}: expected !PATH"));
            assert!(
                !path.contains(['*', '?', '[']),
                "{l}: a literal path, so this test can read it"
            );
            clean(path)
        })
        .collect();
    let mut copied = build_plan(&file).sources();
    for stage in &file.stages {
        for c in copies(stage).into_iter().filter(|c| c.from.is_none()) {
            copied.extend(c.sources.iter().map(|s| clean(s)));
        }
    }
    assert_eq!(
        let_in, copied,
        ".dockerignore's !lines and the COPY sources differ"
    );
}

#[test]
fn the_builder_has_the_crates_toolchain_and_the_runtimes_glibc() {
    let file = dockerfile();
    let version = |v: &str| -> Vec<u32> { v.split('.').map(|p| p.parse().unwrap()).collect() };
    let rust = &file.args["RUST_VERSION"];
    assert!(
        version(rust) >= version(env!("CARGO_PKG_RUST_VERSION")),
        "RUST_VERSION {rust} is older than Cargo.toml's rust-version"
    );
    // A binary linked against a newer glibc than the runtime's fails to start.
    let debian = |image: &str| {
        [
            ("bookworm", "12"),
            ("debian12", "12"),
            ("trixie", "13"),
            ("debian13", "13"),
        ]
        .iter()
        .find(|(name, _)| image.contains(name))
        .map(|(_, release)| *release)
        .unwrap_or_else(|| panic!("{image}: which Debian release?"))
    };
    let builder = &file.stages.first().unwrap().base;
    assert_eq!(
        debian(builder),
        debian(&file.runtime().base),
        "{builder} vs the runtime's"
    );
    // What distroless/cc (glibc and libgcc_s) provides.
    let ldd = Command::new("ldd").arg(GLINT).output().unwrap();
    let libraries = String::from_utf8(ldd.stdout).unwrap();
    for line in libraries.lines() {
        let name = line.split_whitespace().next().unwrap_or_default();
        let name = name.rsplit('/').next().unwrap();
        let provided = [
            "linux-vdso.so.1",
            "libc.so.6",
            "libm.so.6",
            "libgcc_s.so.1",
            "libdl.so.2",
        ]
        .contains(&name)
            || name.starts_with("ld-linux")
            || name.starts_with("libpthread")
            || name.starts_with("librt");
        assert!(
            provided,
            "the binary links against {name}, which the runtime image lacks"
        );
    }
}

/// The subcommands `glint --help` lists.
fn subcommands() -> Vec<String> {
    let out = Command::new(GLINT).arg("--help").output().unwrap();
    let help = String::from_utf8(out.stdout).unwrap();
    help.lines()
        .skip_while(|l| !l.starts_with("Commands:"))
        .skip(1)
        .take_while(|l| !l.trim().is_empty())
        .filter_map(|l| l.split_whitespace().next().map(String::from))
        .collect()
}

/// The image's user as (uid, gid).
fn image_user(file: &Dockerfile) -> (u32, u32) {
    let user = file.runtime().one("USER");
    let numeric = |s: &str| {
        s.parse::<u32>().unwrap_or_else(|_| {
            panic!("USER {user}: a numeric uid:gid, so runAsNonRoot can check it")
        })
    };
    let (uid, gid) = user.split_once(':').unwrap_or((user, user));
    (numeric(uid), numeric(gid))
}

/// The port of the image's GLINT_BIND.
fn image_port(file: &Dockerfile) -> u16 {
    let bind = &file.runtime().env()["GLINT_BIND"];
    bind.parse::<SocketAddr>()
        .expect("GLINT_BIND is an address")
        .port()
}

#[test]
fn the_runtime_stage_runs_the_built_binary_as_a_non_root_user_on_its_port() {
    let file = dockerfile();
    let runtime = file.runtime();
    let (uid, gid) = image_user(&file);
    assert!(uid != 0 && gid != 0, "USER {uid}:{gid} is root");

    let port = image_port(&file);
    let exposed: Vec<String> = runtime
        .all("EXPOSE")
        .flat_map(|a| a.split_whitespace())
        .map(String::from)
        .collect();
    assert_eq!(
        exposed,
        [port.to_string()],
        "EXPOSE is GLINT_BIND's port, and only it"
    );

    // The entrypoint is the file the build stage produced.
    let entrypoint = exec_form(runtime.one("ENTRYPOINT"));
    assert_eq!(
        entrypoint.len(),
        1,
        "ENTRYPOINT is the binary alone; CMD holds the arguments"
    );
    let plan = build_plan(&file);
    let installed = copies(runtime)
        .into_iter()
        .find(|c| c.dest == entrypoint[0])
        .unwrap_or_else(|| panic!("nothing is copied to the entrypoint {}", entrypoint[0]));
    assert_eq!(installed.sources.len(), 1);
    assert!(
        plan.artifacts.contains_key(&installed.sources[0]),
        "the entrypoint comes from {}, which the build stage does not produce ({:?})",
        installed.sources[0],
        plan.artifacts
    );
    assert!(plan.artifacts[&installed.sources[0]].ends_with("/glint"));

    let cmd = exec_form(runtime.one("CMD"));
    assert!(
        subcommands().contains(&cmd[0]),
        "CMD {cmd:?}: {} is not a subcommand of glint --help ({:?})",
        cmd[0],
        subcommands()
    );
    assert_eq!(cmd[0], "serve");

    // HEALTHCHECK [--options] CMD ["/usr/local/bin/glint", "health"]: on the
    // bound port (glint health's default URL), with Docker's timeout above
    // the check's own.
    let (options, rest) = flags_and_rest(runtime.one("HEALTHCHECK"));
    let check = exec_form(rest.strip_prefix("CMD").expect("HEALTHCHECK CMD").trim());
    assert_eq!(check, [entrypoint[0].clone(), "health".to_string()]);
    let help = Command::new(GLINT)
        .args(["health", "--help"])
        .output()
        .unwrap();
    assert!(help.status.success());
    let help = String::from_utf8(help.stdout).unwrap();
    let default_url = help
        .split("--url <URL>")
        .nth(1)
        .and_then(|s| s.split("[default: ").nth(1))
        .and_then(|s| s.split(']').next())
        .expect("glint health --help shows the default URL");
    let url: glint::health::HttpUrl = default_url.parse().unwrap();
    assert_eq!(
        (url.host.as_str(), url.port),
        ("127.0.0.1", port),
        "glint health's default URL"
    );
    let seconds = |s: &str| {
        s.strip_suffix('s')
            .and_then(|n| n.parse::<u64>().ok())
            .unwrap()
    };
    let timeout = Duration::from_secs(seconds(&options["timeout"]));
    assert!(
        timeout > glint::health::TIMEOUT,
        "HEALTHCHECK --timeout must exceed glint health's"
    );

    let labels: BTreeMap<String, String> = runtime.all("LABEL").flat_map(key_values).collect();
    let label = |key: &str| {
        labels
            .get(&format!("org.opencontainers.image.{key}"))
            .unwrap_or_else(|| panic!("no org.opencontainers.image.{key} label"))
            .as_str()
    };
    assert_eq!(label("title"), env!("CARGO_PKG_NAME"));
    assert_eq!(label("description"), env!("CARGO_PKG_DESCRIPTION"));
    assert_eq!(label("version"), env!("CARGO_PKG_VERSION"));
    assert_eq!(label("licenses"), env!("CARGO_PKG_LICENSE"));
    label("source");
    label("revision");
}

/// A Kubernetes manifest of deploy/kubernetes/ as JSON.
fn manifest(name: &str) -> Value {
    serde_yaml_ng::from_str(&read(&format!("deploy/kubernetes/{name}"))).unwrap()
}

#[test]
fn the_kubernetes_manifests_agree_with_the_image() {
    let file = dockerfile();
    let deployment = manifest("deployment.yaml");
    let pod = &deployment["spec"]["template"]["spec"];
    let containers = pod["containers"].as_array().unwrap();
    assert_eq!(containers.len(), 1);
    let c = &containers[0];

    let (uid, gid) = image_user(&file);
    for context in [&pod["securityContext"], &c["securityContext"]] {
        assert_eq!(context["runAsNonRoot"], true);
        assert_eq!(context["runAsUser"], uid, "runAsUser is the image's USER");
        assert_eq!(context["runAsGroup"], gid);
    }
    let security = &c["securityContext"];
    assert_eq!(security["readOnlyRootFilesystem"], true);
    assert_eq!(security["allowPrivilegeEscalation"], false);
    assert_eq!(security["capabilities"]["drop"], serde_json::json!(["ALL"]));
    assert_eq!(
        pod["securityContext"]["seccompProfile"]["type"],
        "RuntimeDefault"
    );

    // One port, the image's, named http; the probes and the Service use the name.
    let port = image_port(&file);
    assert_eq!(
        c["ports"],
        serde_json::json!([{"name": "http", "containerPort": port, "protocol": "TCP"}])
    );
    let env: BTreeMap<&str, &str> = c["env"]
        .as_array()
        .unwrap()
        .iter()
        .map(|e| (e["name"].as_str().unwrap(), e["value"].as_str().unwrap()))
        .collect();
    assert_eq!(
        env["GLINT_BIND"].parse::<SocketAddr>().unwrap().port(),
        port
    );
    for (probe, path) in [
        ("startupProbe", "/healthz"),
        ("livenessProbe", "/healthz"),
        ("readinessProbe", "/readyz"),
    ] {
        assert_eq!(
            c[probe]["httpGet"],
            serde_json::json!({"path": path, "port": "http"}),
            "{probe}"
        );
    }
    assert_eq!(
        manifest("service.yaml")["spec"]["ports"][0]["targetPort"],
        "http"
    );

    // The arguments are the image's CMD (the entrypoint stays the binary).
    assert!(
        c.get("command").is_none(),
        "command would replace the image's ENTRYPOINT"
    );
    assert_eq!(
        c["args"],
        serde_json::json!(exec_form(file.runtime().one("CMD")))
    );

    // The kubelet's SIGKILL comes after the preStop pause and the server's grace.
    let grace: u64 = env["GLINT_SHUTDOWN_GRACE"].parse().unwrap();
    let pause = c["lifecycle"]["preStop"]["sleep"]["seconds"]
        .as_u64()
        .unwrap();
    let kill = pod["terminationGracePeriodSeconds"].as_u64().unwrap();
    assert!(
        kill > pause + grace,
        "terminationGracePeriodSeconds {kill} ≤ preStop {pause} + grace {grace}"
    );

    // The image tag and the version label are the crate's version.
    let kustomization = manifest("kustomization.yaml");
    assert_eq!(c["image"], format!("glint:{}", env!("CARGO_PKG_VERSION")));
    assert_eq!(
        kustomization["images"][0]["newTag"],
        env!("CARGO_PKG_VERSION")
    );
    assert_eq!(
        kustomization["labels"][0]["pairs"]["app.kubernetes.io/version"],
        env!("CARGO_PKG_VERSION")
    );
    let listed: BTreeSet<&str> = kustomization["resources"]
        .as_array()
        .unwrap()
        .iter()
        .map(|r| r.as_str().unwrap())
        .collect();
    let files: BTreeSet<String> = std::fs::read_dir(Path::new(REPO).join("deploy/kubernetes"))
        .unwrap()
        .map(|e| e.unwrap().file_name().to_string_lossy().into_owned())
        .filter(|n| n.ends_with(".yaml") && n != "kustomization.yaml")
        .collect();
    assert_eq!(
        listed,
        files.iter().map(String::as_str).collect(),
        "kustomization.yaml lists every manifest"
    );
}

/// `glint serve --help`.
fn serve_help() -> String {
    let help = Command::new(GLINT)
        .args(["serve", "--help"])
        .output()
        .unwrap();
    assert!(help.status.success());
    String::from_utf8(help.stdout).unwrap()
}

/// Every `GLINT_*` variable the Deployment sets is one `glint serve` reads
/// (`[env: NAME=]` in its help): a renamed flag cannot leave the manifest
/// setting nothing.
#[test]
fn the_deployments_environment_is_read_by_glint_serve() {
    let help = serve_help();
    let manifest = std::fs::read_to_string("deploy/kubernetes/deployment.yaml").unwrap();
    let names: Vec<&str> = manifest
        .lines()
        .filter_map(|l| l.trim().strip_prefix("- name: "))
        .filter(|n| n.starts_with("GLINT_"))
        .collect();
    assert!(names.contains(&"GLINT_SHUTDOWN_GRACE"), "{names:?}");
    for name in names {
        assert!(
            help.contains(&format!("[env: {name}=")),
            "deployment.yaml sets {name}, which glint serve does not read"
        );
    }
}

/// Every flag of `glint serve` has a row in the README's table of options,
/// with its environment variable (`[env: NAME=]` in the help): an option
/// added to the binary cannot stay undocumented.
#[test]
fn every_serve_option_is_in_the_readmes_table() {
    let help = serve_help();
    let readme = std::fs::read_to_string("README.md").unwrap();
    // Each option's entry: its flag line, then its description up to the
    // next flag, where clap prints the variable.
    let mut entries: Vec<(String, Option<String>)> = Vec::new();
    for line in help.lines() {
        let trimmed = line.trim_start();
        if let Some(flag) = trimmed.strip_prefix("--") {
            let flag = flag.split_whitespace().next().unwrap().to_string();
            entries.push((flag, None));
        } else if let (Some(start), Some(entry)) = (trimmed.find("[env: "), entries.last_mut()) {
            let name = &trimmed[start + "[env: ".len()..];
            entry.1 = Some(name[..name.find('=').unwrap()].to_string());
        }
    }
    let flags: Vec<&str> = entries.iter().map(|(f, _)| f.as_str()).collect();
    assert!(flags.contains(&"work-per-thread-second"), "{flags:?}");
    for (flag, variable) in entries.iter().filter(|(f, _)| f != "help") {
        let row = readme
            .lines()
            .find(|l| l.starts_with(&format!("| `--{flag}")))
            .unwrap_or_else(|| panic!("README.md's options table has no row for --{flag}"));
        let variable = variable
            .as_ref()
            .unwrap_or_else(|| panic!("--{flag} has no environment variable"));
        assert!(
            row.contains(&format!("`{variable}`")),
            "README.md's row for --{flag} does not name {variable}: {row}"
        );
    }
}
