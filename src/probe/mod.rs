//! `probe`: a small stage kind for exercising the runner on tiny manifests — it combines its inputs'
//! values with its own, can take its time, use threads, or fail on purpose.

use serde::{Deserialize, Serialize};
use stage_api::params::{check_range, Params};
use stage_api::{InputSlot, ParamError, StageContext, StageError, TypedStage};

pub struct ProbeStage;

#[derive(Debug, Clone, Serialize, Deserialize)]
#[serde(default, deny_unknown_fields)]
pub struct ProbeParams {
    /// Value written to `value.txt` together with the inputs' values. Default 0.
    pub value: i64,
    /// Milliseconds to spend before finishing, in 20 ms ticks of the progress bar. Default 0.
    pub sleep_ms: u64,
    /// Fail instead of producing outputs. Default false.
    pub fail: bool,
    /// Panic instead of producing outputs (a bug inside a stage). Default false.
    pub panic: bool,
    /// Threads the stage declares it uses. Default 1.
    pub threads: usize,
    /// Also write `probe.json`, a one-cell report table (row `probe`, column `value`), for
    /// exercising `pipeline check`. Default false.
    pub table: bool,
    /// Also write `pad.bin` of this many bytes (a large output, for full-disk tests). Default 0.
    pub pad_bytes: u64,
}

impl Default for ProbeParams {
    fn default() -> Self {
        ProbeParams { value: 0, sleep_ms: 0, fail: false, panic: false, threads: 1, table: false, pad_bytes: 0 }
    }
}

impl Params for ProbeParams {
    fn validate(&self) -> Result<(), ParamError> {
        check_range("threads", self.threads, 1, 64)?;
        check_range("sleep_ms", self.sleep_ms, 0, 600_000)?;
        check_range("pad_bytes", self.pad_bytes, 0, 1 << 30)
    }
}

const SLOTS: &[InputSlot] = &[InputSlot { name: "up", many: true, kinds: &["probe"], about: "upstream probes" }];

impl TypedStage for ProbeStage {
    const KIND: &'static str = "probe";
    const ABOUT: &'static str = "test stage: writes its value and its inputs' values, optionally slowly or failing";
    const INPUTS: &'static [InputSlot] = SLOTS;
    type Params = ProbeParams;
    fn threads_for(&self, params: &Self::Params, available: usize) -> usize {
        params.threads.min(available).max(1)
    }
    fn produce(&self, ctx: &StageContext, p: &ProbeParams) -> Result<(), StageError> {
        let ticks = p.sleep_ms / 20;
        ctx.progress.set_length(ticks.max(1));
        for _ in 0..ticks {
            std::thread::sleep(std::time::Duration::from_millis(20));
            ctx.progress.inc(1);
        }
        if p.fail {
            return Err(StageError::failed("failing on purpose (parameter `fail`)"));
        }
        if p.panic {
            panic!("panicking on purpose (parameter `panic`)");
        }
        let mut text = format!("{}", p.value);
        for dir in ctx.inputs_of("up") {
            let path = dir.join("value.txt");
            let up = std::fs::read_to_string(&path).map_err(|e| StageError::io(&path, e))?;
            text.push_str(&format!(" ({})", up.trim()));
        }
        ctx.log(format!("value {text}"));
        if p.table {
            let table = stage_api::ReportTable {
                name: "probe".into(),
                title: "probe value".into(),
                cells: vec![stage_api::ReportCell::single("probe", "value", Some(p.value as f64), None)],
            };
            let path = ctx.out("probe.json");
            std::fs::write(&path, serde_json::to_vec_pretty(&table).unwrap()).map_err(|e| StageError::io(&path, e))?;
        }
        if p.pad_bytes > 0 {
            let pad = ctx.out("pad.bin");
            std::fs::write(&pad, vec![7u8; p.pad_bytes as usize]).map_err(|e| StageError::io(&pad, e))?;
        }
        let out = ctx.out("value.txt");
        std::fs::write(&out, text + "\n").map_err(|e| StageError::io(&out, e))
    }
}
