//! The server's end of standard input and output: LSP frames (`Content-Length` headers, then
//! that many bytes of JSON) read and written by two threads, as `lsp_server::Connection::stdio`
//! does, but reading frames itself so that the editor's word is not trusted blindly: a frame's
//! declared length is capped, a larger frame is skipped without allocating it, a header that
//! is not one is skipped, and neither ends the server. What was refused reaches the server as a
//! [`TRANSPORT_PROBLEM`] notification, which it passes on to the editor's log.

use lsp_server::{Connection, Message, Notification};
use std::io::{BufRead, Read, Write};

/// The largest frame read: 64 MiB, a thousand times the largest architecture anyone writes
/// (the shipped ones are under 3 KB), small enough that a hostile `Content-Length` cannot make
/// the server allocate what it would not use.
pub const MAX_FRAME_BYTES: u64 = 64 << 20;

/// The longest header line read, and the most header lines a frame may have.
const MAX_HEADER_LINE: usize = 1024;
const MAX_HEADERS: usize = 16;

/// How much of a refused frame is quoted in the log.
const EXCERPT_BYTES: usize = 200;

/// The method of the notification the reader sends the server when it refused something; its
/// params are the message to log.
pub const TRANSPORT_PROBLEM: &str = "$/subsume/transportProblem";

/// The threads behind a [`Connection`] on standard input and output.
pub struct Transport {
    writer: std::thread::JoinHandle<()>,
}

impl Transport {
    /// Waits until every message the server sent is written. Called once the server has
    /// dropped its connection; the reader is not waited for (it may be blocked on an input the
    /// editor keeps open).
    pub fn finish(self) {
        let _ = self.writer.join();
    }
}

/// A connection on standard input and output.
pub fn stdio() -> (Connection, Transport) {
    let (server, editor) = Connection::memory();
    let incoming = editor.sender;
    std::thread::spawn(move || {
        let mut input = std::io::BufReader::new(std::io::stdin().lock());
        read_messages(&mut input, &mut |message| incoming.send(message).is_ok());
    });
    let outgoing = editor.receiver;
    let writer = std::thread::spawn(move || {
        let mut output = std::io::BufWriter::new(std::io::stdout().lock());
        for message in outgoing {
            if message.write(&mut output).and_then(|()| output.flush()).is_err() {
                return;
            }
        }
    });
    (server, Transport { writer })
}

/// Reads frames until the input ends, the editor sends `exit`, or `deliver` says the server is
/// gone, giving each message (and each problem, as a [`TRANSPORT_PROBLEM`]) to `deliver`.
pub fn read_messages(input: &mut impl BufRead, deliver: &mut dyn FnMut(Message) -> bool) {
    loop {
        let frame = match read_frame(input) {
            Ok(Some(frame)) => frame,
            Ok(None) | Err(_) => return,
        };
        let message = match frame {
            Frame::Body(body) => match serde_json::from_slice::<Message>(&body) {
                Ok(message) => message,
                Err(error) => {
                    problem(format!("a message that is not JSON-RPC was skipped ({error}): {}", excerpt(&body)))
                }
            },
            Frame::Refused(why) => problem(why),
        };
        let exit = matches!(&message, Message::Notification(notification) if notification.method == "exit");
        if !deliver(message) || exit {
            return;
        }
    }
}

fn problem(text: String) -> Message {
    Message::Notification(Notification::new(TRANSPORT_PROBLEM.to_string(), text))
}

enum Frame {
    Body(Vec<u8>),
    /// A frame skipped, and why.
    Refused(String),
}

