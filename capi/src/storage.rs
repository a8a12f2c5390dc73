//! Rust values in the caller's storage, and the caller's pointers read: the crate's `unsafe`.

use omnismc::{AsmcRbf, EncoderObserver, Plant, Smc};

use crate::types::{
    OmnismcAsmcRbf, OmnismcAsmcRbfF32, OmnismcEncoderObserver, OmnismcPlant, OmnismcSmc,
    OmnismcSmcF32,
};

/// A block of storage tagged with the type it holds.
pub(crate) trait Slot {
    /// The value it holds (a `Copy` type: nothing to drop when it is overwritten).
    type Value: Copy;
    /// Marks an initialised block of this type.
    const TAG: u64;
    fn parts(&mut self) -> (&mut u64, &mut [u64]);
    fn parts_ref(&self) -> (u64, &[u64]);

    /// Places `value` in the storage and tags it.
    fn put(&mut self, value: Self::Value) {
        let (tag, words) = self.parts();
        // SAFETY: the storage is at least `size_of::<Value>()` bytes and 8-byte aligned,
        // which is enough for `Value` (the const assertions above); `Value` is `Copy`, so
        // overwriting whatever was there drops nothing.
        unsafe { words.as_mut_ptr().cast::<Self::Value>().write(value) };
        *tag = Self::TAG;
    }

    /// The value, if the storage was initialised for this type.
    fn get(&mut self) -> Option<&mut Self::Value> {
        let (tag, words) = self.parts();
        if *tag != Self::TAG {
            return None;
        }
        // SAFETY: the tag is only set by `put`, which wrote a valid `Value` here; size and
        // alignment as in `put`; the borrow of `self` makes the reference unique.
        Some(unsafe { &mut *words.as_mut_ptr().cast::<Self::Value>() })
    }

    /// The value, read-only, if initialised for this type.
    fn get_ref(&self) -> Option<&Self::Value> {
        let (tag, words) = self.parts_ref();
        if tag != Self::TAG {
            return None;
        }
        // SAFETY: as in `get`, shared.
        Some(unsafe { &*words.as_ptr().cast::<Self::Value>() })
    }
}

macro_rules! slot {
    ($storage:ty, $value:ty, $tag:expr) => {
        impl Slot for $storage {
            type Value = $value;
            const TAG: u64 = $tag;
            fn parts(&mut self) -> (&mut u64, &mut [u64]) {
                (&mut self.tag, &mut self.storage)
            }
            fn parts_ref(&self) -> (u64, &[u64]) {
                (self.tag, &self.storage)
            }
        }
    };
}

slot!(OmnismcAsmcRbf, AsmcRbf<f64>, 0x4f4d_4e49_4153_4d43); // "OMNIASMC"
slot!(OmnismcSmc, Smc<f64>, 0x4f4d_4e49_534d_4300); // "OMNISMC"
slot!(OmnismcPlant, Plant<f64>, 0x4f4d_4e49_504c_4e54); // "OMNIPLNT"
slot!(OmnismcAsmcRbfF32, AsmcRbf<f32>, 0x4f4d_4e49_4153_3332); // "OMNIAS32"
slot!(OmnismcSmcF32, Smc<f32>, 0x4f4d_4e49_534d_3332); // "OMNISM32"
slot!(
    OmnismcEncoderObserver,
    EncoderObserver<f64>,
    0x4f4d_4e49_454e_434f
); // "OMNIENCO"

/// The caller's `*const T` as a reference, or `None` for NULL.
///
/// # Safety
/// A non-NULL `p` must point to a valid `T` for the duration of the call.
pub(crate) unsafe fn read<'a, T>(p: *const T) -> Option<&'a T> {
    // SAFETY: the caller's contract.
    unsafe { p.as_ref() }
}

/// `N` numbers from the caller's pointer, or `None` for NULL.
///
/// # Safety
/// A non-NULL `p` must point to `N` readable numbers.
pub(crate) unsafe fn read_array<T: Copy, const N: usize>(p: *const T) -> Option<[T; N]> {
    if p.is_null() {
        return None;
    }
    // SAFETY: the caller's contract.
    let values = unsafe { core::slice::from_raw_parts(p, N) };
    values.try_into().ok()
}

/// Writes `values` to the caller's pointer; false for NULL.
///
/// # Safety
/// A non-NULL `p` must point to `N` writable numbers.
pub(crate) unsafe fn write_array<T: Copy, const N: usize>(p: *mut T, values: &[T; N]) -> bool {
    if p.is_null() {
        return false;
    }
    // SAFETY: the caller's contract; `values` is a Rust array, not the caller's memory.
    unsafe { core::ptr::copy_nonoverlapping(values.as_ptr(), p, N) };
    true
}

/// The caller's `*mut T` as a unique reference, or `None` for NULL.
///
/// # Safety
/// A non-NULL `p` must point to a valid `T`, not aliased, for the duration of the call.
pub(crate) unsafe fn write<'a, T>(p: *mut T) -> Option<&'a mut T> {
    // SAFETY: the caller's contract.
    unsafe { p.as_mut() }
}
