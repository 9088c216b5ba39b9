//! The control law allocates nothing: every control step of experiment I (12 s at 500 Hz,
//! every Sec. 4.1 effect on) is replayed through the no_std controller, in f64 and in f32,
//! under a global allocator that counts, and not one allocation may happen inside a step.
//! The flight is recorded first (the simulator around the law allocates freely); the
//! controller is deterministic, so the replay is the flight's own sequence of steps.

use std::alloc::{GlobalAlloc, Layout, System};
use std::cell::Cell;

use skyarm_controller::{Controller, Desired, Kernels, Output, Real};
use skyarm_generated::tilthex_arm2::{Model, NQ, NU};
use skyarm_sim::Scenario;
use skyarm_sim::experiments::paper::{experiment1_course, experiment1_options};
use skyarm_sim::experiments::setup::{configured, fly};
use skyarm_sim::flight::Recorder;

struct Counting;

thread_local! {
    static ALLOCATIONS: Cell<usize> = const { Cell::new(0) };
}

unsafe impl GlobalAlloc for Counting {
    unsafe fn alloc(&self, layout: Layout) -> *mut u8 {
        let _ = ALLOCATIONS.try_with(|n| n.set(n.get() + 1));
        unsafe { System.alloc(layout) }
    }
    unsafe fn realloc(&self, ptr: *mut u8, layout: Layout, size: usize) -> *mut u8 {
        let _ = ALLOCATIONS.try_with(|n| n.set(n.get() + 1));
        unsafe { System.realloc(ptr, layout, size) }
    }
    unsafe fn dealloc(&self, ptr: *mut u8, layout: Layout) {
        unsafe { System.dealloc(ptr, layout) }
    }
}

#[global_allocator]
static COUNTING: Counting = Counting;

fn count<R>(f: impl FnOnce() -> R) -> (R, usize) {
    let before = ALLOCATIONS.with(Cell::get);
    let r = f();
    (r, ALLOCATIONS.with(Cell::get) - before)
}

fn replay<T: Real>(inputs: &[(Vec<f64>, Vec<f64>, Desired)], settings: skyarm_controller::Settings) -> (usize, usize)
where
    Model: Kernels<T, NQ, NU>,
{
    let mut controller = Controller::<Model, T, NQ, NU>::new(settings);
    let mut out = Output::default();
    let (mut allocations, mut faults) = (0, 0);
    for (q, qd, desired) in inputs {
        let q: [T; NQ] = core::array::from_fn(|k| T::from_f64(q[k]));
        let qd: [T; NQ] = core::array::from_fn(|k| T::from_f64(qd[k]));
        let desired = desired.cast::<T>();
        let (result, n) = count(|| controller.step(&q, &qd, &desired, &mut out));
        allocations += n;
        faults += usize::from(result.is_err());
    }
    (allocations, faults)
}

#[test]
fn no_control_step_of_experiment_one_allocates() {
    skyarm_sim::install_compiled_models!(skyarm_generated);
    let (p, q0, trajectory) = experiment1_course("tilthex_arm2").unwrap();
    let options = experiment1_options(&Scenario::default());
    let (inner, cylinder) = configured(&p, &options);
    let settings = *inner.settings();
    let mut recorder = Recorder { inner, inputs: Vec::new() };
    let run = fly(&p, &q0, trajectory, options, &mut recorder, cylinder);
    assert!(run.summary.stop.is_none(), "experiment I flies: {:?}", run.summary.stop);
    let steps = recorder.inputs.len();
    assert!(steps > 6000, "12 s at 500 Hz: {steps} steps");
    // The counter sees this thread's allocations: a Vec here must register, or it counts nothing.
    let ((), n) = count(|| drop(std::hint::black_box(vec![1u8; 10])));
    assert_eq!(n, 1, "the counting allocator counts");
    assert_eq!(replay::<f64>(&recorder.inputs, settings), (0, 0), "f64: allocations and faults over {steps} steps");
    assert_eq!(replay::<f32>(&recorder.inputs, settings), (0, 0), "f32: allocations and faults over {steps} steps");
}

/// The navigation filter allocates nothing either: every reading of experiment I flown with
/// the IMU suite (alignment included) replayed through it, in f64 and in f32.
#[test]
fn no_navigation_update_allocates() {
    use skyarm_controller::navigation::{Fix, Imu, Navigation};
    use skyarm_sim::sensors::{ImuConfig, ImuSuite, Reading};
    skyarm_sim::install_compiled_models!(skyarm_generated);
    let scenario = Scenario {
        imu: Some(ImuConfig::default()),
        motion_capture_rate: 100.0,
        motion_capture_latency: 0.005,
        velocity_filter_cutoff: 20.0,
        ..Scenario::default()
    };
    let (p, q0, trajectory) = experiment1_course("tilthex_arm2").unwrap();
    let mut options = experiment1_options(&scenario);
    options.record_every = 1;
    let (mut controller, cylinder) = configured(&p, &options);
    let run = fly(&p, &q0, trajectory, options, controller.as_mut(), cylinder);
    assert!(run.summary.stop.is_none(), "{:?}", run.summary.stop);
    let settings = ImuSuite::navigation_settings(&scenario, scenario.imu.as_ref().unwrap());
    fn replay<T: Real, const H: usize>(readings: &[Reading], settings: skyarm_controller::NavigationSettings) -> (usize, usize) {
        let mut filter = Box::new(Navigation::<T, H>::new(settings));
        let narrow = |x: [f64; 3]| x.map(T::from_f64);
        let (mut allocations, mut updates) = (0, 0);
        for reading in readings {
            let n = match reading {
                Reading::Imu(s) => {
                    count(|| filter.propagate(&Imu { stamp_us: s.stamp_us, gyro: narrow(s.gyro), accel: narrow(s.accel) })).1
                }
                Reading::Fix(f) => {
                    let fix = Fix { stamp_us: f.stamp_us, position: narrow(f.position), attitude: f.attitude.map(T::from_f64) };
                    count(|| filter.fix(&fix)).1
                }
                Reading::Encoders(_) | Reading::Rotors(..) => continue,
            };
            allocations += n;
            updates += 1;
            std::hint::black_box(filter.estimate());
        }
        (allocations, updates)
    }
    let (allocations, updates) = replay::<f64, 64>(&run.readings, settings);
    assert_eq!(allocations, 0, "f64: allocations over {updates} updates");
    assert!(updates > 14_000, "2 s of alignment and 12 s of flight at 1 kHz and 100 Hz: {updates}");
    assert_eq!(replay::<f32, 16>(&run.readings, settings).0, 0, "f32");
}
