//! skyarm on a Cortex-M4F: the compiled kernels of `robot` (a crate `skyarm gen --crate`
//! wrote), the no_std controller and its navigation filter, in f32 on the FPU, on inputs
//! recorded from host flights (`io/inputs.bin` and `io/navigation.bin`, written by
//! qemu-test.sh). Prints every output as f32 bit patterns over semihosting for the host to
//! compare, and the peak stack of one controller step and of one filter update, measured
//! by painting the stack.
//!
//! No heap: the global allocator calls a function that is defined nowhere, so any heap use
//! that survives optimisation fails to link.

#![no_std]
#![no_main]

use core::alloc::{GlobalAlloc, Layout};
use core::fmt::Write;

use cortex_m_rt::entry;
use cortex_m_semihosting::{debug, hio};
use robot::skyarm_controller::navigation::{Fix, Imu, Navigation, NavigationSettings};
use robot::skyarm_controller::{Controller, Desired, Output};
use robot::skyarm_model::{Kernels, Quantities};
use robot::{Model, NQ, NU};

unsafe extern "C" {
    /// Defined nowhere: a reference to it is a link error.
    fn skyarm_firmware_must_not_allocate() -> !;
}

struct NoHeap;

unsafe impl GlobalAlloc for NoHeap {
    unsafe fn alloc(&self, _: Layout) -> *mut u8 {
        unsafe { skyarm_firmware_must_not_allocate() }
    }
    unsafe fn dealloc(&self, _: *mut u8, _: Layout) {
        unsafe { skyarm_firmware_must_not_allocate() }
    }
}

#[global_allocator]
static HEAP: NoHeap = NoHeap;

/// `2 nq + 24` little-endian f32 a step: `q`, `qd`, then the desired position, velocity,
/// acceleration, rotation (rows), angular velocity and acceleration.
static INPUTS: &[u8] = include_bytes!(concat!(env!("CARGO_MANIFEST_DIR"), "/io/inputs.bin"));
const PER_STEP: usize = 2 * NQ + 24;
/// States whose kernels are printed (the host expects the same number).
const KERNEL_STATES: usize = 16;
/// Steps whose stack is measured (each painted afresh).
const STACK_STEPS: usize = 20;
const PAINT: u32 = 0x5ca1_ab1e;

/// The navigation filter's readings: `NAV_WORDS` little-endian words each, kind (1 IMU,
/// 2 fix), stamp (low, high), then seven f32 (`sim/examples/firmware_io.rs` writes them).
static NAVIGATION: &[u8] = include_bytes!(concat!(env!("CARGO_MANIFEST_DIR"), "/io/navigation.bin"));
const NAV_WORDS: usize = 10;
/// Latency the filter covers: 16 samples, 16 ms at 1 kHz.
type Filter = Navigation<f32, 16>;
/// Readings whose stack is measured (the alignment's first fixes among them).
const NAV_STACK_READINGS: usize = 60;

fn nav_word(i: usize) -> u32 {
    let b = &NAVIGATION[4 * i..4 * i + 4];
    u32::from_le_bytes([b[0], b[1], b[2], b[3]])
}

/// Reading `r`: an IMU sample or a fix.
fn nav_reading(r: usize) -> Result<Imu<f32>, Fix<f32>> {
    let at = r * NAV_WORDS;
    let stamp_us = u64::from(nav_word(at + 1)) | (u64::from(nav_word(at + 2)) << 32);
    let f = |k: usize| f32::from_bits(nav_word(at + 3 + k));
    if nav_word(at) == 1 {
        Ok(Imu { stamp_us, gyro: [f(0), f(1), f(2)], accel: [f(3), f(4), f(5)] })
    } else {
        Err(Fix { stamp_us, position: [f(0), f(1), f(2)], attitude: [f(3), f(4), f(5), f(6)] })
    }
}

/// One filter update behind one call, for the flash and stack figures.
#[inline(never)]
fn navigation_update(filter: &mut Filter, reading: &Result<Imu<f32>, Fix<f32>>) {
    match reading {
        Ok(sample) => filter.propagate(sample),
        Err(fix) => {
            filter.fix(fix);
        }
    }
}

/// The filter over every recorded reading, the base state after each fix printed.
fn navigate(out: &mut hio::HostStream) {
    let mut filter = Filter::new(NavigationSettings::default());
    let mut peak = 0;
    for r in 0..NAVIGATION.len() / (4 * NAV_WORDS) {
        let reading = nav_reading(r);
        let mut update = || navigation_update(&mut filter, &reading);
        if r < NAV_STACK_READINGS {
            peak = peak.max(stack_used(&mut update));
        } else {
            update();
        }
        if reading.is_err() {
            let (q, qd) = filter.base_state();
            let mut line = Line::new("N");
            line.words(q);
            line.words(qd);
            line.send(out);
        }
    }
    let mut line = Line::new("NSTACK");
    let _ = write!(line, " {peak}");
    line.send(out);
}

fn value(i: usize) -> f32 {
    let b = &INPUTS[4 * i..4 * i + 4];
    f32::from_le_bytes([b[0], b[1], b[2], b[3]])
}

