//! The web pages ashlar writes (the batch diff report; later the chart's index.html) opened in a
//! real browser: headless Chromium (Debian's `chromium`, which `.ci/run` installs).
//!
//! [`check_page`] loads a page twice, each run bounded by [`CHROMIUM_TIMEOUT`]:
//! 1. a copy of the page, written next to it (so relative links still resolve) with a probe
//!    script injected as the first thing in `<head>`, is loaded with `--dump-dom`. The probe
//!    records `console.error` calls, uncaught exceptions, unhandled promise rejections, CSP
//!    violations and every element that failed to load (capture-phase `error` events); on
//!    `load` it makes lazy images eager, waits for every `<img>` to settle and writes the report
//!    (base64 JSON) into a hidden `<pre id="ashlar-browser-check">`, which the harness reads back
//!    from the dumped DOM. No report in the DOM (the page never finished loading) is an error.
//! 2. when a screenshot is asked for, the unmodified page is loaded with `--screenshot`; its
//!    `--enable-logging=stderr` output is scanned for Chromium's `CONSOLE` lines that start with
//!    "Uncaught", so an error the probe could somehow not see is still caught.
//!
//! Chromium missing: with `CI=true` the tests fail ("apt-get install chromium"); elsewhere they
//! print a WARNING and check nothing. `ASHLAR_CHROMIUM=/path` picks the browser binary.

use std::io::Read as _;

use crate::common;
use std::path::{Path, PathBuf};
use std::process::{Command, Stdio};
use std::time::{Duration, Instant};

use base64::Engine as _;
use image::{Rgb, RgbImage};

/// The longest one Chromium run may take before it is killed.
pub const CHROMIUM_TIMEOUT: Duration = Duration::from_secs(30);

/// The id of the element the probe writes its report into.
const RESULT_ID: &str = "ashlar-browser-check";

/// What a page did in the browser.
#[derive(Debug, Clone, Default)]
pub struct PageReport {
    /// Every `<img>` of the page once it settled.
    pub images: Vec<ImageStatus>,
    /// Console errors, uncaught exceptions, unhandled rejections and failed loads, in order.
    pub console_errors: Vec<String>,
    /// Every inline `<svg>` of the page (the chart index shows its charts inline).
    pub svgs: Vec<SvgStatus>,
}

/// One inline `<svg>`, as the browser laid it out.
#[derive(Debug, Clone, Default)]
pub struct SvgStatus {
    /// The `id` of the `<section>` holding it.
    pub section: String,
    /// Its `<title>` elements (hover tooltips).
    pub titles: usize,
    /// The rendered boxes (left, top, width, height) of its `text.point-label` elements.
    pub labels: Vec<[f64; 4]>,
}

/// One `<img>`: its source (data URLs shortened) and whether it decoded to a picture.
#[derive(Debug, Clone)]
pub struct ImageStatus {
    /// `currentSrc`, at most 80 characters.
    pub src: String,
    /// `complete && naturalWidth > 0`.
    pub loaded: bool,
    /// `naturalWidth`.
    pub width: u32,
    /// `naturalHeight`.
    pub height: u32,
}

impl PageReport {
    /// How many `<img>` elements the page has.
    pub fn images_found(&self) -> usize {
        self.images.len()
    }

    /// How many of them loaded (`naturalWidth > 0`).
    pub fn images_loaded(&self) -> usize {
        self.images.iter().filter(|i| i.loaded).count()
    }

    /// Every problem, one a line; empty when the page is clean.
    pub fn problems(&self) -> Vec<String> {
        let mut out: Vec<String> = self.images.iter().filter(|i| !i.loaded).map(|i| format!("image did not load: {}", i.src)).collect();
        out.extend(self.console_errors.iter().map(|e| format!("console: {e}")));
        out
    }
}

