//! The pages as a person sees them: headless Chromium, driven over WebDriver by chromedriver,
//! opens a replay and a study's `report.html` from disk, checks that they load with no console
//! error and no network request, plays, pauses and scrubs the timeline and checks what the page
//! shows against the trace, and saves screenshots into `target/browser-screenshots/`.
//!
//! It needs Debian's `chromium` and `chromium-driver`, which `.ci/run` installs; plain
//! `cargo test` skips it (run it with `cargo test --test browser -- --ignored`).

mod common;

use base64::Engine;
use common::{path_str, scratch, small_study, subsume, text, workspace};
use serde_json::{json, Value};
use std::io::{Read, Write};
use std::net::TcpStream;
use std::process::{Child, Command, Stdio};
use std::time::{Duration, Instant};

/// One WebDriver request over plain HTTP/1.1 on the loopback, its JSON `value` returned.
fn webdriver(port: u16, method: &str, path: &str, body: Option<Value>) -> Result<Value, String> {
    let mut stream = TcpStream::connect(("127.0.0.1", port)).map_err(|error| error.to_string())?;
    stream.set_read_timeout(Some(Duration::from_secs(60))).map_err(|error| error.to_string())?;
    let body = body.map(|body| body.to_string()).unwrap_or_default();
    let request = format!(
        "{method} {path} HTTP/1.1\r\nHost: 127.0.0.1:{port}\r\nContent-Type: application/json; charset=utf-8\r\n\
         Content-Length: {}\r\nConnection: close\r\n\r\n{body}",
        body.len()
    );
    stream.write_all(request.as_bytes()).map_err(|error| error.to_string())?;
    let mut response = Vec::new();
    let mut buffer = [0u8; 65536];
    let (head_end, length) = loop {
        let read = stream.read(&mut buffer).map_err(|error| error.to_string())?;
        if read == 0 {
            return Err(format!("{method} {path}: the connection closed before the headers"));
        }
        response.extend_from_slice(&buffer[..read]);
        if let Some(end) = response.windows(4).position(|window| window == b"\r\n\r\n") {
            let head = String::from_utf8_lossy(&response[..end]).to_ascii_lowercase();
            let length = head
                .lines()
                .find_map(|line| line.strip_prefix("content-length:"))
                .and_then(|value| value.trim().parse::<usize>().ok())
                .ok_or_else(|| format!("{method} {path}: no content-length in {head}"))?;
            break (end + 4, length);
        }
    };
    while response.len() < head_end + length {
        let read = stream.read(&mut buffer).map_err(|error| error.to_string())?;
        if read == 0 {
            break;
        }
        response.extend_from_slice(&buffer[..read]);
    }
    let reply: Value = serde_json::from_slice(&response[head_end..]).map_err(|error| error.to_string())?;
    if reply["value"].get("error").is_some() {
        return Err(format!("{method} {path}: {}", reply["value"]));
    }
    Ok(reply["value"].clone())
}

struct Browser {
    driver: Child,
    port: u16,
    session: String,
}

impl Browser {
    fn start() -> Browser {
        let port = std::net::TcpListener::bind("127.0.0.1:0").unwrap().local_addr().unwrap().port();
        let driver = Command::new("chromedriver")
            .arg(format!("--port={port}"))
            .stdout(Stdio::null())
            .stderr(Stdio::null())
            .spawn()
            .expect("chromedriver is not installed: `apt-get install chromium chromium-driver`");
        let started = Instant::now();
        while webdriver(port, "GET", "/status", None).is_err() {
            assert!(started.elapsed() < Duration::from_secs(30), "chromedriver did not start");
            std::thread::sleep(Duration::from_millis(100));
        }
        let capabilities = json!({"capabilities": {"alwaysMatch": {
            "browserName": "chrome",
            "goog:chromeOptions": {
                "binary": "/usr/bin/chromium",
                "args": ["--headless=new", "--no-sandbox", "--disable-gpu", "--window-size=1400,1100"]
            },
            "goog:loggingPrefs": {"browser": "ALL", "performance": "ALL"}
        }}});
        let session = webdriver(port, "POST", "/session", Some(capabilities)).unwrap();
        let session = session["sessionId"].as_str().unwrap().to_string();
        Browser { driver, port, session }
    }

    fn call(&self, method: &str, path: &str, body: Option<Value>) -> Value {
        let path = format!("/session/{}{path}", self.session);
        webdriver(self.port, method, &path, body).unwrap_or_else(|error| panic!("{error}"))
    }

    fn open(&self, path: &std::path::Path) {
        self.call("POST", "/url", Some(json!({"url": format!("file://{}", path.display())})));
    }

    fn script(&self, script: &str) -> Value {
        self.call("POST", "/execute/sync", Some(json!({"script": script, "args": []})))
    }

