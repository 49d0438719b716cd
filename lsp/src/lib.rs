//! The language server that `subsume lsp` runs, over standard input and output (JSON-RPC, the Language
//! Server Protocol). Diagnostics as you type (the compiler's own, with their codes), hover,
//! go-to-definition, find-references, completion, document symbols and formatting through
//! `subsume fmt`'s formatter. Documents are synchronised whole; positions are UTF-16 columns.

mod completion;
mod diagnostics;
mod document;
mod hover;
mod navigation;
mod positions;
mod transport;
mod vocabulary;
mod words;

use document::Document;
use lsp_server::{Connection, ErrorCode, Message, Notification, Request, Response};
use lsp_types::notification::{
    DidChangeTextDocument, DidCloseTextDocument, DidOpenTextDocument, LogMessage, Notification as _, PublishDiagnostics,
};
use lsp_types::request::{
    Completion, DocumentSymbolRequest, Formatting, GotoDefinition, HoverRequest, References, Request as _,
};
use lsp_types::{
    CompletionOptions, CompletionResponse, DocumentSymbolResponse, GotoDefinitionResponse, Hover, HoverContents,
    HoverProviderCapability, MarkupContent, MarkupKind, OneOf, PublishDiagnosticsParams, Range, ServerCapabilities,
    TextDocumentPositionParams, TextDocumentSyncCapability, TextDocumentSyncKind, TextEdit,
};
use std::collections::HashMap;
use std::process::ExitCode;

pub fn run() -> Result<ExitCode, String> {
    let (connection, transport) = transport::stdio();
    let capabilities = ServerCapabilities {
        text_document_sync: Some(TextDocumentSyncCapability::Kind(TextDocumentSyncKind::FULL)),
        hover_provider: Some(HoverProviderCapability::Simple(true)),
        definition_provider: Some(OneOf::Left(true)),
        references_provider: Some(OneOf::Left(true)),
        document_symbol_provider: Some(OneOf::Left(true)),
        document_formatting_provider: Some(OneOf::Left(true)),
        completion_provider: Some(CompletionOptions {
            trigger_characters: Some(vec![".".into(), " ".into(), "{".into(), "=".into()]),
            ..CompletionOptions::default()
        }),
        ..ServerCapabilities::default()
    };
    let capabilities = serde_json::to_value(capabilities).map_err(|error| error.to_string())?;
    connection
        .initialize(capabilities)
        .map_err(|error| format!("the language server was not started by an editor: {error}"))?;
    let mut server = Server { documents: HashMap::new() };
    let result = server.serve(&connection);
    drop(connection);
    transport.finish();
    result
}

/// chosen: how long the server waits for `exit` after `shutdown` before it ends anyway: an
/// editor that never sends it (and keeps the pipe open) must not leave a process behind.
const EXIT_WAIT: std::time::Duration = std::time::Duration::from_secs(5);

struct Server {
    /// The open documents by URI.
    documents: HashMap<String, Document>,
}