/// The probe injected into the copy of the page. It must run before any of the page's scripts.
const PROBE: &str = r#"<script>/* ashlar browser check */
(() => {
  const errors = [];
  const text = (x) => {
    if (typeof x === "string") return x;
    if (x instanceof Error) return String(x);
    try { return JSON.stringify(x); } catch (_) { return String(x); }
  };
  const consoleError = console.error;
  console.error = function (...args) { errors.push(args.map(text).join(" ")); return consoleError.apply(this, args); };
  addEventListener("error", (e) => {
    const t = e.target;
    if (t && t !== window && t.nodeType === 1) {
      const src = String(t.currentSrc || t.src || t.href || "");
      errors.push("failed to load <" + t.tagName.toLowerCase() + "> " + src.slice(0, 80));
    } else {
      errors.push(String(e.message || e.error));
    }
  }, true);
  addEventListener("unhandledrejection", (e) => errors.push("Uncaught (in promise) " + text(e.reason)));
  addEventListener("securitypolicyviolation", (e) => errors.push("CSP violation: " + e.violatedDirective + " " + e.blockedURI));
  addEventListener("load", async () => {
    const images = Array.from(document.images);
    for (const i of images) if (i.loading === "lazy") i.loading = "eager";
    await Promise.all(images.map((i) => i.complete ? null : new Promise((done) => {
      i.addEventListener("load", done); i.addEventListener("error", done);
    })));
    const svgs = Array.from(document.querySelectorAll("svg")).map((svg) => ({
      section: (svg.closest("section") || {}).id || "",
      titles: svg.querySelectorAll("title").length,
      labels: Array.from(svg.querySelectorAll("text.point-label")).map((t) => {
        const r = t.getBoundingClientRect();
        return [r.left, r.top, r.width, r.height];
      }),
    }));
    const report = {
      svgs,
      images: images.map((i) => ({
        src: String(i.currentSrc || i.src).slice(0, 80),
        loaded: i.complete && i.naturalWidth > 0,
        width: i.naturalWidth, height: i.naturalHeight,
      })),
      errors,
    };
    const pre = document.createElement("pre");
    pre.id = "ashlar-browser-check";
    pre.hidden = true;
    pre.textContent = btoa(unescape(encodeURIComponent(JSON.stringify(report))));
    document.documentElement.appendChild(pre);
  });
})();
</script>
"#;

/// The Chromium binary: `ASHLAR_CHROMIUM` if set (a path that does not exist means none),
/// else `chromium` or `chromium-browser` on `PATH`.
pub fn find_chromium() -> Option<PathBuf> {
    if let Some(p) = std::env::var_os("ASHLAR_CHROMIUM").filter(|p| !p.is_empty()) {
        let p = PathBuf::from(p);
        return p.is_file().then_some(p);
    }
    let path = std::env::var_os("PATH")?;
    std::env::split_paths(&path)
        .flat_map(|d| ["chromium", "chromium-browser"].map(|n| d.join(n)))
        .find(|p| p.is_file())
}

/// The browser, or `None` after a loud warning; panics when `CI=true` (no silent skips in CI).
pub fn require_chromium(test: &str) -> Option<PathBuf> {
    if let Some(p) = find_chromium() {
        return Some(p);
    }
    if std::env::var("CI").is_ok_and(|v| v == "true") {
        panic!("{test}: chromium is not installed and CI=true: browser tests must not skip (apt-get install chromium)");
    }
    // Straight to the process's stderr: libtest captures eprintln! of a passing test.
    use std::io::Write as _;
    let _ = writeln!(std::io::stderr(), "WARNING: chromium is not installed; {test} checks nothing in a browser (apt-get install chromium)");
    None
}

/// Where screenshots go: `$CARGO_TARGET_DIR/browser/NAME`, else `<manifest>/target/browser/NAME`.
pub fn screenshot_path(name: &str) -> PathBuf {
    let manifest = &common::manifest_dir();
    let target = std::env::var_os("CARGO_TARGET_DIR").filter(|t| !t.is_empty()).map(|t| manifest.join(t)).unwrap_or_else(|| manifest.join("target"));
    target.join("browser").join(name)
}

