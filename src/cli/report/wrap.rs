//! Text that fits a terminal: word wrapping at [`WIDTH`] columns with a hanging indent.

/// The widest line a text report prints (by default; the full ledger of `--verbose` is a table
/// meant for a pager or a file).
pub(crate) const WIDTH: usize = 100;

/// `text` wrapped at [`WIDTH`] columns: the first line starts with `first`, the others with
/// `rest` (usually spaces as wide as `first`). A word longer than a line is not broken.
pub(crate) fn wrap(first: &str, rest: &str, text: &str) -> String {
    let mut out = String::new();
    let mut line = String::from(first);
    let mut fresh = true;
    for word in text.split_whitespace() {
        let width = line.chars().count();
        if !fresh && width + 1 + word.chars().count() > WIDTH {
            out.push_str(&line);
            out.push('\n');
            line = String::from(rest);
            fresh = true;
        }
        if !fresh {
            line.push(' ');
        }
        line.push_str(word);
        fresh = false;
    }
    out.push_str(&line);
    out
}

/// Prints `text` wrapped as [`wrap`] makes it.
pub(crate) fn say(first: &str, rest: &str, text: &str) {
    println!("{}", wrap(first, rest, text));
}

/// Prints `label` padded to `pad` columns, then `text` wrapped under it.
pub(crate) fn labelled(label: &str, pad: usize, text: &str) {
    let first = format!("{label:<pad$}");
    let rest = " ".repeat(first.chars().count());
    say(&first, &rest, text);
}

/// `1-4`, `1, 3`, `1-2, 5-7` for sorted 1-based agent numbers.
pub(crate) fn agent_ranges(agents: &[usize]) -> String {
    let mut parts: Vec<String> = Vec::new();
    let mut k = 0;
    while k < agents.len() {
        let start = agents[k];
        let mut end = start;
        while k + 1 < agents.len() && agents[k + 1] == end + 1 {
            k += 1;
            end = agents[k];
        }
        parts.push(if end == start {
            start.to_string()
        } else if end == start + 1 {
            format!("{start}, {end}")
        } else {
            format!("{start}-{end}")
        });
        k += 1;
    }
    parts.join(", ")
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn wraps_within_the_width_with_a_hanging_indent() {
        let text = "word ".repeat(60);
        let out = wrap("label: ", "       ", &text);
        assert!(out.lines().count() > 1);
        for line in out.lines() {
            assert!(line.chars().count() <= WIDTH, "{line:?}");
        }
        assert!(out.lines().nth(1).unwrap().starts_with("       word"));
        assert_eq!(out.split_whitespace().count(), 61);
    }

    #[test]
    fn agent_ranges_collapse_runs() {
        assert_eq!(agent_ranges(&[1, 2, 3, 4]), "1-4");
        assert_eq!(agent_ranges(&[1, 2]), "1, 2");
        assert_eq!(agent_ranges(&[1, 3, 4, 5, 9]), "1, 3-5, 9");
        assert_eq!(agent_ranges(&[7]), "7");
    }
}