    fn click(&self, selector: &str) {
        let found = self.call("POST", "/element", Some(json!({"using": "css selector", "value": selector})));
        let id =
            found.as_object().and_then(|object| object.values().next()).and_then(Value::as_str).unwrap().to_string();
        self.call("POST", &format!("/element/{id}/click"), Some(json!({})));
    }

    /// Console messages at level SEVERE (errors), and every URL the page requested.
    fn errors_and_requests(&self) -> (Vec<String>, Vec<String>) {
        let console = self.call("POST", "/se/log", Some(json!({"type": "browser"})));
        let errors = console
            .as_array()
            .unwrap()
            .iter()
            .filter(|entry| entry["level"] == "SEVERE")
            .map(|entry| entry["message"].to_string())
            .collect();
        let performance = self.call("POST", "/se/log", Some(json!({"type": "performance"})));
        let requests = performance
            .as_array()
            .unwrap()
            .iter()
            .filter_map(|entry| serde_json::from_str::<Value>(entry["message"].as_str()?).ok())
            .filter(|message| message["message"]["method"] == "Network.requestWillBeSent")
            .filter_map(|message| message["message"]["params"]["request"]["url"].as_str().map(str::to_string))
            .collect();
        (errors, requests)
    }

    fn screenshot(&self, name: &str) {
        let encoded = self.call("GET", "/screenshot", None);
        let png = base64::engine::general_purpose::STANDARD.decode(encoded.as_str().unwrap()).unwrap();
        let directory = workspace().join("target/browser-screenshots");
        std::fs::create_dir_all(&directory).unwrap();
        std::fs::write(directory.join(format!("{name}.png")), png).unwrap();
    }
}

impl Drop for Browser {
    fn drop(&mut self) {
        let _ = webdriver(self.port, "DELETE", &format!("/session/{}", self.session), None);
        let _ = self.driver.kill();
        let _ = self.driver.wait();
    }
}

fn assert_offline_and_clean(browser: &Browser, page: &str) {
    let (errors, requests) = browser.errors_and_requests();
    assert!(errors.is_empty(), "{page}: console errors: {errors:?}");
    let fetched: Vec<&String> =
        requests.iter().filter(|url| !url.starts_with("file://") && !url.starts_with("data:")).collect();
    assert!(fetched.is_empty(), "{page}: network requests: {fetched:?}");
}

#[test]
#[ignore = "needs chromium and chromedriver; .ci/run installs them and runs it"]
fn a_replay_plays_pauses_and_scrubs_and_shows_what_the_trace_recorded() {
    let directory = scratch("browser-replay", true);
    let (trace_path, page) = (directory.join("t.json"), directory.join("replay.html"));
    let output = subsume(&[
        "run",
        "obelix6",
        "--world",
        "original",
        "--trials",
        "3",
        "--trace",
        path_str(&trace_path),
        "--replay",
        path_str(&page),
    ]);
    assert!(output.status.success(), "{}", text(&output));
    let trace: Value = serde_json::from_str(&std::fs::read_to_string(&trace_path).unwrap()).unwrap();

    let browser = Browser::start();
    browser.open(&page);
    assert_eq!(browser.script("return window.subsumeReplays.length"), json!(1), "the viewer did not start");
    assert_eq!(browser.script("return window.subsumeReplays[0].position()"), json!({"trial": 0, "step": 0}));

    // Play for a moment, then pause: the cursor moved and stays.
    browser.click("[data-control=play]");
    std::thread::sleep(Duration::from_millis(600));
    browser.click("[data-control=play]");
    let paused = browser.script("return window.subsumeReplays[0].position().step").as_u64().unwrap();
    assert!(paused > 0, "playing did not move the cursor");
    assert_eq!(browser.script("return window.subsumeReplays[0].playing()"), json!(false));
    std::thread::sleep(Duration::from_millis(300));
    assert_eq!(browser.script("return window.subsumeReplays[0].position().step").as_u64().unwrap(), paused);

    // Scrub with the slider as a user drags it, on the second trial, and read the page.
    browser.script(
        "var s = document.querySelector('[data-control=trial]'); s.value = 1; s.dispatchEvent(new Event('change'));",
    );
    let trial = &trace["trials"][1];
    let bump_bit = trace["sensors"]["bump_bit"].as_u64().unwrap();
    for step in [1u64, 17, 42, 99] {
        browser.script(&format!(
            "var s = document.querySelector('[data-control=scrub]'); s.value = {step}; s.dispatchEvent(new Event('input'));"
        ));
        let field =
            |name: &str| browser.script(&format!("return document.querySelector('[data-field={name}]').textContent"));
        let move_index = (step - 1) as usize;
        let active = trial["active"][move_index].as_u64().unwrap() as usize;
        assert_eq!(field("behavior"), trace["behaviors"][active], "step {step}");
        let action = trial["actions"][move_index].as_u64().unwrap() as usize;
        assert!(
            field("action").as_str().unwrap().starts_with(trace["actions"][action].as_str().unwrap()),
            "step {step}"
        );
        let reason = trial["reasons"][move_index].as_u64().unwrap() as usize;
        assert_eq!(field("reason"), trace["reasons"][reason], "step {step}");
        let bump = trial["percepts"][step as usize].as_u64().unwrap() >> bump_bit & 1 == 1;
        assert_eq!(field("bump"), json!(if bump { "on" } else { "off" }), "step {step}");
        let lit = browser.script(
            "return Array.from(document.querySelectorAll('.wiring .lit')).map(n => n.getAttribute('data-behavior'))",
        );
        assert_eq!(lit, json!([active.to_string()]), "step {step}: the wiring lights the behavior in control");
    }
    // A row of the transitions table jumps to its move.
    browser.click("table.transitions tr[data-move]:nth-child(3)");
    let jumped = browser.script("return window.subsumeReplays[0].position().step");
    let row = browser.script(
        "return document.querySelector('table.transitions tr[data-move]:nth-child(3)').getAttribute('data-move')",
    );
    assert_eq!(jumped.to_string(), row.as_str().unwrap());
    browser.screenshot("replay");
    assert_offline_and_clean(&browser, "replay.html");
}

