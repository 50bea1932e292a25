//! Finds Intel Embree 3 and, where it is installed, builds the Embree backend
//! (`cfg(sprig_embree)`, linking `libembree3`); elsewhere sprig has the built-in BVH
//! only. No feature flag: Debian's `libembree-dev` is all it takes.
//!
//! Embree is found by pkg-config (`embree3.pc`, where the install ships one) or else
//! in the usual places (`libembree3.so` and `embree3/rtcore_config.h` under /usr and
//! /usr/local: Debian's package has no .pc file). The header must say Embree 3 built
//! with the layout sprig's bindings declare (one instance level, no minimum width).
//! `SPRIG_NO_EMBREE=1` skips the search (to build and test the BVH-only sprig).

use std::env;
use std::path::{Path, PathBuf};

fn main() {
    println!("cargo::rustc-check-cfg=cfg(sprig_embree)");
    println!("cargo:rerun-if-changed=build.rs");
    println!("cargo:rerun-if-env-changed=SPRIG_NO_EMBREE");
    // Installing or removing a Debian package (libembree-dev) runs the search again.
    if Path::new("/var/lib/dpkg/status").exists() {
        println!("cargo:rerun-if-changed=/var/lib/dpkg/status");
    }
    if env::var("SPRIG_NO_EMBREE").is_ok_and(|v| !v.is_empty() && v != "0") {
        return;
    }
    match find() {
        Ok(found) => {
            // (The linker searches the system's own folders anyway.)
            for dir in found.link_paths.iter().filter(|d| !is_system(d)) {
                println!("cargo:rustc-link-search=native={}", dir.display());
            }
            println!("cargo:rustc-link-lib=dylib=embree3");
            println!("cargo:rerun-if-changed={}", found.config_header.display());
            println!("cargo:rustc-cfg=sprig_embree");
        }
        Err(Some(why)) => println!("cargo:warning=not using Embree: {why}"),
        Err(None) => {}
    }
}

fn is_system(dir: &Path) -> bool {
    ["/usr/lib", "/lib"].iter().any(|d| dir.starts_with(d)) || dir == Path::new("/usr/lib64")
}

struct Found {
    link_paths: Vec<PathBuf>,
    config_header: PathBuf,
}

/// Where Embree 3 is; `Err(None)` where it is not installed, `Err(Some(why))` where
/// it is but cannot be used.
fn find() -> Result<Found, Option<String>> {
    let mut include_dirs: Vec<PathBuf> = Vec::new();
    let mut link_paths: Vec<PathBuf> = Vec::new();
    let probe = pkg_config::Config::new()
        .atleast_version("3.0")
        .cargo_metadata(false)
        .probe("embree3");
    match probe {
        Ok(lib) => {
            include_dirs.extend(lib.include_paths);
            link_paths.extend(lib.link_paths);
        }
        // Cross builds need pkg-config's word; natively, look where packages install.
        Err(_) if env::var("HOST") != env::var("TARGET") => return Err(None),
        Err(_) => {
            let dir = lib_dirs()
                .into_iter()
                .find(|d| d.join("libembree3.so").exists())
                .ok_or(None)?;
            link_paths.push(dir);
        }
    }
    include_dirs.extend(["/usr/include", "/usr/local/include"].map(PathBuf::from));
    let config_header = include_dirs
        .iter()
        .map(|d| d.join("embree3/rtcore_config.h"))
        .find(|h| h.exists())
        .ok_or_else(|| Some("libembree3 has no headers (install libembree-dev)".into()))?;
    let text = std::fs::read_to_string(&config_header)
        .map_err(|e| Some(format!("{}: {e}", config_header.display())))?;
    let define = |name: &str| {
        text.lines().find_map(|l| {
            let mut words = l.split_whitespace();
            (words.next() == Some("#define") && words.next() == Some(name))
                .then(|| words.next().unwrap_or("").to_string())
        })
    };
    let layout = [
        ("RTC_VERSION_MAJOR", "3"),
        ("RTC_MAX_INSTANCE_LEVEL_COUNT", "1"),
        ("EMBREE_MIN_WIDTH", "0"),
    ];
    for (name, expected) in layout {
        let value = define(name);
        if value.as_deref() != Some(expected) {
            return Err(Some(format!(
                "{} has {name} {}, sprig's bindings need {expected}",
                config_header.display(),
                value.as_deref().unwrap_or("undefined")
            )));
        }
    }
    Ok(Found {
        link_paths,
        config_header,
    })
}

/// Library folders of native builds: the multiarch ones (Debian), then the others.
fn lib_dirs() -> Vec<PathBuf> {
    let mut dirs = Vec::new();
    let arch = env::var("CARGO_CFG_TARGET_ARCH").unwrap_or_default();
    let os = env::var("CARGO_CFG_TARGET_OS").unwrap_or_default();
    let target_env = env::var("CARGO_CFG_TARGET_ENV").unwrap_or_default();
    if os == "linux" && !arch.is_empty() {
        let triple = format!("{arch}-linux-{target_env}");
        for prefix in ["/usr/lib", "/lib", "/usr/local/lib"] {
            dirs.push(Path::new(prefix).join(&triple));
        }
    }
    for d in [
        "/usr/lib64",
        "/usr/lib",
        "/usr/local/lib64",
        "/usr/local/lib",
    ] {
        dirs.push(PathBuf::from(d));
    }
    dirs
}
