//! Checks run on the manifest's text before and after the YAML parser, so that hostile or broken
//! files end in a located error instead of a hang, an exhausted memory or a silently replaced
//! value: flow collections nested too deep, a second YAML document, and non-finite numbers.

/// Deepest nesting of `[` / `{` accepted (the real manifest uses 3); the parser's time grows
/// with the square of the depth (100 000 levels took over 20 s).
pub const MAX_FLOW_DEPTH: usize = 64;

/// A problem and the 1-based line it is on.
pub type Located = (Option<usize>, String);

/// Before parsing: flow nesting depth and a second document.
pub fn check_text(text: &str) -> Result<(), Located> {
    let mut depth = 0usize;
    let mut content = false;
    for (i, line) in text.lines().enumerate() {
        let trimmed = line.trim_end();
        if trimmed == "---" || trimmed.starts_with("--- ") {
            if content {
                return Err((Some(i + 1), "a second YAML document starts here; the manifest is one document".into()));
            }
            continue;
        }
        let code = strip_comment(line);
        if !code.trim().is_empty() {
            content = true;
        }
        let mut quote: Option<char> = None;
        for c in code.chars() {
            match (quote, c) {
                (Some(q), c) if c == q => quote = None,
                (Some(_), _) => {}
                (None, '"' | '\'') => quote = Some(c),
                (None, '[' | '{') => {
                    depth += 1;
                    if depth > MAX_FLOW_DEPTH {
                        return Err((Some(i + 1), format!("collections nested more than {MAX_FLOW_DEPTH} deep")));
                    }
                }
                (None, ']' | '}') => depth = depth.saturating_sub(1),
                _ => {}
            }
        }
    }
    Ok(())
}

/// The part of a line before a `#` comment (outside quotes).
fn strip_comment(line: &str) -> &str {
    let mut quote: Option<char> = None;
    for (i, c) in line.char_indices() {
        match (quote, c) {
            (Some(q), c) if c == q => quote = None,
            (Some(_), _) => {}
            (None, '"' | '\'') => quote = Some(c),
            (None, '#') if i == 0 || line[..i].ends_with([' ', '\t']) => return &line[..i],
            _ => {}
        }
    }
    line
}

/// After parsing: no number anywhere may be NaN or infinite (they would become `null`, which a
/// parameter reads as "use the default": `count: .nan` gave 200 cylinders).
pub fn check_values(text: &str, doc: &serde_yaml::Value) -> Result<(), Located> {
    match first_non_finite(doc, "") {
        None => Ok(()),
        Some(path) => {
            let line = text.lines().position(|l| {
                let l = strip_comment(l).to_ascii_lowercase();
                l.contains(".nan") || l.contains(".inf")
            });
            Err((line.map(|l| l + 1), format!("`{path}` is not a finite number (`.nan` and `.inf` are not accepted)")))
        }
    }
}

pub fn first_non_finite(v: &serde_yaml::Value, path: &str) -> Option<String> {
    use serde_yaml::Value as V;
    let join = |k: &str| if path.is_empty() { k.to_string() } else { format!("{path}.{k}") };
    match v {
        V::Number(n) => n.as_f64().filter(|x| !x.is_finite()).map(|_| path.to_string()),
        V::Sequence(s) => s.iter().enumerate().find_map(|(i, x)| first_non_finite(x, &join(&i.to_string()))),
        V::Mapping(m) => m.iter().find_map(|(k, x)| {
            let key = k.as_str().map(str::to_string).unwrap_or_else(|| format!("{k:?}"));
            first_non_finite(x, &join(&key))
        }),
        V::Tagged(t) => first_non_finite(&t.value, path),
        _ => None,
    }
}

/// The line to name for a parser error that carries no position (the parser's limit on alias
/// expansion, for one): for a limit on aliases, the first line that uses one (`*name`); else the
/// last line of the shortest run of first lines that gives the same error (`parse` says which
/// error a text gives), found by bisection; else the last line.
pub fn unlocated_line(text: &str, message: &str, parse: impl Fn(&str) -> Option<String>) -> usize {
    let lines: Vec<&str> = text.lines().collect();
    if message.contains("repetition limit") || message.contains("recursion limit") {
        if let Some(i) = lines.iter().position(|l| uses_alias(l)) {
            return i + 1;
        }
    }
    let same = |k: usize| parse(&lines[..k].join("\n")).is_some_and(|m| m.split(" at line ").next() == Some(message));
    let (mut lo, mut hi) = (1, lines.len().max(1));
    if !same(hi) {
        return hi;
    }
    while lo < hi {
        let mid = (lo + hi) / 2;
        if same(mid) {
            hi = mid;
        } else {
            lo = mid + 1;
        }
    }
    hi
}