#[test]
#[ignore = "needs chromium and chromedriver; .ci/run installs them and runs it"]
fn a_study_report_opens_from_disk_with_its_tables_figures_and_replays() {
    let directory = scratch("browser-report", true);
    let out = directory.join("out");
    let study = small_study();
    let study_path = directory.join("small.toml");
    std::fs::write(&study_path, study).unwrap();
    let output = subsume(&["study", path_str(&study_path), "--seeds", "3", "--quiet", "--out", path_str(&out)]);
    assert!(output.status.success(), "{}", text(&output));
    let page = out.join("report.html");
    assert!(page.exists(), "no report.html beside report.md");

    let browser = Browser::start();
    browser.open(&page);
    let tables = browser.script("return document.querySelectorAll('table').length").as_u64().unwrap();
    assert!(tables >= 2, "only {tables} tables");
    let figures = browser.script("return document.querySelectorAll('figure svg').length").as_u64().unwrap();
    assert!(figures >= 1, "no inline figure");
    // Every link to a run lands on an element of the page.
    let broken = browser.script(
        "return Array.from(document.querySelectorAll('a[href^=\"#\"]')).map(a => a.getAttribute('href')).filter(h => !document.getElementById(h.slice(1)))",
    );
    assert_eq!(broken, json!([]), "links to nothing");
    let replays = browser.script("return window.subsumeReplays ? window.subsumeReplays.length : 0").as_u64().unwrap();
    assert!(replays >= 1, "no replay in the report");
    browser.script("window.subsumeReplays[0].setStep(20)");
    assert_eq!(browser.script("return window.subsumeReplays[0].position().step"), json!(20));
    browser.screenshot("report");
    assert_offline_and_clean(&browser, "report.html");
}

/// Every payload sets `window.__pwned` (or its parent's) if it ever runs; `<!--` would comment
/// out the rest of a page, and the Markdown link would be a `javascript:` one.
const HOSTILE: &str = "<script>window.__pwned=1</script><img src=x onerror=\"window.__pwned=2\"><!-- \
     [x](javascript:window.__pwned=3) <iframe srcdoc=\"<script>parent.__pwned=4</script>\"></iframe> \
     <svg onload=\"window.__pwned=5\"></svg> </script> `tick` | pipe";

/// The same, short enough to be a world's name (at most 200 characters).
const HOSTILE_NAME: &str = "<script>window.__pwned=1</script><img src=x onerror=\"window.__pwned=2\"><!-- </script>";

/// Asserts that no payload ran, nothing was refused by the page's policy or logged as an error
/// (an injected script the policy blocked would show there), the page was not cut short, and
/// the hostile text is on the page as text.
fn assert_inert(browser: &Browser, page: &str, shown: &str) {
    assert_eq!(
        browser.script(
            "return [typeof window.__pwned, document.querySelectorAll('iframe, img, body *[onerror], body *[onload]').length, \
             Array.from(document.scripts).filter(s => !s.type && !s.textContent.startsWith('// The replay viewer')).length]"
        ),
        json!(["undefined", 0, 0]),
        "{page}: a payload became an element or ran"
    );
    let text = browser.script("return document.body.textContent").as_str().unwrap().to_string();
    assert!(text.contains(shown), "{page}: the hostile text is not shown as text");
    assert_eq!(browser.script("return document.body.lastElementChild !== null"), json!(true), "{page}");
    assert_offline_and_clean(browser, page);
}

