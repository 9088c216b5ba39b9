//! `skyarm.Model`: a compiled model's kernels (or, for a spec loaded at run time, the numeric
//! reference) on numpy arrays. The kernel methods expand from the kernel table
//! (`skyarm_model::for_each_kernel!`): a kernel added there is a method here with no edit.
//! One state or a batch per call; a batch runs with the GIL released, through the batched
//! kernels where the table has them (at the CPU's best instruction set) and per state in Rust
//! for the others.

use core::mem::MaybeUninit;

use numpy::{Element, PyArrayMethods};
use pyo3::exceptions::PyValueError;
use pyo3::prelude::*;
use pyo3::types::PyDict;
use skyarm_model::kernel_table::{KERNELS, Kernel, Output};
use skyarm_model::registry::{BatchKernel, BatchKernels, FlatKernel, ModelInfo, SliceKernels};
use skyarm_model::{Quantity, Simd};
use skyarm_sim::registry::CompiledModel;

use crate::arrays::{self, Precision};
use crate::reference::ReferenceModel;
pub use crate::states::StateInputs;

/// Where a model's numbers come from.
pub enum Backend {
    /// Generated kernels compiled into this extension (or one `skyarm.compile` built).
    Compiled(&'static dyn CompiledModel),
    /// The numeric reference of a spec loaded at run time (f64 only; boxed: its workspace
    /// is large beside a reference).
    Reference(Box<ReferenceModel>),
}

/// A model: its sizes, spec and kernels.
#[pyclass(frozen, module = "skyarm._native")]
pub struct Model {
    pub backend: Backend,
    /// The validated spec (for the names and parameters; the reference's own copy for a
    /// loaded spec).
    pub spec: skyarm_spec::Model,
}

impl Model {
    pub fn of_compiled(entry: &'static dyn CompiledModel) -> Model {
        Model { backend: Backend::Compiled(entry), spec: skyarm_sim::compiled_model(entry.info()) }
    }

    pub fn info(&self) -> Option<&'static ModelInfo> {
        match &self.backend {
            Backend::Compiled(entry) => Some(entry.info()),
            Backend::Reference(_) => None,
        }
    }

    pub fn nq(&self) -> usize {
        self.spec.nq()
    }

    pub fn nu(&self) -> usize {
        self.spec.nu()
    }

    /// Inputs of `kernel` of a model with `nq` coordinates and `nu` rotors: each name and
    /// length.
    fn input_lengths(&self, kernel: &Kernel) -> Vec<(&'static str, usize)> {
        kernel.inputs.iter().map(|&(name, dim)| (name, dim.of(self.nq(), self.nu()))).collect()
    }
}

/// A row's field of the batched kernels of one width.
pub type BatchedField<T> = fn(&BatchKernels<T>) -> BatchKernel<T>;

/// One kernel of the table in both precisions, single-state and (where it has one) batched.
pub struct Entry {
    pub kernel: &'static Kernel,
    pub f64: fn(&SliceKernels<f64>) -> FlatKernel<f64>,
    pub f32: fn(&SliceKernels<f32>) -> FlatKernel<f32>,
    pub batched_f64: Option<BatchedField<f64>>,
    pub batched_f32: Option<BatchedField<f32>>,
}

impl Entry {
    fn of(name: &str) -> &'static Kernel {
        KERNELS.iter().find(|k| k.name == name).expect("every method is a row of the kernel table")
    }
}

macro_rules! batched_field {
    (yes, $name:ident) => {
        Some(|b| b.$name)
    };
    (no, $name:ident) => {
        None
    };
}