/// The public entry point for a page test (the diff report, the chart's index.html): opens
/// `html` in Chromium, saves a screenshot to [`screenshot_path`]`(screenshot_name)` and panics
/// unless at least one image is on the page, every image loaded and the console has no errors.
/// `None` when Chromium is missing outside CI (see [`require_chromium`]).
pub fn assert_page_ok(test: &str, html: &Path, screenshot_name: &str) -> Option<PageReport> {
    require_chromium(test)?;
    let shot = screenshot_path(screenshot_name);
    let report = check_page(html, Some(&shot)).unwrap_or_else(|e| panic!("{test}: {}: {e}", html.display()));
    let problems = report.problems();
    assert!(problems.is_empty(), "{test}: {} in the browser:\n  {}", html.display(), problems.join("\n  "));
    assert!(report.images_found() + report.svgs.len() > 0, "{test}: {} has no <img> and no <svg> at all", html.display());
    eprintln!("{test}: {} images loaded, no console errors; screenshot {}", report.images_loaded(), shot.display());
    Some(report)
}

/// Opens `html` in headless Chromium: which images loaded and what went to the console as an
/// error; with `screenshot`, also saves a 1200×900 PNG of the unmodified page there.
/// `Err` when the browser is missing, fails, times out or the page never finished loading.
pub fn check_page(html: &Path, screenshot: Option<&Path>) -> Result<PageReport, String> {
    check_page_within(html, screenshot, CHROMIUM_TIMEOUT)
}

/// [`check_page`] with each Chromium run killed after `timeout`.
pub fn check_page_within(html: &Path, screenshot: Option<&Path>, timeout: Duration) -> Result<PageReport, String> {
    let chromium = find_chromium().ok_or("chromium is not installed (apt-get install chromium)")?;
    let html = std::fs::canonicalize(html).map_err(|e| format!("{}: {e}", html.display()))?;
    let source = std::fs::read_to_string(&html).map_err(|e| format!("{}: {e}", html.display()))?;
    let dir = html.parent().ok_or("page has no folder")?;
    let name = html.file_name().ok_or("page has no file name")?.to_string_lossy();

    // 1. The probed copy, next to the page; removed however this returns.
    let probed = RemoveOnDrop(dir.join(format!(".{name}.{}.ashlar-browser-check.html", std::process::id())));
    std::fs::write(&probed.0, inject(&source)).map_err(|e| format!("{}: {e}", probed.0.display()))?;
    let run = run_chromium(&chromium, &["--dump-dom".into()], &probed.0, timeout)?;
    let encoded = extract_result(&run.stdout)
        .ok_or_else(|| format!("the page never reported (no load event within the budget?); chromium said:\n{}", run.log_tail()))?;
    let json = base64::engine::general_purpose::STANDARD.decode(encoded.trim()).map_err(|e| format!("probe report: {e}"))?;
    let value: serde_json::Value = serde_json::from_slice(&json).map_err(|e| format!("probe report: {e}"))?;
    let mut report = PageReport::default();
    for v in value["svgs"].as_array().into_iter().flatten() {
        let labels = v["labels"].as_array().into_iter().flatten().map(|r| std::array::from_fn(|k| r[k].as_f64().unwrap_or(0.0))).collect();
        report.svgs.push(SvgStatus { section: v["section"].as_str().unwrap_or_default().into(), titles: v["titles"].as_u64().unwrap_or(0) as usize, labels });
    }
    for i in value["images"].as_array().into_iter().flatten() {
        report.images.push(ImageStatus {
            src: i["src"].as_str().unwrap_or_default().to_string(),
            loaded: i["loaded"].as_bool().unwrap_or(false),
            width: i["width"].as_u64().unwrap_or(0) as u32,
            height: i["height"].as_u64().unwrap_or(0) as u32,
        });
    }
    report.console_errors = value["errors"].as_array().into_iter().flatten().map(|e| e.as_str().unwrap_or_default().to_string()).collect();

    // 2. The screenshot of the page as it is; its uncaught errors count too.
    if let Some(shot) = screenshot {
        if let Some(parent) = shot.parent() {
            std::fs::create_dir_all(parent).map_err(|e| format!("{}: {e}", parent.display()))?;
        }
        let _ = std::fs::remove_file(shot);
        let shot = std::path::absolute(shot).map_err(|e| format!("{}: {e}", shot.display()))?;
        let run = run_chromium(&chromium, &[format!("--screenshot={}", shot.display()), "--hide-scrollbars".into()], &html, timeout)?;
        let png = std::fs::read(&shot).map_err(|e| format!("no screenshot at {}: {e}; chromium said:\n{}", shot.display(), run.log_tail()))?;
        if !png.starts_with(b"\x89PNG") {
            return Err(format!("{} is not a PNG", shot.display()));
        }
        for e in run.uncaught() {
            if !report.console_errors.contains(&e) {
                report.console_errors.push(e);
            }
        }
    }
    Ok(report)
}

