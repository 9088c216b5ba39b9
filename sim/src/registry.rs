//! The compiled models, for code chosen at run time by a model's name. The control law is
//! generic over the model's type; this crate is not, and it does not depend on the crate of
//! generated kernels: a binary installs the registry once at start-up with
//! [`install_compiled_models!`], which instantiates the generic parts (a controller factory,
//! the step benchmark) for every model of `skyarm-generated`. Editing a spec then recompiles
//! the kernels and that binary, not the simulator (README, "Edit and rebuild").

use std::hint::black_box;
use std::marker::PhantomData;
use std::sync::OnceLock;

use skyarm_controller::{Controller, Desired, Kernels, Output, Real, Robot};
use skyarm_model::registry::ModelInfo;

use crate::flight::{Flight, Precision, make_controller};
use crate::flight_states;
use crate::timing::{interleaved, median};

/// What the simulator and the CLI need of a compiled model, behind one object.
pub trait CompiledModel: Send + Sync {
    fn info(&self) -> &'static ModelInfo;
    /// The model's controller with its default settings.
    fn controller(&self, precision: Precision) -> Box<dyn Flight>;
    /// ns per controller step in f64 and in f32, interleaved rounds, on the states
    /// `(q[i], qd[i])` with the desired pose at each state's own end-effector (and asked to
    /// accelerate past the rotors, [`StepTimes`]).
    fn controller_step_times(&self, q: &[Vec<f64>], qd: &[Vec<f64>], rounds: usize) -> StepTimes;
}

/// Medians of one controller step (ns): f64 and f32 at the given states, and f64 asked more
/// than the rotors can give, with the fraction of those steps that bounded the acceleration.
#[derive(Clone, Debug)]
pub struct StepTimes {
    pub f64: f64,
    pub f32: f64,
    pub saturated: f64,
    pub saturated_fraction: f64,
    /// f64 with the velocity observer in place of the momentum observer (the default before
    /// 2026-12-22), interleaved with the others.
    pub velocity_observer: f64,
    /// f64 along a smooth path instead of the random states (each coordinate 0.05 off the
    /// first state at 1 Hz, the velocities its derivative, periodic over the states: what a
    /// loop sees from step to step, where a random sequence's velocity jumps look to the
    /// momentum observer like accelerations of hundreds of rad/s^2), with the momentum
    /// observer and with the velocity observer.
    pub smooth: f64,
    pub smooth_velocity_observer: f64,
    /// f64 along a closed-loop flight of the nominal model (`flight_states.rs`: 1,000 steps,
    /// the end effector moved 5 cm from rest at the first state's position and yaw, the base
    /// level, the arm at zero), replayed from its start every round (its first `n` steps when
    /// there are fewer states), and the fraction of its steps
    /// that bounded the acceleration; `Err` says why the flight could not be flown.
    pub flight: Result<(f64, f64), String>,
}

struct Entry<M, const NQ: usize, const NU: usize> {
    info: &'static ModelInfo,
    model: PhantomData<fn() -> M>,
}

