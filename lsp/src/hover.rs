//! Hover: what the name under the cursor is. A `let` shows its definition, a behavior its
//! header, a sonar group its units, a bin its range, an action its motion, a learner field its
//! meaning, values and default, a keyword or percept what it means.

use super::document::Document;
use super::vocabulary::{described, KEYWORDS, PERCEPTS};
use super::words::{in_comment, word_at};
use subsume_dsl::file_problems::written_number as number;
use subsume_dsl::lower::settings::LEARNER_FIELD_DOCS;
use subsume_dsl::outline::Referent;
use subsume_dsl::robot::RobotProfile;

/// The hover text (Markdown) at `offset`, if there is anything to say.
pub fn hover(document: &Document, offset: usize) -> Option<String> {
    let text = &document.text;
    if in_comment(text, offset) {
        return None;
    }
    if let Some(outline) = &document.outline {
        if let Some((name, referent)) = outline.name_at(offset) {
            let symbol = outline.definition(name, referent)?;
            let written = &text[symbol.span.start..symbol.span.end];
            return Some(match referent {
                Referent::Let => format!("```subsume\n{written}\n```\na named condition"),
                Referent::Behavior => {
                    let header: Vec<&str> = written.lines().take(8).collect();
                    let more = if written.lines().count() > 8 { "\n    ..." } else { "" };
                    format!("```subsume\n{}{more}\n```\nbehavior `{name}`", header.join("\n"))
                }
            });
        }
    }
    let word = word_at(text, offset)?;
    let profile = document.profile.as_ref();
    // `prev.X` reads X before the move: explain X, or `prev` itself.
    let (segments, segment) = match word.segments.as_slice() {
        ["prev", rest @ ..] if word.segment > 0 && !rest.is_empty() => (rest.to_vec(), word.segment - 1),
        _ => (word.segments.clone(), word.segment),
    };
    let current = *segments.get(segment)?;
    if let Some(profile) = profile {
        if let Some(found) = sonar_hover(profile, &segments, segment) {
            return Some(found);
        }
        if segments.len() == 1 {
            if let Some(action) = profile.actions.iter().find(|action| action.name == current) {
                return Some(format!("action `{}` of robot `{}`: {}", action.name, profile.name, action.motion()));
            }
        }
    }
    if segments.len() == 1 {
        let after = text[word.start + current.len()..].trim_start();
        if after.starts_with('=') && !after.starts_with("==") {
            if let Some(field) = LEARNER_FIELD_DOCS.iter().find(|field| field.name == current) {
                return Some(format!(
                    "learner field `{}`: {}\n\nvalues: {}\n\ndefault: `{}`",
                    field.name,
                    field.meaning,
                    field.values.iter().map(|value| format!("`{value}`")).collect::<Vec<_>>().join(", "),
                    field.default
                ));
            }
        }
        if let Some(meaning) = described(PERCEPTS, current).or_else(|| described(KEYWORDS, current)) {
            return Some(format!("`{current}`: {meaning}"));
        }
    }
    None
}

/// `sonar`, `sonar.GROUP`, `sonar.GROUP.BIN`, `sN` and `sN.BIN`, at the segment under the cursor.
fn sonar_hover(profile: &RobotProfile, segments: &[&str], segment: usize) -> Option<String> {
    let sonar = &profile.sonar;
    let bin_text = |name: &str| {
        sonar.bins.iter().find(|bin| bin.name == name).map(|bin| format!("sonar bin `{}`: {}", bin.name, bin.range()))
    };
    let unit_text = |index: usize| {
        sonar
            .units
            .get(index)
            .map(|unit| format!("sonar unit `s{index}`: {}; cone {} deg", unit.placement(), number(sonar.cone_deg)))
    };
    match (segments, segment) {
        (["sonar", ..], 0) => Some(format!(
            "the sonar of robot `{}`: {} units, bins {}; groups {}",
            profile.name,
            sonar.units.len(),
            sonar.bins.iter().map(|bin| format!("`{}`", bin.name)).collect::<Vec<_>>().join(", "),
            sonar.groups.keys().map(|group| format!("`{group}`")).collect::<Vec<_>>().join(", ")
        )),
        (["sonar", group, ..], 1) => sonar.groups.get(*group).map(|units| {
            let listed: Vec<String> = units.iter().map(|unit| format!("s{unit}")).collect();
            format!("sonar group `{group}`: units {}; reduce a bin with `any(..)` or `all(..)`", listed.join(", "))
        }),
        (["sonar", _, bin], 2) => bin_text(bin),
        ([unit, ..], 0) => unit.strip_prefix('s')?.parse::<usize>().ok().and_then(unit_text),
        ([unit, bin], 1) if unit.starts_with('s') => bin_text(bin),
        _ => None,
    }
}