/// The page with [`PROBE`] right after `<head>` (else after `<html>`, else after the doctype,
/// else first), so that it runs before the page's own scripts and leaves standards mode alone.
fn inject(source: &str) -> String {
    let lower = source.to_ascii_lowercase();
    let after_tag = |tag: &str| {
        let mut from = 0;
        while let Some(i) = lower[from..].find(tag).map(|i| i + from) {
            let next = lower.as_bytes().get(i + tag.len()).copied();
            if matches!(next, Some(b'>' | b' ' | b'\t' | b'\n' | b'\r')) {
                return lower[i..].find('>').map(|j| i + j + 1);
            }
            from = i + tag.len();
        }
        None
    };
    let at = after_tag("<head").or_else(|| after_tag("<html")).or_else(|| after_tag("<!doctype")).unwrap_or(0);
    format!("{}{PROBE}{}", &source[..at], &source[at..])
}

/// The text of the last `<pre id="ashlar-browser-check" ...>` in the dumped DOM.
fn extract_result(dom: &str) -> Option<&str> {
    let start = dom.rfind(&format!("id=\"{RESULT_ID}\""))?;
    let body = start + dom[start..].find('>')? + 1;
    let end = body + dom[body..].find("</pre>")?;
    Some(&dom[body..end])
}

struct RemoveOnDrop(PathBuf);

impl Drop for RemoveOnDrop {
    fn drop(&mut self) {
        let _ = std::fs::remove_file(&self.0);
    }
}

struct Run {
    stdout: String,
    stderr: String,
}

impl Run {
    /// Chromium's log without the noise of a machine with no D-Bus, GPU or display.
    fn log_tail(&self) -> String {
        let lines: Vec<&str> = self.stderr.lines().filter(|l| !l.contains("dbus") && !l.contains("D-Bus")).collect();
        lines[lines.len().saturating_sub(30)..].join("\n")
    }

    /// `[...:INFO:CONSOLE:12] "Uncaught TypeError: ...", source: file:///... (12)` lines.
    /// Chromium logs every console level as INFO, so only the uncaught ones are told apart.
    fn uncaught(&self) -> Vec<String> {
        self.stderr
            .lines()
            .filter_map(|l| l.split_once(":CONSOLE").map(|(_, rest)| rest))
            .filter_map(|rest| rest.split_once("] \"").map(|(_, m)| m))
            .filter(|m| m.starts_with("Uncaught"))
            .map(|m| m.rsplit_once("\", source:").map_or(m, |(m, _)| m).to_string())
            .collect()
    }
}

