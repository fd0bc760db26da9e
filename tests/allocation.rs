//! The per-step path allocates nothing: a counting global allocator around
//! one closed-loop step of every algorithm, natively and through the FMU
//! adapters' doStep.

use eha_fmu::controller_filter::config::ControllerConfig;
use eha_fmu::models::plant_config::PlantConfig;
use eha_fmu::simulation::closed_loop::Loop;
use eha_fmu::simulation::scenario::Scenario;
use std::alloc::{GlobalAlloc, Layout, System};
use std::sync::atomic::{AtomicUsize, Ordering};

struct Counting;
static ALLOCS: AtomicUsize = AtomicUsize::new(0);

thread_local! {
    // Per thread: the test harness runs tests in parallel threads.
    static MINE: std::cell::Cell<usize> = const { std::cell::Cell::new(0) };
}

fn count() {
    ALLOCS.fetch_add(1, Ordering::Relaxed);
    let _ = MINE.try_with(|c| c.set(c.get() + 1));
}

fn mine() -> usize {
    MINE.with(|c| c.get())
}

unsafe impl GlobalAlloc for Counting {
    unsafe fn alloc(&self, l: Layout) -> *mut u8 {
        count();
        unsafe { System.alloc(l) }
    }
    unsafe fn dealloc(&self, p: *mut u8, l: Layout) {
        unsafe { System.dealloc(p, l) }
    }
    unsafe fn realloc(&self, p: *mut u8, l: Layout, n: usize) -> *mut u8 {
        count();
        unsafe { System.realloc(p, l, n) }
    }
}

#[global_allocator]
static GLOBAL: Counting = Counting;

#[test]
fn closed_loop_steps_do_not_allocate() {
    for algorithm in 1..=6 {
        let s = Scenario {
            controller: ControllerConfig {
                algorithm,
                ..ControllerConfig::default()
            },
            plant: PlantConfig {
                model: if algorithm == 1 || algorithm == 3 {
                    1
                } else {
                    2
                },
                ..PlantConfig::default()
            },
            ..Scenario::default()
        };
        let mut lp = Loop::new(&s).unwrap();
        lp.step().unwrap();
        let before = mine();
        for _ in 0..2000 {
            lp.step().unwrap();
        }
        assert_eq!(mine() - before, 0, "algorithm {algorithm}");
    }
}

#[test]
fn fmu_do_step_does_not_allocate() {
    let mut c = (eha_fmu::fmus::controller::INFO.instantiate)();
    let mut p = (eha_fmu::fmus::plant::INFO.instantiate)();
    c.exit_initialization(0.0).unwrap();
    p.exit_initialization(0.0).unwrap();
    let before = mine();
    for k in 0..2000 {
        let t = k as f64 * 1e-3;
        c.set_real(1, p.get_real(13)).unwrap();
        c.set_real(2, p.get_real(14)).unwrap();
        c.do_step(t, 1e-3).unwrap();
        p.set_real(1, c.get_real(10)).unwrap();
        p.do_step(t, 1e-3).unwrap();
    }
    assert_eq!(mine() - before, 0);
}
