//! An error with everything that caused it, on one line: what a failed stage's line and the
//! `error:` line print, so the cause a typed error carries as its source is never dropped.

/// `e`, then each of its sources in turn, joined by ": ".
pub fn chain(e: &dyn std::error::Error) -> String {
    let mut out = e.to_string();
    let mut source = e.source();
    while let Some(s) = source {
        let said = s.to_string();
        // Some errors repeat their source's words in their own; say each cause once.
        if !out.ends_with(&said) {
            out.push_str(": ");
            out.push_str(&said);
        }
        source = s.source();
    }
    out
}

#[cfg(test)]
mod tests {
    use super::*;

    #[derive(Debug, thiserror::Error)]
    #[error("cannot lock {path}")]
    struct Outer {
        path: String,
        #[source]
        source: std::io::Error,
    }

    #[test]
    fn every_cause_is_printed_once_in_order() {
        let e = Outer { path: "/s/.lock".into(), source: std::io::Error::other("disk quota exceeded") };
        assert_eq!(chain(&e), "cannot lock /s/.lock: disk quota exceeded");
        let plain = std::io::Error::other("no such file");
        assert_eq!(chain(&plain), "no such file");
    }
}
