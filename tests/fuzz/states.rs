//! `fmi2DeSerializeFMUstate` of arbitrary and corrupted bytes: refused, or a state that steps.
use std::ffi::c_char;

use crate::support::fmi_support::*;
use crate::{no_panic, report, Rng};
use fmi_sys::fmi2::*;
use myofmu::fmu::exports::*;

/// A serialized state after a few steps of the trial-like motion, with fatigue on.
fn valid_state(f: &Fmu) -> Vec<c_char> {
    assert_eq!(f.set_integer(&[vr("fatigue_model")], &[2]), OK);
    f.init(0.0);
    for k in 0..5 {
        f.step_with_inputs(0.01 * k as f64, 0.01);
    }
    unsafe {
        let mut h: fmi2FMUstate = std::ptr::null_mut();
        assert_eq!(fmi2GetFMUstate(f.c, &mut h), OK);
        let mut n = 0;
        assert_eq!(fmi2SerializedFMUstateSize(f.c, h, &mut n), OK);
        let mut b = vec![0 as c_char; n];
        assert_eq!(fmi2SerializeFMUstate(f.c, h, b.as_mut_ptr(), n), OK);
        fmi2FreeFMUstate(f.c, &mut h);
        b
    }
}

fn mutate(rng: &mut Rng, good: &[c_char]) -> Vec<c_char> {
    let mut b = good.to_vec();
    match rng.below(6) {
        0 => {
            for _ in 0..1 + rng.below(8) {
                let i = rng.below(b.len());
                b[i] ^= 1 << rng.below(8);
            }
        }
        1 => {
            let i = rng.below(b.len());
            b[i] = rng.next_u64() as c_char;
        }
        2 => b.truncate(rng.below(b.len())),
        3 => b.extend((0..1 + rng.below(64)).map(|_| rng.next_u64() as c_char)),
        4 => {
            let n = rng.below(2 * good.len());
            b = (0..n).map(|_| rng.next_u64() as c_char).collect();
        }
        _ => {
            // A run of bytes copied from elsewhere in the state (a splice).
            let (i, j) = (rng.below(b.len()), rng.below(b.len()));
            let n = rng.below(64).min(b.len() - i.max(j));
            b.copy_within(j..j + n, i);
            if i == j || n == 0 {
                b[i] ^= i8::MIN;
            }
        }
    }
    b
}

/// A buffer whose end touches a page mapped without access.
struct Guarded {
    base: *mut u8,
    len: usize,
    guard: *mut u8,
}

impl Guarded {
    fn new(capacity: usize) -> Guarded {
        let page = 4096;
        let len = capacity.div_ceil(page) * page + page;
        unsafe {
            let base = libc::mmap(
                std::ptr::null_mut(),
                len,
                libc::PROT_READ | libc::PROT_WRITE,
                libc::MAP_PRIVATE | libc::MAP_ANONYMOUS,
                -1,
                0,
            );
            assert_ne!(base, libc::MAP_FAILED);
            let base = base as *mut u8;
            let guard = base.add(len - page);
            assert_eq!(libc::mprotect(guard as *mut _, page, libc::PROT_NONE), 0);
            Guarded { base, len, guard }
        }
    }

    /// `b` copied to end at the guard page; its first byte.
    fn place(&mut self, b: &[c_char]) -> *const c_char {
        assert!(b.len() <= self.len - 4096);
        unsafe {
            let at = self.guard.sub(b.len()) as *mut c_char;
            std::ptr::copy_nonoverlapping(b.as_ptr(), at, b.len());
            at
        }
    }
}

impl Drop for Guarded {
    fn drop(&mut self) {
        unsafe { libc::munmap(self.base as *mut _, self.len) };
    }
}

#[test]
fn corrupted_or_random_states_are_refused() {
    let f = Fmu::new("fuzz_states");
    let good = valid_state(&f);
    let mut rng = Rng::new(crate::seed() ^ 0x5757);
    let n = 2000 * crate::scale();
    let (mut refused, mut accepted_identical) = (0, 0);
    let mut findings = Vec::new();
    let outs = output_vrs();
    let t0 = std::time::Instant::now();
    let mut guarded = Guarded::new(2 * good.len() + 64);
    for i in 0..n {
        // The bytes end where a page the process may not read begins: a read past them is a
        // crash. In 30 % of the calls the state is the good one and the size claims more than
        // it holds (the importer's word is all the FMU has, so a size that lies about bytes
        // whose header lies too cannot be caught; a size past an intact state must be).
        let over = rng.chance(0.3);
        let b = if over {
            good.clone()
        } else {
            mutate(&mut rng, &good)
        };
        let at = guarded.place(&b);
        let size = b.len() + if over { 1 + rng.below(5000) } else { 0 };
        let r = no_panic("deserialize", || unsafe {
            let mut h: fmi2FMUstate = std::ptr::null_mut();
            let s = fmi2DeSerializeFMUstate(f.c, at, size, &mut h);
            if s != OK {
                return Ok(false);
            }
            if b != good || size != b.len() {
                return Err(format!(
                    "mutation {i}: corrupted bytes ({} of {}) accepted",
                    b.len(),
                    good.len()
                ));
            }
            // Unchanged after all (a mutation that undid itself): it must step like the original.
            assert_eq!(fmi2SetFMUstate(f.c, h), OK);
            fmi2FreeFMUstate(f.c, &mut h);
            let mut x = vec![0.0; outs.len()];
            let st = fmi2GetReal(f.c, outs.as_ptr(), outs.len(), x.as_mut_ptr());
            if st == OK && x.iter().any(|v| !v.is_finite()) {
                return Err(format!("mutation {i}: non-finite output"));
            }
            Ok(true)
        });
        match r {
            Ok(Ok(false)) => refused += 1,
            Ok(Ok(true)) => accepted_identical += 1,
            Ok(Err(e)) | Err(e) => findings.push(e),
        }
    }
    // Refusals leave the instance usable: it still steps.
    assert_eq!(f.do_step(0.05, 0.01), OK, "{:?}", f.messages().last());
    report(
        "states",
        &format!(
            "{n} mutated states of {} bytes: {refused} refused, {accepted_identical} unchanged and accepted, in {:.1} s",
            good.len(),
            t0.elapsed().as_secs_f64()
        ),
        &findings,
    );
}