/// A visitor that makes the registry entry of a model (see [`install_compiled_models!`]).
pub struct Entries(pub &'static ModelInfo);

impl skyarm_model::Visitor for Entries {
    type Output = Box<dyn CompiledModel>;
    fn visit<M: Robot<NQ, NU>, const NQ: usize, const NU: usize>(self) -> Box<dyn CompiledModel> {
        Box::new(Entry::<M, NQ, NU> { info: self.0, model: PhantomData })
    }
}

struct Inputs<T, const NQ: usize> {
    q: Vec<[T; NQ]>,
    qd: Vec<[T; NQ]>,
    desired: Vec<Desired<T>>,
}

fn inputs<M: Kernels<T, NQ, NU>, T: Real, const NQ: usize, const NU: usize>(q: &[Vec<f64>], qd: &[Vec<f64>]) -> Inputs<T, NQ> {
    let array = |x: &Vec<f64>| -> [T; NQ] { core::array::from_fn(|k| T::from_f64(x[k])) };
    let q: Vec<[T; NQ]> = q.iter().map(array).collect();
    let desired = q
        .iter()
        .map(|x| {
            let (p, r) = M::end_effector(x);
            Desired::at_rest(p, r)
        })
        .collect();
    Inputs { q, qd: qd.iter().map(array).collect(), desired }
}

impl<M: Robot<NQ, NU>, const NQ: usize, const NU: usize> CompiledModel for Entry<M, NQ, NU> {
    fn info(&self) -> &'static ModelInfo {
        self.info
    }

    fn controller(&self, precision: Precision) -> Box<dyn Flight> {
        make_controller::<M, NQ, NU>(precision)
    }

    fn controller_step_times(&self, q: &[Vec<f64>], qd: &[Vec<f64>], rounds: usize) -> StepTimes {
        let (a, b) = (inputs::<M, f64, NQ, NU>(q, qd), inputs::<M, f32, NQ, NU>(q, qd));
        let mut c64 = Controller::<M, f64, NQ, NU>::default();
        let mut c32 = Controller::<M, f32, NQ, NU>::default();
        let (mut out64, mut out32) = (Output::default(), Output::default());
        let mut step64 = |i: usize| {
            let r = c64.step(black_box(&a.q[i]), black_box(&a.qd[i]), &a.desired[i], &mut out64);
            black_box((&r, &out64));
        };
        let mut step32 = |i: usize| {
            let r = c32.step(black_box(&b.q[i]), black_box(&b.qd[i]), &b.desired[i], &mut out32);
            black_box((&r, &out32));
        };
        // The same states asked to accelerate sideways at 3 g: more than the rotors have, so
        // every step bounds the joint acceleration (the QP of bounded_acceleration.rs).
        let mut saturated = Controller::<M, f64, NQ, NU>::default();
        let mut out = Output::default();
        let sideways: Vec<Desired<f64>> = a.desired.iter().map(|d| Desired { acceleration: [3.0 * 9.81, 0.0, 0.0], ..*d }).collect();
        let mut bounded = 0usize;
        let mut step_saturated = |i: usize| {
            let r = saturated.step(black_box(&a.q[i]), black_box(&a.qd[i]), &sideways[i], &mut out);
            bounded += usize::from(r.is_ok() && out.report.bounded);
            black_box((&r, &out));
        };
        let mut settings = skyarm_controller::Settings::for_model(&M::PARAMETERS);
        settings.momentum_observer = None;
        settings.observer = Some(skyarm_controller::observer::Observer::default());
        let mut velocity = Controller::<M, f64, NQ, NU>::new(settings);
        let mut out_velocity = Output::default();
        let mut step_velocity = |i: usize| {
            let r = velocity.step(black_box(&a.q[i]), black_box(&a.qd[i]), &a.desired[i], &mut out_velocity);
            black_box((&r, &out_velocity));
        };
        let n = a.q.len();
        let omega = 2.0 * core::f64::consts::PI / (n as f64 * settings.period);
        let path: Vec<([f64; NQ], [f64; NQ])> = (0..n)
            .map(|k| {
                let t = k as f64 * settings.period;
                let q = core::array::from_fn(|i| a.q[0][i] + 0.05 * (omega * t + i as f64).sin());
                (q, core::array::from_fn(|i| 0.05 * omega * (omega * t + i as f64).cos()))
            })
            .collect();
        let hold = a.desired[0];
        let (mut smooth, mut smooth_velocity) = (Controller::<M, f64, NQ, NU>::default(), Controller::<M, f64, NQ, NU>::new(settings));
        let (mut out_smooth, mut out_smooth_velocity) = (Output::default(), Output::default());
        let mut step_smooth = |i: usize| {
            let r = smooth.step(black_box(&path[i].0), black_box(&path[i].1), &hold, &mut out_smooth);
            black_box((&r, &out_smooth));
        };
        let mut step_smooth_velocity = |i: usize| {
            let r = smooth_velocity.step(black_box(&path[i].0), black_box(&path[i].1), &hold, &mut out_smooth_velocity);
            black_box((&r, &out_smooth_velocity));
        };
        let start: [f64; NQ] = core::array::from_fn(|i| if matches!(i, 0 | 1 | 2 | 5) { a.q[0][i] } else { 0.0 });
        // Two seconds at the default period, whatever the number of states: the path's
        // accelerations do not grow as a short benchmark shortens it.
        let flight = flight_states::closed_loop::<M, NQ, NU>(&start, 1000);
        let mut replay = Controller::<M, f64, NQ, NU>::default();
        let mut out_replay = Output::default();
        let mut step_flight = |i: usize| {
            if let Ok(f) = &flight {
                let i = i % f.q.len();
                if i == 0 {
                    replay.reset();
                }
                let r = replay.step(black_box(&f.q[i]), black_box(&f.qd[i]), &f.desired[i], &mut out_replay);
                black_box((&r, &out_replay));
            }
        };
        let t = interleaved(
            rounds,
            n,
            &mut [
                &mut step64,
                &mut step32,
                &mut step_saturated,
                &mut step_velocity,
                &mut step_smooth,
                &mut step_smooth_velocity,
                &mut step_flight,
            ],
        );
        StepTimes {
            f64: median(&t[0]),
            f32: median(&t[1]),
            saturated: median(&t[2]),
            saturated_fraction: bounded as f64 / ((rounds + 1) * a.q.len()) as f64,
            velocity_observer: median(&t[3]),
            smooth: median(&t[4]),
            smooth_velocity_observer: median(&t[5]),
            flight: flight.map(|f| (median(&t[6]), f.bounded as f64 / f.q.len() as f64)),
        }
    }
}