#[test]
#[ignore = "needs chromium and chromedriver; .ci/run installs them and runs it"]
fn no_text_from_a_study_world_trace_or_file_name_runs_in_any_page() {
    let directory = scratch("browser-hostile", true);
    // A file name is text too: the world lives in a folder named like a payload.
    let folder = directory.join("x<img src=y onerror=window.__pwned=6>");
    std::fs::create_dir_all(&folder).unwrap();
    let world = std::fs::read_to_string(workspace().join("worlds/original.toml"))
        .unwrap()
        .replace("name = \"original\"", &format!("name = '{HOSTILE_NAME}'"));
    let world_path = folder.join("w.toml");
    std::fs::write(&world_path, world).unwrap();
    let architecture = workspace().join("architectures/obelix3.arch");
    let study = format!(
        "name = \"hostile\"\ntitle = '{HOSTILE}'\ndescription = '''{HOSTILE}\n\n{HOSTILE}'''\ntrajectories = [\"a\"]\n\
         [[experiments]]\nid = \"a\"\nlabel = '{HOSTILE}'\narchitecture = '{}'\nworld = '{}'\ntrials = 2\nsteps = 60\n\
         [[experiments]]\nid = \"b\"\narchitecture = '{}'\nworld = '{}'\ntrials = 2\nsteps = 80\n\
         [[figures]]\ntable = '{HOSTILE}'\nrow = '{HOSTILE}'\nexperiment = \"a\"\nmeasure = \"measures.distance_ft\"\n\
         published = 1.0\nsource = '{HOSTILE}'\n\
         [[comparisons]]\nclaim = '{HOSTILE}'\nsource = '{HOSTILE}'\nmeasure = \"measures.distance_ft\"\na = \"a\"\n\
         b = \"b\"\nexpect = \"a_better\"\n",
        architecture.display(),
        world_path.display(),
        architecture.display(),
        world_path.display()
    );
    let study_path = directory.join("hostile.toml");
    std::fs::write(&study_path, study).unwrap();
    let out = directory.join("out");
    let output = subsume(&[
        "study",
        path_str(&study_path),
        "--seeds",
        "2",
        "--quiet",
        "--replay-seeds",
        "1",
        "--out",
        path_str(&out),
    ]);
    assert!(output.status.success(), "{}", text(&output));
    let ab_page = directory.join("ab.html");
    let output = subsume(&[
        "ab",
        "obelix3",
        "obelix6",
        "--world",
        path_str(&world_path),
        "--seeds",
        "2",
        "--html",
        path_str(&ab_page),
        "--quiet",
    ]);
    assert!(output.status.success(), "{}", text(&output));
    // A trace whose every string is hostile, replayed and drawn.
    let trace_path = directory.join("t.json");
    let output = subsume(&[
        "run",
        "obelix3",
        "--world",
        path_str(&world_path),
        "--trials",
        "1",
        "--steps",
        "40",
        "--trace",
        path_str(&trace_path),
    ]);
    assert!(output.status.success(), "{}", text(&output));
    let mut trace: Value = serde_json::from_str(&std::fs::read_to_string(&trace_path).unwrap()).unwrap();
    trace["architecture"] = json!(HOSTILE);
    for list in ["behaviors", "actions", "state_bits", "reasons"] {
        trace[list][0] = json!(HOSTILE);
    }
    trace["sensors"]["bins"][0][0] = json!(HOSTILE);
    std::fs::write(&trace_path, serde_json::to_string(&trace).unwrap()).unwrap();
    let replay_page = directory.join("replay.html");
    let output = subsume(&["replay", path_str(&trace_path), "--output", path_str(&replay_page)]);
    assert!(output.status.success(), "{}", text(&output));
    let picture = directory.join("trace.svg");
    let output =
        subsume(&["render", path_str(&world_path), "--trace", path_str(&trace_path), "--output", path_str(&picture)]);
    assert!(output.status.success(), "{}", text(&output));

    let browser = Browser::start();
    let shown = "<script>window.__pwned=1</script>";
    for (page, replays) in [(out.join("report.html"), 1), (ab_page, 1), (replay_page, 1)] {
        browser.open(&page);
        let name = page.file_name().unwrap().to_string_lossy().to_string();
        assert_inert(&browser, &name, shown);
        let started = browser.script("return window.subsumeReplays ? window.subsumeReplays.length : 0");
        assert!(started.as_u64().unwrap() >= replays, "{name}: the replay viewer did not start");
        browser.script("window.subsumeReplays[0].setStep(10)");
        assert_eq!(browser.script("return window.subsumeReplays[0].position().step"), json!(10), "{name}");
        assert_inert(&browser, &name, shown);
    }
    browser.open(&picture);
    assert_eq!(browser.script("return typeof window.__pwned"), json!("undefined"), "trace.svg");
    assert_offline_and_clean(&browser, "trace.svg");
}
