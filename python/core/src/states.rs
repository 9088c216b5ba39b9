//! A kernel's inputs, one state after the other, as the slice kernels read them: `(q, qd)`
//! of `nq` each per state.

use std::borrow::Cow;

use skyarm_model::kernel_table::{Dim, Kernel};

/// A kernel's inputs per state as `(q, qd)` of `nq` each: the caller's arrays where the
/// kernel takes `q` (and `qd`) as they are, else copies with an `eta` input placed in
/// `q[3..6]` (the slice adapters read it there); an absent `qd` is zero.
pub struct StateInputs<'a, T: Clone> {
    pub q: Cow<'a, [T]>,
    /// `None`: zero at every state.
    pub qd: Option<Cow<'a, [T]>>,
    zeros: Vec<T>,
    pub nq: usize,
    pub states: usize,
}

impl<'a, T: Copy + Default> StateInputs<'a, T> {
    pub fn new(kernel: &Kernel, slices: &[&'a [T]], nq: usize, states: usize) -> StateInputs<'a, T> {
        let zeros = vec![T::default(); nq];
        match (kernel.inputs, slices) {
            ([("q", Dim::Nq)], [q]) => return StateInputs { q: Cow::Borrowed(q), qd: None, zeros, nq, states },
            ([("q", Dim::Nq), ("qd", Dim::Nq)], [q, qd]) => {
                return StateInputs { q: Cow::Borrowed(q), qd: Some(Cow::Borrowed(qd)), zeros, nq, states };
            }
            _ => {}
        }
        let mut q = vec![T::default(); states * nq];
        let mut qd = vec![T::default(); states * nq];
        for (&(name, dim), values) in kernel.inputs.iter().zip(slices) {
            let n = dim.of(nq, 0);
            let (target, at) = match (name, dim) {
                ("qd", _) => (&mut qd, 0),
                ("eta", Dim::Fixed(3)) => (&mut q, 3),
                _ => (&mut q, 0),
            };
            for s in 0..states {
                target[s * nq + at..s * nq + at + n].copy_from_slice(&values[s * n..(s + 1) * n]);
            }
        }
        StateInputs { q: Cow::Owned(q), qd: Some(Cow::Owned(qd)), zeros, nq, states }
    }

    /// The same states in another precision (the reference's f64).
    pub fn map<U: Copy + Default>(&self, f: impl Fn(T) -> U) -> StateInputs<'static, U> {
        StateInputs {
            q: Cow::Owned(self.q.iter().map(|&x| f(x)).collect()),
            qd: self.qd.as_ref().map(|qd| Cow::Owned(qd.iter().map(|&x| f(x)).collect())),
            zeros: vec![U::default(); self.nq],
            nq: self.nq,
            states: self.states,
        }
    }

    pub fn q(&self, s: usize) -> &[T] {
        &self.q[s * self.nq..(s + 1) * self.nq]
    }

    pub fn qd(&self, s: usize) -> &[T] {
        match &self.qd {
            Some(qd) => &qd[s * self.nq..(s + 1) * self.nq],
            None => &self.zeros,
        }
    }
}
