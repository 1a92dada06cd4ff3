//! Manifest errors: where (file, line, column) and what was expected, in words or as a typed cause.

use std::fmt;
use std::path::PathBuf;

use super::executor::ExecutorError;
use super::expand::{MatrixError, ParamsError};
use super::expectations::ExpectationError;
use super::overrides::OverrideError;
use super::replicate::ReplicateError;

/// Printed whole by `error_chain::chain`: its own text says where, its `cause` (the source) what.
#[derive(Debug)]
pub struct ManifestError {
    pub file: PathBuf,
    pub line: Option<usize>,
    pub column: Option<usize>,
    /// What is wrong; with a `cause`, the context it went wrong in (empty when the cause says it all).
    pub message: String,
    /// Boxed: the causes are large, and a manifest error travels in every `Result` of the parse.
    pub cause: Option<Box<Cause>>,
}

/// The typed error behind a manifest error: the part that refused the manifest or a `--set`, or
/// why the manifest could not be read.
#[derive(Debug, thiserror::Error)]
pub enum Cause {
    #[error(transparent)]
    Override(#[from] OverrideError),
    #[error(transparent)]
    Executor(#[from] ExecutorError),
    #[error(transparent)]
    Expectation(#[from] ExpectationError),
    #[error(transparent)]
    Matrix(#[from] MatrixError),
    #[error(transparent)]
    Params(#[from] ParamsError),
    #[error(transparent)]
    Replicate(#[from] ReplicateError),
    #[error("cannot read the manifest")]
    Unreadable(#[source] std::io::Error),
    /// A stage's kind refused its parameters.
    #[error("stage `{stage}`")]
    Param {
        stage: String,
        #[source]
        source: stage_api::ParamError,
    },
}

impl ManifestError {
    pub fn new(file: &std::path::Path, line: Option<usize>, message: impl Into<String>) -> Self {
        ManifestError { file: file.into(), line, column: None, message: message.into(), cause: None }
    }

    /// An error `cause` found in `context` (e.g. "profile `ci`"; empty for none).
    pub fn caused(file: &std::path::Path, line: Option<usize>, context: impl Into<String>, cause: impl Into<Cause>) -> Self {
        ManifestError { cause: Some(Box::new(cause.into())), ..ManifestError::new(file, line, context) }
    }

    /// The same error, said to lie within `context` (e.g. "profile `ci`"), unless it says so already.
    pub fn within(mut self, context: &str) -> Self {
        if self.message.is_empty() {
            self.message = context.to_string();
        } else if self.message != context && !self.message.starts_with(&format!("{context}: ")) {
            self.message = format!("{context}: {}", self.message);
        }
        self
    }
}

impl fmt::Display for ManifestError {
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        write!(f, "{}", self.file.display())?;
        if let Some(l) = self.line {
            write!(f, ":{l}")?;
            if let Some(c) = self.column {
                write!(f, ":{c}")?;
            }
        }
        if !self.message.is_empty() {
            write!(f, ": {}", self.message)?;
        }
        Ok(())
    }
}

impl std::error::Error for ManifestError {
    fn source(&self) -> Option<&(dyn std::error::Error + 'static)> {
        self.cause.as_deref().map(|c| c as _)
    }
}

#[cfg(test)]
mod tests {
    use std::path::Path;

    use super::*;
    use crate::error_chain::chain;

    #[test]
    fn a_cause_follows_the_place_and_each_context_once() {
        let cause = ExpectationError::AlphaWithoutOrder;
        let e = ManifestError::caused(Path::new("m.yaml"), Some(7), "expectation under `ci`", cause);
        assert_eq!(chain(&e), "m.yaml:7: expectation under `ci`: `alpha` is the level of an `order`");
        // Without context the cause comes straight after the file; more context goes in front.
        let e = ManifestError::caused(Path::new("m.yaml"), None, "", OverrideError::NoValue { text: "a.b=".into() });
        assert_eq!(chain(&e), "m.yaml: `--set a.b=`: no value after `=` (write `null` to unset a parameter)");
        let e = e.within("profile `ci`");
        assert_eq!(chain(&e), "m.yaml: profile `ci`: `--set a.b=`: no value after `=` (write `null` to unset a parameter)");
        assert_eq!(
            chain(&e.within("profile `ci`")),
            "m.yaml: profile `ci`: `--set a.b=`: no value after `=` (write `null` to unset a parameter)"
        );
        let plain = ManifestError::new(Path::new("m.yaml"), Some(2), "duplicate stage name `a/b`").within("profile `ci`");
        assert_eq!(chain(&plain), "m.yaml:2: profile `ci`: duplicate stage name `a/b`");
        assert_eq!(chain(&plain.within("profile `ci`")), "m.yaml:2: profile `ci`: duplicate stage name `a/b`");
    }
}
