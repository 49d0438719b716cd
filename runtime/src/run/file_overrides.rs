//! `--set world.KEY=VALUE` and `--set robot.KEY=VALUE`: edits of the world file and of the
//! robot profile, made on their TOML documents before they are checked, so that an override
//! is checked exactly as the same line written in the file would be. KEY is a dotted path
//! (`contact.model`, `stuck.rule`); VALUE is a TOML value, or a bare word taken as a string.

/// Which document an override edits.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub(crate) enum Target {
    World,
    Robot,
    /// The plan: every key the language's `--set` knows.
    Plan,
}

/// The document an override edits, and the rest of its key.
pub(crate) fn target_of(text: &str) -> (Target, &str) {
    if let Some(rest) = text.strip_prefix("world.") {
        (Target::World, rest)
    } else if let Some(rest) = text.strip_prefix("robot.") {
        (Target::Robot, rest)
    } else {
        (Target::Plan, text)
    }
}

/// Sets `path=value` (the override without its `world.` or `robot.` prefix) in `document`.
pub(crate) fn apply(document: &mut toml::Table, edit: &str) -> Result<(), String> {
    let Some((path, value_text)) = edit.split_once('=') else {
        return Err("an override reads KEY=VALUE".into());
    };
    let path: Vec<&str> = path.trim().split('.').collect();
    if path.iter().any(|segment| segment.is_empty()) {
        return Err(format!("`{}` is not a dotted key", path.join(".")));
    }
    let value_text = value_text.trim();
    let value = match toml::from_str::<toml::Table>(&format!("value = {value_text}")) {
        Ok(mut table) => table.remove("value").unwrap_or(toml::Value::String(value_text.into())),
        // A bare word (`slip`, `until_forward`) is a string, as it would be quoted in the file.
        Err(_)
            if !value_text.is_empty()
                && value_text.chars().all(|c| c.is_ascii_alphanumeric() || c == '_' || c == '-') =>
        {
            toml::Value::String(value_text.into())
        }
        Err(_) => return Err(format!("`{value_text}` is not a TOML value")),
    };
    let (last, parents) = path.split_last().expect("a split has one segment");
    let mut table = document;
    for (depth, segment) in parents.iter().enumerate() {
        let entry = table.entry(segment.to_string()).or_insert_with(|| toml::Value::Table(toml::Table::new()));
        table = match entry {
            toml::Value::Table(inner) => inner,
            _ => {
                return Err(format!(
                    "`{}` is not a table, so it has no `{}`",
                    path[..=depth].join("."),
                    path[depth + 1]
                ))
            }
        };
    }
    table.insert(last.to_string(), value);
    Ok(())
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn edits_nested_keys_with_typed_values_and_bare_words() {
        let mut document: toml::Table = toml::from_str("name = \"w\"\n[arena]\nwidth = 10.0\n").unwrap();
        apply(&mut document, "arena.width=20.5").unwrap();
        apply(&mut document, "contact.model=carried").unwrap();
        apply(&mut document, "contact.friction = 0.3").unwrap();
        assert_eq!(document["arena"]["width"].as_float(), Some(20.5));
        assert_eq!(document["contact"]["model"].as_str(), Some("carried"));
        assert_eq!(document["contact"]["friction"].as_float(), Some(0.3));
        assert!(apply(&mut document, "name.first=1").unwrap_err().contains("not a table"));
        assert!(apply(&mut document, "arena..width=1").is_err());
        assert!(apply(&mut document, "arena.width=[1,").is_err());
        assert!(apply(&mut document, "arena.width").is_err());
    }
}
