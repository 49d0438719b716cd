//! Go-to-definition, find-references and document symbols, from the outline.

use super::document::Document;
use lsp_types::{DocumentSymbol, Location, SymbolKind};
use subsume_dsl::outline::{self, Symbol};

/// Where the `let` or behavior under the cursor is defined.
pub fn definition(document: &Document, offset: usize) -> Option<Location> {
    let outline = document.outline.as_ref()?;
    let (name, referent) = outline.name_at(offset)?;
    let symbol = outline.definition(name, referent)?;
    Some(Location::new(document.uri.clone(), document.lines.range(&document.text, symbol.name_span)))
}

/// Every use of the `let` or behavior under the cursor, and its definition if asked.
pub fn references(document: &Document, offset: usize, include_declaration: bool) -> Option<Vec<Location>> {
    let outline = document.outline.as_ref()?;
    let (name, referent) = outline.name_at(offset)?;
    let mut spans = Vec::new();
    if include_declaration {
        spans.extend(outline.definition(name, referent).map(|symbol| symbol.name_span));
    }
    spans.extend(outline.uses_of(name, referent).map(|found| found.span));
    Some(
        spans
            .into_iter()
            .map(|span| Location::new(document.uri.clone(), document.lines.range(&document.text, span)))
            .collect(),
    )
}

/// The file's items as a tree: the architecture, its lets, learner, behaviors (with their
/// rewards and policies) and wiring (with its `from` blocks).
pub fn symbols(document: &Document) -> Option<Vec<DocumentSymbol>> {
    let outline = document.outline.as_ref()?;
    Some(vec![symbol(document, &outline.architecture)])
}

fn symbol(document: &Document, found: &Symbol) -> DocumentSymbol {
    let kind = match found.kind {
        outline::SymbolKind::Architecture => SymbolKind::MODULE,
        outline::SymbolKind::Robot => SymbolKind::PROPERTY,
        outline::SymbolKind::Let => SymbolKind::VARIABLE,
        outline::SymbolKind::Learner => SymbolKind::OBJECT,
        outline::SymbolKind::Behavior => SymbolKind::CLASS,
        outline::SymbolKind::Reward => SymbolKind::EVENT,
        outline::SymbolKind::Policy => SymbolKind::METHOD,
        outline::SymbolKind::Subsumption => SymbolKind::NAMESPACE,
        outline::SymbolKind::Fsm => SymbolKind::ENUM,
        outline::SymbolKind::FromBlock => SymbolKind::ENUM_MEMBER,
    };
    let range = document.lines.range(&document.text, found.span);
    let children: Vec<DocumentSymbol> = found.children.iter().map(|child| symbol(document, child)).collect();
    #[allow(deprecated)] // `deprecated` is a required field of the type, superseded by `tags`.
    DocumentSymbol {
        name: found.name.clone(),
        detail: None,
        kind,
        tags: None,
        deprecated: None,
        range,
        selection_range: document.lines.range(&document.text, found.name_span),
        children: (!children.is_empty()).then_some(children),
    }
}
