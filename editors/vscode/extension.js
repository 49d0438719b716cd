// The subsume extension: highlighting from the TextMate grammar, and everything else from the
// language server, `subsume lsp`, started for every .arch file. The `subsume` it starts is the
// setting `subsume.server.path` (default: `subsume` on PATH).
"use strict";

const vscode = require("vscode");
const { LanguageClient } = require("vscode-languageclient/node");

let client;

function activate(context) {
  const command = vscode.workspace.getConfiguration("subsume").get("server.path") || "subsume";
  const server = { command, args: ["lsp"] };
  client = new LanguageClient(
    "subsume",
    "subsume language server",
    { run: server, debug: server },
    {
      documentSelector: [
        { scheme: "file", language: "subsume" },
        { scheme: "untitled", language: "subsume" },
      ],
    },
  );
  context.subscriptions.push({ dispose: () => client && client.stop() });
  return client.start();
}

function deactivate() {
  return client ? client.stop() : undefined;
}

module.exports = { activate, deactivate };
