//! `subsume lsp` driven as an editor drives it: the binary started with pipes, JSON-RPC
//! messages framed with `Content-Length` written to it and read back.

use serde_json::{json, Value};
use std::io::{BufRead, BufReader, Read, Write};
use std::process::{Child, ChildStdin, Command, Stdio};
use std::sync::mpsc::{Receiver, RecvTimeoutError};
use std::time::Duration;

/// One editor's end of the connection.
struct Editor {
    child: Child,
    stdin: ChildStdin,
    messages: Receiver<Value>,
    next_id: i64,
}

impl Editor {
    fn start() -> Editor {
        let mut child = Command::new(env!("CARGO_BIN_EXE_subsume"))
            .arg("lsp")
            .stdin(Stdio::piped())
            .stdout(Stdio::piped())
            .stderr(Stdio::inherit())
            .spawn()
            .expect("subsume lsp starts");
        let stdin = child.stdin.take().unwrap();
        let mut stdout = BufReader::new(child.stdout.take().unwrap());
        let (sender, messages) = std::sync::mpsc::channel();
        std::thread::spawn(move || loop {
            let mut length = None;
            loop {
                let mut header = String::new();
                if stdout.read_line(&mut header).unwrap_or(0) == 0 {
                    return;
                }
                let header = header.trim_end();
                if header.is_empty() {
                    break;
                }
                if let Some(value) = header.strip_prefix("Content-Length: ") {
                    length = value.parse::<usize>().ok();
                }
            }
            let mut body = vec![0; length.expect("every message has a Content-Length")];
            stdout.read_exact(&mut body).unwrap();
            if sender.send(serde_json::from_slice(&body).expect("every message is JSON")).is_err() {
                return;
            }
        });
        let mut editor = Editor { child, stdin, messages, next_id: 0 };
        let initialized = editor.request("initialize", json!({"processId": null, "rootUri": null, "capabilities": {}}));
        let capabilities = &initialized["result"]["capabilities"];
        for provider in ["hoverProvider", "definitionProvider", "referencesProvider", "documentFormattingProvider"] {
            assert_eq!(capabilities[provider], json!(true), "{provider}: {initialized}");
        }
        editor.notify("initialized", json!({}));
        editor
    }

    fn send(&mut self, message: Value) {
        let body = message.to_string();
        write!(self.stdin, "Content-Length: {}\r\n\r\n{body}", body.len()).unwrap();
        self.stdin.flush().unwrap();
    }

    fn notify(&mut self, method: &str, params: Value) {
        self.send(json!({"jsonrpc": "2.0", "method": method, "params": params}));
    }

    /// The next message the server sends that satisfies `wanted`.
    fn wait_for(&mut self, what: &str, wanted: impl Fn(&Value) -> bool) -> Value {
        loop {
            match self.messages.recv_timeout(Duration::from_secs(30)) {
                Ok(message) if wanted(&message) => return message,
                Ok(_) => continue,
                Err(RecvTimeoutError::Timeout) => panic!("no {what} within 30 s"),
                Err(RecvTimeoutError::Disconnected) => panic!("the server closed before {what}"),
            }
        }
    }

    fn request(&mut self, method: &str, params: Value) -> Value {
        self.next_id += 1;
        let id = self.next_id;
        self.send(json!({"jsonrpc": "2.0", "id": id, "method": method, "params": params}));
        self.wait_for(&format!("an answer to {method}"), |message| message["id"] == json!(id))
    }

    fn diagnostics(&mut self) -> Vec<Value> {
        let published =
            self.wait_for("diagnostics", |message| message["method"] == json!("textDocument/publishDiagnostics"));
        published["params"]["diagnostics"].as_array().unwrap().clone()
    }

    /// A request at the position of the `nth` occurrence of `needle` in `text`, `into` bytes in.
    fn at(&mut self, method: &str, text: &str, needle: &str, into: usize) -> Value {
        let offset = text.match_indices(needle).next().unwrap_or_else(|| panic!("`{needle}` is in the text")).0 + into;
        self.request(method, json!({"textDocument": {"uri": URI}, "position": position(text, offset)}))
    }
}

const URI: &str = "file:///tmp/subsume-lsp-test/mine.arch";

/// The LSP position of a byte offset (the texts here are ASCII, so columns are bytes).
fn position(text: &str, offset: usize) -> Value {
    let before = &text[..offset];
    let line = before.matches('\n').count();
    let column = offset - before.rfind('\n').map_or(0, |index| index + 1);
    json!({"line": line, "character": column})
}

