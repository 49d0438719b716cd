//! `subsume new NAME --subsumption|--fsm`: a new architecture file from a template that
//! compiles, with a comment on every line a new author needs.

use crate::output::write_file;
use std::path::PathBuf;
use std::process::ExitCode;

#[derive(clap::Args)]
pub struct NewArguments {
    /// The architecture's name (letters, digits and `_`); the file is NAME.arch unless -o says.
    pub name: String,
    /// Wire the behaviors as a finite-state machine (the default is a subsumption network).
    #[arg(long, conflicts_with = "subsumption")]
    pub fsm: bool,
    /// Wire the behaviors by subsumption: higher behaviors suppress lower ones (the default).
    #[arg(long)]
    pub subsumption: bool,
    /// The file to write.
    #[arg(short, long)]
    pub output: Option<PathBuf>,
    /// Overwrite the file if it exists.
    #[arg(long)]
    pub force: bool,
}

const SUBSUMPTION: &str = r#"# NAME: a subsumption architecture. `subsume check FILE` lists every problem;
# docs/language.md is the reference. Run it: subsume run FILE --world original
architecture NAME {
    robot obelix

    # Names for conditions, used below; `any(sonar.front.near)` is true when any front unit
    # reads its near bin.
    let box_ahead = any(sonar.front.near) or any(sonar.front.far)

    # Learned behaviors share these learner settings unless they give their own.
    learner {
        method = q
        beta   = 0.5
        gamma  = 0.9
    }

    # The highest priority: gets the robot free when it is stuck.
    behavior unwedge {
        applicable stuck
        reward {
            +1 if not stuck
             0 otherwise
        }
    }

    # Pushes what it bumps into, and keeps control 5 moves after the bump ends.
    behavior push {
        applicable bump
        history 5
        reward {
            +1 if bump and action == forward
            -1 if not bump
             0 otherwise
        }
    }

    # The default: always applicable, it looks for boxes.
    behavior find {
        applicable always
        reward {
            +1 if box_ahead
             0 otherwise
        }
    }

    # Highest priority first.
    subsumption {
        unwedge > push > find
    }
}
"#;

const FSM: &str = r#"# NAME: a finite-state machine. `subsume check FILE` lists every problem;
# docs/language.md is the reference. Run it: subsume run FILE --world original
architecture NAME {
    robot obelix

    let box_ahead = any(sonar.front.near) or any(sonar.front.far)

    # In an FSM a behavior's `history` is how many moves it stays before `expired` fires.
    behavior find {
        history 20
        reward {
            +1 if box_ahead
             0 otherwise
        }
    }

    behavior push {
        history 10
        reward {
            +1 if bump and action == forward
             0 otherwise
        }
    }

    behavior unwedge {
        history 3
        reward {
            +1 if not stuck
             0 otherwise
        }
    }

    # Rules are tried in order, `from any` first; the first that holds moves the machine.
    fsm {
        start find
        from any     { stuck -> unwedge }
        from find    { bump -> push, expired -> find }
        from push    { expired -> find }
        from unwedge { expired -> find }
    }
}
"#;

/// The template's text for an architecture called `name`.
pub fn template(name: &str, fsm: bool) -> String {
    (if fsm { FSM } else { SUBSUMPTION }).replace("NAME", name)
}

pub fn run(arguments: &NewArguments) -> Result<ExitCode, String> {
    let name = &arguments.name;
    let valid = name.chars().next().is_some_and(|first| first.is_ascii_alphabetic())
        && name.chars().all(|c| c.is_ascii_alphanumeric() || c == '_');
    if !valid {
        return Err(format!(
            "`{name}` is not an architecture name: use letters, digits and `_`, starting with a letter"
        ));
    }
    let path = arguments.output.clone().unwrap_or_else(|| PathBuf::from(format!("{name}.arch")));
    write_file(&path, template(name, arguments.fsm).as_bytes(), arguments.force)?;
    crate::say!("wrote {}; check it with `subsume check {}`", path.display(), path.display());
    Ok(ExitCode::SUCCESS)
}

#[cfg(test)]
mod tests {
    use super::*;
    use subsume_dsl::robot::ProfileLibrary;
    use subsume_dsl::source::SourceFile;

    #[test]
    fn both_templates_compile_without_a_diagnostic() {
        for fsm in [false, true] {
            let text = template("mine", fsm);
            let compiled = subsume_dsl::compile(&SourceFile::new("mine.arch", text), &ProfileLibrary::default());
            assert!(compiled.diagnostics.is_empty(), "fsm = {fsm}: {:?}", compiled.diagnostics);
            assert_eq!(compiled.plan.unwrap().architecture, "mine");
        }
    }
}
