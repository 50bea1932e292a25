//! The hardening catalogue (issue 16, item 5): malformed and hostile inputs over every file
//! type and command, each run through the real `sprig` binary with the outcome it must have.
//!
//! Cases live in `tests/catalogue/*.cases`, many to a file; the format is described in
//! `tests/catalogue/README.md`. Every case runs in a folder of its own under a wall-clock
//! limit (60 s) and an address-space limit (4 GiB, `RLIMIT_AS` set in the child before
//! `exec`; an allocation past it fails, so a run that would exhaust memory aborts instead of
//! taking the machine with it), and its peak resident memory is read from `wait4`'s
//! `rusage`. A case fails on a panic (`panicked at`, exit status 101), a signal, a run past
//! the limits, raw control characters on stderr, or an outcome other than the expected one.
//! `CATALOGUE=text` runs only the cases whose name contains `text`.

use std::collections::BTreeMap;
use std::io::Read;
use std::os::unix::process::CommandExt;
use std::path::{Path, PathBuf};
use std::process::{Command, Stdio};
use std::sync::Mutex;
use std::time::{Duration, Instant};

mod common;

/// A case may run this long (wall clock) before it counts as a hang.
const TIME_LIMIT: Duration = Duration::from_secs(60);
/// The child's address space (`RLIMIT_AS`), and the most resident memory it may reach.
const MEMORY_LIMIT: u64 = 4 << 30;

#[derive(Debug, Clone, Copy, PartialEq, Eq, PartialOrd, Ord)]
enum Class {
    /// Exit status 1 (2 for the option parser's usage errors) and every `message:` on
    /// stderr.
    Error,
    /// Exit status 0, `warning:` and every `message:` on stderr.
    Warning,
    /// Exit status 0 and no warning (every `message:` on stdout or stderr).
    Ok,
    /// Not fixed yet: run and listed, never failed (`reason:` says why).
    KnownGap,
}

impl Class {
    fn name(self) -> &'static str {
        match self {
            Class::Error => "error",
            Class::Warning => "warning",
            Class::Ok => "ok",
            Class::KnownGap => "known-gap",
        }
    }
}

/// How a case's file is made.
#[derive(Debug, Clone)]
enum Content {
    /// The lines that follow the `--- NAME` line.
    Text(String),
    /// `--- NAME !escaped`: the lines, with `\xNN` turned into the byte `NN`.
    Bytes(Vec<u8>),
    /// `--- NAME !repeat N TEXT`: TEXT (with `\n` for a line break) N times, in place of
    /// `{}` in the lines that follow (or alone where none follow).
    Repeat(usize, String, String),
    /// `--- NAME !png W H`: a valid grey PNG of W × H pixels, all black, whose few hundred
    /// kilobytes decode to W × H bytes and more (a decompression bomb).
    Png(u32, u32),
    /// `--- NAME !symlink TARGET`.
    Symlink(String),
    /// `--- NAME !dir`: an empty folder.
    Dir,
}

#[derive(Debug, Clone)]
struct Case {
    /// `FILE.cases: title`.
    name: String,
    /// The case file's stem: the input type or command it is about.
    group: String,
    args: Vec<String>,
    class: Class,
    messages: Vec<String>,
    /// `absent:` texts that must appear in neither stdout nor stderr.
    absent: Vec<String>,
    /// `output FILE lacks TEXT`: a file the command writes must not contain TEXT.
    output_lacks: Vec<(String, String)>,
    reason: Option<String>,
    files: Vec<(String, Content)>,
}