const THREE_ERRORS: &str = "architecture mine {
    robot obelix
    let front = any(sonar.front.near)
    learner {
        alpha = 0.5
    }
    behavior find {
        applicable always
        reward {
            +1 if action == forwards
             0 otherwise
        }
    }
    behavior push {
        applicable bump and frnt
        reward {
            +1 if front
             0 otherwise
        }
    }
    subsumption {
        push > find
    }
}
";

#[test]
fn diagnostics_hover_definition_references_completion_symbols_and_formatting() {
    let mut editor = Editor::start();
    editor.notify(
        "textDocument/didOpen",
        json!({"textDocument": {"uri": URI, "languageId": "subsume", "version": 1, "text": THREE_ERRORS}}),
    );
    let diagnostics = editor.diagnostics();
    let found: Vec<(String, Value)> = diagnostics
        .iter()
        .map(|diagnostic| (diagnostic["code"].as_str().unwrap().to_string(), diagnostic["range"]["start"].clone()))
        .collect();
    let expected: Vec<(String, Value)> = [("E0106", "alpha"), ("E0105", "forwards"), ("E0101", "frnt")]
        .iter()
        .map(|(code, word)| (code.to_string(), position(THREE_ERRORS, THREE_ERRORS.find(word).unwrap())))
        .collect();
    assert_eq!(found, expected, "{diagnostics:#?}");
    let end = &diagnostics[1]["range"]["end"];
    assert_eq!(end, &position(THREE_ERRORS, THREE_ERRORS.find("forwards").unwrap() + "forwards".len()));
    assert!(diagnostics[1]["message"].as_str().unwrap().contains("did you mean `forward`?"));
    assert_eq!(diagnostics[1]["severity"], json!(1));

    // Hover: a let's definition, a sonar group's units, an action's motion, a learner field.
    let shown = |answer: &Value| answer["result"]["contents"]["value"].as_str().unwrap_or_default().to_string();
    let on_let = editor.at("textDocument/hover", THREE_ERRORS, "if front", 4);
    assert!(shown(&on_let).contains("let front = any(sonar.front.near)"), "{on_let}");
    let on_group = editor.at("textDocument/hover", THREE_ERRORS, "sonar.front", 7);
    assert!(shown(&on_group).contains("units s2, s3, s4, s5"), "{on_group}");
    let on_field = editor.at("textDocument/hover", THREE_ERRORS, "alpha", 0);
    assert_eq!(on_field["result"], Value::Null, "an unknown field has no hover: {on_field}");

    // Definition and references: a behavior in the wiring, a let in two places.
    let definition = editor.at("textDocument/definition", THREE_ERRORS, "push > find", 8);
    assert_eq!(definition["result"]["range"]["start"], position(THREE_ERRORS, THREE_ERRORS.find("find {").unwrap()));
    assert_eq!(definition["result"]["uri"], json!(URI));
    let offset = THREE_ERRORS.find("let front").unwrap() + 5;
    let references = editor.request(
        "textDocument/references",
        json!({"textDocument": {"uri": URI}, "position": position(THREE_ERRORS, offset), "context": {"includeDeclaration": true}}),
    );
    let places: Vec<Value> =
        references["result"].as_array().unwrap().iter().map(|place| place["range"]["start"].clone()).collect();
    assert_eq!(
        places,
        [position(THREE_ERRORS, offset - 1), position(THREE_ERRORS, THREE_ERRORS.find("if front").unwrap() + 3)]
    );

    // Document symbols: the architecture and its items.
    let symbols = editor.request("textDocument/documentSymbol", json!({"textDocument": {"uri": URI}}));
    let root = &symbols["result"][0];
    assert_eq!(root["name"], json!("mine"));
    let names: Vec<&str> =
        root["children"].as_array().unwrap().iter().map(|child| child["name"].as_str().unwrap()).collect();
    assert_eq!(names, ["obelix", "front", "learner", "find", "push", "subsumption"]);

    // A change: the errors fixed, the layout messy, a half-typed line for completion.
    let typing = "architecture mine {\n  robot obelix\nlet front = any(sonar.front.near)\n  learner { method = q\n beta = 0.5 }\n  behavior find { applicable always\n reward { +1 if action == left45\n 0 otherwise } }\n  behavior push { applicable bump reward { +1 if forward\n 0 otherwise } }\n  subsumption { push > find }\n}\n";
    editor.notify(
        "textDocument/didChange",
        json!({"textDocument": {"uri": URI, "version": 2}, "contentChanges": [{"text": typing}]}),
    );
    assert_eq!(editor.diagnostics(), Vec::<Value>::new(), "the fixed file has no diagnostics");
    let on_action = editor.at("textDocument/hover", typing, "left45", 1);
    assert!(shown(&on_action).contains("turn left 45 deg in place"), "{on_action}");
    let on_beta = editor.at("textDocument/hover", typing, "beta", 1);
    assert!(shown(&on_beta).contains("learning rate") && shown(&on_beta).contains("default: `0.5`"), "{on_beta}");

    let labels = |answer: &Value| -> Vec<String> {
        answer["result"].as_array().unwrap().iter().map(|item| item["label"].as_str().unwrap().to_string()).collect()
    };
    let groups = labels(&editor.at("textDocument/completion", typing, "sonar.", 6));
    assert!(groups.contains(&"front".to_string()) && groups.contains(&"left".to_string()), "{groups:?}");
    let bins = labels(&editor.at("textDocument/completion", typing, "sonar.front.", 12));
    assert_eq!(bins, ["near", "far"]);
    let fields = labels(&editor.at("textDocument/completion", typing, " beta", 1));
    assert!(fields.contains(&"gamma".to_string()) && fields.contains(&"generalize".to_string()), "{fields:?}");
    let actions = labels(&editor.at("textDocument/completion", typing, "left45", 0));
    assert!(actions.contains(&"right22".to_string()), "{actions:?}");
    let wired = labels(&editor.at("textDocument/completion", typing, "push > find", 7));
    assert_eq!(wired, ["find", "push"]);
    let values = labels(&editor.at("textDocument/completion", typing, "= q", 2));
    assert!(values.iter().any(|value| value.starts_with("clustering(")), "{values:?}");

    // Formatting: one edit, the whole file in the formatter's layout.
    let formatted = editor.request(
        "textDocument/formatting",
        json!({"textDocument": {"uri": URI}, "options": {"tabSize": 4, "insertSpaces": true}}),
    );
    let edits = formatted["result"].as_array().unwrap();
    assert_eq!(edits.len(), 1, "{formatted}");
    assert_eq!(edits[0]["newText"].as_str().unwrap(), subsume_dsl::format::format_text(typing).unwrap());
    assert_eq!(edits[0]["range"]["end"], position(typing, typing.len()));

    let unknown = editor.request("textDocument/rename", json!({}));
    assert_eq!(unknown["error"]["code"], json!(-32601), "{unknown}");

    let shutdown = editor.request("shutdown", Value::Null);
    assert_eq!(shutdown["result"], Value::Null);
    editor.notify("exit", Value::Null);
    assert!(editor.child.wait().unwrap().success());
}

