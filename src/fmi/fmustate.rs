//! FMU-state snapshots (fmi2GetFMUstate & co) and their serialized form.
//!
//! A snapshot records the slave's state and the state-machine state it was taken in, so that
//! restoring one after an error resumes where it was taken (the standard's recovery path).
//! Serialized layout, little-endian: magic `FMI2SNAP`, u32 layout version, u32 machine state,
//! u32 GUID length, GUID bytes, u64 payload length, payload (the slave's own format), and a
//! CRC-32 of everything before it: every byte is covered, the machine state included (a
//! flipped bit there would otherwise restore an instance into another state).

use super::{MachineState, Slave};

const MAGIC: u64 = 0x6d79_6f66_6d75_5332; // "myofmuS2": marks a live snapshot in memory
const FILE_MAGIC: &[u8; 8] = b"FMI2SNAP";
const LAYOUT_VERSION: u32 = 2;

/// What [`Snapshot::envelope_len`] can tell from a prefix of a serialized snapshot.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub enum Envelope {
    /// A prefix of this many bytes is needed to tell the length.
    Need(usize),
    /// The serialized snapshot is this many bytes long.
    Len(usize),
}

pub struct Snapshot<S: Slave> {
    magic: u64,
    pub machine: MachineState,
    pub state: S::State,
}

impl<S: Slave> Snapshot<S> {
    pub fn new(machine: MachineState, state: S::State) -> Box<Snapshot<S>> {
        Box::new(Snapshot {
            magic: MAGIC,
            machine,
            state,
        })
    }

    /// # Safety
    /// `p` must be NULL or a pointer from [`Snapshot::into_raw`] not yet freed.
    pub unsafe fn from_raw_mut<'a>(p: *mut std::ffi::c_void) -> Option<&'a mut Snapshot<S>> {
        // SAFETY: per the contract; the magic catches most stray pointers.
        let s = unsafe { (p as *mut Snapshot<S>).as_mut() }?;
        (s.magic == MAGIC).then_some(s)
    }

    pub fn into_raw(b: Box<Snapshot<S>>) -> *mut std::ffi::c_void {
        Box::into_raw(b) as *mut std::ffi::c_void
    }

    /// # Safety
    /// As for [`Snapshot::from_raw_mut`], and the pointer is invalid afterwards.
    pub unsafe fn free(p: *mut std::ffi::c_void) -> bool {
        // SAFETY: forwarded contract.
        if unsafe { Self::from_raw_mut(p) }.is_none() {
            return false;
        }
        // SAFETY: checked live above; created by Box::into_raw.
        let mut b = unsafe { Box::from_raw(p as *mut Snapshot<S>) };
        b.magic = 0;
        true
    }

    pub fn serialize(&self, slave: &S) -> Vec<u8> {
        let mut payload = Vec::new();
        slave.serialize_state(&self.state, &mut payload);
        let guid = S::guid().as_bytes();
        let mut out = Vec::with_capacity(32 + guid.len() + payload.len());
        out.extend_from_slice(FILE_MAGIC);
        out.extend_from_slice(&LAYOUT_VERSION.to_le_bytes());
        out.extend_from_slice(&(self.machine as u32).to_le_bytes());
        out.extend_from_slice(&(guid.len() as u32).to_le_bytes());
        out.extend_from_slice(guid);
        out.extend_from_slice(&(payload.len() as u64).to_le_bytes());
        out.extend_from_slice(&payload);
        let crc = crc32fast::hash(&out);
        out.extend_from_slice(&crc.to_le_bytes());
        out
    }

    /// The length of the serialized snapshot that begins with `prefix`, read from its header
    /// alone: [`Envelope::Need`] a longer prefix (of that many bytes) to tell, or
    /// [`Envelope::Len`] the whole length. The importer's `size` is only its word: the bytes
    /// past the header are read after the header's own lengths agree with it, so a size that
    /// claims more than the state holds reads nothing beyond the state.
    pub fn envelope_len(prefix: &[u8]) -> Result<Envelope, String> {
        const FIXED: usize = 8 + 4 + 4 + 4; // magic, layout, machine, GUID length
        if prefix.len() < FIXED {
            return Ok(Envelope::Need(FIXED));
        }
        if &prefix[..8] != FILE_MAGIC {
            return Err("not a serialized FMU state of this FMU (bad magic)".into());
        }
        let version = u32::from_le_bytes(prefix[8..12].try_into().expect("4 bytes"));
        if version != LAYOUT_VERSION {
            return Err(format!(
                "serialized FMU state layout {version}, this FMU reads {LAYOUT_VERSION}"
            ));
        }
        let guid_len = u32::from_le_bytes(prefix[16..20].try_into().expect("4 bytes")) as usize;
        if guid_len != S::guid().len() {
            return Err(format!(
                "serialized FMU state is from another FMU (a GUID of {guid_len} bytes, this one {})",
                S::guid()
            ));
        }
        let head = FIXED + guid_len + 8;
        if prefix.len() < head {
            return Ok(Envelope::Need(head));
        }
        let payload = u64::from_le_bytes(prefix[head - 8..head].try_into().expect("8 bytes"));
        usize::try_from(payload)
            .ok()
            .and_then(|p| p.checked_add(head + 4))
            .map(Envelope::Len)
            .ok_or_else(|| format!("serialized FMU state declares a payload of {payload} bytes"))
    }

    /// Reads a serialized snapshot into `into`, which is left unchanged on error.
    pub fn deserialize(
        slave: &S,
        bytes: &[u8],
        into: &mut S::State,
    ) -> Result<MachineState, String> {
        // The checks that name an honest mistake (not a state, another FMU or version) come
        // first; then the checksum; then what the covered bytes say.
        let (covered, crc) = match bytes.split_last_chunk::<4>() {
            Some((c, crc)) if bytes.len() >= 12 => (c, u32::from_le_bytes(*crc)),
            _ => return Err("serialized FMU state is truncated".into()),
        };
        let mut r = covered;
        let mut take = |n: usize| -> Result<&[u8], String> {
            if r.len() < n {
                return Err("serialized FMU state is truncated".into());
            }
            let (a, b) = r.split_at(n);
            r = b;
            Ok(a)
        };
        if take(8)? != FILE_MAGIC {
            return Err("not a serialized FMU state of this FMU (bad magic)".into());
        }
        let u32_of = |b: &[u8]| u32::from_le_bytes(b.try_into().expect("4 bytes"));
        let version = u32_of(take(4)?);
        if version != LAYOUT_VERSION {
            return Err(format!(
                "serialized FMU state layout {version}, this FMU reads {LAYOUT_VERSION}"
            ));
        }
        let machine = u32_of(take(4)?);
        let n = u32_of(take(4)?) as usize;
        let guid = take(n)?;
        if guid != S::guid().as_bytes() {
            return Err(format!(
                "serialized FMU state is from another FMU (GUID {}, this one {})",
                String::from_utf8_lossy(guid),
                S::guid()
            ));
        }
        let n = u64::from_le_bytes(take(8)?.try_into().expect("8 bytes"));
        let payload = take(usize::try_from(n).unwrap_or(usize::MAX))?;
        if !r.is_empty() {
            return Err(format!(
                "serialized FMU state has {} trailing bytes",
                r.len()
            ));
        }
        if crc32fast::hash(covered) != crc {
            return Err("serialized FMU state is corrupted (checksum mismatch)".into());
        }
        let machine = MachineState::from_index(machine)
            .filter(|m| *m != MachineState::StartAndEnd)
            .ok_or("serialized FMU state: bad machine state")?;
        slave.deserialize_state(payload, into)?;
        Ok(machine)
    }
}
