//! The project's own fuzzing: random and mutated inputs at every door an importer or a user
//! can push data through, on stable Rust (no coverage guidance: seeded random generation and
//! mutation of valid seeds, so a run is repeatable from its seed).
//!
//! - `calls`: random FMI call sequences through the exported C functions, each status checked
//!   against the FMI 2.0 co-simulation state table transcribed here from the standard
//!   (FMI 2.0.4, section 4.2.4), not from `src/fmi/state.rs`; every non-finite value after
//!   fmi2OK/fmi2Warning is a finding.
//! - `states`: `fmi2DeSerializeFMUstate` of arbitrary and corrupted bytes, ending at a page
//!   the process may not read, with sizes that sometimes claim more than there is.
//! - `twins`: two instances of a drawn configuration (contact, pad, seat, polygon, fatigue,
//!   `model`) stepped alike, one of them also refused, read and saved at random: every status
//!   and output agrees bit for bit; `model` files that are no model data fail by name.
//! - `osim`: the `.osim` importer on mutated gait2392 files (an error, never a panic).
//! - `model_json`: the model data reader on mutated `data/gait2392_r.json`, and a step of
//!   every model it accepts.
//! - `motion_files`: `myofmu run`'s readers on mutated OpenSim files (the trial's kinematics
//!   `.sto`, its ExternalLoads `.xml` and `.mot`): an error, or finite q, qd, qdd and loads.
//!
//! `scripts/test.sh` runs the short default. A longer run: `MYOFMU_FUZZ_SCALE=100 cargo test
//! --release --test fuzz -- --nocapture` (each target prints what it did and found; the seed
//! is `MYOFMU_FUZZ_SEED`, default 1).
use myofmu_test_support as support;
myofmu_test_support::install_alloc_counter!();

mod calls;
mod model_json;
mod motion_files;
mod osim;
mod states;
mod twins;

/// How many times the default budget each target runs.
pub fn scale() -> usize {
    std::env::var("MYOFMU_FUZZ_SCALE")
        .ok()
        .and_then(|s| s.parse().ok())
        .unwrap_or(1)
}

pub fn seed() -> u64 {
    std::env::var("MYOFMU_FUZZ_SEED")
        .ok()
        .and_then(|s| s.parse().ok())
        .unwrap_or(1)
}

/// The tests' one generator (SplitMix64, test-support's `testgen`).
pub use support::testgen::Rng;

/// Runs `f`, turning a panic into a finding with its message.
pub fn no_panic<T>(what: &str, f: impl FnOnce() -> T) -> Result<T, String> {
    std::panic::catch_unwind(std::panic::AssertUnwindSafe(f)).map_err(|e| {
        let msg = e
            .downcast_ref::<String>()
            .cloned()
            .or_else(|| e.downcast_ref::<&str>().map(|s| s.to_string()))
            .unwrap_or_default();
        format!("{what}: panic: {msg}")
    })
}

/// Fails the test with every finding listed (after printing the target's figures).
pub fn report(target: &str, figures: &str, findings: &[String]) {
    println!("fuzz {target}: {figures}; {} findings", findings.len());
    for f in findings.iter().take(20) {
        println!("  finding: {f}");
    }
    assert!(
        findings.is_empty(),
        "fuzz {target}: {} findings, first: {}",
        findings.len(),
        findings[0]
    );
}

/// What the model-reading targets count: a reader's refusals (each with a message) and the
/// models it accepted, each evaluated once.
#[derive(Default)]
pub struct Tally {
    refused: usize,
    accepted: usize,
    findings: Vec<String>,
}

impl Tally {
    /// One reader's answer to input `what` (a panic already turned into `Err`).
    pub fn judge(
        &mut self,
        what: &str,
        read: Result<Result<myofmu::model::Model, String>, String>,
    ) {
        match read {
            Err(e) => self.findings.push(format!("{what}: {e}")),
            Ok(Err(msg)) => {
                self.refused += 1;
                if msg.trim().is_empty() {
                    self.findings
                        .push(format!("{what}: an empty error message"));
                }
            }
            Ok(Ok(model)) => {
                self.accepted += 1;
                match no_panic("evaluate", || evaluate_model(model)) {
                    Ok(Ok(())) => {}
                    Ok(Err(e)) | Err(e) => self.findings.push(format!("{what}: {e}")),
                }
            }
        }
    }

    pub fn report(&self, target: &str, inputs: &str, read: &str, t0: std::time::Instant) {
        report(
            target,
            &format!(
                "{} {inputs}: {} refused with a message, {} {read} and evaluated, in {:.1} s",
                self.refused + self.accepted,
                self.refused,
                self.accepted,
                t0.elapsed().as_secs_f64()
            ),
            &self.findings,
        );
    }
}

/// One evaluation of an accepted model at rest and at its default pose, compliant tendon and
/// capacity on: an error or finite outputs, never a panic (checked by the caller) or NaN.
pub fn evaluate_model(model: myofmu::model::Model) -> Result<(), String> {
    use myofmu::leg::Leg;
    let Ok(mut leg) = Leg::new(model) else {
        return Ok(()); // refused by the pipeline with a message: fine
    };
    let mut inputs = leg.inputs();
    for (q, c) in inputs.q.iter_mut().zip(&leg.model().coordinates) {
        *q = c.default_value;
    }
    let mut params = leg.params();
    params.so.tendon = myofmu::analysis::TendonMode::Compliant;
    leg.configure(&params);
    let mut memory = leg.memory();
    let mut out = leg.outputs();
    if leg
        .evaluate(0.0, &inputs, &params, &mut memory, &mut out)
        .is_ok()
    {
        non_finite(&serde_json::to_value(&out).unwrap(), "outputs")?;
    }
    Ok(())
}

/// serde_json writes a non-finite f64 as null: find one.
fn non_finite(v: &serde_json::Value, at: &str) -> Result<(), String> {
    match v {
        serde_json::Value::Null => Err(format!("{at} is not finite after an OK evaluation")),
        serde_json::Value::Array(a) => a
            .iter()
            .enumerate()
            .try_for_each(|(i, x)| non_finite(x, &format!("{at}[{i}]"))),
        serde_json::Value::Object(o) => o
            .iter()
            .try_for_each(|(k, x)| non_finite(x, &format!("{at}.{k}"))),
        _ => Ok(()),
    }
}
