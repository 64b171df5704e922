//! "Did you mean ...?" for misspelled field names, planner names and keywords.

/// `" (did you mean 'x'?)"` for the candidate closest to `word` ([`nearest`]), else an empty
/// string.
pub fn did_you_mean(word: &str, candidates: &[&str]) -> String {
    nearest(word, candidates)
        .map(|c| format!(" (did you mean '{c}'?)"))
        .unwrap_or_default()
}

/// The candidate closest to `word`, if any is close enough: within an edit distance of a third
/// of the word's length (at least 1), or with a Jaro-Winkler similarity of 0.92 or more (a
/// shared prefix such as `joint_` alone does not make `joint_jerkk` close to `joint_torque`);
/// ties go to the smaller edit distance.
pub fn nearest<'a>(word: &str, candidates: &[&'a str]) -> Option<&'a str> {
    let lower = word.to_lowercase();
    let mut best: Option<(usize, f64, &str)> = None;
    for &c in candidates {
        let cl = c.to_lowercase();
        let d = strsim::levenshtein(&lower, &cl);
        let jw = strsim::jaro_winkler(&lower, &cl);
        let close = d <= (lower.chars().count() / 3).max(1) || jw >= 0.92;
        if close && best.is_none_or(|(bd, bj, _)| d < bd || (d == bd && jw > bj)) {
            best = Some((d, jw, c));
        }
    }
    best.map(|(_, _, c)| c)
}

/// Adds a suggestion to serde's "unknown field `x`, expected one of `a`, `b`" (and "unknown
/// variant") messages, wherever they are in `message` (after a location or a field path);
/// other messages are returned unchanged.
pub fn improve_serde_message(message: &str) -> String {
    for kind in ["unknown field `", "unknown variant `"] {
        let Some(at) = message.find(kind) else {
            continue;
        };
        let (before, rest) = message.split_at(at);
        // serde's list ends with the last backticked name; anything after it (serde_json's
        // " at line 3 column 5") is kept.
        let end = rest.rfind('`').map_or(rest.len(), |i| i + 1);
        let (serde_part, after) = rest.split_at(end);
        let names = backticked(serde_part);
        let Some((word, candidates)) = names.split_first() else {
            continue;
        };
        let candidates: Vec<&str> = candidates.iter().map(String::as_str).collect();
        let list = if candidates.is_empty() {
            "there are no fields here".to_string()
        } else {
            format!("valid here: {}", candidates.join(", "))
        };
        let what = if kind.starts_with("unknown field") {
            "unknown field"
        } else {
            "unknown value"
        };
        return format!(
            "{before}{what} '{word}'{}; {list}{after}",
            did_you_mean(word, &candidates)
        );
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
        let constraints = ["joint_velocity", "joint_acceleration", "joint_torque"];
        assert_eq!(nearest("joint_jerkk", &constraints), None);
        assert_eq!(
            nearest("joint_velocty", &constraints),
            Some("joint_velocity")
        );
        assert_eq!(improve_serde_message("other"), "other");
        // After a location and a field path, as the file readers of every crate write it.
        assert_eq!(
            improve_serde_message(
                "p.json:9:5: constraints.joint_velocty: unknown field `joint_velocty`, expected one of `joint_velocity`, `joint_torque`"
            ),
            "p.json:9:5: constraints.joint_velocty: unknown field 'joint_velocty' (did you mean 'joint_velocity'?); valid here: joint_velocity, joint_torque"
        );
        let once = improve_serde_message("a: unknown field `x`, expected `y`");
        assert_eq!(improve_serde_message(&once), once);
    }
}
