//! The words of the language an editor explains on hover and offers as completions, beside
//! those the robot profile and the learner fields define.

/// Words a condition may use that are not the robot's sonar or actions.
pub const PERCEPTS: &[(&str, &str)] = &[
    ("bump", "the BUMP bit of the latest percept: the robot touched something"),
    ("stuck", "the STUCK bit of the latest percept: the robot is wedged"),
    ("forward", "the latest action was the robot's forward action"),
    ("expired", "the behavior in control has used up its stall limit (FSM guards only)"),
    ("always", "true"),
    ("never", "false"),
    ("prev", "`prev.X`: X in the percept before the move (`prev.bump`, `any(prev.sonar.front.near)`)"),
];

/// Keywords, with what each item does.
pub const KEYWORDS: &[(&str, &str)] = &[
    ("architecture", "`architecture NAME { ... }`: the file's one architecture"),
    ("robot", "`robot NAME`: the robot profile the architecture runs (exactly one)"),
    ("let", "`let NAME = CONDITION`: a named condition, usable wherever a condition is"),
    ("learner", "`learner { FIELD = VALUE ... }`: learner settings; inside a behavior, overrides of single fields"),
    ("behavior", "`behavior NAME { ... }`: one behavior, learned unless it has a policy"),
    ("applicable", "`applicable CONDITION`: when a subsumption behavior may take control"),
    ("history", "`history N`: moves a behavior keeps control after its condition stops holding"),
    ("stall_limit", "`stall_limit N`: moves without reward before an FSM behavior's `expired` holds"),
    ("reward", "`reward { VALUE if CONDITION ... VALUE otherwise }`: the first case that holds is the reward"),
    ("policy", "`policy { ACTION if CONDITION ... }` or `policy random`: a hand-written behavior"),
    ("subsumption", "`subsumption { a > b > c }`: fixed priorities, highest first"),
    ("fsm", "`fsm { start S  from S { GUARD -> T, ... } }`: a state machine over behaviors"),
    ("start", "`start S`: the state the machine starts each trial in"),
    ("from", "`from S { GUARD -> T, ... }`: rules tried in state S (`from any` in every state), first that holds wins"),
    ("any", "`any(sonar.GROUP.BIN)`: some unit of the group reads that bin; `from any`: in every state"),
    ("all", "`all(sonar.GROUP.BIN)`: every unit of the group reads that bin"),
    ("action", "`action == NAME`, `action in { A, B }`: the latest action"),
    ("in", "`action in { A, B }`: the latest action is one of these"),
    ("otherwise", "the last reward or policy case: holds when no earlier one does"),
    ("not", "negation; binds tightest"),
    ("and", "conjunction; binds tighter than `or`"),
    ("or", "disjunction"),
    ("if", "`VALUE if CONDITION`: a reward or policy case"),
    ("random", "`policy random`: a uniformly random action each move"),
];

pub fn described(list: &[(&'static str, &'static str)], word: &str) -> Option<&'static str> {
    list.iter().find(|(name, _)| *name == word).map(|(_, meaning)| *meaning)
}

#[cfg(test)]
mod tests {
    use super::*;

    /// Every word the grammar spells out is explained on hover, and every keyword explained is
    /// one the grammar has: the list cannot drift from the language.
    #[test]
    fn the_keywords_are_the_grammar_s_words() {
        let words = subsume_dsl::parse::grammar_words();
        assert!(words.len() > 20, "{words:?}");
        for word in &words {
            assert!(
                described(KEYWORDS, word).is_some() || described(PERCEPTS, word).is_some(),
                "the grammar's `{word}` has no hover text in KEYWORDS or PERCEPTS"
            );
        }
        for (keyword, _) in KEYWORDS {
            assert!(words.contains(keyword), "KEYWORDS explains `{keyword}`, which the grammar does not spell");
        }
    }
}