/// One frame: `Ok(None)` at the end of the input.
fn read_frame(input: &mut impl BufRead) -> std::io::Result<Option<Frame>> {
    let mut length: Option<Result<u64, String>> = None;
    let mut headers = 0;
    loop {
        let Some(line) = read_header_line(input)? else { return Ok(None) };
        let line = match line {
            Ok(line) => line,
            Err(why) => return Ok(Some(Frame::Refused(why))),
        };
        if line.is_empty() {
            if headers == 0 {
                // Blank lines between frames are tolerated.
                continue;
            }
            break;
        }
        headers += 1;
        if headers > MAX_HEADERS {
            return Ok(Some(Frame::Refused(format!("a frame with more than {MAX_HEADERS} header lines was skipped"))));
        }
        if let Some((name, value)) = line.split_once(':') {
            if name.trim().eq_ignore_ascii_case("content-length") {
                let value = value.trim();
                length = Some(if !value.is_empty() && value.bytes().all(|byte| byte.is_ascii_digit()) {
                    Ok(value.parse::<u64>().unwrap_or(u64::MAX))
                } else {
                    Err(format!("a frame with the Content-Length `{}` was skipped", excerpt(value.as_bytes())))
                });
            }
        }
    }
    let length = match length {
        Some(Ok(length)) => length,
        Some(Err(why)) => return Ok(Some(Frame::Refused(why))),
        None => return Ok(Some(Frame::Refused("a frame without a Content-Length header was skipped".into()))),
    };
    if length > MAX_FRAME_BYTES {
        // Read past it a block at a time, so that the next frame is found and nothing is held.
        let skipped = std::io::copy(&mut input.take(length), &mut std::io::sink())?;
        let why = format!(
            "a frame of {length} bytes was skipped: frames are read up to {MAX_FRAME_BYTES} bytes{}",
            if skipped < length { " (the input ended inside it)" } else { "" }
        );
        return Ok(Some(Frame::Refused(why)));
    }
    let mut body = Vec::new();
    input.take(length).read_to_end(&mut body)?;
    if (body.len() as u64) < length {
        return Ok(None);
    }
    Ok(Some(Frame::Body(body)))
}

/// One header line without its line end: `Ok(None)` at the end of the input, `Ok(Some(Err))`
/// for a line too long to be a header (skipped to its end) or not text.
fn read_header_line(input: &mut impl BufRead) -> std::io::Result<Option<Result<String, String>>> {
    let mut line = Vec::new();
    let read = input.by_ref().take(MAX_HEADER_LINE as u64).read_until(b'\n', &mut line)?;
    if read == 0 {
        return Ok(None);
    }
    if line.last() != Some(&b'\n') {
        if line.len() < MAX_HEADER_LINE {
            return Ok(None);
        }
        // Too long: skip to the end of the line, a block at a time.
        loop {
            let buffer = input.fill_buf()?;
            if buffer.is_empty() {
                return Ok(None);
            }
            match buffer.iter().position(|byte| *byte == b'\n') {
                Some(at) => {
                    input.consume(at + 1);
                    break;
                }
                None => {
                    let all = buffer.len();
                    input.consume(all);
                }
            }
        }
        return Ok(Some(Err(format!(
            "a header line longer than {MAX_HEADER_LINE} bytes was skipped: {}",
            excerpt(&line)
        ))));
    }
    while matches!(line.last(), Some(b'\n' | b'\r')) {
        line.pop();
    }
    Ok(Some(String::from_utf8(line).map_err(|error| format!("a header line that is not text was skipped: {error}"))))
}

