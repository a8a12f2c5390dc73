//! The PIL firmware: the controller of `omnismc export rust`'s settings (`OMNISMC_SETTINGS`,
//! see build.rs), or a preset of the sliding-mode family (`OMNISMC_PRESET=eso_smc`, ...), in
//! `f32`, driven over UART0 by the host's plant (`omnismc pil`, or firmware/c/drive.py). The link
//! protocol (docs/firmware.md): HELLO at boot; each SAMPLE answered by one OUTPUT (the wheel
//! inputs, the status, the instructions the update took); `Q` answered by BYE (stack used,
//! updates done), then semihosting's exit. A byte that starts no frame is answered `!` and
//! the byte; nothing the link sends reaches a panic (the samples' values are the
//! controller's to refuse: a refused one answers status 4, the held output).
#![no_std]
#![no_main]

mod stack;
mod uart;

// The settings `omnismc export rust` wrote, laid out as generated.
#[allow(dead_code, clippy::approx_constant, clippy::all)]
#[rustfmt::skip]
mod settings {
    include!(concat!(env!("OUT_DIR"), "/settings.rs"));
}
mod kind {
    include!(concat!(env!("OUT_DIR"), "/kind.rs"));
}

use core::hint::black_box;
use core::sync::atomic::{compiler_fence, Ordering};

use cortex_m::peripheral::syst::SystClkSource;
use cortex_m::peripheral::SYST;
use cortex_m_rt::{entry, exception, ExceptionFrame};
use omnismc::nalgebra::Vector3;
use omnismc::{Controller, Reference, State, Status};
use uart::Uart;

/// The protocol's version.
const VERSION: u8 = 1;
/// The firmware language byte: 0 Rust.
const LANGUAGE: u8 = 0;
/// f32 values in a SAMPLE frame.
const SAMPLE_VALUES: usize = 17;
/// The C API's status of a refused sample (`OMNISMC_STATUS_HELD_LAST`).
const HELD_LAST: i32 = 4;
/// The C API's status of settings that build no controller (`OMNISMC_STATUS_INVALID_PARAMETER`).
const INVALID_PARAMETER: i32 = 2;
/// SysTick's reload: the whole 24-bit range.
const RELOAD: u32 = 0x00FF_FFFF;

#[panic_handler]
fn panic(_: &core::panic::PanicInfo) -> ! {
    park()
}

/// Waits for interrupts, for ever (none are enabled).
fn park() -> ! {
    loop {
        cortex_m::asm::wfi();
    }
}

#[exception]
unsafe fn HardFault(_: &ExceptionFrame) -> ! {
    // A semihosting call with semihosting off faults here: park, as the protocol says.
    park()
}

/// SysTick ticks from `start` to `end` (it counts down, modulo its 24-bit range).
fn ticks(start: u32, end: u32) -> u32 {
    start.wrapping_sub(end) & RELOAD
}

/// Instructions in `ticks` SysTick ticks under QEMU's `-icount shift=6`: each instruction
/// takes 2⁶ = 64 ns of virtual time and SysTick counts the 25 MHz processor clock (40 ns a
/// tick), so an instruction is 1.6 ticks: `instructions = round(ticks · 40 / 64)`, to ±1.
fn instructions(ticks: u32) -> u32 {
    (ticks * 5 + 4) / 8
}

/// The little-endian f32 values of a SAMPLE payload.
fn values(payload: &[u8; 4 * SAMPLE_VALUES]) -> [f32; SAMPLE_VALUES] {
    let mut words = payload.chunks_exact(4);
    core::array::from_fn(|_| {
        words
            .next()
            .and_then(|b| b.try_into().ok())
            .map_or(0.0, f32::from_le_bytes)
    })
}

/// The controller's answer to one sample: `(u, status, SysTick ticks of the update)`.
fn update<C: Controller<f32>>(
    controller: &mut Option<C>,
    v: &[f32; SAMPLE_VALUES],
) -> ([f32; 3], i32, u32) {
    let Some(c) = controller.as_mut() else {
        return ([0.0; 3], INVALID_PARAMETER, 0);
    };
    let v3 = |i: usize| Vector3::new(v[i], v[i + 1], v[i + 2]);
    let state = State::<f32>::from_fn(|i, _| v[1 + i]);
    let reference = Reference {
        position: v3(7),
        velocity: v3(10),
        acceleration: v3(13),
    };
    let (t, period) = (v[0], v[16]);
    let (state, reference) = (black_box(state), black_box(reference));
    compiler_fence(Ordering::SeqCst);
    let start = SYST::get_current();
    compiler_fence(Ordering::SeqCst);
    let d = black_box(c.sample(t, &state, &reference, period));
    compiler_fence(Ordering::SeqCst);
    let end = SYST::get_current();
    compiler_fence(Ordering::SeqCst);
    let status = match d.status() {
        Status::Ok => 0,
        Status::HeldLast => HELD_LAST,
    };
    (d.u.into(), status, ticks(start, end))
}

/// SysTick ticks of an empty measurement (the two reads), subtracted from each update's.
fn overhead() -> u32 {
    compiler_fence(Ordering::SeqCst);
    let start = SYST::get_current();
    compiler_fence(Ordering::SeqCst);
    let end = SYST::get_current();
    compiler_fence(Ordering::SeqCst);
    ticks(start, end)
}

/// The protocol loop, for ever (until `Q`).
fn serve<C: Controller<f32>>(mut controller: Option<C>, link: &mut Uart) -> ! {
    let adaptation = controller
        .as_ref()
        .map_or(0, |c| c.adaptation().len() as u32);
    let mut hello = [0u8; 12];
    hello[..4].copy_from_slice(b"OSMC");
    hello[4..8].copy_from_slice(&[VERSION, kind::KIND, LANGUAGE, 0]);
    hello[8..].copy_from_slice(&adaptation.to_le_bytes());
    link.put_all(&hello);
    let empty = overhead();
    let mut updates: u32 = 0;
    let mut payload = [0u8; 4 * SAMPLE_VALUES];
    loop {
        match link.get() {
            b'S' => {
                link.get_all(&mut payload);
                let (u, status, took) = update(&mut controller, &values(&payload));
                updates = updates.wrapping_add(1);
                let mut out = [0u8; 21];
                out[0] = b'U';
                for (slot, u) in out[1..13].chunks_exact_mut(4).zip(u.iter()) {
                    slot.copy_from_slice(&u.to_le_bytes());
                }
                out[13..17].copy_from_slice(&status.to_le_bytes());
                let n = instructions(took.saturating_sub(empty));
                out[17..].copy_from_slice(&n.to_le_bytes());
                link.put_all(&out);
            }
            b'Q' => {
                let mut bye = [0u8; 9];
                bye[0] = b'E';
                bye[1..5].copy_from_slice(&stack::used().to_le_bytes());
                bye[5..].copy_from_slice(&updates.to_le_bytes());
                link.put_all(&bye);
                cortex_m_semihosting::debug::exit(cortex_m_semihosting::debug::EXIT_SUCCESS);
                park()
            }
            other => link.put_all(&[b'!', other]),
        }
    }
}

#[entry]
fn main() -> ! {
    stack::paint();
    let mut link = Uart::new();
    if let Some(mut p) = cortex_m::Peripherals::take() {
        p.SYST.set_clock_source(SystClkSource::Core);
        p.SYST.set_reload(RELOAD);
        p.SYST.clear_current();
        p.SYST.enable_counter();
    }
    serve(settings::controller::<f32>().ok(), &mut link)
}
