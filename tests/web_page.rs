//! The app as a web page in a real headless browser: build it (`scripts/build-web`), serve it on
//! 127.0.0.1, open it in headless Chromium over WebDriver (chromedriver), and check that the
//! first frame comes, that the screenshot shows the plots with both runs' lines after Space
//! plays, that the simulated time advances, that a setup link in the address sets the
//! parameters it names, and that a finger's tap works as a click.
//!
//! Needs Chromium and its driver (apt: `chromium chromium-driver`, which `scripts/test-all`
//! installs) and builds the wasm once. `WTDR_WEB_PAGE=DIR` uses a page already built into DIR
//! instead of building it. A missing Chromium fails the test (`cargo test -- --skip web_page`
//! leaves it out).
#![cfg(feature = "gui")]

use std::io::{Read, Write};
use std::net::{TcpListener, TcpStream};
use std::path::{Path, PathBuf};
use std::process::{Child, Command, Stdio};
use std::time::{Duration, Instant};

mod common;

use common::assert_shows_the_plots;
use serde_json::{json, Value};
use wtdr_gui::link;
use wtdr_gui::panels::plots::RUN_COLORS;

/// The page's WebAssembly module, as `scripts/build-web` writes it.
const WASM: &str = "wtdr_web_bg.wasm";

/// Size budget of [`WASM`] (the `web` profile: size over speed), bytes: 6 MB.
const WASM_LIMIT: u64 = 6_000_000;

/// A line on the test's standard error, written to the process's stream itself: libtest
/// captures `eprintln!` of a passing test, and these figures are for the CI log.
fn report(line: std::fmt::Arguments) {
    let mut err = std::io::stderr().lock();
    let _ = writeln!(err, "web page: {line}");
}

fn free_port() -> u16 {
    TcpListener::bind("127.0.0.1:0")
        .and_then(|l| l.local_addr())
        .expect("a free port on 127.0.0.1")
        .port()
}

/// The built page: from `WTDR_WEB_PAGE`, or built now by the project's script.
fn page_dir() -> PathBuf {
    if let Some(dir) = std::env::var_os("WTDR_WEB_PAGE") {
        return PathBuf::from(dir);
    }
    let root = Path::new(env!("CARGO_MANIFEST_DIR"));
    let target = std::env::var_os("CARGO_TARGET_DIR")
        .map(PathBuf::from)
        .unwrap_or_else(|| root.join("target"));
    let out = target.join("web-page");
    let status = Command::new("sh")
        .arg(root.join("scripts/build-web"))
        .arg(&out)
        .env("CARGO_TARGET_DIR", &target)
        .status()
        .expect("sh runs scripts/build-web");
    assert!(status.success(), "scripts/build-web failed");
    out
}

/// A static file server on 127.0.0.1 (one thread per request), for `dir`.
fn serve(dir: PathBuf) -> u16 {
    let listener = TcpListener::bind("127.0.0.1:0").expect("bind 127.0.0.1");
    let port = listener.local_addr().unwrap().port();
    std::thread::spawn(move || {
        for stream in listener.incoming().flatten() {
            let dir = dir.clone();
            std::thread::spawn(move || answer(stream, &dir));
        }
    });
    port
}

fn answer(mut stream: TcpStream, dir: &Path) {
    let mut buf = [0u8; 4096];
    let n = stream.read(&mut buf).unwrap_or(0);
    let request = String::from_utf8_lossy(&buf[..n]);
    let path = request.split_whitespace().nth(1).unwrap_or("/");
    let path = path.split(['?', '#']).next().unwrap_or("/");
    let name = if path == "/" {
        "index.html"
    } else {
        path.trim_start_matches('/')
    };
    let file = (!name.contains("..")).then(|| dir.join(name));
    let (status, body) = match file.and_then(|f| std::fs::read(f).ok()) {
        Some(b) => ("200 OK", b),
        None => ("404 Not Found", b"not found".to_vec()),
    };
    let kind = match name.rsplit('.').next() {
        Some("html") => "text/html; charset=utf-8",
        Some("js") => "text/javascript",
        Some("wasm") => "application/wasm",
        _ => "application/octet-stream",
    };
    let head = format!(
        "HTTP/1.0 {status}\r\nContent-Type: {kind}\r\nContent-Length: {}\r\nConnection: close\r\n\r\n",
        body.len()
    );
    let _ = stream.write_all(head.as_bytes());
    let _ = stream.write_all(&body);
}

/// A minimal WebDriver client (HTTP/1.0 and JSON over `std::net`).
struct Driver {
    port: u16,
    session: String,
    child: Child,
}

