//! The golden traces of the core on a Cortex-M7 (qemu-system-arm -M
//! mps2-an500, semihosting): each case is a golden scenario's loop as the
//! host built it (tests/mcu.rs: its controller's configuration and its
//! plant, postcard), run here through eha_core::closed_loop as the native
//! runner runs it; printed: the SHA-256 of its 17-column trace (the digest
//! of tests/golden/traces.toml) and the SysTick ticks of the controller's
//! steps. The controller is built here, from its configuration, and a twin
//! of it, stepped with the same inputs, is the one timed (its outputs must
//! equal the loop's, bit for bit). The steps' heap allocations are counted
//! (there must be none).
//!
//! Also printed: the SysTick ticks of 4,000 nops (the counts' scale) and
//! the stack's high-water mark over every run.
//!
//! Under `-icount shift=0` qemu advances its virtual clock 1 ns per
//! instruction and the board's 25 MHz SysTick one tick per 40 instructions:
//! ticks x 40 is the instruction count (tests/mcu.rs).

#![no_std]
#![no_main]

extern crate alloc;

use alloc::string::String;
use alloc::vec::Vec;
use core::alloc::{GlobalAlloc, Layout};
use core::mem::MaybeUninit;
use core::sync::atomic::{AtomicU32, Ordering};
use cortex_m::peripheral::syst::SystClkSource;
use cortex_m::peripheral::SYST;
use cortex_m_rt::entry;
use cortex_m_semihosting::{debug, hprintln};
use eha_core::closed_loop::{Loop, MasterOrder, Sample};
use eha_core::controller_filter::config::ControllerConfig;
use eha_core::controller_filter::ControllerFilter;
use eha_core::models::plant::Plant;
use embedded_alloc::LlffHeap as Heap;
use serde::Deserialize;
use sha2::{Digest, Sha256};

/// One golden scenario's loop; the same fields, in the same order, as the
/// `Case` tests/mcu.rs serialises.
#[derive(Deserialize)]
struct Case {
    name: String,
    controller: ControllerConfig,
    plant: Plant,
    ts: f64,
    master: MasterOrder,
    samples: u32,
}

/// Columns of the golden trace: time, u, x_*, z_*, xhat_*, ref_*, s, k_*.
const TRACE_COLUMNS: usize = 17;

static CASES: &[u8] = include_bytes!(concat!(env!("OUT_DIR"), "/cases.bin"));

static HEAP: Heap = Heap::empty();

/// The heap, counting its allocations: the steps must make none (the core's
/// rule; tests/allocation.rs checks it on the host).
struct Counting;

static ALLOCATIONS: AtomicU32 = AtomicU32::new(0);

// SAFETY: forwards to the heap, which upholds GlobalAlloc's contract.
unsafe impl GlobalAlloc for Counting {
    unsafe fn alloc(&self, layout: Layout) -> *mut u8 {
        ALLOCATIONS.fetch_add(1, Ordering::Relaxed);
        HEAP.alloc(layout)
    }
    unsafe fn dealloc(&self, ptr: *mut u8, layout: Layout) {
        HEAP.dealloc(ptr, layout)
    }
}

#[global_allocator]
static ALLOCATOR: Counting = Counting;
const HEAP_SIZE: usize = 1 << 20;

/// End the emulation with a status (semihosting); on hardware, wait.
fn exit(ok: bool) -> ! {
    debug::exit(if ok {
        debug::EXIT_SUCCESS
    } else {
        debug::EXIT_FAILURE
    });
    loop {
        cortex_m::asm::wfi();
    }
}

#[panic_handler]
fn panic(info: &core::panic::PanicInfo) -> ! {
    hprintln!("panic {}", info);
    exit(false)
}

#[entry]
fn main() -> ! {
    {
        static mut MEMORY: [MaybeUninit<u8>; HEAP_SIZE] = [MaybeUninit::uninit(); HEAP_SIZE];
        // SAFETY: called once, before any allocation; MEMORY is used by
        // nothing else.
        #[allow(static_mut_refs)]
        unsafe {
            HEAP.init(MEMORY.as_ptr() as usize, HEAP_SIZE)
        }
    }
    let mut core = cortex_m::Peripherals::take().unwrap();
    let syst = &mut core.SYST;
    syst.set_clock_source(SystClkSource::Core);
    syst.set_reload(0x00FF_FFFF);
    syst.clear_current();
    syst.enable_counter();
    let cases: Vec<Case> = match postcard::from_bytes(CASES) {
        Ok(c) => c,
        Err(e) => {
            hprintln!("error the cases do not deserialise: {:?}", e);
            exit(false)
        }
    };
    hprintln!("cases {}", cases.len());
    hprintln!(
        "calibration {} nops ticks {}",
        CALIBRATION_NOPS,
        calibrate()
    );
    let stack_top = paint_stack();
    for case in &cases {
        run(case);
    }
    hprintln!("stack {}", stack_top - painted_floor());
    exit(true)
}