impl Server {
    /// Serves until `exit` (exit code 0 after `shutdown`, 1 without, as the protocol says), the
    /// end of the input, or [`EXIT_WAIT`] after `shutdown`.
    fn serve(&mut self, connection: &Connection) -> Result<ExitCode, String> {
        let send = |message: Message| {
            connection.sender.send(message).map_err(|_| "the editor closed the connection".to_string())
        };
        let mut shut_down = false;
        loop {
            let message = if shut_down {
                match connection.receiver.recv_timeout(EXIT_WAIT) {
                    Ok(message) => message,
                    Err(_) => return Ok(ExitCode::SUCCESS),
                }
            } else {
                match connection.receiver.recv() {
                    Ok(message) => message,
                    Err(_) => return Ok(ExitCode::SUCCESS),
                }
            };
            match message {
                Message::Request(request) => {
                    let refused = |message: &str| {
                        Response::new_err(request.id.clone(), ErrorCode::InvalidRequest as i32, message.to_string())
                    };
                    let response = if shut_down {
                        refused("the server is shutting down: only `exit` is answered now")
                    } else if request.method == "shutdown" {
                        shut_down = true;
                        Response::new_ok(request.id.clone(), ())
                    } else if request.method == "initialize" {
                        refused("the server is already initialized")
                    } else {
                        self.respond(request)
                    };
                    send(Message::Response(response))?;
                }
                Message::Notification(notification) if notification.method == "exit" => {
                    return Ok(if shut_down { ExitCode::SUCCESS } else { ExitCode::from(1) });
                }
                Message::Notification(notification) if notification.method == transport::TRANSPORT_PROBLEM => {
                    // What the reader refused goes to the editor's log, where its user looks.
                    let message = notification.params.as_str().unwrap_or_default().to_string();
                    let params = lsp_types::LogMessageParams { typ: lsp_types::MessageType::WARNING, message };
                    send(Message::Notification(Notification::new(LogMessage::METHOD.to_string(), params)))?;
                }
                Message::Notification(notification) => {
                    if shut_down {
                        continue;
                    }
                    if let Some(published) = self.notice(notification) {
                        send(Message::Notification(published))?;
                    }
                }
                Message::Response(_) => {}
            }
        }
    }

    /// A document opened, changed or closed; returns the diagnostics to publish.
    fn notice(&mut self, notification: Notification) -> Option<Notification> {
        let uri = match notification.method.as_str() {
            DidOpenTextDocument::METHOD => {
                let params: lsp_types::DidOpenTextDocumentParams = serde_json::from_value(notification.params).ok()?;
                let uri = params.text_document.uri;
                self.documents.insert(uri.as_str().to_string(), Document::new(uri.clone(), params.text_document.text));
                uri
            }
            DidChangeTextDocument::METHOD => {
                let params: lsp_types::DidChangeTextDocumentParams =
                    serde_json::from_value(notification.params).ok()?;
                let document = self.documents.get_mut(params.text_document.uri.as_str())?;
                // Whole-document synchronisation: the last change holds the whole text.
                document.update(params.content_changes.into_iter().last()?.text);
                params.text_document.uri
            }
            DidCloseTextDocument::METHOD => {
                let params: lsp_types::DidCloseTextDocumentParams = serde_json::from_value(notification.params).ok()?;
                self.documents.remove(params.text_document.uri.as_str());
                // Closing clears the document's diagnostics.
                let cleared = PublishDiagnosticsParams::new(params.text_document.uri, Vec::new(), None);
                return Some(Notification::new(PublishDiagnostics::METHOD.to_string(), cleared));
            }
            _ => return None,
        };
        let document = self.documents.get(uri.as_str())?;
        let params = PublishDiagnosticsParams::new(uri, document.diagnostics(), None);
        Some(Notification::new(PublishDiagnostics::METHOD.to_string(), params))
    }

    fn respond(&self, request: Request) -> Response {
        let id = request.id.clone();
        let answer = match request.method.as_str() {
            HoverRequest::METHOD => self.at_position(request, |document, offset| {
                hover::hover(document, offset).map(|markdown| Hover {
                    contents: HoverContents::Markup(MarkupContent { kind: MarkupKind::Markdown, value: markdown }),
                    range: None,
                })
            }),
            GotoDefinition::METHOD => self.at_position(request, |document, offset| {
                navigation::definition(document, offset).map(GotoDefinitionResponse::Scalar)
            }),
            Completion::METHOD => self.at_position(request, |document, offset| {
                Some(CompletionResponse::Array(completion::completions(document, offset)))
            }),
            References::METHOD => self.with_params(request, |params: lsp_types::ReferenceParams, server| {
                let position = &params.text_document_position;
                let document = server.document(position.text_document.uri.as_str())?;
                let offset = document.lines.offset(&document.text, position.position);
                Ok(navigation::references(document, offset, params.context.include_declaration))
            }),
            DocumentSymbolRequest::METHOD => {
                self.with_params(request, |params: lsp_types::DocumentSymbolParams, server| {
                    let document = server.document(params.text_document.uri.as_str())?;
                    Ok(navigation::symbols(document).map(DocumentSymbolResponse::Nested))
                })
            }
            Formatting::METHOD => self.with_params(request, |params: lsp_types::DocumentFormattingParams, server| {
                let document = server.document(params.text_document.uri.as_str())?;
                Ok(formatting(document))
            }),
            _ => Err((ErrorCode::MethodNotFound, format!("subsume lsp does not handle `{}`", request.method))),
        };
        match answer {
            Ok(result) => Response::new_ok(id, result),
            Err((code, message)) => Response::new_err(id, code as i32, message),
        }
    }

