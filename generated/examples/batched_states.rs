//! The README's batched example ("Batched kernels"): eight states per call. `cargo test`
//! runs it (a test target with the `batched` feature, which `cargo test --workspace` has).

#[cfg_attr(test, allow(dead_code))]
fn main() {
    use skyarm_generated::tilthex_arm4::{NQ, batched::f64x8};
    use skyarm_model::Simd;

    let simd = Simd::detect(); // the widest instruction set this CPU runs, asked once
    let (mut q, qd) = ([f64x8::Lanes::splat(0.0); NQ], [f64x8::Lanes::splat(0.1); NQ]);
    for l in 0..8 {
        q[6].0[l] = 0.2 * l as f64; // state l: its first joint at 0.2 l rad
    }
    let mut out = f64x8::Quantities::filled(f64x8::Lanes::splat(0.0));
    f64x8::evaluate_into(simd, &q, &qd, &mut out); // out.mass_matrix[i][j].0[l] = M(q_l)[i][j]
    let state_3: [f64; NQ] = core::array::from_fn(|i| q[i].0[3]);
    let single = skyarm_generated::tilthex_arm4::f64::mass_matrix(&state_3);
    assert_eq!(out.mass_matrix[6][6].0[3].to_bits(), single[6][6].to_bits()); // lane 3 = state 3, bit for bit
    println!("M[6][6] of the eight states: {:?}", out.mass_matrix[6][6].0);
}

#[test]
fn the_readme_example_runs() {
    main();
}