/// `file://` URL of an absolute path, percent-encoding what a URL path may not hold.
fn file_url(path: &Path) -> String {
    let mut url = String::from("file://");
    for b in path.to_string_lossy().bytes() {
        if b.is_ascii_alphanumeric() || b"/-._~".contains(&b) {
            url.push(b as char);
        } else {
            url.push_str(&format!("%{b:02X}"));
        }
    }
    url
}

/// One headless Chromium run on `page` with a fresh profile, killed (its whole process group)
/// after `timeout`.
fn run_chromium(chromium: &Path, extra: &[String], page: &Path, timeout: Duration) -> Result<Run, String> {
    use std::os::unix::process::CommandExt as _;
    let scratch = tempfile::tempdir().map_err(|e| format!("temp dir: {e}"))?;
    let (out_path, err_path) = (scratch.path().join("stdout"), scratch.path().join("stderr"));
    let file = |p: &Path| std::fs::File::create(p).map_err(|e| format!("{}: {e}", p.display()));
    let mut child = Command::new(chromium)
        .args([
            "--headless",
            "--no-sandbox",
            "--disable-gpu",
            "--disable-quic",
            "--no-first-run",
            "--disable-background-networking",
            "--disable-component-update",
            "--disable-sync",
            "--disable-dev-shm-usage",
            "--enable-logging=stderr",
            "--v=0",
            "--window-size=1200,900",
            "--run-all-compositor-stages-before-draw",
            "--virtual-time-budget=5000",
        ])
        .arg(format!("--user-data-dir={}", scratch.path().join("profile").display()))
        .args(extra)
        .arg(file_url(page))
        .stdin(Stdio::null())
        .stdout(file(&out_path)?)
        .stderr(file(&err_path)?)
        .process_group(0)
        .spawn()
        .map_err(|e| format!("cannot start {}: {e}", chromium.display()))?;
    let started = Instant::now();
    let status = loop {
        match child.try_wait().map_err(|e| format!("waiting for chromium: {e}"))? {
            Some(status) => break status,
            None if started.elapsed() > timeout => {
                // The group is the child's own (process_group(0)): the browser and its helpers.
                let _ = Command::new("kill").args(["-KILL", "--", &format!("-{}", child.id())]).status();
                let _ = child.kill();
                let _ = child.wait();
                let stderr = read_lossy(&err_path);
                let tail = Run { stdout: String::new(), stderr }.log_tail();
                return Err(format!("chromium did not finish within {timeout:?} on {}; killed. Its log:\n{tail}", page.display()));
            }
            None => std::thread::sleep(Duration::from_millis(50)),
        }
    };
    let run = Run { stdout: read_lossy(&out_path), stderr: read_lossy(&err_path) };
    if !status.success() {
        return Err(format!("chromium exited with {status} on {}:\n{}", page.display(), run.log_tail()));
    }
    Ok(run)
}

fn read_lossy(path: &Path) -> String {
    let mut bytes = Vec::new();
    let _ = std::fs::File::open(path).and_then(|mut f| f.read_to_end(&mut bytes));
    String::from_utf8_lossy(&bytes).into_owned()
}

// ---------------------------------------------------------------------------------------------

fn picture(w: u32, h: u32, shade: u8) -> RgbImage {
    RgbImage::from_fn(w, h, |x, y| Rgb([(x * 255 / w) as u8, (y * 255 / h) as u8, shade]))
}

fn data_url(img: &RgbImage) -> String {
    let mut png = std::io::Cursor::new(Vec::new());
    img.write_to(&mut png, image::ImageFormat::Png).unwrap();
    format!("data:image/png;base64,{}", base64::engine::general_purpose::STANDARD.encode(png.into_inner()))
}

