//! A throwaway project folder with a manifest, and the `pipeline` binary run inside it.

use std::path::{Path, PathBuf};
use std::process::{Command, Output};

pub struct Project {
    dir: tempfile::TempDir,
}

impl Project {
    pub fn new(manifest: &str) -> Project {
        let dir = tempfile::tempdir().unwrap();
        std::fs::write(dir.path().join("experiments.yaml"), manifest).unwrap();
        Project { dir }
    }
    pub fn path(&self) -> &Path {
        self.dir.path()
    }
    pub fn write(&self, manifest: &str) {
        std::fs::write(self.path().join("experiments.yaml"), manifest).unwrap();
    }
    /// The binary with `args`, in the project's folder, the store variable of the caller's shell
    /// removed so that the project's own store is used.
    pub fn cmd(&self, args: &[&str]) -> Command {
        pipeline(self.path(), args)
    }
    pub fn run(&self, args: &[&str]) -> Output {
        self.cmd(args).output().unwrap()
    }
    pub fn artifact(&self, stage: &str) -> PathBuf {
        self.artifact_in(stage, "default")
    }
    pub fn artifact_in(&self, stage: &str, profile: &str) -> PathBuf {
        let out = self.run(&["path", stage, "--profile", profile]);
        assert!(out.status.success(), "path {stage}: {}", text(&out));
        PathBuf::from(String::from_utf8(out.stdout).unwrap().trim())
    }
}

/// The binary with `args`, in `dir`.
pub fn pipeline(dir: &Path, args: &[&str]) -> Command {
    let mut c = Command::new(env!("CARGO_BIN_EXE_pipeline"));
    c.args(args).current_dir(dir).env_remove("PIPELINE_ARTIFACTS");
    c
}

/// What a command printed, stdout then stderr.
pub fn text(o: &Output) -> String {
    format!("{}{}", String::from_utf8_lossy(&o.stdout), String::from_utf8_lossy(&o.stderr))
}

/// Its exit code (-1 if a signal ended it).
pub fn code(o: &Output) -> i32 {
    o.status.code().unwrap_or(-1)
}