fn parse_cases(path: &Path) -> Vec<Case> {
    let text = std::fs::read_to_string(path).expect("case file");
    let group = path.file_stem().unwrap().to_string_lossy().into_owned();
    let mut cases: Vec<Case> = Vec::new();
    // The file whose lines are being collected: (name, lines).
    let mut file: Option<(String, Vec<&str>)> = None;
    let finish_file = |case: &mut Case, file: &mut Option<(String, Vec<&str>)>| {
        if let Some((name, lines)) = file.take() {
            let mut body = lines.join("\n");
            if !lines.is_empty() {
                body.push('\n');
            }
            let content = match name.split_once(" !") {
                Some((name, generator)) => {
                    let content = generator_content(generator, &body, path);
                    (name.trim().to_string(), content)
                }
                None => (name, Content::Text(body)),
            };
            case.files.push(content);
        }
    };
    for (n, line) in text.lines().enumerate() {
        let at = || format!("{}:{}", path.display(), n + 1);
        if let Some(title) = line.strip_prefix("=== ") {
            if let Some(case) = cases.last_mut() {
                finish_file(case, &mut file);
            }
            cases.push(Case {
                name: format!("{group}: {}", title.trim()),
                group: group.clone(),
                args: Vec::new(),
                class: Class::Ok,
                messages: Vec::new(),
                absent: Vec::new(),
                output_lacks: Vec::new(),
                reason: None,
                files: Vec::new(),
            });
            continue;
        }
        let Some(case) = cases.last_mut() else {
            assert!(
                line.trim().is_empty() || line.starts_with('#'),
                "{}: text before the first `=== ` case",
                at()
            );
            continue;
        };
        if let Some(name) = line.strip_prefix("--- ") {
            finish_file(case, &mut file);
            file = Some((name.trim().to_string(), Vec::new()));
            continue;
        }
        if let Some((_, lines)) = &mut file {
            lines.push(line);
            continue;
        }
        if line.trim().is_empty() || line.starts_with('#') {
            continue;
        }
        let (key, value) = line
            .split_once(':')
            .unwrap_or_else(|| panic!("{}: expected `key: value`", at()));
        let value = value.trim().to_string();
        match key.trim() {
            "args" => case.args = split_args(&value),
            "expect" => {
                case.class = match value.as_str() {
                    "error" => Class::Error,
                    "warning" => Class::Warning,
                    "ok" => Class::Ok,
                    "known-gap" => Class::KnownGap,
                    other => panic!("{}: unknown class `{other}`", at()),
                }
            }
            "message" => case.messages.push(value),
            "absent" => case.absent.push(value),
            "output" => {
                let (file, text) = value
                    .split_once(" lacks ")
                    .unwrap_or_else(|| panic!("{}: expected `output: FILE lacks TEXT`", at()));
                case.output_lacks.push((file.to_string(), text.to_string()));
            }
            "reason" => case.reason = Some(value),
            other => panic!("{}: unknown key `{other}`", at()),
        }
    }
    if let Some(case) = cases.last_mut() {
        finish_file(case, &mut file);
    }
    for case in &cases {
        assert!(!case.args.is_empty(), "{}: no `args:`", case.name);
        assert!(
            case.class != Class::KnownGap || case.reason.is_some(),
            "{}: a known gap needs a `reason:`",
            case.name
        );
        assert!(
            !matches!(case.class, Class::Error | Class::Warning) || !case.messages.is_empty(),
            "{}: an error or warning case names at least one `message:`",
            case.name
        );
    }
    cases
}

fn generator_content(generator: &str, body: &str, path: &Path) -> Content {
    let mut words = generator.split_whitespace();
    let kind = words.next().unwrap_or_default();
    let number = |w: Option<&str>| -> usize {
        w.and_then(|w| w.parse().ok())
            .unwrap_or_else(|| panic!("{}: `!{generator}` needs a number", path.display()))
    };
    match kind {
        "escaped" => Content::Bytes(unescape(body)),
        "repeat" => {
            let n = number(words.next());
            let text = words.collect::<Vec<_>>().join(" ").replace("\\n", "\n");
            Content::Repeat(n, text, body.to_string())
        }
        "png" => {
            let w = number(words.next()) as u32;
            let h = number(words.next()) as u32;
            Content::Png(w, h)
        }
        "symlink" => Content::Symlink(words.next().expect("symlink target").to_string()),
        "dir" => Content::Dir,
        other => panic!("{}: unknown generator `!{other}`", path.display()),
    }
}

/// `\xNN` as the byte NN; everything else as written.
fn unescape(text: &str) -> Vec<u8> {
    let b = text.as_bytes();
    let mut out = Vec::with_capacity(b.len());
    let mut i = 0;
    while i < b.len() {
        if b[i] == b'\\'
            && b.get(i + 1) == Some(&b'x')
            && i + 4 <= b.len()
            && let Some(v) = std::str::from_utf8(&b[i + 2..i + 4])
                .ok()
                .and_then(|h| u8::from_str_radix(h, 16).ok())
        {
            out.push(v);
            i += 4;
            continue;
        }
        out.push(b[i]);
        i += 1;
    }
    out
}