fn input(step: usize) -> ([f32; NQ], [f32; NQ], Desired<f32>) {
    let at = step * PER_STEP;
    let desired = Desired::from_array(&core::array::from_fn(|k| value(at + 2 * NQ + k)));
    (core::array::from_fn(|k| value(at + k)), core::array::from_fn(|k| value(at + NQ + k)), desired)
}

/// A line of text in a fixed buffer, written with one semihosting call.
struct Line {
    buf: [u8; 8192],
    len: usize,
}

impl Write for Line {
    fn write_str(&mut self, s: &str) -> core::fmt::Result {
        let end = self.len + s.len();
        self.buf.get_mut(self.len..end).ok_or(core::fmt::Error)?.copy_from_slice(s.as_bytes());
        self.len = end;
        Ok(())
    }
}

impl Line {
    fn new(tag: &str) -> Line {
        let mut line = Line { buf: [0; 8192], len: 0 };
        let _ = line.write_str(tag);
        line
    }
    fn words(&mut self, values: impl IntoIterator<Item = f32>) {
        for v in values {
            let _ = write!(self, " {:08x}", v.to_bits());
        }
    }
    fn send(mut self, out: &mut hio::HostStream) {
        let _ = self.write_str("\n");
        let _ = out.write_all(&self.buf[..self.len]);
    }
}

/// The kernels and the control law each behind one call, so that the flash figures can
/// name them (what is inlined into these counts with them).
#[inline(never)]
fn kernels(q: &[f32; NQ], qd: &[f32; NQ]) -> Quantities<f32, NQ, NU> {
    <Model as Kernels<f32, NQ, NU>>::evaluate(q, qd)
}

#[inline(never)]
fn control_step(
    controller: &mut Controller<Model, f32, NQ, NU>,
    q: &[f32; NQ],
    qd: &[f32; NQ],
    desired: &Desired<f32>,
    out: &mut Output<f32, NQ, NU>,
) -> u32 {
    match controller.step(q, qd, desired, out) {
        Ok(()) => 0,
        Err(_) => 1,
    }
}

fn print_quantities(out: &mut hio::HostStream, k: &Quantities<f32, NQ, NU>) {
    let mut line = Line::new("K");
    line.words(k.mass_matrix.iter().flatten().copied());
    line.words(k.coriolis);
    line.words(k.gravity);
    line.words(k.jacobian.iter().flatten().copied());
    line.words(k.jacobian_dot.iter().flatten().copied());
    line.words(k.allocation.iter().flatten().copied());
    line.words(k.position);
    line.words(k.rotation.iter().flatten().copied());
    line.send(out);
}

unsafe extern "C" {
    /// End of .data and .bss (cortex-m-rt's linker script): the stack may grow down to here.
    static mut __sheap: u32;
}

/// Bytes of stack `f` used below the caller's frame: the stack is painted from the end of
/// the static data up to just below the current stack pointer, `f` runs, and the lowest
/// word no longer painted marks its deepest frame.
#[inline(never)]
fn stack_used(f: &mut dyn FnMut()) -> usize {
    let sp = cortex_m::register::msp::read() as usize;
    let bottom = core::ptr::addr_of_mut!(__sheap) as usize;
    let top = sp - 64; // this function's own frame lies above
    let words = (top - bottom) / 4;
    let base = bottom as *mut u32;
    for i in 0..words {
        // SAFETY: [bottom, top) is unused stack between the statics and this frame.
        unsafe { base.add(i).write_volatile(PAINT) };
    }
    f();
    let first_used = (0..words).find(|&i| unsafe { base.add(i).read_volatile() } != PAINT).unwrap_or(words);
    sp - (bottom + 4 * first_used)
}

#[entry]
fn main() -> ! {
    let Ok(mut out) = hio::hstdout() else { exit(debug::EXIT_FAILURE) };
    let steps = INPUTS.len() / (4 * PER_STEP);
    for s in 0..KERNEL_STATES.min(steps) {
        let (q, qd, _) = input(s);
        print_quantities(&mut out, &kernels(&q, &qd));
    }
    let mut controller = Controller::<Model, f32, NQ, NU>::default();
    let mut command = Output::default();
    let mut peak = 0;
    for s in 0..steps {
        let (q, qd, desired) = input(s);
        let mut status = 0u32;
        let mut step = || status = control_step(&mut controller, &q, &qd, &desired, &mut command);
        if s < STACK_STEPS {
            peak = peak.max(stack_used(&mut step));
        } else {
            step();
        }
        let mut line = Line::new("S");
        let _ = write!(line, " {status}");
        line.words(command.rotors);
        line.words(command.tau);
        line.send(&mut out);
    }
    let mut line = Line::new("STACK");
    let _ = write!(line, " {peak}");
    line.send(&mut out);
    navigate(&mut out);
    exit(debug::EXIT_SUCCESS)
}

/// Ends the emulation with `code` (semihosting's exit does not return under QEMU).
fn exit(code: debug::ExitStatus) -> ! {
    debug::exit(code);
    loop {
        cortex_m::asm::wfi();
    }
}

#[panic_handler]
fn panic(info: &core::panic::PanicInfo) -> ! {
    if let Ok(mut out) = hio::hstderr() {
        let _ = writeln!(out, "panic: {info}");
    }
    exit(debug::EXIT_FAILURE)
}
