//! The per-step path allocates nothing: a counting global allocator around
//! one closed-loop step of every algorithm, natively and through the FMU
//! adapters' doStep.

use eha::simulation::closed_loop::Loop;
use eha::simulation::scenario::Scenario;
use eha_fmu::controller_filter::config::ControllerConfig;
use eha_fmu::models::plant_config::PlantConfig;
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

#[test]
fn steps_through_faults_do_not_allocate() {
    // Every algorithm through a dropout, a spike, a freeze for good (the
    // safe state after coast_max) and a saturating actuator limit: the
    // screening, the coasting and the status changes allocate nothing.
    for algorithm in 1..=7 {
        let mut s = Scenario {
            stop_time: 3.0,
            controller: ControllerConfig {
                algorithm,
                u_max: 30.0,
                coast_max: 0.5,
                ..ControllerConfig::default()
            },
            ..Scenario::default()
        };
        for o in [
            "plant.fault_dropout_start=0.3",
            "plant.fault_dropout_duration=0.05",
            "plant.fault_spike_time=0.6",
            "plant.fault_spike_pos=1e-3",
            "plant.fault_freeze_start=1.0",
            "plant.fault_freeze_duration=1e9",
        ] {
            s.apply_override(o).unwrap();
        }
        let mut lp = Loop::new(&s).unwrap();
        lp.step().unwrap();
        let before = mine();
        for _ in 0..2500 {
            lp.step().unwrap();
        }
        assert_eq!(mine() - before, 0, "algorithm {algorithm}");
    }
}

#[test]
fn fmu_do_step_through_a_dropout_does_not_allocate_unless_asked_to_log() {
    let mut c = (eha_fmu::fmus::controller::INFO.instantiate)();
    c.exit_initialization(0.0).unwrap();
    let before = mine();
    let mut changes = 0;
    for k in 0..2000 {
        let out = (600..650).contains(&k);
        c.set_boolean(8, !out).unwrap();
        c.set_real(1, if out { f64::NAN } else { 1e-6 * k as f64 })
            .unwrap();
        c.do_step(k as f64 * 1e-3, 1e-3).unwrap();
        // the layer asks with `wanted` false when logFaults is off
        changes += usize::from(c.take_fault_notice(false).is_some());
    }
    assert_eq!(mine() - before, 0);
    assert_eq!(changes, 0, "nothing formatted when not wanted");
    assert!(
        c.get_integer(24) == 50,
        "fault_missing {}",
        c.get_integer(24)
    );
}

#[test]
fn steps_with_a_load_and_the_load_fmu_do_not_allocate() {
    // The three-component loop through the adapters: the plant with its
    // test load and end stops, f_ext from EhaLoad, the load's own steps.
    let mut c = (eha_fmu::fmus::controller::INFO.instantiate)();
    let mut p = (eha_fmu::fmus::plant::INFO.instantiate)();
    let mut l = (eha_fmu::fmus::load::INFO.instantiate)();
    let vr = |info: &eha_fmu::fmi::ModelInfo, name: &str| {
        (info.variables)()
            .iter()
            .find(|v| v.name == name)
            .unwrap()
            .vr
    };
    let plant = &eha_fmu::fmus::plant::INFO;
    p.set_real(vr(plant, "load_step_force"), 200.0).unwrap();
    p.set_real(vr(plant, "load_step_time"), 0.5).unwrap();
    p.set_real(vr(plant, "load_sine_amplitude"), 100.0).unwrap();
    p.set_real(vr(plant, "load_sine_freq"), 3.0).unwrap();
    p.set_boolean(vr(plant, "end_stops"), true).unwrap();
    p.set_real(vr(plant, "x_max"), 5e-3).unwrap();
    c.exit_initialization(0.0).unwrap();
    p.exit_initialization(0.0).unwrap();
    l.exit_initialization(0.0).unwrap();
    let before = mine();
    for k in 0..2000 {
        let t = k as f64 * 1e-3;
        c.set_real(1, p.get_real(13)).unwrap();
        c.set_real(2, p.get_real(14)).unwrap();
        l.set_real(1, p.get_real(10)).unwrap();
        l.set_real(2, p.get_real(11)).unwrap();
        p.set_real(2, l.get_real(10)).unwrap();
        c.do_step(t, 1e-3).unwrap();
        p.set_real(1, c.get_real(10)).unwrap();
        p.do_step(t, 1e-3).unwrap();
        l.do_step(t, 1e-3).unwrap();
    }
    assert_eq!(mine() - before, 0);
    assert!(p.get_real(18).abs() > 50.0, "the load moved the pressure");
}