/// At most [`EXCERPT_BYTES`] of `bytes`, as text, with what was left out counted.
fn excerpt(bytes: &[u8]) -> String {
    let shown = String::from_utf8_lossy(&bytes[..bytes.len().min(EXCERPT_BYTES)]).escape_debug().to_string();
    if bytes.len() > EXCERPT_BYTES {
        format!("{shown}... ({} bytes more)", bytes.len() - EXCERPT_BYTES)
    } else {
        shown
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    fn messages_of(input: &[u8]) -> Vec<Message> {
        let mut messages = Vec::new();
        read_messages(&mut std::io::BufReader::new(input), &mut |message| {
            messages.push(message);
            true
        });
        messages
    }

    fn problem_text(message: &Message) -> String {
        match message {
            Message::Notification(notification) if notification.method == TRANSPORT_PROBLEM => {
                notification.params.as_str().unwrap().to_string()
            }
            other => panic!("not a problem: {other:?}"),
        }
    }

    const PING: &str = r#"{"jsonrpc":"2.0","method":"initialized","params":{}}"#;

    fn frame(body: &str) -> String {
        format!("Content-Length: {}\r\n\r\n{body}", body.len())
    }

    /// Hostile lengths and headers are refused without allocating them, and the frame after
    /// each is still read.
    #[test]
    fn hostile_frames_are_skipped_and_the_next_one_is_read() {
        let mut input = Vec::new();
        input.extend(format!("Content-Length: {}\r\n\r\n", u64::MAX).bytes());
        let messages = messages_of(&input);
        assert_eq!(messages.len(), 1);
        assert!(problem_text(&messages[0]).contains("18446744073709551615 bytes was skipped"));
        // A declared 1e11 bytes with a little body: skipped to the end, nothing allocated.
        let messages = messages_of(b"Content-Length: 100000000000\r\n\r\n{}");
        assert!(problem_text(&messages[0]).contains("the input ended inside it"), "{messages:?}");
        // A non-number, no length, a huge header line, a body that is not JSON, a good frame,
        // then overflowing digits (whose frame takes the rest of the input, as it says).
        let mut input = String::new();
        input.push_str("Content-Length: -5\r\n\r\n");
        input.push_str("X-Other: 1\r\n\r\n");
        input.push_str(&format!("X-Long: {}\r\n\r\n", "a".repeat(5000)));
        input.push_str(&frame("{not json"));
        input.push_str(&frame(PING));
        input.push_str("Content-Length: 99999999999999999999999999\r\n\r\n");
        input.push_str(&frame(PING));
        let messages = messages_of(input.as_bytes());
        assert_eq!(messages.len(), 6, "{messages:?}");
        let texts: Vec<String> = messages[..4].iter().map(problem_text).collect();
        assert!(texts[0].contains("Content-Length `-5`"), "{texts:?}");
        assert!(texts[1].contains("without a Content-Length"), "{texts:?}");
        assert!(texts[2].contains("longer than 1024 bytes"), "{texts:?}");
        assert!(texts[3].contains("not JSON-RPC"), "{texts:?}");
        assert!(matches!(&messages[4], Message::Notification(n) if n.method == "initialized"));
        assert!(problem_text(&messages[5]).contains("was skipped: frames are read up to"));
    }

    /// A large malformed message is quoted in a bounded excerpt, not whole.
    #[test]
    fn a_malformed_message_is_quoted_in_a_bounded_excerpt() {
        let body = "x".repeat(1_000_000);
        let messages = messages_of(frame(&body).as_bytes());
        let text = problem_text(&messages[0]);
        assert!(text.len() < 600, "{} bytes logged", text.len());
        assert!(text.contains("999800 bytes more"));
    }

    proptest::proptest! {
        #![proptest_config(proptest::prelude::ProptestConfig { cases: 2000, failure_persistence: None, ..Default::default() })]

        /// Any bytes at all end the reader without a panic, and every problem it logs is short.
        #[test]
        fn any_input_is_read_to_its_end_without_a_panic(bytes in proptest::collection::vec(proptest::prelude::any::<u8>(), 0..400)) {
            for message in messages_of(&bytes) {
                if let Message::Notification(notification) = &message {
                    if notification.method == TRANSPORT_PROBLEM {
                        proptest::prop_assert!(notification.params.as_str().unwrap().len() < 1200);
                    }
                }
            }
        }

        /// Frames made of hostile headers and bodies, then a good frame: the good one is read
        /// unless a frame before it claims the rest of the input.
        #[test]
        fn a_good_frame_after_hostile_ones_is_read(
            pieces in proptest::collection::vec(proptest::sample::select(vec![
                "Content-Length: 5\r\n\r\n{\"a\":",
                "Content-Length: x\r\n\r\n",
                "Content-Length:\r\n\r\n",
                "\r\n",
                "X: y\r\n\r\n",
                "Content-Length: 2\r\n\r\n{}",
                "Content-Length: 4\r\n\r\nnull",
                "content-length: 2\r\nContent-Type: a\r\n\r\n[]",
            ]), 0..12)
        ) {
            let mut input = pieces.concat();
            input.push_str(&frame(PING));
            let messages = messages_of(input.as_bytes());
            let last = messages.last();
            proptest::prop_assert!(matches!(last, Some(Message::Notification(n)) if n.method == "initialized"), "{:?}", messages);
        }
    }
}