/// The server ends cleanly when the editor goes away without shutting it down.
#[test]
fn a_closed_connection_ends_the_server_without_a_panic() {
    let mut editor = Editor::start();
    drop(editor.stdin);
    let status = editor.child.wait().unwrap();
    assert!(status.code().is_some(), "the server exits rather than being killed by a signal");
}

/// A frame past the cap (here 70 MB against 64 MiB) is skipped without the server holding it
/// or dying, the editor's log says so in a bounded line, and the next request is answered.
#[test]
fn an_oversized_or_broken_frame_is_skipped_and_the_server_answers_on() {
    let mut editor = Editor::start();
    let huge = 70usize << 20;
    write!(editor.stdin, "Content-Length: {huge}\r\n\r\n").unwrap();
    let block = vec![b'x'; 1 << 20];
    for _ in 0..70 {
        editor.stdin.write_all(&block).unwrap();
    }
    write!(editor.stdin, "Content-Length: 9\r\n\r\n{{\"broken\"").unwrap();
    editor.stdin.flush().unwrap();
    let logged = editor.wait_for("a log line", |message| message["method"] == json!("window/logMessage"));
    let text = logged["params"]["message"].as_str().unwrap();
    assert!(text.contains(&format!("a frame of {huge} bytes was skipped")), "{text}");
    let logged = editor.wait_for("a log line", |message| message["method"] == json!("window/logMessage"));
    assert!(logged["params"]["message"].as_str().unwrap().len() < 600);
    editor.notify(
        "textDocument/didOpen",
        json!({"textDocument": {"uri": URI, "languageId": "subsume", "version": 1, "text": THREE_ERRORS}}),
    );
    assert_eq!(editor.diagnostics().len(), 3);
}