/// The harness itself: a clean page passes, and each kind of breakage is caught.
#[test]
fn harness_catches_broken_images_and_console_errors() {
    if require_chromium("harness_catches_broken_images_and_console_errors").is_none() {
        return;
    }
    let dir = tempfile::tempdir().unwrap();
    picture(40, 30, 90).save(dir.path().join("ok.png")).unwrap();
    let page = |name: &str, body: &str| {
        let p = dir.path().join(name);
        std::fs::write(&p, format!("<!DOCTYPE html>\n<html><head><meta charset=\"utf-8\"><title>{name}</title></head><body>\n{body}\n</body></html>\n")).unwrap();
        p
    };
    let good = format!("<img src=\"ok.png\"><img src=\"{}\"><div style=\"height:3000px\"></div><img loading=\"lazy\" src=\"ok.png\">", data_url(&picture(8, 8, 0)));

    // Clean, with a lazy image below the fold: everything loads, nothing is logged.
    let shot = dir.path().join("shots").join("clean.png");
    let r = check_page(&page("clean.html", &good), Some(&shot)).unwrap();
    assert_eq!((r.images_found(), r.images_loaded()), (3, 3), "{r:#?}");
    assert!(r.problems().is_empty(), "{r:#?}");
    assert_eq!((r.images[0].width, r.images[0].height), (40, 30));
    assert!(image::open(&shot).is_ok_and(|s| s.width() > 0), "screenshot {}", shot.display());
    // The probed copy is gone.
    let left: Vec<_> = std::fs::read_dir(dir.path()).unwrap().filter_map(|e| e.ok()).map(|e| e.file_name()).filter(|n| n.to_string_lossy().contains("ashlar-browser-check")).collect();
    assert!(left.is_empty(), "{left:?}");

    // A missing file and a corrupt data URL.
    let r = check_page(&page("broken.html", "<img src=\"ok.png\"><img src=\"missing.png\"><img src=\"data:image/png;base64,iVBORw0KGgoAAAA\">"), None).unwrap();
    assert_eq!((r.images_found(), r.images_loaded()), (3, 1), "{r:#?}");
    assert!(r.console_errors.iter().any(|e| e.contains("failed to load <img>") && e.contains("missing.png")), "{r:#?}");
    assert_eq!(r.problems().len(), 4, "{r:#?}");

    // console.error from a script, and console.log is not an error.
    let r = check_page(&page("console.html", "<img src=\"ok.png\"><script>console.log('fine'); console.error('boom', 42, {a: 1});</script>"), None).unwrap();
    assert_eq!(r.images_loaded(), 1);
    assert_eq!(r.console_errors, ["boom 42 {\"a\":1}"], "{r:#?}");

    // An uncaught exception and a rejected promise; with a screenshot, the unmodified page's
    // stderr reports them too (Chromium 156 words them as the probe does: not counted twice).
    let shot = dir.path().join("throws.png");
    let r = check_page(&page("throws.html", "<img src=\"ok.png\"><script>undefinedFunction();</script><script>Promise.reject(new Error('nope'));</script>"), Some(&shot)).unwrap();
    assert!(r.console_errors.iter().any(|e| e.contains("undefinedFunction is not defined")), "{r:#?}");
    assert!(r.console_errors.iter().any(|e| e.starts_with("Uncaught (in promise)") && e.contains("nope")), "{r:#?}");
    // The screenshot run alone (stderr, no probe) sees an uncaught error.
    let run = run_chromium(&find_chromium().unwrap(), &[format!("--screenshot={}", shot.display())], &dir.path().join("throws.html"), CHROMIUM_TIMEOUT).unwrap();
    assert!(run.uncaught().iter().any(|e| e.contains("undefinedFunction is not defined")), "{}", run.stderr);

    // A page that throws before anything else, in <head>, is still seen (the probe runs first).
    let p = dir.path().join("head.html");
    std::fs::write(&p, "<!DOCTYPE html><html><head><script>throw new Error('early')</script></head><body><img src=\"ok.png\"></body></html>").unwrap();
    let r = check_page(&p, None).unwrap();
    assert!(r.console_errors.iter().any(|e| e.contains("early")), "{r:#?}");

    // A page that never finishes (a script that never ends) is killed and is an error.
    let started = Instant::now();
    let r = check_page_within(&page("hang.html", "<script>for (;;) {}</script>"), None, Duration::from_secs(5));
    assert!(r.as_ref().is_err_and(|e| e.contains("did not finish within")), "{r:?}");
    assert!(started.elapsed() < Duration::from_secs(15), "{:?}", started.elapsed());
}

