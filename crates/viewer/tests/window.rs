//! The window under Xvfb: it opens and draws frames, and a saved L-system is derived
//! again: a broken one prints its error while the window stays open, the fixed one is
//! drawn. Without Xvfb or a GPU adapter (not even Mesa's lavapipe) the test says so and
//! passes.

use std::io::Read;
use std::path::{Path, PathBuf};
use std::process::{Child, Command, Stdio};
use std::time::{Duration, Instant};

/// An X server of our own, ended when dropped.
struct Xvfb {
    child: Child,
    display: String,
}

impl Drop for Xvfb {
    fn drop(&mut self) {
        let _ = self.child.kill();
        let _ = self.child.wait();
    }
}

fn xvfb() -> Option<Xvfb> {
    // A display number per test and process.
    static NEXT: std::sync::atomic::AtomicU32 = std::sync::atomic::AtomicU32::new(0);
    let k = NEXT.fetch_add(1, std::sync::atomic::Ordering::Relaxed);
    let n = 100 + (std::process::id() % 400) * 4 + k % 4;
    let child = Command::new("Xvfb")
        .args([
            format!(":{n}").as_str(),
            "-screen",
            "0",
            "640x480x24",
            "-nolisten",
            "tcp",
        ])
        .stdout(Stdio::null())
        .stderr(Stdio::null())
        .spawn()
        .ok()?;
    let mut x = Xvfb {
        child,
        display: format!(":{n}"),
    };
    let socket = PathBuf::from(format!("/tmp/.X11-unix/X{n}"));
    let t0 = Instant::now();
    // Ours once the socket takes connections and our server still runs (not another's
    // socket; the file appears before the server listens on it).
    while std::os::unix::net::UnixStream::connect(&socket).is_err()
        || x.child.try_wait().ok()?.is_some()
    {
        if t0.elapsed() > Duration::from_secs(10) {
            return None;
        }
        std::thread::sleep(Duration::from_millis(50));
    }
    Some(x)
}

fn ready() -> Option<Xvfb> {
    match sprig_viewer::gpu::Gpu::new() {
        Err(sprig_viewer::Error::NoAdapter(e)) => {
            eprintln!("skipped: no GPU adapter (install mesa-vulkan-drivers): {e}");
            return None;
        }
        Err(e) => panic!("{e}"),
        Ok(_) => {}
    }
    let x = xvfb();
    if x.is_none() {
        eprintln!("skipped: no Xvfb (install xvfb)");
    }
    x
}

fn example(name: &str) -> PathBuf {
    Path::new(env!("CARGO_MANIFEST_DIR"))
        .join("../../examples")
        .join(name)
}

/// Waits for the child, killing it after `limit`.
fn wait(child: &mut Child, limit: Duration) -> std::process::ExitStatus {
    let t0 = Instant::now();
    loop {
        if let Some(s) = child.try_wait().unwrap() {
            return s;
        }
        if t0.elapsed() > limit {
            let _ = child.kill();
            panic!("sprig-view ran past {limit:?}");
        }
        std::thread::sleep(Duration::from_millis(50));
    }
}

#[test]
fn the_window_opens_and_draws() {
    let Some(x) = ready() else {
        return;
    };
    let mut child = Command::new(env!("CARGO_BIN_EXE_sprig-view"))
        .arg(example("flowering-stem"))
        .args(["--size", "200x200", "--exit-after", "3"])
        .env("DISPLAY", &x.display)
        .stderr(Stdio::piped())
        .spawn()
        .unwrap();
    let status = wait(&mut child, Duration::from_secs(120));
    let mut err = String::new();
    child
        .stderr
        .take()
        .unwrap()
        .read_to_string(&mut err)
        .unwrap();
    assert!(status.success(), "{err}");
    assert!(err.contains("drawing on"), "{err}");
}

/// Polls a log file until it holds `text` (after `from` bytes).
fn wait_for(log: &Path, from: usize, text: &str, child: &mut Child) -> usize {
    wait_saving(log, from, text, child, || {})
}

/// [`wait_for`], calling `save` now and every few seconds until `text` appears: a save the
/// watcher saw only half of (the file read between its truncation and its writing) is
/// made again, as an editor's next save would.
fn wait_saving(log: &Path, from: usize, text: &str, child: &mut Child, save: impl Fn()) -> usize {
    let t0 = Instant::now();
    let mut saved = Instant::now();
    save();
    loop {
        if saved.elapsed() > Duration::from_secs(5) {
            save();
            saved = Instant::now();
        }
        let s = std::fs::read_to_string(log).unwrap_or_default();
        if let Some(i) = s.get(from..).and_then(|rest| rest.find(text)) {
            return from + i + text.len();
        }
        if let Some(status) = child.try_wait().unwrap() {
            panic!("sprig-view ended ({status}) before printing `{text}`:\n{s}");
        }
        if t0.elapsed() > Duration::from_secs(90) {
            let _ = child.kill();
            panic!("no `{text}` in 90 s:\n{s}");
        }
        std::thread::sleep(Duration::from_millis(100));
    }
}