/// Words split at spaces; `'…'` keeps spaces inside one word.
fn split_args(line: &str) -> Vec<String> {
    let mut args = Vec::new();
    let mut word = String::new();
    let mut quoted = false;
    let mut any = false;
    for c in line.chars() {
        match c {
            '\'' => {
                quoted = !quoted;
                any = true;
            }
            c if c.is_whitespace() && !quoted => {
                if any || !word.is_empty() {
                    args.push(std::mem::take(&mut word));
                }
                any = false;
            }
            c => word.push(c),
        }
    }
    if any || !word.is_empty() {
        args.push(word);
    }
    args
}

/// A PNG of `w × h` one-bit grey pixels, all 0, written by hand: its image data are a zlib
/// stream of one literal zero and then copies of 258 bytes at distance 1 in fixed-Huffman
/// blocks, so a 20000² image takes about 300 kB.
fn bomb_png(w: u32, h: u32) -> Vec<u8> {
    let raw_len = (w as u64).div_ceil(8).saturating_add(1) * h as u64;
    let mut bits = BitWriter::default();
    bits.put(1, 1); // BFINAL
    bits.put(0b01, 2); // fixed Huffman codes
    // Literal 0: the 8-bit code 0x30, most significant bit first.
    bits.put_code(0x30, 8);
    let mut left = raw_len - 1;
    while left > 0 {
        let n = left.min(258);
        if n < 3 {
            for _ in 0..n {
                bits.put_code(0x30, 8);
            }
        } else if n == 258 {
            // Length 258: code 285, the 8-bit code 0xC5; distance 1: the 5-bit code 0.
            bits.put_code(0xC5, 8);
            bits.put_code(0, 5);
        } else {
            // Lengths 3..257 by their literal/length code and extra bits.
            let (code, base, extra) = length_code(n as u32);
            if code < 280 {
                bits.put_code(code - 256, 7);
            } else {
                bits.put_code(code - 280 + 0xC0, 8);
            }
            bits.put(n as u32 - base, extra);
            bits.put_code(0, 5);
        }
        left -= n;
    }
    bits.put_code(0, 7); // end of block (256)
    let mut zlib = vec![0x78, 0x01];
    zlib.extend(bits.finish());
    // Adler-32 of raw_len zero bytes: a = 1, b = raw_len (mod 65521).
    let adler = ((raw_len % 65521) << 16) as u32 | 1;
    zlib.extend(adler.to_be_bytes());
    let mut png = b"\x89PNG\r\n\x1a\n".to_vec();
    let mut ihdr = Vec::new();
    ihdr.extend(w.to_be_bytes());
    ihdr.extend(h.to_be_bytes());
    ihdr.extend([1, 0, 0, 0, 0]); // bit depth 1, grey, deflate, filter 0, no interlace
    chunk(&mut png, b"IHDR", &ihdr);
    chunk(&mut png, b"IDAT", &zlib);
    chunk(&mut png, b"IEND", &[]);
    png
}

/// Deflate's length code for a copy of `n` bytes (3 ≤ n ≤ 257): (code, base length, extra bits).
fn length_code(n: u32) -> (u32, u32, u32) {
    let mut code = 257;
    let mut base = 3;
    let mut extra = 0;
    loop {
        let span = 1 << extra;
        if n < base + span || code == 284 {
            return (code, base, extra);
        }
        base += span;
        code += 1;
        // Codes 265.. take 1 extra bit, 269.. 2, 273.. 3, 277.. 4, 281.. 5.
        if code >= 265 {
            extra = (code - 261) / 4;
        }
    }
}

#[derive(Default)]
struct BitWriter {
    bytes: Vec<u8>,
    acc: u32,
    n: u32,
}

impl BitWriter {
    /// `count` bits of `v`, least significant first (deflate's order for values).
    fn put(&mut self, v: u32, count: u32) {
        for i in 0..count {
            self.acc |= ((v >> i) & 1) << self.n;
            self.n += 1;
            if self.n == 8 {
                self.bytes.push(self.acc as u8);
                self.acc = 0;
                self.n = 0;
            }
        }
    }

    /// A Huffman code of `count` bits, most significant first.
    fn put_code(&mut self, code: u32, count: u32) {
        for i in (0..count).rev() {
            self.put((code >> i) & 1, 1);
        }
    }

    fn finish(mut self) -> Vec<u8> {
        if self.n > 0 {
            self.bytes.push(self.acc as u8);
        }
        self.bytes
    }
}

fn chunk(png: &mut Vec<u8>, kind: &[u8; 4], data: &[u8]) {
    png.extend((data.len() as u32).to_be_bytes());
    let start = png.len();
    png.extend(kind);
    png.extend(data);
    let crc = crc32(&png[start..]);
    png.extend(crc.to_be_bytes());
}