static REGISTRY: OnceLock<Vec<Box<dyn CompiledModel>>> = OnceLock::new();

/// Installs the compiled models (once per process; later calls change nothing).
pub fn install(models: impl FnOnce() -> Vec<Box<dyn CompiledModel>>) {
    REGISTRY.get_or_init(models);
}

/// Every installed model.
pub fn all() -> &'static [Box<dyn CompiledModel>] {
    REGISTRY.get().map_or(&[], Vec::as_slice)
}

/// The installed model `name`, or an error naming the ones there are.
pub fn find(name: &str) -> Result<&'static dyn CompiledModel, String> {
    if let Some(m) = all().iter().find(|m| m.info().name == name) {
        return Ok(m.as_ref());
    }
    if REGISTRY.get().is_none() {
        return Err(format!("unknown model {name:?}: no compiled models are installed (skyarm_sim::install_compiled_models!)"));
    }
    let known: Vec<&str> = all().iter().map(|m| m.info().name).collect();
    Err(format!("unknown model {name:?}: compiled models are {}", known.join(", ")))
}

/// The registry entries of every model of a crate of generated kernels (`skyarm_generated`,
/// or a crate with the same `MODELS` and `visit`), instantiated where the macro expands.
#[macro_export]
macro_rules! compiled_model_entries {
    ($generated:path) => {{
        use $generated as generated;
        generated::MODELS
            .iter()
            .map(|info| generated::visit(info.name, $crate::registry::Entries(info)).expect("every model of MODELS is visitable"))
            .collect::<Vec<Box<dyn $crate::registry::CompiledModel>>>()
    }};
}

/// Installs every model of a crate of generated kernels, and `extra` entries (made with
/// [`compiled_model_entries!`] elsewhere):
/// `skyarm_sim::install_compiled_models!(skyarm_generated);`.
#[macro_export]
macro_rules! install_compiled_models {
    ($generated:path) => {
        $crate::registry::install(|| $crate::compiled_model_entries!($generated))
    };
    ($generated:path, extra: $extra:expr) => {
        $crate::registry::install(|| {
            let mut entries = $crate::compiled_model_entries!($generated);
            entries.extend($extra);
            entries
        })
    };
}
