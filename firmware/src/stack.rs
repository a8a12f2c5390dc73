//! Stack painting: at start the unused stack (from the bottom, `_stack_end`, to just below the
//! current stack pointer) is filled with a pattern; the high-water mark is the lowest word
//! that no longer holds it. The stack grows down from `_stack_start` (the top of RAM).

/// The paint.
const PAINT: u32 = 0x5AA5_C33C;
/// Bytes left unpainted below the stack pointer when painting (the painter's own calls).
const MARGIN: usize = 64;

extern "C" {
    /// The top of the stack (cortex-m-rt's link.x).
    static _stack_start: u32;
    /// The bottom of the stack: the end of .bss and .uninit (cortex-m-rt's link.x).
    static _stack_end: u32;
}

fn bounds() -> (usize, usize) {
    // Addresses only: the statics are never read.
    let top = &raw const _stack_start as usize;
    let bottom = &raw const _stack_end as usize;
    (bottom, top)
}

/// Paints the unused stack; called once, first thing in `main`, with no interrupts enabled.
pub fn paint() {
    let (bottom, _) = bounds();
    let sp = cortex_m::register::msp::read() as usize;
    let mut a = bottom;
    while a + 4 <= sp.saturating_sub(MARGIN) {
        // SAFETY: `a` lies between the end of the static data (`_stack_end`) and below the
        // current stack pointer less a margin: stack memory that nothing uses yet (no
        // interrupt is enabled, and the frames of this call sit above the margin). Aligned to 4
        // bytes (link.x asserts `_stack_end % 4 == 0`).
        unsafe { core::ptr::write_volatile(a as *mut u32, PAINT) };
        a += 4;
    }
}

/// Stack bytes used so far: from the top to the lowest word the paint no longer holds.
pub fn used() -> u32 {
    let (bottom, top) = bounds();
    let mut a = bottom;
    while a < top {
        // SAFETY: `a` is an aligned word of the stack region [`_stack_end`, `_stack_start`),
        // RAM that is always mapped; reading it has no effect.
        if unsafe { core::ptr::read_volatile(a as *const u32) } != PAINT {
            break;
        }
        a += 4;
    }
    (top - a) as u32
}
