//! Finds the line of a stage, or of a key inside a stage, in the manifest text, so that errors found
//! after parsing (unknown references, bad parameters) still point at a line.

/// 1-based line of the stage entry whose `name:` is `stage` (or the matrix template it came from).
pub fn stage_line(text: &str, stage: &str) -> Option<usize> {
    text.lines().position(|l| name_of(l) == Some(stage)).map(|i| i + 1)
}

/// 1-based lines of every stage entry named `stage` (more than one for a duplicate).
pub fn stage_lines(text: &str, stage: &str) -> Vec<usize> {
    text.lines().enumerate().filter(|(_, l)| name_of(l) == Some(stage)).map(|(i, _)| i + 1).collect()
}

/// 1-based line of `key:` inside the block of stage `stage`, or failing that the stage's line.
pub fn key_line(text: &str, stage: &str, key: &str) -> Option<usize> {
    let start = stage_line(text, stage)?;
    let lines: Vec<&str> = text.lines().collect();
    for (i, l) in lines.iter().enumerate().skip(start) {
        if name_of(l).is_some() || (!l.starts_with(' ') && !l.trim().is_empty() && !l.starts_with('#')) {
            break;
        }
        let t = l.trim_start().trim_start_matches("- ");
        if t.starts_with(&format!("{key}:")) || t.contains(&format!("{{{key}:")) || t.contains(&format!(" {key}:")) {
            return Some(i + 1);
        }
    }
    Some(start)
}

/// 1-based line of `key:` under the top-level section `section` (e.g. a profile's overlay).
pub fn section_key_line(text: &str, section: &str, key: &str) -> Option<usize> {
    let mut inside = false;
    for (i, l) in text.lines().enumerate() {
        if !l.starts_with(' ') && !l.trim().is_empty() && !l.starts_with('#') {
            inside = l.starts_with(&format!("{section}:"));
        } else if inside && l.trim_start().starts_with(&format!("{key}:")) {
            return Some(i + 1);
        }
    }
    None
}

fn name_of(line: &str) -> Option<&str> {
    let t = line.trim_start().trim_start_matches("- ").trim_start();
    let v = t.strip_prefix("name:")?.trim();
    let v = v.split(" #").next().unwrap_or(v).trim();
    Some(v.trim_matches('"').trim_matches('\''))
}

#[cfg(test)]
mod tests {
    use super::*;

    const TEXT: &str = "stages:\n  - name: a/one\n    params:\n      steps: 3\n  - name: b/two\n    params: {steps: 4}\n";

    #[test]
    fn finds_stage_and_key_lines() {
        assert_eq!(stage_line(TEXT, "b/two"), Some(5));
        assert_eq!(key_line(TEXT, "a/one", "steps"), Some(4));
        assert_eq!(key_line(TEXT, "b/two", "steps"), Some(6));
        assert_eq!(key_line(TEXT, "a/one", "missing"), Some(2));
    }
}