fn http(port: u16, method: &str, path: &str, body: Option<&Value>) -> Value {
    let body = body.map(|b| b.to_string()).unwrap_or_default();
    let mut s = TcpStream::connect(("127.0.0.1", port)).expect("chromedriver listens");
    s.set_read_timeout(Some(Duration::from_secs(120))).unwrap();
    let req = format!(
        "{method} {path} HTTP/1.1\r\nHost: 127.0.0.1:{port}\r\nContent-Type: application/json\r\nContent-Length: {}\r\nConnection: close\r\n\r\n{body}",
        body.len()
    );
    s.write_all(req.as_bytes()).unwrap();
    // chromedriver keeps the connection open: read the head, then Content-Length bytes.
    let mut resp = Vec::new();
    let mut chunk = [0u8; 65536];
    let (head_end, length) = loop {
        let n = s.read(&mut chunk).expect("a WebDriver reply");
        assert!(
            n > 0,
            "{method} {path}: chromedriver closed without a reply"
        );
        resp.extend_from_slice(&chunk[..n]);
        if let Some(i) = resp.windows(4).position(|w| w == b"\r\n\r\n") {
            let head = String::from_utf8_lossy(&resp[..i]).to_ascii_lowercase();
            let length = head
                .lines()
                .find_map(|l| l.strip_prefix("content-length:"))
                .and_then(|v| v.trim().parse::<usize>().ok())
                .unwrap_or_else(|| panic!("{method} {path}: no Content-Length: {head}"));
            break (i + 4, length);
        }
    };
    while resp.len() < head_end + length {
        let n = s.read(&mut chunk).expect("the reply's body");
        assert!(n > 0, "{method} {path}: reply cut short");
        resp.extend_from_slice(&chunk[..n]);
    }
    let json = String::from_utf8_lossy(&resp[head_end..head_end + length]);
    serde_json::from_str(&json).unwrap_or_else(|e| panic!("{method} {path}: {e}: {json}"))
}

fn executable(name: &str) -> Option<PathBuf> {
    std::env::var_os("PATH").and_then(|paths| {
        std::env::split_paths(&paths)
            .map(|p| p.join(name))
            .find(|p| p.is_file())
    })
}

impl Driver {
    fn start() -> Self {
        let chromedriver = executable("chromedriver").unwrap_or_else(|| {
            panic!("chromedriver is not installed: apt-get install chromium chromium-driver")
        });
        let chromium = ["chromium", "chromium-browser", "google-chrome"]
            .into_iter()
            .find_map(executable)
            .unwrap_or_else(|| {
                panic!("chromium is not installed: apt-get install chromium chromium-driver")
            });
        let port = free_port();
        let child = Command::new(chromedriver)
            .arg(format!("--port={port}"))
            .stdout(Stdio::null())
            .stderr(Stdio::null())
            .spawn()
            .expect("chromedriver starts");
        let start = Instant::now();
        while TcpStream::connect(("127.0.0.1", port)).is_err() {
            assert!(
                start.elapsed() < Duration::from_secs(20),
                "chromedriver did not listen"
            );
            std::thread::sleep(Duration::from_millis(100));
        }
        let caps = json!({"capabilities": {"alwaysMatch": {
            "browserName": "chrome",
            "goog:chromeOptions": {
                "binary": chromium,
                // WebGL2 on the CPU (SwiftShader), as DESIGN.md checked on this machine.
                "args": ["--headless=new", "--no-sandbox", "--disable-gpu", "--use-gl=angle",
                    "--use-angle=swiftshader", "--enable-unsafe-swiftshader",
                    "--window-size=1280,800", "--disable-dev-shm-usage"]
            }
        }}});
        let r = http(port, "POST", "/session", Some(&caps));
        let session = r["value"]["sessionId"]
            .as_str()
            .unwrap_or_else(|| panic!("no WebDriver session: {r}"))
            .to_owned();
        Self {
            port,
            session,
            child,
        }
    }

    fn call(&self, method: &str, path: &str, body: Option<Value>) -> Value {
        let r = http(
            self.port,
            method,
            &format!("/session/{}{path}", self.session),
            body.as_ref(),
        );
        assert!(r["value"]["error"].is_null(), "{method} {path}: {r}");
        r["value"].clone()
    }

    fn go(&self, url: &str) {
        self.call("POST", "/url", Some(json!({ "url": url })));
    }

    fn script(&self, js: &str) -> Value {
        self.call(
            "POST",
            "/execute/sync",
            Some(json!({"script": js, "args": []})),
        )
    }