/// The SysTick ticks of 4,000 `nop`s: the scale of the counts (tests/mcu.rs
/// checks it is 40 instructions per tick).
const CALIBRATION_NOPS: u32 = 4000;

fn calibrate() -> u32 {
    let t0 = SYST::get_current();
    // SAFETY: nops only.
    unsafe { core::arch::asm!(".rept 4000", "nop", ".endr", options(nomem, nostack)) };
    elapsed(t0, SYST::get_current())
}

/// The stack's high-water mark: the free RAM below the stack (from the end
/// of .bss, cortex-m-rt's __sheap, to 256 bytes under the current stack
/// pointer) is painted with a pattern; what the runs overwrote of it is
/// stack they used. Returns the top of the stack (cortex-m-rt's
/// _stack_start).
const PAINT: u32 = 0x5AFE_C0DE;

extern "C" {
    static __sheap: u32;
    static _stack_start: u32;
}

fn paint_stack() -> usize {
    let floor = core::ptr::addr_of!(__sheap) as usize;
    let sp = cortex_m::register::msp::read() as usize - 256;
    let mut p = floor;
    while p < sp {
        // SAFETY: [floor, sp) is RAM nothing else uses: above .bss and the
        // heap's static array, below the live stack.
        unsafe { core::ptr::write_volatile(p as *mut u32, PAINT) };
        p += 4;
    }
    core::ptr::addr_of!(_stack_start) as usize
}

/// The lowest address the stack reached (the first word of the painted
/// region, from below, that is not the pattern).
fn painted_floor() -> usize {
    let mut p = core::ptr::addr_of!(__sheap) as usize;
    // SAFETY: reads of the region paint_stack wrote.
    while unsafe { core::ptr::read_volatile(p as *const u32) } == PAINT {
        p += 4;
    }
    p
}

/// SysTick counts down, 24 bits.
fn elapsed(start: u32, end: u32) -> u32 {
    start.wrapping_sub(end) & 0x00FF_FFFF
}

fn run(case: &Case) {
    let build = |what: &str| match ControllerFilter::new(&case.controller) {
        Ok(c) => Some(c),
        Err(e) => {
            hprintln!("case {} error {} controller {}", case.name, what, e);
            None
        }
    };
    let heap_before = HEAP.used();
    let Some(mut twin) = build("twin") else {
        return;
    };
    // what one controller keeps on the heap (its configuration's strings)
    let heap = HEAP.used() - heap_before;
    let Some(controller) = build("loop") else {
        return;
    };
    let mut lp = Loop::new(controller, case.plant.clone(), case.ts, case.master);
    let mut sha = Sha256::new();
    let (mut ticks, mut worst, mut equal) = (0u64, 0u32, true);
    let mut rows = 0u32;
    let allocations = ALLOCATIONS.load(Ordering::Relaxed);
    for k in 0..case.samples as usize {
        let inputs = lp.inputs();
        let t0 = SYST::get_current();
        let twin_out = twin.step_with(&inputs).copied();
        let dt = elapsed(t0, SYST::get_current());
        ticks += u64::from(dt);
        worst = worst.max(dt);
        let sample: Sample = match lp.sample(&inputs) {
            Ok(s) => s,
            Err(e) => {
                hprintln!("case {} diverged sample {} {:?}", case.name, k, e);
                break;
            }
        };
        equal &= twin_out.is_ok_and(|o| o == sample.out);
        for v in &sample.row(k, case.ts)[..TRACE_COLUMNS] {
            sha.update(v.to_le_bytes());
        }
        rows += 1;
    }
    let allocations = ALLOCATIONS.load(Ordering::Relaxed) - allocations;
    let digest = sha.finalize();
    let mut hex = String::with_capacity(64);
    for b in digest {
        let d = b"0123456789abcdef";
        hex.push(d[usize::from(b >> 4)] as char);
        hex.push(d[usize::from(b & 15)] as char);
    }
    hprintln!(
        "case {} rows {} sha256 {} ticks {} worst {} twin {} heap {} allocations {}",
        case.name,
        rows,
        hex,
        ticks,
        worst,
        if equal { "equal" } else { "differs" },
        heap,
        allocations
    );
}