/// Whether the line uses a YAML alias (`*name`) outside quotes and comments.
fn uses_alias(line: &str) -> bool {
    let code = strip_comment(line);
    let mut quote: Option<char> = None;
    let mut prev = ' ';
    for (i, c) in code.char_indices() {
        match (quote, c) {
            (Some(q), c) if c == q => quote = None,
            (Some(_), _) => {}
            (None, '"' | '\'') => quote = Some(c),
            (None, '*')
                if matches!(prev, ' ' | '\t' | '[' | '{' | ',' | ':' | '-')
                    && code[i + 1..].chars().next().is_some_and(|n| !n.is_whitespace() && !matches!(n, ',' | ']' | '}')) =>
            {
                return true;
            }
            _ => {}
        }
        prev = c;
    }
    false
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn errors_without_a_position_get_a_line() {
        let parse = |t: &str| serde_yaml::from_str::<serde_yaml::Value>(t).err().map(|e| e.to_string());
        // Aliases that expand past the parser's limit: the first line that uses one.
        let mut bomb = String::from("stages: []\na: &a [x, x, x, x, x, x, x, x, x, x]\n");
        for k in 0..8 {
            bomb.push_str(&format!(
                "{}: &{} [*{}, *{}, *{}, *{}, *{}, *{}, *{}, *{}]\n",
                (b'b' + k) as char,
                (b'b' + k) as char,
                (b'a' + k) as char,
                (b'a' + k) as char,
                (b'a' + k) as char,
                (b'a' + k) as char,
                (b'a' + k) as char,
                (b'a' + k) as char,
                (b'a' + k) as char,
                (b'a' + k) as char
            ));
        }
        let e = serde_yaml::from_str::<serde_yaml::Value>(&bomb).unwrap_err();
        assert!(e.location().is_none() && e.to_string().contains("repetition limit"), "{e}");
        assert_eq!(unlocated_line(&bomb, &e.to_string(), parse), 3);
        assert!(uses_alias("  x: [*a]") && uses_alias("- *b") && !uses_alias("x: '*a'") && !uses_alias("x: 2 * 3") && !uses_alias("# *a"));
        // Otherwise the shortest run of first lines giving the same error.
        let fake = |t: &str| t.contains("bad").then(|| "oops".to_string());
        assert_eq!(unlocated_line("a\nb\nbad\nc\n", "oops", fake), 3);
        assert_eq!(unlocated_line("a\nb\n", "other", fake), 2);
    }

    #[test]
    fn deep_nesting_and_second_documents_are_located() {
        let deep = format!("seed: 1\nstages: {}{}\n", "[".repeat(100_000), "]".repeat(100_000));
        let start = std::time::Instant::now();
        assert_eq!(check_text(&deep).unwrap_err().0, Some(2));
        assert!(start.elapsed().as_secs_f64() < 1.0);
        assert!(check_text("a: [[1, 2], {b: [3]}]  # [[[[ in a comment\nc: '[[['\n").is_ok());
        assert_eq!(check_text("--- \nseed: 1\n---\nseed: 2\n").unwrap_err().0, Some(3));
    }

    #[test]
    fn non_finite_numbers_are_named_with_their_line() {
        let text = "seed: 1\ndefaults:\n  shapes: {count: .nan}\n";
        let doc: serde_yaml::Value = serde_yaml::from_str(text).unwrap();
        let (line, msg) = check_values(text, &doc).unwrap_err();
        assert_eq!(line, Some(3));
        assert!(msg.contains("`defaults.shapes.count`"), "{msg}");
        let ok = "a: {b: [1.5, -2, 1e300]}\n";
        assert!(check_values(ok, &serde_yaml::from_str(ok).unwrap()).is_ok());
        let inf = "x: [1, -.inf]\n";
        assert!(check_values(inf, &serde_yaml::from_str(inf).unwrap()).unwrap_err().1.contains("`x.1`"));
    }
}