/// After `shutdown` every request is refused with InvalidRequest, as is a second `initialize`
/// before it; `exit` then ends the server with 0, and without `exit` it ends by itself.
#[test]
fn shutdown_and_initialize_are_answered_as_the_protocol_says() {
    let mut editor = Editor::start();
    let again = editor.request("initialize", json!({"processId": null, "rootUri": null, "capabilities": {}}));
    assert_eq!(again["error"]["code"], json!(-32600), "{again}");
    assert_eq!(editor.request("shutdown", json!(null))["result"], json!(null));
    let after = editor
        .request("textDocument/hover", json!({"textDocument": {"uri": URI}, "position": {"line": 0, "character": 0}}));
    assert_eq!(after["error"]["code"], json!(-32600), "{after}");
    editor.notify("exit", json!(null));
    assert_eq!(editor.child.wait().unwrap().code(), Some(0));

    // No `exit`, and the pipe kept open: the server still ends.
    let mut editor = Editor::start();
    editor.request("shutdown", json!(null));
    let started = std::time::Instant::now();
    loop {
        if let Some(status) = editor.child.try_wait().unwrap() {
            assert_eq!(status.code(), Some(0));
            break;
        }
        assert!(started.elapsed() < Duration::from_secs(60), "the server waits for `exit` for ever");
        std::thread::sleep(Duration::from_millis(100));
    }
    drop(editor.stdin);
}

/// A file with a byte-order mark and one with old Mac line ends get the diagnostics
/// `subsume check` gives them, at the same lines and columns.
#[test]
fn marked_and_cr_only_files_get_what_check_gives_them() {
    let folder = std::env::temp_dir().join(format!("subsume-lsp-normal-{}", std::process::id()));
    std::fs::create_dir_all(&folder).unwrap();
    for (name, text) in
        [("marked.arch", format!("\u{feff}{THREE_ERRORS}")), ("old-mac.arch", THREE_ERRORS.replace('\n', "\r"))]
    {
        let path = folder.join(name);
        std::fs::write(&path, &text).unwrap();
        let checked = Command::new(env!("CARGO_BIN_EXE_subsume"))
            .args(["check", "--message-format", "json"])
            .arg(&path)
            .output()
            .unwrap();
        let from_check: Vec<(u64, u64)> = String::from_utf8_lossy(&checked.stdout)
            .lines()
            .filter_map(|line| serde_json::from_str::<Value>(line).ok())
            .filter(|value| value["code"].is_string())
            .map(|value| (value["start"]["line"].as_u64().unwrap() - 1, value["start"]["column"].as_u64().unwrap() - 1))
            .collect();
        assert_eq!(from_check.len(), 3, "{name}: {}", String::from_utf8_lossy(&checked.stdout));
        let mut editor = Editor::start();
        let uri = format!("file://{}", path.display());
        editor.notify(
            "textDocument/didOpen",
            json!({"textDocument": {"uri": uri, "languageId": "subsume", "version": 1, "text": text}}),
        );
        let from_server: Vec<(u64, u64)> = editor
            .diagnostics()
            .iter()
            .map(|diagnostic| {
                let start = &diagnostic["range"]["start"];
                let line = start["line"].as_u64().unwrap();
                // The editor's first line holds the mark before the text; check counts from the text.
                let shift = u64::from(line == 0 && name == "marked.arch");
                (line, start["character"].as_u64().unwrap() - shift)
            })
            .collect();
        assert_eq!(from_server, from_check, "{name}");
    }
    let _ = std::fs::remove_dir_all(&folder);
}

/// The crates' declared dependencies, as `cargo metadata` reads them: the language server
/// protocol's crates are dependencies of `subsume-lsp` alone, and it builds on the language
/// crate only (no runtime, no command line).
#[test]
fn only_the_language_server_crate_knows_the_protocol() {
    let output = Command::new(env!("CARGO"))
        .args(["metadata", "--format-version", "1", "--no-deps", "--manifest-path"])
        .arg(concat!(env!("CARGO_MANIFEST_DIR"), "/Cargo.toml"))
        .output()
        .expect("cargo metadata runs");
    assert!(output.status.success(), "{}", String::from_utf8_lossy(&output.stderr));
    let metadata: Value = serde_json::from_slice(&output.stdout).unwrap();
    let members: Vec<&Value> = metadata["workspace_members"].as_array().unwrap().iter().collect();
    let packages: Vec<&Value> =
        metadata["packages"].as_array().unwrap().iter().filter(|package| members.contains(&&package["id"])).collect();
    let depends_on = |package: &Value, wanted: &str| {
        package["dependencies"].as_array().unwrap().iter().any(|dependency| {
            dependency["name"] == wanted && dependency["kind"].is_null() && dependency["target"].is_null()
        })
    };
    let mut knowing = Vec::new();
    for package in &packages {
        if depends_on(package, "lsp-server") || depends_on(package, "lsp-types") {
            knowing.push(package["name"].as_str().unwrap());
        }
    }
    assert_eq!(knowing, ["subsume-lsp"], "the crates that depend on the protocol's crates");
    let server = packages.iter().find(|package| package["name"] == "subsume-lsp").unwrap();
    assert!(depends_on(server, "subsume-dsl"));
    for other in ["subsume", "subsume-runtime", "clap"] {
        assert!(!depends_on(server, other), "subsume-lsp depends on {other}");
    }
}
