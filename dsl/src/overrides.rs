//! `--set KEY=VALUE`: changes to a compiled plan, checked like the file itself.
//!
//! Keys: `learner.FIELD` (every learning behavior), `behavior.NAME.learner.FIELD`,
//! `behavior.NAME.history`, `behavior.NAME.stall_limit`. Values are written as in the file.

use crate::ast::Name;
use crate::diagnostic::{Code, Diagnostic};
use crate::lower::settings::{apply_learner_setting, behavior_number};
use crate::parse::parse_value;
use crate::plan::{Control, Generalize, Method, Plan};
use crate::robot::RobotProfile;
use crate::source::{SourceFile, Span};
use crate::suggest::did_you_mean;

/// Applies one override. On failure, the diagnostics refer to a source named `--set` whose text
/// is the override itself.
pub fn apply_override(
    plan: &mut Plan,
    text: &str,
    profile: Option<&RobotProfile>,
) -> Result<(), (SourceFile, Vec<Diagnostic>)> {
    let source = SourceFile::new("--set", text);
    let fail = |diagnostics: Vec<Diagnostic>| Err((source.clone(), diagnostics));
    let Some((key, value_text)) = text.split_once('=') else {
        return fail(vec![Diagnostic::new(Code::SyntaxError, Span::new(0, text.len()), "an override reads KEY=VALUE")
            .with_label("no `=`")
            .with_hint("for example `--set learner.beta=0.3` or `--set behavior.pusher.history=3`")]);
    };
    let value_offset = key.len() + 1;
    let value = match parse_value(value_text.trim()) {
        Ok(value) => shift_value(value, value_offset + (value_text.len() - value_text.trim_start().len())),
        Err(mut diagnostic) => {
            diagnostic.span = Span::new(diagnostic.span.start + value_offset, diagnostic.span.end + value_offset);
            return fail(vec![diagnostic]);
        }
    };
    let segments: Vec<&str> = key.split('.').collect();
    let segment_span = |index: usize| {
        let start: usize = segments[..index].iter().map(|segment| segment.len() + 1).sum();
        Span::new(start, start + segments[index].len())
    };
    let name = |index: usize| Name { text: segments[index].to_string(), span: segment_span(index) };
    let behaviors: Vec<String> = plan.behaviors.iter().map(|behavior| behavior.name.clone()).collect();
    let diagnostics = match segments.as_slice() {
        ["learner", _] => {
            let mut diagnostics = Vec::new();
            let mut any = false;
            for behavior in &mut plan.behaviors {
                if let Control::Learned(settings) = &mut behavior.control {
                    any = true;
                    diagnostics = apply_learner_setting(settings, &name(1), &value, profile);
                    if !diagnostics.is_empty() {
                        break;
                    }
                }
            }
            if !any {
                diagnostics.push(
                    Diagnostic::new(Code::IgnoredSetting, segment_span(0), "no behavior of this architecture learns")
                        .with_label("nothing to set"),
                );
            }
            diagnostics
        }
        ["behavior", behavior, rest @ ..] if !rest.is_empty() => {
            let Some(index) = behaviors.iter().position(|known| known == behavior) else {
                return fail(vec![Diagnostic::new(
                    Code::UndeclaredBehavior,
                    segment_span(1),
                    format!("no behavior `{behavior}`"),
                )
                .with_label("unknown behavior")
                .with_optional_hint(did_you_mean(behavior, behaviors.iter().map(String::as_str)))
                .with_hint(format!("behaviors: {}", behaviors.join(", ")))]);
            };
            let target = &mut plan.behaviors[index];
            match rest {
                ["history"] => match behavior_number(&value, "history", 0) {
                    Ok(number) => {
                        target.history = number;
                        Vec::new()
                    }
                    Err(diagnostics) => diagnostics,
                },
                ["stall_limit"] => match behavior_number(&value, "stall_limit", 1) {
                    Ok(number) => {
                        target.stall_limit = Some(number);
                        Vec::new()
                    }
                    Err(diagnostics) => diagnostics,
                },
                ["learner", _] => match &mut target.control {
                    Control::Learned(settings) => apply_learner_setting(settings, &name(3), &value, profile),
                    _ => vec![Diagnostic::new(
                        Code::IgnoredSetting,
                        segment_span(1),
                        format!("behavior `{behavior}` has a fixed policy"),
                    )
                    .with_label("does not learn")],
                },
                _ => vec![unknown_key(segment_span(2), rest[0])],
            }
        }
        _ => vec![unknown_key(Span::new(0, key.len()), key)],
    };
    if diagnostics.is_empty() {
        Ok(())
    } else {
        fail(diagnostics)
    }
}

/// After every override: a behavior may not combine clustering with a generalisation.
pub fn check_overridden_plan(plan: &Plan) -> Result<(), String> {
    for behavior in &plan.behaviors {
        if let Control::Learned(settings) = &behavior.control {
            if matches!(settings.method, Method::Clustering { .. }) && settings.generalize != Generalize::None {
                return Err(format!(
                    "behavior `{}` would combine `method = clustering(..)` with `generalize` ({}); \
                     add `--set learner.generalize=none`",
                    behavior.name,
                    Code::GeneralizeWithClustering.as_str()
                ));
            }
        }
    }
    Ok(())
}

fn unknown_key(span: Span, key: &str) -> Diagnostic {
    let known = ["learner", "behavior"];
    Diagnostic::new(Code::UnknownSetting, span, format!("unknown override key `{key}`"))
        .with_label("not a key")
        .with_optional_hint(did_you_mean(key, known.iter().copied()))
        .with_hint("keys: learner.FIELD, behavior.NAME.learner.FIELD, behavior.NAME.history, behavior.NAME.stall_limit")
}

fn shift_value(value: crate::ast::Value, offset: usize) -> crate::ast::Value {
    use crate::ast::{Argument, Value};
    let shift = |span: Span| Span::new(span.start + offset, span.end + offset);
    match value {
        Value::Number { value, text, span } => Value::Number { value, text, span: shift(span) },
        Value::Word(name) => Value::Word(Name { text: name.text, span: shift(name.span) }),
        Value::Call { function, arguments, span } => Value::Call {
            function: Name { text: function.text, span: shift(function.span) },
            arguments: arguments
                .into_iter()
                .map(|argument| Argument {
                    name: argument.name.map(|name| Name { text: name.text, span: shift(name.span) }),
                    value: shift_value(argument.value, offset),
                })
                .collect(),
            span: shift(span),
        },
    }
}
