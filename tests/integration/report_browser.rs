//! The report opened in a real browser (Debian's headless chromium, driven over WebDriver by
//! chromedriver): every image loads, the console stays free of errors, every number on the page
//! equals report.json at its pointer, and a full-page screenshot is written. Fails (never skips)
//! when chromium or chromedriver is missing: `apt-get install -y chromium chromium-driver`.

use std::io::{Read, Write};
use std::net::TcpStream;
use std::path::Path;
use std::process::{Child, Command, Stdio};

use serde_json::{json, Value};

use super::report_cli::report_run;

/// Width of the screenshot window, pixels.
const SCREENSHOT_WIDTH_PX: u32 = 1300;

struct Driver {
    child: Child,
    port: u16,
    session: String,
}

impl Drop for Driver {
    fn drop(&mut self) {
        let _ = http(self.port, "DELETE", &format!("/session/{}", self.session), None);
        let _ = self.child.kill();
        let _ = self.child.wait();
    }
}

/// One HTTP/1.1 request to chromedriver; the JSON body of its answer.
fn http(port: u16, method: &str, path: &str, body: Option<&Value>) -> std::io::Result<Value> {
    let mut stream = TcpStream::connect(("127.0.0.1", port))?;
    let body = body.map(Value::to_string).unwrap_or_default();
    write!(
        stream,
        "{method} {path} HTTP/1.1\r\nHost: 127.0.0.1:{port}\r\nContent-Type: application/json\r\nContent-Length: {}\r\nConnection: close\r\n\r\n{body}",
        body.len()
    )?;
    // Read the head, then exactly Content-Length bytes (chromedriver keeps the connection open).
    let mut raw = Vec::new();
    let mut byte = [0u8; 1];
    while !raw.ends_with(b"\r\n\r\n") {
        if stream.read(&mut byte)? == 0 {
            break;
        }
        raw.push(byte[0]);
    }
    let head = String::from_utf8_lossy(&raw).to_ascii_lowercase();
    let length =
        head.lines().find_map(|l| l.strip_prefix("content-length:").and_then(|v| v.trim().parse::<usize>().ok()));
    let payload = match length {
        Some(n) => {
            let mut body = vec![0u8; n];
            stream.read_exact(&mut body)?;
            String::from_utf8_lossy(&body).into_owned()
        }
        None => {
            let mut rest = String::new();
            stream.read_to_string(&mut rest)?;
            if head.contains("transfer-encoding: chunked") {
                dechunk(&rest)
            } else {
                rest
            }
        }
    };
    serde_json::from_str(&payload).map_err(|e| std::io::Error::other(format!("{e}: {payload}")))
}

fn dechunk(mut rest: &str) -> String {
    let mut out = String::new();
    while let Some((size, tail)) = rest.split_once("\r\n") {
        let n = usize::from_str_radix(size.trim(), 16).unwrap_or(0);
        if n == 0 {
            break;
        }
        out.push_str(&tail[..n]);
        rest = &tail[n + 2..];
    }
    out
}

fn start_driver() -> Driver {
    let port = std::net::TcpListener::bind("127.0.0.1:0").unwrap().local_addr().unwrap().port();
    let child = Command::new("chromedriver")
        .arg(format!("--port={port}"))
        .stdout(Stdio::null())
        .stderr(Stdio::null())
        .spawn()
        .expect(
            "chromedriver must be installed (apt-get install -y chromium chromium-driver); this test does not skip",
        );
    // Wait until it answers (it starts in well under a second; 100 tries of 100 ms).
    let mut ready = false;
    for _ in 0..100 {
        if http(port, "GET", "/status", None).is_ok_and(|v| v["value"]["ready"] == true) {
            ready = true;
            break;
        }
        std::thread::sleep(std::time::Duration::from_millis(100));
    }
    assert!(ready, "chromedriver on port {port} never became ready");
    let caps = json!({"capabilities": {"alwaysMatch": {
        "browserName": "chrome",
        "goog:chromeOptions": {"args": ["--headless", "--no-sandbox", "--disable-gpu", "--window-size=1300,900"]},
        "goog:loggingPrefs": {"browser": "ALL"}
    }}});
    let answer = http(port, "POST", "/session", Some(&caps)).unwrap();
    let session = answer["value"]["sessionId"].as_str().unwrap_or_else(|| panic!("no session: {answer}")).to_string();
    Driver { child, port, session }
}