#[test]
fn a_saved_lsystem_is_derived_again_and_an_error_keeps_the_window() {
    let Some(x) = ready() else {
        return;
    };
    let dir = Path::new(env!("CARGO_TARGET_TMPDIR")).join("viewer-reload");
    let _ = std::fs::remove_dir_all(&dir);
    std::fs::create_dir_all(&dir).unwrap();
    for f in std::fs::read_dir(example("flowering-stem")).unwrap() {
        let f = f.unwrap().path();
        std::fs::copy(&f, dir.join(f.file_name().unwrap())).unwrap();
    }
    let lsystem = dir.join("stem.l");
    let good = std::fs::read_to_string(&lsystem).unwrap();
    let log = dir.join("stderr.txt");
    let mut child = Command::new(env!("CARGO_BIN_EXE_sprig-view"))
        .arg(&dir)
        .args(["--size", "200x200"])
        .env("DISPLAY", &x.display)
        .stderr(std::fs::File::create(&log).unwrap())
        .spawn()
        .unwrap();
    let at = wait_for(&log, 0, "drawing on", &mut child);
    std::thread::sleep(Duration::from_millis(500));
    let broken = format!("{good}\ngarbage --> (((\n");
    let at = wait_saving(&log, at, "expected `Lsystem:`", &mut child, || {
        std::fs::write(&lsystem, &broken).unwrap()
    });
    assert!(child.try_wait().unwrap().is_none(), "the window closed");
    let fixed = good.replace("derivation length: N + 1", "derivation length: 3");
    assert_ne!(fixed, good, "the example's derivation length changed");
    wait_saving(&log, at, "reloaded (", &mut child, || {
        std::fs::write(&lsystem, &fixed).unwrap()
    });
    let _ = child.kill();
    let _ = child.wait();
}

/// Where `xdotool` (which sends the window keys and drags) is missing, says so.
fn xdotool(display: &str, args: &[&str]) -> Option<String> {
    let out = Command::new("xdotool")
        .args(args)
        .env("DISPLAY", display)
        .output()
        .ok()?;
    out.status
        .success()
        .then(|| String::from_utf8_lossy(&out.stdout).trim().to_string())
}

/// Presses key `k` in `window`. xdotool's key now and then fails while the window is
/// busy (seen once in ten runs beside a fuzzer); it is sent again, a few times.
fn press(display: &str, window: &str, k: &str) {
    for _ in 0..10 {
        xdotool(display, &["windowfocus", "--sync", window]);
        if xdotool(display, &["key", "--window", window, k]).is_some() {
            return;
        }
        std::thread::sleep(Duration::from_millis(200));
    }
    panic!("xdotool could not send `{k}` in ten tries");
}

/// [`ready`], where `xdotool` (which presses the window's keys) is there too.
fn ready_with_keys() -> Option<Xvfb> {
    let x = ready()?;
    if xdotool(&x.display, &["version"]).is_none() {
        eprintln!("skipped: no xdotool (install xdotool) to press the window's keys");
        return None;
    }
    Some(x)
}

/// Opens `model` in a window on `x` with `args`, run in a fresh `folder` of the test
/// target's, its stderr in `stderr.txt` there.
fn open(x: &Xvfb, folder: &str, model: &str, args: &[&str]) -> (PathBuf, PathBuf, Child) {
    let dir = Path::new(env!("CARGO_TARGET_TMPDIR")).join(folder);
    let _ = std::fs::remove_dir_all(&dir);
    std::fs::create_dir_all(&dir).unwrap();
    let log = dir.join("stderr.txt");
    let child = Command::new(env!("CARGO_BIN_EXE_sprig-view"))
        .arg(example(model))
        .args(args)
        .current_dir(&dir)
        .env("DISPLAY", &x.display)
        .stderr(std::fs::File::create(&log).unwrap())
        .spawn()
        .unwrap();
    (dir, log, child)
}

