//! Expression handles with operator overloading, so that derivations read like the maths
//! and reuse the generic `Vec3`/`Mat3` of `skyarm_spec::linalg`.
//!
//! A [`Sym`] is an id into the graph of the current thread, installed for the duration of
//! one derivation by [`with_graph`]. One derivation runs on one thread; separate threads
//! derive separate models independently.

use std::cell::RefCell;
use std::ops::{Add, Mul, Neg, Sub};

use skyarm_spec::linalg::Scalar;

use crate::expr::{Graph, Id};

thread_local! {
    static GRAPH: RefCell<Option<Graph>> = const { RefCell::new(None) };
}

/// A symbolic scalar: a node of the current graph.
#[derive(Clone, Copy, Debug, PartialEq, Eq, Hash)]
pub struct Sym(pub Id);

/// Runs `f` with a fresh graph installed, returning its result and the graph.
pub fn with_graph<R>(f: impl FnOnce() -> R) -> (R, Graph) {
    GRAPH.with(|g| {
        let previous = g.borrow_mut().replace(Graph::new());
        assert!(previous.is_none(), "with_graph does not nest");
    });
    let result = f();
    let graph = GRAPH.with(|g| g.borrow_mut().take()).unwrap_or_default();
    (result, graph)
}

/// Mutable access to the current graph.
pub fn graph<R>(f: impl FnOnce(&mut Graph) -> R) -> R {
    GRAPH.with(|g| f(g.borrow_mut().as_mut().expect("symbolic arithmetic outside with_graph")))
}

impl Sym {
    pub fn coordinate(k: usize) -> Sym {
        Sym(graph(|g| g.coordinate(k)))
    }
    pub fn velocity(k: usize) -> Sym {
        Sym(graph(|g| g.velocity(k)))
    }
    pub fn acceleration(k: usize) -> Sym {
        Sym(graph(|g| g.acceleration(k)))
    }
    pub fn sin(k: usize) -> Sym {
        Sym(graph(|g| g.sin(k)))
    }
    pub fn cos(k: usize) -> Sym {
        Sym(graph(|g| g.cos(k)))
    }
}

impl Scalar for Sym {
    fn constant(value: f64) -> Sym {
        Sym(graph(|g| g.constant(value)))
    }
}

impl Add for Sym {
    type Output = Sym;
    fn add(self, o: Sym) -> Sym {
        Sym(graph(|g| g.add(self.0, o.0)))
    }
}

impl Sub for Sym {
    type Output = Sym;
    fn sub(self, o: Sym) -> Sym {
        Sym(graph(|g| g.sub(self.0, o.0)))
    }
}

impl Mul for Sym {
    type Output = Sym;
    fn mul(self, o: Sym) -> Sym {
        Sym(graph(|g| g.mul(self.0, o.0)))
    }
}

impl Neg for Sym {
    type Output = Sym;
    fn neg(self) -> Sym {
        Sym(graph(|g| g.neg(self.0)))
    }
}