    /// The canvas attribute `data-wtdr-NAME`, or an empty string.
    fn attr(&self, name: &str) -> String {
        let v = self.script(&format!(
            "const c = document.getElementById('wtdr'); return c ? (c.getAttribute('data-wtdr-{name}') || '') : '';"
        ));
        v.as_str().unwrap_or("").to_owned()
    }

    fn wait_for(&self, what: &str, timeout: Duration, ok: impl Fn(&Self) -> bool) {
        let start = Instant::now();
        while !ok(self) {
            let error = self.attr("error");
            assert!(error.is_empty(), "the page failed: {error}");
            assert!(start.elapsed() < timeout, "timed out waiting for {what}");
            std::thread::sleep(Duration::from_millis(100));
        }
    }

    fn number(&self, name: &str) -> f64 {
        self.attr(name).parse().unwrap_or(f64::NAN)
    }

    fn screenshot(&self) -> (u32, u32, Vec<[u8; 4]>) {
        let b64 = self.call("GET", "/screenshot", None);
        decode_png(&base64(b64.as_str().expect("base64 PNG")))
    }
}

impl Drop for Driver {
    fn drop(&mut self) {
        let _ = http(
            self.port,
            "DELETE",
            &format!("/session/{}", self.session),
            None,
        );
        let _ = self.child.kill();
        let _ = self.child.wait();
    }
}

fn base64(text: &str) -> Vec<u8> {
    let val = |c: u8| match c {
        b'A'..=b'Z' => Some(c - b'A'),
        b'a'..=b'z' => Some(c - b'a' + 26),
        b'0'..=b'9' => Some(c - b'0' + 52),
        b'+' => Some(62),
        b'/' => Some(63),
        _ => None,
    };
    let digits: Vec<u8> = text.bytes().filter_map(val).collect();
    digits
        .chunks(4)
        .flat_map(|c| {
            let n = c
                .iter()
                .enumerate()
                .fold(0u32, |n, (i, &d)| n | (d as u32) << (18 - 6 * i));
            let bytes = [(n >> 16) as u8, (n >> 8) as u8, n as u8];
            bytes.into_iter().take(c.len().saturating_sub(1))
        })
        .collect()
}

fn decode_png(bytes: &[u8]) -> (u32, u32, Vec<[u8; 4]>) {
    let decoder = png::Decoder::new(std::io::Cursor::new(bytes));
    let mut reader = decoder.read_info().expect("a PNG");
    let mut buf = vec![0; reader.output_buffer_size()];
    let info = reader.next_frame(&mut buf).expect("a PNG frame");
    let channels = match info.color_type {
        png::ColorType::Rgba => 4,
        png::ColorType::Rgb => 3,
        c => panic!("screenshot colour type {c:?}"),
    };
    let px = buf[..info.buffer_size()]
        .chunks_exact(channels)
        .map(|c| [c[0], c[1], c[2], 255])
        .collect();
    (info.width, info.height, px)
}