impl Driver {
    fn post(&self, what: &str, body: &Value) -> Value {
        let path = format!("/session/{}/{what}", self.session);
        let answer = http(self.port, "POST", &path, Some(body)).unwrap();
        assert!(answer["value"].get("error").is_none(), "{what}: {answer}");
        answer["value"].clone()
    }

    fn script(&self, source: &str) -> Value {
        self.post("execute/sync", &json!({"script": source, "args": []}))
    }
}

/// Decimals written in a number's text.
fn decimals(text: &str) -> i32 {
    text.split_once('.').map_or(0, |(_, d)| d.len() as i32)
}

#[test]
fn report_opens_in_chromium_with_every_image_and_number() {
    let run = report_run();
    let index = run.out.join("index.html");
    let report: Value = serde_json::from_str(&std::fs::read_to_string(run.out.join("report.json")).unwrap()).unwrap();
    let driver = start_driver();
    driver.post("url", &json!({"url": format!("file://{}", index.display())}));
    let images = driver.script("return Array.from(document.images).map(i => [i.getAttribute('src'), i.complete, i.naturalWidth, i.naturalHeight]);");
    let images = images.as_array().unwrap();
    assert!(images.len() >= 10, "{} images on the page", images.len());
    for im in images {
        assert!(im[1] == true && im[2].as_u64().unwrap() > 0, "image not loaded: {im}");
    }
    let spans = driver
        .script("return Array.from(document.querySelectorAll('span.num')).map(s => [s.dataset.json, s.textContent]);");
    let spans = spans.as_array().unwrap();
    assert!(spans.len() >= 50, "{} numbers on the page", spans.len());
    for s in spans {
        let (pointer, text) = (s[0].as_str().unwrap(), s[1].as_str().unwrap());
        let want = report
            .pointer(pointer)
            .and_then(Value::as_f64)
            .unwrap_or_else(|| panic!("{pointer} not a number in report.json"));
        let shown: f64 = text.parse().unwrap_or_else(|_| panic!("{pointer}: '{text}' is not a number"));
        // Shown rounded to its decimals: within half a unit of the last place.
        let bound = 0.5 * 10f64.powi(-decimals(text)) * (1.0 + 1e-9) + 1e-12 * want.abs();
        assert!((shown - want).abs() <= bound, "{pointer}: page shows {text}, report.json has {want}");
    }
    let logs = driver.post("se/log", &json!({"type": "browser"}));
    let errors: Vec<&Value> = logs.as_array().unwrap().iter().filter(|l| l["level"] == "SEVERE").collect();
    assert!(errors.is_empty(), "console errors: {errors:?}");
    let height = driver.script("return document.documentElement.scrollHeight;").as_u64().unwrap() as u32;
    drop(driver);
    let shot = run.out.join("screenshot.png");
    screenshot(&index, &shot, height);
    let img = image::open(&shot).unwrap().to_rgb8();
    assert_eq!(img.width(), SCREENSHOT_WIDTH_PX);
    let distinct: std::collections::HashSet<[u8; 3]> = img.pixels().step_by(97).map(|p| p.0).collect();
    assert!(distinct.len() > 200, "screenshot looks blank ({} colours)", distinct.len());
}

/// chromium --headless --screenshot of the whole page (`height_px` tall).
fn screenshot(index: &Path, png: &Path, height_px: u32) {
    let out = Command::new("chromium")
        .args(["--headless", "--no-sandbox", "--disable-gpu", "--hide-scrollbars"])
        .arg(format!("--screenshot={}", png.display()))
        .arg(format!("--window-size={SCREENSHOT_WIDTH_PX},{height_px}"))
        .arg(format!("file://{}", index.display()))
        .output()
        .expect("chromium must be installed (apt-get install -y chromium); this test does not skip");
    assert!(out.status.success() && png.is_file(), "chromium --screenshot: {}", String::from_utf8_lossy(&out.stderr));
}