/// `]` selects a shader parameter, `+` scales it live (the window says the `--set` that
/// gives the same), `M` switches between the compiled materials and the preview's look,
/// `W` to the wireframe and back, Space runs the derivation.
#[test]
fn sliders_m_and_space_work_live() {
    let Some(x) = ready_with_keys() else {
        return;
    };
    let (_, log, mut child) = open(&x, "viewer-sliders", "backlit-leaf", &["--size", "120x100"]);
    let at = wait_for(&log, 0, "drawing on", &mut child);
    let window = xdotool(&x.display, &["search", "--sync", "--name", "sprig-view"])
        .and_then(|w| w.lines().next().map(String::from))
        .expect("the window");
    let key = |k: &str| press(&x.display, &window, k);
    key("bracketright");
    let at = wait_for(&log, at, "--set ", &mut child);
    key("equal");
    let at = wait_for(&log, at, "×1.100", &mut child);
    let text = std::fs::read_to_string(&log).unwrap();
    let line = text
        .lines()
        .rev()
        .find(|l| l.contains("×1.100"))
        .unwrap()
        .to_string();
    assert!(line.contains("(2 of "), "{line}");
    let title = xdotool(&x.display, &["getwindowname", &window]).unwrap();
    assert!(title.contains("×1.100"), "{title}");
    key("m");
    let at = wait_for(&log, at, "look Preview", &mut child);
    key("m");
    let at = wait_for(&log, at, "look Materials", &mut child);
    key("w");
    let at = wait_for(&log, at, "wireframe on", &mut child);
    key("w");
    let at = wait_for(&log, at, "wireframe off", &mut child);
    // Space runs from the axiom (the last step is shown) to the derivation length, 1.
    key("space");
    let at = wait_for(&log, at, "reloaded (step 0", &mut child);
    let at = wait_for(&log, at, "reloaded (step 1", &mut child);
    wait_for(&log, at, "run ended at step 1", &mut child);
    key("q");
    let status = wait(&mut child, Duration::from_secs(30));
    assert!(status.success());
    let text = std::fs::read_to_string(&log).unwrap();
    assert!(!text.contains("GPU error"), "{text}");
}

/// `T` refines the view in the window and `S` saves it: the saved PNG is the headless
/// `--screenshot --trace` of the same view and size; an orbit goes back to the rasterized
/// view, and `T` then traces the moved view.
#[test]
fn t_refines_the_view_and_s_saves_it() {
    let Some(x) = ready_with_keys() else {
        return;
    };
    let (dir, log, mut child) = open(
        &x,
        "viewer-refine",
        "flowering-stem",
        &["--size", "120x100", "--trace", "8"],
    );
    let at = wait_for(&log, 0, "drawing on", &mut child);
    let window = xdotool(&x.display, &["search", "--sync", "--name", "sprig-view"])
        .and_then(|w| w.lines().next().map(String::from))
        .expect("the window");
    let key = |k: &str| press(&x.display, &window, k);
    key("t");
    let at = wait_for(&log, at, "traced 8 samples per pixel", &mut child);
    let title = xdotool(&x.display, &["getwindowname", &window]).unwrap();
    assert!(title.contains("8/8 samples per pixel"), "{title}");
    key("s");
    let at = wait_for(&log, at, "saved ", &mut child);
    let (png, exr) = (
        dir.join("flowering-stem-trace-1.png"),
        dir.join("flowering-stem-trace-1.exr"),
    );
    assert!(exr.is_file(), "no {}", exr.display());
    let shot = dir.join("headless.png");
    let headless = Command::new(env!("CARGO_BIN_EXE_sprig-view"))
        .arg(example("flowering-stem"))
        .args(["--size", "120x100", "--trace", "8", "-q", "--screenshot"])
        .arg(&shot)
        .status()
        .unwrap();
    assert!(headless.success());
    let saved = image::open(&png).unwrap().to_rgb8();
    assert_eq!(saved, image::open(&shot).unwrap().to_rgb8());
    // An orbit goes back to the rasterized view; `T` then traces the moved view.
    xdotool(
        &x.display,
        &[
            "mousemove",
            "--window",
            &window,
            "60",
            "50",
            "mousedown",
            "1",
            "mousemove",
            "--window",
            &window,
            "90",
            "60",
            "mouseup",
            "1",
        ],
    )
    .expect("xdotool drag");
    let at = wait_for(&log, at, "back to the rasterized view", &mut child);
    key("t");
    let at = wait_for(&log, at, "traced 8 samples per pixel", &mut child);
    key("s");
    wait_for(&log, at, "saved ", &mut child);
    let moved = image::open(dir.join("flowering-stem-trace-2.png"))
        .unwrap()
        .to_rgb8();
    assert_ne!(moved, saved, "the orbit did not move the traced view");
    key("q");
    let status = wait(&mut child, Duration::from_secs(30));
    assert!(status.success());
}
