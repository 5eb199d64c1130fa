/*!
The `fmi2FMUstate` handles given to the host: each points to a [`StateHandle`] that starts
with a tag and names the instance that made it, and both are checked before the state is
used, overwritten or freed. A foreign pointer to readable memory, a handle of another
instance, or a handle already freed (its tag is cleared before its memory is released) is
refused with an fmi2Error and a logged message instead of being used.

Limits: the check reads the first 16 bytes behind the pointer, so a pointer to unmapped
memory still faults, and a freed handle whose memory has since been reused for a new handle
of the same instance cannot be told from that handle; nothing inside the library can check
those.
*/

use crate::fmi2::FmuState;
use crate::instance::{Instance, R, SavedState, error};

/// The first 8 bytes of a live handle ("CLBMSTAT" in little-endian order).
pub const STATE_TAG: u64 = u64::from_le_bytes(*b"CLBMSTAT");

/// What an `fmi2FMUstate` points to.
#[repr(C)]
pub struct StateHandle {
    tag: u64,
    /// Address of the instance that made the handle.
    owner: usize,
    state: SavedState,
}

/// A new handle of `owner` holding `state`, owned by the host until fmi2FreeFMUstate.
pub fn new_handle(owner: &Instance, state: SavedState) -> FmuState {
    let h = StateHandle { tag: STATE_TAG, owner: owner as *const Instance as usize, state };
    Box::into_raw(Box::new(h)) as FmuState
}

/// The handle behind `p` after checking its tag and owner.
///
/// # Safety
/// `p` is NULL, a handle from [`new_handle`] not yet freed, or a pointer to at least 16
/// readable bytes (anything else cannot be detected).
pub unsafe fn checked<'a>(p: FmuState, owner: &Instance, what: &str) -> R<&'a mut StateHandle> {
    if p.is_null() {
        return Err(error(format!("{what} is NULL")));
    }
    // SAFETY: the caller's contract: 16 readable bytes; read unaligned, as garbage may be.
    let (tag, who) = unsafe {
        let words = p as *const u64;
        (words.read_unaligned(), words.add(1).read_unaligned() as usize)
    };
    match tag {
        STATE_TAG if who == owner as *const Instance as usize => {
            // SAFETY: the tag marks a live StateHandle made by new_handle.
            Ok(unsafe { &mut *(p as *mut StateHandle) })
        }
        STATE_TAG => Err(error(format!(
            "{what} belongs to another instance of this FMU; serialize it (fmi2SerializeFMUstate) to move it"
        ))),
        _ => Err(error(format!(
            "{what} is not a live FMU state of this FMU (a foreign or freed pointer: its first 8 bytes are {tag:#018x})"
        ))),
    }
}

impl StateHandle {
    /// The saved state.
    pub fn state(&self) -> &SavedState {
        &self.state
    }

    /// Replaces the saved state (fmi2GetFMUstate or fmi2DeSerializeFMUstate into a handle).
    pub fn replace(&mut self, state: SavedState) {
        self.state = state;
    }
}

/// Frees the handle `p` (checked by [`checked`] first), clearing its tag first so that a
/// second free of the same pointer is refused.
///
/// # Safety
/// As [`checked`].
pub unsafe fn free(p: FmuState, owner: &Instance, what: &str) -> R<()> {
    // SAFETY: the caller's contract.
    let h = unsafe { checked(p, owner, what) }?;
    h.tag = 0;
    // SAFETY: a live handle made by new_handle with Box::into_raw; the host gives it up here.
    let h = unsafe { Box::from_raw(h as *mut StateHandle) };
    let StateHandle { state, .. } = *h;
    drop(state);
    Ok(())
}