macro_rules! kernel_methods {
    (() $([$name:ident $into:ident $of:ident ($($arg:ident: $len:tt),*) ($($output:tt)*) [$($quantity:ident),*] $batched:ident $doc:literal $c_doc:literal])*) => {
        #[pymethods]
        impl Model {
            $(
                #[doc = $doc]
                #[doc = ""]
                #[doc = "One state (1-d inputs) or a batch (2-d, one state per row); `dtype=numpy.float32` for the f32 kernels."]
                #[pyo3(signature = ($($arg),*, *, dtype = None))]
                fn $name<'py>(&self, py: Python<'py>, $($arg: &Bound<'py, PyAny>,)* dtype: Option<&Bound<'py, PyAny>>) -> PyResult<Bound<'py, PyAny>> {
                    let entry = Entry {
                        kernel: Entry::of(stringify!($name)),
                        f64: |k| k.$name,
                        f32: |k| k.$name,
                        batched_f64: batched_field!($batched, $name),
                        batched_f32: batched_field!($batched, $name),
                    };
                    self.call(py, &entry, &[$($arg),*], dtype)
                }
            )*
        }
    };
}

skyarm_model::for_each_kernel!(kernel_methods);

impl Model {
    /// `entry` at the inputs: checks, converts, runs, shapes the output.
    fn call<'py>(
        &self,
        py: Python<'py>,
        entry: &Entry,
        inputs: &[&Bound<'py, PyAny>],
        dtype: Option<&Bound<'py, PyAny>>,
    ) -> PyResult<Bound<'py, PyAny>> {
        match arrays::precision(py, dtype, inputs)? {
            Precision::F64 => self.call_in::<f64>(py, entry, inputs),
            Precision::F32 => {
                if matches!(self.backend, Backend::Reference(_)) {
                    return Err(PyValueError::new_err(
                        "dtype=float32: a model loaded from a spec is evaluated by the numeric reference, in float64 only (skyarm.compile gives the f32 kernels)",
                    ));
                }
                self.call_in::<f32>(py, entry, inputs)
            }
        }
    }

    fn call_in<'py, T: Scalar>(&self, py: Python<'py>, entry: &Entry, inputs: &[&Bound<'py, PyAny>]) -> PyResult<Bound<'py, PyAny>> {
        let named: Vec<_> = self.input_lengths(entry.kernel).into_iter().zip(inputs).map(|((name, n), &x)| (name, n, x)).collect();
        let (views, batch) = arrays::inputs::<T>(py, &named)?;
        let slices = arrays::slices(&views)?;
        let (nq, nu) = (self.nq(), self.nu());
        let entries = entry.kernel.output.entries(nq, nu);
        let states = batch.unwrap_or(1);
        let states_in = StateInputs::new(entry.kernel, &slices, nq, states);
        let info = self.info();
        // A matrix or vector is made in its final shape (no reshape); a pose or `evaluate` flat,
        // then split.
        let dims: Vec<usize> = match entry.kernel.output {
            Output::Matrix(r, c) => batch.into_iter().chain([r.of(nq, nu), c.of(nq, nu)]).collect(),
            Output::Vector(n) => batch.into_iter().chain([n.of(nq, nu)]).collect(),
            Output::Pose | Output::Quantities => vec![states * entries],
        };
        let flat = match info.and_then(|info| T::batched(info, entry)).filter(|&(_, lanes)| states >= lanes) {
            Some((kernel, lanes)) => {
                let single = T::single(info.expect("a compiled model"), entry);
                // Uninitialised (no memset of a large output): every entry is written below,
                // through `MaybeUninit` (nothing reads it before).
                let flat = unsafe { numpy::PyArrayDyn::<T>::new(py, dims, false) };
                // SAFETY: the array is fresh and owned here; no other view of it exists.
                let out = unsafe { core::slice::from_raw_parts_mut(flat.data().cast::<core::mem::MaybeUninit<T>>(), states * entries) };
                py.detach(|| run_batched(kernel, lanes, single, &states_in, out))?;
                flat
            }
            None => {
                let flat = numpy::PyArrayDyn::<T>::zeros(py, dims, false);
                // SAFETY: the array is fresh and owned here; no other view of it exists.
                let out = unsafe { flat.as_slice_mut() }.map_err(|e| PyValueError::new_err(e.to_string()))?;
                match &self.backend {
                    _ if states == 0 => {}
                    Backend::Compiled(_) => {
                        let single = T::single(info.expect("a compiled model"), entry);
                        // One state is shorter than releasing and taking the GIL again.
                        if states == 1 { run_single(single, &states_in, out)? } else { py.detach(|| run_single(single, &states_in, out))? }
                    }
                    Backend::Reference(reference) => {
                        let wide = states_in.map(Into::<f64>::into);
                        let mut out64 = vec![0.0; out.len()];
                        reference.run(entry.kernel, &wide, &mut out64)?;
                        for (o, x) in out.iter_mut().zip(out64) {
                            *o = T::narrow(x);
                        }
                    }
                }
                flat
            }
        };
        shape_output(py, entry.kernel, flat, batch, nq, nu)
    }
}

