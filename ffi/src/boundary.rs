/*!
The panic boundary and the pointer and string checks that every export goes through.

Each exported body runs inside [`std::panic::catch_unwind`]: a panic becomes
[`CapsuleStatus::Panic`] with the panic's message stored on the instance, which is then
marked unusable (its state may be half-updated). Nothing unwinds into the host. The crate
must therefore not be built with `panic = "abort"`.
*/

use super::status::{CapsuleStatus, Fail};
use super::{CapsuleSim, Instance};
use lbm::host::panic_message;
use std::ffi::{CStr, c_char};
use std::panic::{AssertUnwindSafe, catch_unwind};

/// Runs `f`, turning a panic into a [`Fail`].
pub(crate) fn catch<T>(f: impl FnOnce() -> Result<T, Fail>) -> Result<T, Fail> {
    match catch_unwind(AssertUnwindSafe(f)) {
        Ok(r) => r,
        Err(payload) => Err(Fail {
            panicked: true,
            ..Fail::new(CapsuleStatus::Panic, format!("internal error (panic): {}", panic_message(&*payload)))
        }),
    }
}

/// Runs `f` on the instance `sim` (NULL gives `None`) with shared access; stores the message
/// of a failure on the instance, prefixed with `name`.
pub(crate) fn with_ref(name: &str, sim: Option<&CapsuleSim>, f: impl FnOnce(&Instance) -> Result<(), Fail>) -> i32 {
    // A panic outside `f` (there should be none) still must not unwind into the host.
    catch_unwind(AssertUnwindSafe(|| {
        let Some(h) = sim.map(CapsuleSim::instance) else {
            return CapsuleStatus::NullArgument as i32;
        };
        let r = match h.refuse_if_poisoned() {
            Err(e) => Err(e),
            Ok(()) => catch(|| f(h)),
        };
        h.finish(name, r)
    }))
    .unwrap_or(CapsuleStatus::Panic as i32)
}

/// Runs `f` on the instance `sim` with exclusive access to all of it but its cancel handle;
/// as [`with_ref`].
pub(crate) fn with_mut(name: &str, sim: Option<&CapsuleSim>, f: impl FnOnce(&mut Instance) -> Result<(), Fail>) -> i32 {
    catch_unwind(AssertUnwindSafe(|| {
        // SAFETY: the threading contract: one thread at a time calls the instance, so no other
        // reference to its `Instance` exists during this call (`capsule_cancel` reads only
        // the `cancel` field, outside the cell).
        let Some(h) = sim.map(|s| unsafe { &mut *s.state.get() }) else {
            return CapsuleStatus::NullArgument as i32;
        };
        let r = match h.refuse_if_poisoned() {
            Err(e) => Err(e),
            Ok(()) => catch(|| f(&mut *h)),
        };
        h.finish(name, r)
    }))
    .unwrap_or(CapsuleStatus::Panic as i32)
}

/// Writes `value` to out-parameter `out` named `arg` (NULL gives `None`: a NULL-argument
/// failure). Call it last, after every other check, so that failures write nothing.
pub(crate) fn put<T>(out: Option<&mut T>, arg: &str, value: T) -> Result<(), Fail> {
    *out.ok_or_else(|| Fail::null(arg))? = value;
    Ok(())
}

/// Fails unless out-pointer `p` named `arg` is non-NULL (checked before any work is done).
pub(crate) fn need<T>(p: *const T, arg: &str) -> Result<(), Fail> {
    if p.is_null() { Err(Fail::null(arg)) } else { Ok(()) }
}

/// The string behind `p` (`None` for NULL); not UTF-8 is an invalid argument.
///
/// # Safety
/// `p` is NULL or points to a NUL-terminated string that outlives `'a`.
pub(crate) unsafe fn opt_str<'a>(p: *const c_char, arg: &str) -> Result<Option<&'a str>, Fail> {
    if p.is_null() {
        return Ok(None);
    }
    // SAFETY: the caller's contract.
    let c = unsafe { CStr::from_ptr(p) };
    c.to_str()
        .map(Some)
        .map_err(|e| Fail::invalid(format!("`{arg}` is not valid UTF-8 (invalid byte at offset {})", e.valid_up_to())))
}

/// Copies `message` into the host's buffer `buf` of `len` bytes, truncated at a character
/// boundary and always NUL-terminated when `len > 0`. NULL or `len == 0` writes nothing.
pub(crate) fn copy_message(message: &str, buf: *mut c_char, len: usize) {
    if buf.is_null() || len == 0 {
        return;
    }
    let mut n = message.len().min(len - 1);
    while !message.is_char_boundary(n) {
        n -= 1;
    }
    // SAFETY: the header requires `buf` to hold `len` writable bytes; n + 1 <= len.
    unsafe {
        std::ptr::copy_nonoverlapping(message.as_ptr().cast::<c_char>(), buf, n);
        buf.add(n).write(0);
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn copy_truncates_at_char_boundary_and_terminates() {
        let mut buf = [0x55 as c_char; 8];
        copy_message("héllo wörld", buf.as_mut_ptr(), buf.len());
        let s = unsafe { CStr::from_ptr(buf.as_ptr()) }.to_str().unwrap();
        assert_eq!(s, "héllo "); // 7 bytes fit: "h" "é"(2) "llo " = 7
        let mut one = [0x55 as c_char; 1];
        copy_message("abc", one.as_mut_ptr(), 1);
        assert_eq!(one[0], 0);
        copy_message("abc", std::ptr::null_mut(), 10); // no crash
    }

    #[test]
    fn catch_turns_panic_into_status() {
        let r: Result<(), Fail> = catch(|| panic!("boom {}", 42));
        let f = r.unwrap_err();
        assert_eq!(f.status, CapsuleStatus::Panic);
        assert!(f.message.contains("boom 42"), "{}", f.message);
        let r: Result<(), Fail> = catch(|| std::panic::panic_any(7_u8));
        assert!(r.unwrap_err().message.contains("non-text"));
    }

    #[test]
    fn invalid_utf8_is_invalid_argument() {
        let bytes = b"{\"scene\":\"\xff\"}\0";
        let r = unsafe { opt_str(bytes.as_ptr().cast(), "scene_json") };
        let f = r.unwrap_err();
        assert_eq!(f.status, CapsuleStatus::InvalidArgument);
        assert!(
            f.message.contains("scene_json") && f.message.contains("UTF-8") && f.message.contains("10"),
            "{}",
            f.message
        );
    }
}