/// `ashlar diff --dir EXPECTED ACTUAL --report report.html`: one pair identical, one differing,
/// one corrupt (exit 2, the worst verdict); the report's triptychs all load, nothing is logged.
#[test]
fn batch_diff_report_loads_in_chromium() {
    const TEST: &str = "batch_diff_report_loads_in_chromium";
    let dir = tempfile::tempdir().unwrap();
    let (expected, actual) = (dir.path().join("expected"), dir.path().join("actual"));
    std::fs::create_dir_all(&expected).unwrap();
    std::fs::create_dir_all(&actual).unwrap();
    let same = picture(48, 32, 60);
    same.save(expected.join("same.png")).unwrap();
    same.save(actual.join("same.png")).unwrap();
    picture(48, 32, 60).save(expected.join("differ.png")).unwrap();
    RgbImage::from_fn(48, 32, |x, _| if x < 24 { Rgb([255, 0, 0]) } else { Rgb([0, 0, 255]) }).save(actual.join("differ.png")).unwrap();
    picture(48, 32, 200).save(expected.join("corrupt.png")).unwrap();
    std::fs::write(actual.join("corrupt.png"), b"\x89PNG\r\n\x1a\nthis is not a png").unwrap();
    let report = dir.path().join("report.html");

    let out = Command::new(env!("CARGO_BIN_EXE_ashlar")).arg("diff").arg("--dir").arg(&expected).arg(&actual).arg("--report").arg(&report).output().unwrap();
    let stdout = String::from_utf8_lossy(&out.stdout);
    let stderr = String::from_utf8_lossy(&out.stderr);
    assert_eq!(out.status.code(), Some(2), "the corrupt pair is unusable (2), the worst verdict\nstdout:\n{stdout}\nstderr:\n{stderr}");
    let html = std::fs::read_to_string(&report).unwrap();
    for (name, verdict) in [("same.png", "pass"), ("differ.png", "fail"), ("corrupt.png", "unusable")] {
        assert!(html.contains(&format!("<tr class=\"{verdict}\" data-overshoot=")) && html.contains(&format!("<td>{name}</td>")), "{name} is not {verdict} in the report:\n{stdout}");
    }

    let Some(r) = assert_page_ok(TEST, &report, "diff-report.png") else { return };
    // Expected, diff and actual thumbnails for each pair that could be compared; none for the
    // corrupt one.
    assert_eq!(r.images_found(), 6, "{r:#?}");
    assert!(r.images.iter().all(|i| (i.width, i.height) == (48, 32)), "48×32 each: {r:#?}");

    // In the browser: the summary is there, the failing row comes first, and the toggle hides
    // the passes (and only them).
    let chromium = find_chromium().unwrap();
    let probe = "<script>window.addEventListener('load',function(){var rows=[].slice.call(document.querySelectorAll('tr[class]'));\
        var vis=function(){return rows.map(function(r){return r.className+':'+(getComputedStyle(r).display!=='none')}).join(',')};\
        var before=vis();var t=document.getElementById('failures-only');t.click();var after=vis();\
        var p=document.createElement('pre');p.id='toggle-result';p.textContent=[document.getElementById('summary').textContent,before,after].join('|');document.body.appendChild(p);});</script></body>";
    let page = dir.path().join("toggled.html");
    std::fs::write(&page, html.replace("</body>", probe)).unwrap();
    let run = run_chromium(&chromium, &["--dump-dom".into()], &page, CHROMIUM_TIMEOUT).unwrap();
    let at = run.stdout.find("id=\"toggle-result\">").unwrap_or_else(|| panic!("no toggle result: {}", run.log_tail()));
    let text = &run.stdout[at + "id=\"toggle-result\">".len()..];
    let text = &text[..text.find("</pre>").unwrap()];
    let parts: Vec<&str> = text.split('|').collect();
    assert_eq!(parts[0], "1 failed, 1 passed, 1 unusable of 3", "{text}");
    assert_eq!(parts[1], "fail:true,unusable:true,pass:true", "failures first, all shown: {text}");
    assert_eq!(parts[2], "fail:true,unusable:true,pass:false", "failures only: {text}");

    // The same report with one thumbnail's PNG bytes spoilt and a script error is caught, so
    // the pass above is not vacuous.
    assert_eq!(html.matches("base64,iVBORw0KGgo").count(), 6);
    let spoilt = html.replacen("base64,iVBORw0KGgo", "base64,AAAAAAAAAAAA", 1).replace("</body>", "<script>console.error('spoilt')</script></body>");
    let spoilt_path = dir.path().join("spoilt.html");
    std::fs::write(&spoilt_path, spoilt).unwrap();
    let r = check_page(&spoilt_path, None).unwrap();
    assert_eq!((r.images_found(), r.images_loaded()), (6, 5), "{r:#?}");
    assert!(r.console_errors.iter().any(|e| e == "spoilt"), "{r:#?}");
}