/// The outputs as arrays: a matrix or vector as made, the pose as `(p_e, R_e)` and
/// `evaluate` as a dict by quantity name (copies of the flat output); a batch axis first.
fn shape_output<'py, T: Element + Copy>(
    py: Python<'py>,
    kernel: &Kernel,
    flat: Bound<'py, numpy::PyArrayDyn<T>>,
    batch: Option<usize>,
    nq: usize,
    nu: usize,
) -> PyResult<Bound<'py, PyAny>> {
    let parts = |quantities: &[Quantity]| -> PyResult<Vec<(Quantity, Bound<'py, PyAny>)>> {
        let view = flat.readonly();
        let out = view.as_slice().map_err(|e| PyValueError::new_err(e.to_string()))?;
        let dims: Vec<Vec<usize>> = quantities
            .iter()
            .map(|q| match q.shape(nq, nu) {
                (rows, 1) => vec![rows],
                (rows, cols) => vec![rows, cols],
            })
            .collect();
        Ok(quantities.iter().copied().zip(arrays::split(py, out, batch, &dims)?).collect())
    };
    match kernel.output {
        Output::Matrix(..) | Output::Vector(_) => Ok(flat.into_any()),
        Output::Pose => arrays::tuple(py, parts(kernel.quantities)?.into_iter().map(|(_, a)| a).collect()),
        Output::Quantities => {
            let dict = PyDict::new(py);
            for (quantity, a) in parts(kernel.quantities)? {
                dict.set_item(quantity.name(), a)?;
            }
            Ok(dict.into_any())
        }
    }
}

/// A precision of the kernels: its slice kernels in a model and the batched widths.
pub trait Scalar: arrays::Real {
    fn single(info: &ModelInfo, entry: &Entry) -> FlatKernel<Self>;
    /// The batched kernel of `entry` and its lanes, where it has one (the first width:
    /// 4 lanes of f64, 8 of f32).
    fn batched(info: &ModelInfo, entry: &Entry) -> Option<(BatchKernel<Self>, usize)>;
}

/// The width the bindings run a batch at: 4 lanes of f64 or 8 of f32, the narrowest (one
/// AVX2 register per value; on tilthex_arm4 the wider ones took 1.1-1.4x its time per state,
/// measured with `skyarm._native.batched_kernel_time(m, kernel, q, qd, lanes)`).
pub fn batched_width<T>(widths: &[BatchKernels<T>]) -> Option<&BatchKernels<T>> {
    widths.iter().min_by_key(|w| w.lanes)
}

macro_rules! scalar {
    ($t:ty, $single:ident, $batched:ident) => {
        impl Scalar for $t {
            fn single(info: &ModelInfo, entry: &Entry) -> FlatKernel<$t> {
                (entry.$single)(&info.$single)
            }
            fn batched(info: &ModelInfo, entry: &Entry) -> Option<(BatchKernel<$t>, usize)> {
                let field = entry.$batched?;
                batched_width(info.$batched).map(|width| (field(width), width.lanes))
            }
        }
    };
}

