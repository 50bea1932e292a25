//! `sprig view` runs `sprig-view` from beside `sprig`, passing its arguments and exit
//! status on, and says how to build it where it is missing.

mod common;

use std::process::Command;

/// A copy of `sprig` alone in a folder of its own.
fn lone_sprig(name: &str) -> std::path::PathBuf {
    let dir = common::scratch(name);
    let sprig = dir.join(format!("sprig{}", std::env::consts::EXE_SUFFIX));
    std::fs::copy(env!("CARGO_BIN_EXE_sprig"), &sprig).unwrap();
    sprig
}

/// Runs `cmd`, again while Linux says "text file busy": another test's thread copying
/// its executable may have forked a child that holds that copy open for writing until
/// the child execs (a known race of copying then running an executable in one process).
fn output(cmd: &mut Command) -> std::process::Output {
    for _ in 0..100 {
        match cmd.output() {
            Err(e) if e.kind() == std::io::ErrorKind::ExecutableFileBusy => {
                std::thread::sleep(std::time::Duration::from_millis(20))
            }
            r => return r.expect("the copy of sprig runs"),
        }
    }
    panic!("the copy of sprig stayed busy for 2 s");
}

#[test]
fn a_missing_viewer_says_how_to_build_it() {
    let sprig = lone_sprig("view-missing");
    let o = output(Command::new(&sprig).args(["view", "examples/bush"]));
    assert!(!o.status.success());
    let e = common::stderr(&o);
    assert!(
        e.contains("sprig-view") && e.contains("cargo build --release -p sprig-viewer"),
        "{e}"
    );
}

#[cfg(unix)]
#[test]
fn the_viewer_gets_the_arguments_and_gives_its_status() {
    use std::os::unix::fs::PermissionsExt;
    let sprig = lone_sprig("view-passes-on");
    let dir = sprig.parent().unwrap();
    let log = dir.join("args.txt");
    let fake = dir.join("sprig-view");
    std::fs::write(
        &fake,
        format!(
            "#!/bin/sh\nprintf '%s\\n' \"$@\" > '{}'\nexit 3\n",
            log.display()
        ),
    )
    .unwrap();
    std::fs::set_permissions(&fake, std::fs::Permissions::from_mode(0o755)).unwrap();
    let o = output(Command::new(&sprig).args([
        "view",
        "m",
        "--screenshot",
        "a b.png",
        "--help",
        "-n",
        "2",
    ]));
    assert_eq!(o.status.code(), Some(3), "{}", common::stderr(&o));
    let got = std::fs::read_to_string(&log).unwrap();
    assert_eq!(got, "m\n--screenshot\na b.png\n--help\n-n\n2\n");
}