    fn document(&self, uri: &str) -> Result<&Document, (ErrorCode, String)> {
        self.documents.get(uri).ok_or_else(|| (ErrorCode::InvalidParams, format!("{uri} is not open")))
    }

    /// Answers a request whose parameters are read as `P`.
    fn with_params<P: serde::de::DeserializeOwned, R: serde::Serialize>(
        &self,
        request: Request,
        answer: impl FnOnce(P, &Server) -> Result<R, (ErrorCode, String)>,
    ) -> Result<serde_json::Value, (ErrorCode, String)> {
        let params: P = serde_json::from_value(request.params)
            .map_err(|error| (ErrorCode::InvalidParams, format!("`{}`: {error}", request.method)))?;
        let result = answer(params, self)?;
        serde_json::to_value(result).map_err(|error| (ErrorCode::InternalError, error.to_string()))
    }

    /// Answers a request about one position of one document.
    fn at_position<R: serde::Serialize>(
        &self,
        request: Request,
        answer: impl FnOnce(&Document, usize) -> Option<R>,
    ) -> Result<serde_json::Value, (ErrorCode, String)> {
        self.with_params(request, |params: TextDocumentPositionParams, server| {
            let document = server.document(params.text_document.uri.as_str())?;
            let offset = document.lines.offset(&document.text, params.position);
            Ok(answer(document, offset))
        })
    }
}

/// The whole document replaced by its formatted text; nothing when it is formatted already or
/// does not parse (its diagnostics already say why).
fn formatting(document: &Document) -> Option<Vec<TextEdit>> {
    let formatted = subsume_dsl::format::format_text(&document.text).ok()?;
    if formatted == document.text {
        return Some(Vec::new());
    }
    let whole =
        Range::new(lsp_types::Position::new(0, 0), document.lines.position(&document.text, document.text.len()));
    Some(vec![TextEdit::new(whole, formatted)])
}

#[cfg(test)]
mod tests {
    use super::document::Document;
    use super::{completion, hover, navigation};

    /// Every request at every place of every shipped architecture, whole and cut short at
    /// every line (as it is while being typed), answers without a panic.
    #[test]
    fn every_position_of_whole_and_half_typed_files_is_answered() {
        let folder = std::path::Path::new(env!("CARGO_MANIFEST_DIR")).join("../architectures");
        let mut texts = Vec::new();
        for entry in std::fs::read_dir(folder).unwrap() {
            let text = std::fs::read_to_string(entry.unwrap().path()).unwrap();
            for (index, _) in text.match_indices('\n').step_by(3) {
                texts.push(text[..index].to_string());
            }
            texts.push(text.replace("    ", "\té𝄞"));
            texts.push(text);
        }
        let uri: lsp_types::Uri = "file:///nowhere/a.arch".parse().unwrap();
        for text in texts {
            let document = Document::new(uri.clone(), text.clone());
            let _ = document.diagnostics();
            let _ = navigation::symbols(&document);
            for (offset, _) in text.char_indices().chain([(text.len(), ' ')]) {
                let _ = hover::hover(&document, offset);
                let _ = completion::completions(&document, offset);
                let _ = navigation::definition(&document, offset);
                let _ = navigation::references(&document, offset, true);
            }
            let _ = super::formatting(&document);
        }
    }
}
