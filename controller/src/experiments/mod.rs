//! The paper's experiments (Sec. 5): I, a full turn of the end-effector in place; II, a
//! translation past an obstacle; III, the Monte Carlo study (montecarlo.rs).

pub mod setup;
