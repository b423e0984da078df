//! `--data DIR`: tables that add to or override the compiled-in metals,
//! validated at start-up with errors that name the file and line.

use std::path::PathBuf;
use std::process::Command;

use glint::cli::load_database;

fn temp_dir(name: &str) -> PathBuf {
    let dir = std::env::temp_dir().join(format!("glint-test-{name}-{}", std::process::id()));
    let _ = std::fs::remove_dir_all(&dir);
    std::fs::create_dir_all(&dir).unwrap();
    dir
}

const INDEX: &str = "id,name,dataset,reference,licence,notes\n\
sn,Tin (my lab),ellipsometry 2026,Lab report 12,proprietary,measured on tinplate\n\
fe,Iron (override),my set,none,proprietary,replaces the embedded fe\n";

#[test]
fn data_directory_adds_and_overrides_metals() {
    let dir = temp_dir("ok");
    std::fs::write(dir.join("index.csv"), INDEX).unwrap();
    std::fs::write(
        dir.join("sn.csv"),
        "wavelength_nm,n,k\n380,1.0,4.0\n780,2.0,6.0\n",
    )
    .unwrap();
    std::fs::write(
        dir.join("fe.csv"),
        "wavelength_nm,n,k\n400,2.0,3.0\n700,3.0,3.0\n",
    )
    .unwrap();
    let db = load_database(Some(&dir)).unwrap();
    let sn = db.get("sn").unwrap();
    assert_eq!(sn.at(580.0).unwrap(), (1.5, 5.0));
    assert_eq!(sn.provenance.licence, "proprietary");
    let fe = db.get("fe").unwrap();
    assert_eq!(fe.name, "Iron (override)");
    assert_eq!(fe.range_nm(), [400.0, 700.0]);
    // The embedded metals are still there, in their order, with sn appended.
    assert_eq!(db.ids().next(), Some("fe"));
    assert!(db.get("cu").is_some());
    assert_eq!(db.ids().last(), Some("sn"));
}

#[test]
fn a_bad_table_stops_the_server_with_file_and_line() {
    let dir = temp_dir("bad");
    std::fs::write(dir.join("index.csv"), INDEX).unwrap();
    std::fs::write(
        dir.join("sn.csv"),
        "wavelength_nm,n,k\n380,1.0,4.0\n780,2.0,6.0\n",
    )
    .unwrap();
    std::fs::write(
        dir.join("fe.csv"),
        "wavelength_nm,n,k\n400,2.0,3.0\n500,0,3.0\n700,3.0,3.0\n",
    )
    .unwrap();
    let out = Command::new(env!("CARGO_BIN_EXE_glint"))
        .args(["serve", "--bind", "127.0.0.1:0", "--data"])
        .arg(&dir)
        .output()
        .unwrap();
    assert!(!out.status.success());
    let stderr = String::from_utf8_lossy(&out.stderr);
    assert!(
        stderr.contains("fe.csv, line 3: n must be finite and > 0"),
        "{stderr}"
    );

    std::fs::remove_file(dir.join("sn.csv")).unwrap();
    let err = load_database(Some(&dir)).unwrap_err();
    assert!(err.contains("sn.csv"), "{err}");
}