#[test]
fn chart_index_loads_in_chromium() {
    const TEST: &str = "chart_index_loads_in_chromium";
    let dir = tempfile::tempdir().unwrap();
    let out = Command::new(env!("CARGO_BIN_EXE_ashlar"))
        .args(["chart", "--quick", "--out-dir"])
        .arg(dir.path())
        .env("LP_NUM_THREADS", "2")
        .output()
        .unwrap();
    assert!(out.status.success(), "{}", String::from_utf8_lossy(&out.stderr));
    let Some(r) = assert_page_ok(TEST, &dir.path().join("index.html"), "chart-index.png") else { return };
    let families = ["filters", "mips", "msaa", "compilers", "cubemaps", "tangents", "bump", "noise", "solid", "terrain", "bake"];
    assert_eq!(r.svgs.iter().map(|s| s.section.as_str()).collect::<Vec<_>>(), families, "one inline chart a family, in order");
    for svg in &r.svgs {
        // Every point has a tooltip, on the page as in the file.
        let json: serde_json::Value = serde_json::from_str(&std::fs::read_to_string(dir.path().join(format!("{}.json", svg.section))).unwrap()).unwrap();
        let points = json["points"].as_array().unwrap().len();
        assert!(svg.titles >= points, "{}: {} tooltips for {points} points", svg.section, svg.titles);
        let file = std::fs::read_to_string(dir.path().join(format!("{}.svg", svg.section))).unwrap();
        assert_eq!(file.matches("<title>").count(), svg.titles, "{}: the SVG file's tooltips are the page's", svg.section);
        // No two labels' rendered boxes intersect.
        for (i, a) in svg.labels.iter().enumerate() {
            for b in &svg.labels[i + 1..] {
                let apart = a[0] + a[2] <= b[0] || b[0] + b[2] <= a[0] || a[1] + a[3] <= b[1] || b[1] + b[3] <= a[1];
                assert!(apart, "{}: labels at {a:?} and {b:?} overlap", svg.section);
            }
        }
    }
    let labelled = r.svgs.iter().filter(|s| !s.labels.is_empty()).count();
    assert!(labelled >= 5, "the scatter charts label their fronts: {:?}", r.svgs.iter().map(|s| (&s.section, s.labels.len())).collect::<Vec<_>>());
    let index = std::fs::read_to_string(dir.path().join("index.html")).unwrap();
    assert!(index.contains("<table id=\"summary\">") && index.contains("class=\"conclusions\""), "the index opens with its table and has conclusions");
}
