//! UART0 of QEMU's mps2 boards: the CMSDK APB UART at 0x4000_4000, polled (no interrupts).
//! Registers: DATA +0x00, STATE +0x04 (bit 0 TX full, bit 1 RX full), CTRL +0x08 (bit 0 TX
//! enable, bit 1 RX enable), BAUDDIV +0x10 (16 or more).
//!
//! The two volatile accesses below are the firmware's only memory-mapped I/O; everything else
//! is safe code.

const BASE: usize = 0x4000_4000;
const DATA: usize = BASE;
const STATE: usize = BASE + 0x04;
const CTRL: usize = BASE + 0x08;
const BAUDDIV: usize = BASE + 0x10;
const TX_FULL: u32 = 1;
const RX_FULL: u32 = 2;

/// Reads the UART register at `address` (one of the consts above).
fn read(address: usize) -> u32 {
    // SAFETY: `address` is one of the CMSDK UART0 registers above, a 4-byte-aligned device
    // register that is always mapped on the mps2 boards; a read has no effect beyond the
    // device's (DATA pops the received byte, which is what the caller wants).
    unsafe { core::ptr::read_volatile(address as *const u32) }
}

/// Writes `value` to the UART register at `address` (one of the consts above).
fn write(address: usize, value: u32) {
    // SAFETY: as in `read`: a mapped, aligned device register, not memory Rust owns.
    unsafe { core::ptr::write_volatile(address as *mut u32, value) }
}

/// The link: UART0, TX and RX enabled.
pub struct Uart(());

impl Uart {
    /// Enables UART0's transmitter and receiver (the baud divider at its minimum, 16: QEMU
    /// ignores the rate).
    pub fn new() -> Self {
        write(BAUDDIV, 16);
        write(CTRL, 0b11);
        Uart(())
    }

    /// Sends one byte, waiting while the transmitter is full.
    pub fn put(&mut self, byte: u8) {
        while read(STATE) & TX_FULL != 0 {}
        write(DATA, u32::from(byte));
    }

    /// Sends `bytes`.
    pub fn put_all(&mut self, bytes: &[u8]) {
        for &b in bytes {
            self.put(b);
        }
    }

    /// Waits for one byte.
    pub fn get(&mut self) -> u8 {
        while read(STATE) & RX_FULL == 0 {}
        (read(DATA) & 0xFF) as u8
    }

    /// Fills `buf` with the next bytes.
    pub fn get_all(&mut self, buf: &mut [u8]) {
        for b in buf.iter_mut() {
            *b = self.get();
        }
    }
}