fn crc32(data: &[u8]) -> u32 {
    let mut crc = !0u32;
    for &b in data {
        crc ^= b as u32;
        for _ in 0..8 {
            crc = if crc & 1 != 0 {
                (crc >> 1) ^ 0xEDB8_8320
            } else {
                crc >> 1
            };
        }
    }
    !crc
}

fn write_files(dir: &Path, case: &Case) {
    for (name, content) in &case.files {
        let path = dir.join(name);
        if let Some(parent) = path.parent() {
            std::fs::create_dir_all(parent).unwrap();
        }
        match content {
            Content::Text(t) => std::fs::write(&path, t).unwrap(),
            Content::Bytes(b) => std::fs::write(&path, b).unwrap(),
            Content::Repeat(n, t, body) => {
                let repeated = t.repeat(*n);
                let text = if body.is_empty() {
                    repeated
                } else {
                    body.replacen("{}", &repeated, 1)
                };
                std::fs::write(&path, text).unwrap()
            }
            Content::Png(w, h) => std::fs::write(&path, bomb_png(*w, *h)).unwrap(),
            Content::Symlink(target) => std::os::unix::fs::symlink(target, &path).unwrap(),
            Content::Dir => std::fs::create_dir_all(&path).unwrap(),
        }
    }
}

/// What one run of `sprig` did.
struct Run {
    /// The exit status, or `None` where a signal ended it.
    code: Option<i32>,
    signal: Option<i32>,
    timed_out: bool,
    /// Peak resident memory in bytes.
    peak: u64,
    seconds: f64,
    stdout: String,
    stderr: String,
    raw_controls: bool,
}

fn run_sprig(dir: &Path, args: &[String]) -> Run {
    let root = common::root().canonicalize().unwrap();
    let args: Vec<String> = args
        .iter()
        .map(|a| a.replace("{root}", &root.to_string_lossy()))
        .collect();
    let mut command = Command::new(env!("CARGO_BIN_EXE_sprig"));
    command
        .args(&args)
        .current_dir(dir)
        // Bounded thread and malloc-arena counts, so that the address-space limit measures
        // the work and not the machine's core count.
        .env("RAYON_NUM_THREADS", "2")
        .env("MALLOC_ARENA_MAX", "2")
        .env_remove("RUST_BACKTRACE")
        .stdin(Stdio::null())
        .stdout(Stdio::piped())
        .stderr(Stdio::piped());
    // SAFETY: setrlimit is async-signal-safe and touches only the child's own limits.
    unsafe {
        command.pre_exec(|| {
            let limit = libc::rlimit {
                rlim_cur: MEMORY_LIMIT as libc::rlim_t,
                rlim_max: MEMORY_LIMIT as libc::rlim_t,
            };
            if libc::setrlimit(libc::RLIMIT_AS, &limit) != 0 {
                return Err(std::io::Error::last_os_error());
            }
            Ok(())
        });
    }
    let start = Instant::now();
    // Reaped by `wait4` below (which also gives its peak memory), not by `Child::wait`.
    #[allow(clippy::zombie_processes)]
    let mut child = command.spawn().expect("sprig starts");
    let pid = child.id() as libc::pid_t;
    let mut out = child.stdout.take().unwrap();
    let mut err = child.stderr.take().unwrap();
    let out_reader = std::thread::spawn(move || {
        let mut v = Vec::new();
        let _ = out.read_to_end(&mut v);
        v
    });
    let err_reader = std::thread::spawn(move || {
        let mut v = Vec::new();
        let _ = err.read_to_end(&mut v);
        v
    });
    let mut timed_out = false;
    let (status, usage) = loop {
        let mut status = 0;
        // SAFETY: rusage is plain data; wait4 fills it when it returns the pid.
        let mut usage: libc::rusage = unsafe { std::mem::zeroed() };
        let r = unsafe { libc::wait4(pid, &mut status, libc::WNOHANG, &mut usage) };
        if r == pid {
            break (status, usage);
        }
        assert!(r == 0, "wait4: {}", std::io::Error::last_os_error());
        if start.elapsed() > TIME_LIMIT && !timed_out {
            timed_out = true;
            // SAFETY: the child is ours and not yet reaped, so the pid is still its own.
            unsafe { libc::kill(pid, libc::SIGKILL) };
        }
        std::thread::sleep(Duration::from_millis(5));
    };
    let seconds = start.elapsed().as_secs_f64();
    let stdout = out_reader.join().unwrap();
    let stderr = err_reader.join().unwrap();
    let raw_controls = stderr
        .iter()
        .any(|&b| (b < 0x20 && b != b'\n' && b != b'\t') || b == 0x7f);
    let (code, signal) = if libc::WIFEXITED(status) {
        (Some(libc::WEXITSTATUS(status)), None)
    } else {
        (None, Some(libc::WTERMSIG(status)))
    };
    Run {
        code,
        signal,
        timed_out,
        peak: usage.ru_maxrss as u64 * 1024,
        seconds,
        stdout: String::from_utf8_lossy(&stdout).into_owned(),
        stderr: String::from_utf8_lossy(&stderr).into_owned(),
        raw_controls,
    }
}

