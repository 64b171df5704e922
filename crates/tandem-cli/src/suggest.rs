//! "Did you mean ...?" for misspelled field names, planner names and keywords.

/// `" (did you mean 'x'?)"` for the candidate closest to `word` (Jaro-Winkler similarity of at
/// least 0.8, or a case-insensitive match), else an empty string.
pub fn did_you_mean(word: &str, candidates: &[&str]) -> String {
    nearest(word, candidates)
        .map(|c| format!(" (did you mean '{c}'?)"))
        .unwrap_or_default()
}

/// The candidate closest to `word`, if any is close enough: within an edit distance of a third
/// of the word's length (at least 1), or with a Jaro-Winkler similarity of 0.85 or more;
/// ties go to the smaller edit distance.
pub fn nearest<'a>(word: &str, candidates: &[&'a str]) -> Option<&'a str> {
    let lower = word.to_lowercase();
    let mut best: Option<(usize, f64, &str)> = None;
    for &c in candidates {
        let cl = c.to_lowercase();
        let d = strsim::levenshtein(&lower, &cl);
        let jw = strsim::jaro_winkler(&lower, &cl);
        let close = d <= (lower.chars().count() / 3).max(1) || jw >= 0.85;
        if close && best.is_none_or(|(bd, bj, _)| d < bd || (d == bd && jw > bj)) {
            best = Some((d, jw, c));
        }
    }
    best.map(|(_, _, c)| c)
}

/// Adds a suggestion to serde's "unknown field `x`, expected one of `a`, `b`" (and "unknown
/// variant") messages; other messages are returned unchanged.
pub fn improve_serde_message(message: &str) -> String {
    for kind in ["unknown field", "unknown variant"] {
        let Some(rest) = message.strip_prefix(kind) else {
            continue;
        };
        let names = backticked(rest);
        let Some((word, candidates)) = names.split_first() else {
            continue;
        };
        let candidates: Vec<&str> = candidates.iter().map(String::as_str).collect();
        let list = if candidates.is_empty() {
            "there are no fields here".to_string()
        } else {
            format!("valid here: {}", candidates.join(", "))
        };
        let what = if kind == "unknown field" {
            "unknown field"
        } else {
            "unknown value"
        };
        return format!("{what} '{word}'{}; {list}", did_you_mean(word, &candidates));
    }
    message.to_string()
}

/// The `backticked` words of a message, in order.
fn backticked(s: &str) -> Vec<String> {
    s.split('`')
        .enumerate()
        .filter(|(i, _)| i % 2 == 1)
        .map(|(_, w)| w.to_string())
        .collect()
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn suggests_the_nearest_field() {
        let m = improve_serde_message(
            "unknown field `velocty`, expected one of `velocity`, `acceleration`, `torque`",
        );
        assert_eq!(
            m,
            "unknown field 'velocty' (did you mean 'velocity'?); valid here: velocity, acceleration, torque"
        );
        assert_eq!(nearest("zzz", &["velocity", "torque"]), None);
        assert_eq!(nearest("rra", &["ra", "ni", "dp"]), Some("ra"));
        assert_eq!(
            nearest("planer", &["path", "planner", "output"]),
            Some("planner")
        );
        assert_eq!(nearest("RA", &["ra", "ni"]), Some("ra"));
        assert_eq!(improve_serde_message("other"), "other");
    }
}