scalar!(f64, f64, batched_f64);
scalar!(f32, f32, batched_f32);

fn length_error(_: skyarm_model::registry::LengthMismatch) -> PyErr {
    PyValueError::new_err("a kernel refused its inputs' lengths (a defect of the bindings)")
}

/// One state per call.
fn run_single<T: Copy + Default>(kernel: FlatKernel<T>, inputs: &StateInputs<'_, T>, out: &mut [T]) -> PyResult<()> {
    let entries = out.len() / inputs.states;
    for (s, chunk) in out.chunks_exact_mut(entries).enumerate() {
        kernel(inputs.q(s), inputs.qd(s), chunk).map_err(length_error)?;
    }
    Ok(())
}

/// `lanes` states per call, the inputs packed as structure of arrays and the outputs
/// unpacked; a last partial group is run state by state, so that every state's values are
/// the single-state kernel's (the batched lanes equal it bit for bit, README "Batched
/// kernels").
pub fn run_batched<T: Copy + Default + 'static>(
    kernel: BatchKernel<T>,
    lanes: usize,
    single: FlatKernel<T>,
    inputs: &StateInputs<'_, T>,
    out: &mut [MaybeUninit<T>],
) -> PyResult<()> {
    // The widths as constants, so that packing and unpacking unroll (they cost as much as the
    // kernel with the width a variable).
    match lanes {
        4 => run_lanes::<T, 4>(kernel, single, inputs, out),
        8 => run_lanes::<T, 8>(kernel, single, inputs, out),
        16 => run_lanes::<T, 16>(kernel, single, inputs, out),
        _ => unreachable!("the batched widths are 4, 8 and 16 lanes"),
    }
}

fn run_lanes<T: Copy + Default + 'static, const L: usize>(
    kernel: BatchKernel<T>,
    single: FlatKernel<T>,
    inputs: &StateInputs<'_, T>,
    out: &mut [MaybeUninit<T>],
) -> PyResult<()> {
    let (nq, states) = (inputs.nq, inputs.states);
    let entries = out.len() / states;
    let simd = Simd::detect();
    let (mut q, mut qd, mut o) = (vec![[T::default(); L]; nq], vec![[T::default(); L]; nq], vec![[T::default(); L]; entries]);
    let groups = states / L;
    for g in 0..groups {
        let states = g * L * nq..(g + 1) * L * nq;
        crate::transpose::pack::<T, L>(&inputs.q[states.clone()], &mut q);
        // A kernel of `q` alone reads zeros, packed once.
        if let Some(velocities) = &inputs.qd {
            crate::transpose::pack::<T, L>(&velocities[states], &mut qd);
        }
        let block = &mut out[g * L * entries..(g + 1) * L * entries];
        crate::transpose::prefetch(block);
        kernel(simd, q.as_flattened(), qd.as_flattened(), o.as_flattened_mut()).map_err(length_error)?;
        crate::transpose::unpack::<T, L>(&o, block);
    }
    let mut scratch = vec![T::default(); entries];
    for s in groups * L..states {
        single(inputs.q(s), inputs.qd(s), &mut scratch).map_err(length_error)?;
        for (value, &x) in out[s * entries..(s + 1) * entries].iter_mut().zip(&scratch) {
            value.write(x);
        }
    }
    Ok(())
}

macro_rules! batched_lookup {
    (() $([$name:ident $into:ident $of:ident ($($arg:ident: $len:tt),*) ($($output:tt)*) [$($quantity:ident),*] $batched:ident $doc:literal $c_doc:literal])*) => {
        /// The f64 batched kernel of the table's row `name`, where it has one.
        pub fn batched_f64(name: &str) -> Option<BatchedField<f64>> {
            $(
                if name == stringify!($name) {
                    return batched_field!($batched, $name);
                }
            )*
            None
        }
    };
}

skyarm_model::for_each_kernel!(batched_lookup);
