//! Embeds the metal database (`data/metals/index.csv` and one CSV per id)
//! into the binary, so `glint serve` needs no files at run time.

use std::{env, fs, path::Path};

fn main() {
    let dir = Path::new(env!("CARGO_MANIFEST_DIR")).join("data/metals");
    println!("cargo:rerun-if-changed={}", dir.display());
    let index = fs::read_to_string(dir.join("index.csv")).expect("data/metals/index.csv");
    let mut out =
        String::from("/// (id, CSV text) of every table listed in data/metals/index.csv.\n");
    out.push_str("pub static EMBEDDED_TABLES: &[(&str, &str)] = &[\n");
    for line in index.lines().skip(1).filter(|l| !l.trim().is_empty()) {
        // Ids are plain tokens, so the first field never needs CSV quoting.
        let id = line.split(',').next().unwrap().trim();
        let file = dir.join(format!("{id}.csv"));
        assert!(
            file.exists(),
            "index.csv lists {id} but {} is missing",
            file.display()
        );
        println!("cargo:rerun-if-changed={}", file.display());
        out.push_str(&format!(
            "    ({id:?}, include_str!({:?})),\n",
            file.display().to_string()
        ));
    }
    out.push_str("];\n/// The text of data/metals/index.csv.\n");
    out.push_str(&format!(
        "pub static EMBEDDED_INDEX: &str = include_str!({:?});\n",
        dir.join("index.csv").display().to_string()
    ));
    fs::write(
        Path::new(&env::var("OUT_DIR").unwrap()).join("embedded_metals.rs"),
        out,
    )
    .unwrap();
}