#[test]
fn the_web_page_draws_plays_and_takes_a_setup_from_its_link() {
    // A missing browser fails here, before the build.
    drop(
        executable("chromedriver")
            .expect("chromedriver is not installed: apt-get install chromium chromium-driver"),
    );
    let dir = page_dir();
    let wasm = std::fs::metadata(dir.join(WASM))
        .unwrap_or_else(|e| panic!("{}: {e}", dir.join(WASM).display()))
        .len();
    report(format_args!(
        "{WASM}: {wasm} bytes ({:.2} MB)",
        wasm as f64 / 1e6
    ));
    assert!(
        wasm < WASM_LIMIT,
        "{WASM} is {wasm} bytes, over the page's budget of {WASM_LIMIT} bytes"
    );
    let port = serve(dir);
    let driver = Driver::start();
    let base = format!("http://127.0.0.1:{port}/");

    // First frame.
    let opened = Instant::now();
    driver.go(&base);
    driver.wait_for("the first frame", Duration::from_secs(90), |d| {
        d.number("frame") >= 1.0
    });
    report(format_args!(
        "first frame {:.2} s after navigation",
        opened.elapsed().as_secs_f64()
    ));
    assert_eq!(driver.number("time"), 0.0, "the app starts paused");

    // Space plays: a real key press on the focused canvas.
    driver.script("document.getElementById('wtdr').focus();");
    let key = |k: &str| {
        json!({"type": "key", "id": "keyboard", "actions": [
        {"type": "keyDown", "value": k}, {"type": "keyUp", "value": k}]})
    };
    driver.call("POST", "/actions", Some(json!({"actions": [key(" ")]})));
    driver.wait_for("playing", Duration::from_secs(10), |d| {
        d.attr("playing") == "1"
    });
    let t0 = driver.number("time");
    std::thread::sleep(Duration::from_secs(3));
    let t1 = driver.number("time");
    assert!(
        t1 > t0 && t1 > 0.1,
        "simulated time did not advance: {t0} s then {t1} s"
    );

    // The screenshot shows the plots: many colours, and both runs' lines in the plot area
    // (right of the controls panel).
    let (w, h, px) = driver.screenshot();
    let plots = w as usize / 3..w as usize;
    assert_shows_the_plots(
        "page",
        (w, h, &px),
        plots,
        &RUN_COLORS.map(|c| c.to_array()),
    );

    // A setup link in the address: the session runs what it names (the controls show the
    // session's parameters).
    let fragment = "v1&scene=wall1d&m=tdpa&b=20&k=5000&T=0.0005&m_d=0.5";
    driver.go(&format!("{base}#{fragment}"));
    driver.wait_for("the link's setup", Duration::from_secs(20), |d| {
        d.attr("message") == "setup loaded from the link"
    });
    let shown = link::from_fragment(&driver.attr("setup")).expect("the page writes a link");
    let c = shown.params.wall1d.controller;
    assert_eq!(shown.params.kind.name(), "wall1d");
    assert_eq!((shown.methods[0].name(), shown.compare), ("tdpa", false));
    assert_eq!(
        (
            c.wave_impedance,
            c.stiffness,
            c.period,
            shown.params.wall1d.mass
        ),
        (20.0, 5000.0, 0.0005, 0.5)
    );
    let address = driver.script("return location.hash;");
    assert_eq!(
        link::from_fragment(address.as_str().unwrap_or("")),
        Ok(shown),
        "the address holds the running setup"
    );

    // A bad link is refused with its reason, and the setup stays.
    driver.go(&format!("{base}#v1&scene=wall1d&k=stiff"));
    driver.wait_for("the refusal", Duration::from_secs(20), |d| {
        d.attr("message").contains("'stiff' is not a finite number")
    });
    assert_eq!(link::from_fragment(&driver.attr("setup")), Ok(shown));

    // Touch works as the mouse does: a finger's tap on Step (the second button of the first row
    // of the controls, at the canvas's top left) advances the paused run by one period of the
    // link's setup, T = 0.5 ms.
    if driver.attr("playing") == "1" {
        driver.call("POST", "/actions", Some(json!({"actions": [key(" ")]})));
        driver.wait_for("paused", Duration::from_secs(10), |d| {
            d.attr("playing") == "0"
        });
    }
    let t0 = driver.number("time");
    let top = driver
        .script("return document.getElementById('wtdr').getBoundingClientRect().top;")
        .as_f64()
        .unwrap_or(0.0);
    let tap = json!({"type": "pointer", "id": "finger", "parameters": {"pointerType": "touch"},
        "actions": [
            {"type": "pointerMove", "x": 87, "y": (top + 12.0).round() as i64, "origin": "viewport"},
            {"type": "pointerDown", "button": 0}, {"type": "pause", "duration": 100},
            {"type": "pointerUp", "button": 0}]});
    driver.call("POST", "/actions", Some(json!({"actions": [tap]})));
    driver.wait_for("the tap's step", Duration::from_secs(10), |d| {
        d.number("time") > t0
    });
    let stepped = driver.number("time") - t0;
    assert!(
        (stepped - 0.0005).abs() < 1e-9,
        "a tap on Step advanced {stepped} s"
    );

    // Samples per second the page sustains while drawing, as fast as it goes.
    driver.go(&format!("{base}?play&speed=fastest#v1&scene=wall1d"));
    driver.wait_for("a fresh page playing", Duration::from_secs(90), |d| {
        d.attr("playing") == "1" && d.number("frame") >= 10.0
    });
    let (n0, f0, at0) = (
        driver.number("samples"),
        driver.number("frame"),
        Instant::now(),
    );
    std::thread::sleep(Duration::from_secs(5));
    let (n1, f1, dt) = (
        driver.number("samples"),
        driver.number("frame"),
        at0.elapsed().as_secs_f64(),
    );
    report(format_args!(
        "as fast as it goes: {:.0} samples/s of wall1d (A/B), {:.1} frames/s",
        (n1 - n0) / dt,
        (f1 - f0) / dt
    ));
    assert!(n1 > n0, "the fastest speed advanced no samples");
}