/// Why the run is not the case's expected outcome, if it is not.
fn judge(case: &Case, dir: &Path, run: &Run) -> Result<(), String> {
    if run.timed_out {
        return Err(format!("ran past {} s", TIME_LIMIT.as_secs()));
    }
    if let Some(s) = run.signal {
        return Err(format!("ended by signal {s}"));
    }
    if run.stderr.contains("panicked at") || run.code == Some(101) {
        return Err("panicked".into());
    }
    if run.peak > MEMORY_LIMIT {
        return Err(format!("peak memory {} MB", run.peak >> 20));
    }
    if run.raw_controls {
        return Err("raw control characters on stderr".into());
    }
    let both = format!("{}{}", run.stdout, run.stderr);
    let expect_in = |text: &str, what: &str| -> Result<(), String> {
        for m in &case.messages {
            if !text.contains(m.as_str()) {
                return Err(format!("{what} lacks `{m}`"));
            }
        }
        Ok(())
    };
    for a in &case.absent {
        if both.contains(a.as_str()) {
            return Err(format!("the output has `{a}`"));
        }
    }
    match case.class {
        Class::Error => {
            if !matches!(run.code, Some(1 | 2)) {
                return Err(format!("exit status {:?}, not 1 or 2", run.code));
            }
            expect_in(&run.stderr, "stderr")?;
        }
        Class::Warning => {
            if run.code != Some(0) {
                return Err(format!("exit status {:?}, not 0", run.code));
            }
            if !run.stderr.contains("warning") {
                return Err("no warning".into());
            }
            expect_in(&run.stderr, "stderr")?;
        }
        Class::Ok => {
            if run.code != Some(0) {
                return Err(format!("exit status {:?}, not 0", run.code));
            }
            if run.stderr.contains("warning") {
                return Err("a warning".into());
            }
            expect_in(&both, "the output")?;
        }
        Class::KnownGap => {}
    }
    for (file, text) in &case.output_lacks {
        let written = std::fs::read(dir.join(file))
            .map_err(|e| format!("the output `{file}` cannot be read: {e}"))?;
        if String::from_utf8_lossy(&written).contains(text.as_str()) {
            return Err(format!("the output `{file}` has `{text}`"));
        }
    }
    Ok(())
}

/// The outcome a run had, as the catalogue's classes name it (for known gaps' listing).
fn observed(run: &Run) -> &'static str {
    if run.timed_out {
        "hang"
    } else if run.signal.is_some() || run.code == Some(101) {
        "crash"
    } else if run.code == Some(0) {
        if run.stderr.contains("warning") {
            "warning"
        } else {
            "ok"
        }
    } else {
        "error"
    }
}

/// At most 3000 characters of a long output: its start and its end.
fn shorten(text: &str) -> String {
    let chars: Vec<char> = text.chars().collect();
    if chars.len() <= 3000 {
        return text.to_string();
    }
    let head: String = chars[..1500].iter().collect();
    let tail: String = chars[chars.len() - 1500..].iter().collect();
    format!("{head}\n[… {} characters …]\n{tail}", chars.len() - 3000)
}

fn all_cases() -> Vec<Case> {
    let folder = common::root().join("crates/cli/tests/catalogue");
    let mut files: Vec<PathBuf> = std::fs::read_dir(&folder)
        .unwrap()
        .map(|e| e.unwrap().path())
        .filter(|p| p.extension().is_some_and(|e| e == "cases"))
        .collect();
    files.sort();
    files.iter().flat_map(|f| parse_cases(f)).collect()
}

#[test]
fn the_png_bomb_is_a_valid_png_of_its_size() {
    let png = bomb_png(1000, 30);
    let img = image::load_from_memory(&png).expect("decodes");
    assert_eq!((img.width(), img.height()), (1000, 30));
    assert!(img.to_luma8().pixels().all(|p| p.0[0] == 0));
    // The compression is what makes it a bomb: a 20000² image in a few hundred kB.
    assert!(bomb_png(20000, 20000).len() < 400_000);
}

