//! Nearest-name suggestions for error messages (Levenshtein edit distance).

/// Levenshtein distance between `a` and `b`, counted in chars, case-sensitive.
pub fn edit_distance(a: &str, b: &str) -> usize {
    let b: Vec<char> = b.chars().collect();
    let mut prev: Vec<usize> = (0..=b.len()).collect();
    let mut cur = vec![0; b.len() + 1];
    for (i, ca) in a.chars().enumerate() {
        cur[0] = i + 1;
        for (j, &cb) in b.iter().enumerate() {
            let subst = prev[j] + usize::from(ca != cb);
            cur[j + 1] = subst.min(prev[j + 1] + 1).min(cur[j] + 1);
        }
        std::mem::swap(&mut prev, &mut cur);
    }
    prev[b.len()]
}

/// The up to `max` candidates nearest to `name`, nearest first (ties keep candidate order).
/// Case differences count half as much as other edits, so `Target_X` finds `target_x`.
pub fn nearest<'a, I>(name: &str, candidates: I, max: usize) -> Vec<String>
where
    I: IntoIterator<Item = &'a str>,
{
    let lower = name.to_lowercase();
    let mut scored: Vec<(usize, usize, &str)> = candidates
        .into_iter()
        .enumerate()
        .map(|(i, c)| {
            let exact = edit_distance(name, c);
            let folded = edit_distance(&lower, &c.to_lowercase());
            // Score in half-edits: a case-only difference costs 1, any other edit 2.
            (folded * 2 + (exact - folded.min(exact)).min(1), i, c)
        })
        .collect();
    scored.sort_by_key(|&(score, i, _)| (score, i));
    scored
        .into_iter()
        .take(max)
        .map(|(_, _, c)| c.to_string())
        .collect()
}

/// `"; nearest: a, b, c"`, or an empty string when there is no candidate.
pub fn nearest_phrase<'a, I>(name: &str, candidates: I) -> String
where
    I: IntoIterator<Item = &'a str>,
{
    let near = nearest(name, candidates, 3);
    if near.is_empty() {
        String::new()
    } else {
        format!("; nearest: {}", near.join(", "))
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn distances() {
        assert_eq!(edit_distance("kitten", "sitting"), 3);
        assert_eq!(edit_distance("", "abc"), 3);
        assert_eq!(edit_distance("abc", "abc"), 0);
        assert_eq!(edit_distance("target_x", "target_y"), 1);
    }

    #[test]
    fn nearest_orders_by_distance() {
        let cands = ["hand_x", "target_x", "target_vx", "phase"];
        assert_eq!(nearest("traget_x", cands, 2), vec!["target_x", "target_vx"]);
        assert_eq!(nearest("Target_X", cands, 1), vec!["target_x"]);
    }
}