#[test]
fn the_catalogue() {
    let filter = std::env::var("CATALOGUE").ok();
    let cases: Vec<Case> = all_cases()
        .into_iter()
        .filter(|c| filter.as_deref().is_none_or(|f| c.name.contains(f)))
        .collect();
    let mut names = std::collections::HashSet::new();
    for c in &cases {
        assert!(names.insert(c.name.clone()), "two cases named {}", c.name);
    }
    let base = PathBuf::from(env!("CARGO_TARGET_TMPDIR")).join("catalogue");
    let _ = std::fs::remove_dir_all(&base);
    let queue = Mutex::new(cases.iter().enumerate());
    let results = Mutex::new(Vec::new());
    let workers = std::thread::available_parallelism().map_or(2, |n| n.get().clamp(2, 4));
    let started = Instant::now();
    std::thread::scope(|s| {
        for _ in 0..workers {
            s.spawn(|| {
                loop {
                    let Some((i, case)) = queue.lock().unwrap().next() else {
                        break;
                    };
                    let dir = base.join(format!("{i:03}"));
                    std::fs::create_dir_all(&dir).unwrap();
                    write_files(&dir, case);
                    let run = run_sprig(&dir, &case.args);
                    let verdict = judge(case, &dir, &run);
                    // A passing case's files go at once (some cases write large files
                    // and CI's disk is small); a failing one's stay to be looked at.
                    if verdict.is_ok() {
                        let _ = std::fs::remove_dir_all(&dir);
                    }
                    results.lock().unwrap().push((i, run, verdict));
                }
            });
        }
    });
    let mut results = results.into_inner().unwrap();
    results.sort_by_key(|r| r.0);
    let mut failures = Vec::new();
    let mut classes: BTreeMap<Class, usize> = BTreeMap::new();
    let mut groups: BTreeMap<&str, BTreeMap<Class, usize>> = BTreeMap::new();
    let mut gaps = Vec::new();
    let (mut slowest, mut largest) = ((0.0, ""), (0, ""));
    for (i, run, verdict) in &results {
        let case = &cases[*i];
        *classes.entry(case.class).or_default() += 1;
        *groups
            .entry(case.group.as_str())
            .or_default()
            .entry(case.class)
            .or_default() += 1;
        if run.seconds > slowest.0 {
            slowest = (run.seconds, case.name.as_str());
        }
        if run.peak > largest.0 {
            largest = (run.peak, case.name.as_str());
        }
        if case.class == Class::KnownGap {
            gaps.push(format!(
                "  {} (now: {}, {:.1} s): {}",
                case.name,
                observed(run),
                run.seconds,
                case.reason.as_deref().unwrap_or_default()
            ));
        }
        if let Err(why) = verdict {
            failures.push(format!(
                "{} [{}]: {why}\n  args: {}\n  exit {:?}, signal {:?}, {:.1} s, {} MB\n  stderr: {}\n",
                case.name,
                case.class.name(),
                case.args.join(" "),
                run.code,
                run.signal,
                run.seconds,
                run.peak >> 20,
                shorten(run.stderr.trim_end()).replace('\n', "\n          ")
            ));
        }
    }
    println!(
        "catalogue: {} cases in {:.1} s ({} workers)",
        cases.len(),
        started.elapsed().as_secs_f64(),
        workers
    );
    let counts = |m: &BTreeMap<Class, usize>| {
        m.iter()
            .map(|(c, n)| format!("{} {n}", c.name()))
            .collect::<Vec<_>>()
            .join(", ")
    };
    println!("  classes: {}", counts(&classes));
    for (g, m) in &groups {
        println!("  {g}: {}", counts(m));
    }
    println!(
        "  slowest: {:.1} s ({}); largest peak: {} MB ({})",
        slowest.0,
        slowest.1,
        largest.0 >> 20,
        largest.1
    );
    if !gaps.is_empty() {
        println!("known gaps:\n{}", gaps.join("\n"));
    }
    assert!(
        failures.is_empty(),
        "{} of {} cases failed:\n{}",
        failures.len(),
        cases.len(),
        failures.join("\n")
    );
    if filter.is_none() {
        assert!(
            cases.len() >= 150,
            "the catalogue holds {} cases",
            cases.len()
        );
    }
}
