//! The exported functions called as C would, on random states of every scale (with NaN,
//! infinities and huge angles among them, as the fuzz tests of the spec use) and on null
//! pointers: each kernel writes exactly what the Rust kernel returns, bit for bit, or
//! nothing for a null pointer; the controller reports a status, never unwinds.

use skyarm_capi::exports::tilthex_arm2::{f32 as c32, f64 as c64};
use skyarm_capi::{CDesired, CReport, SKYARM_BAD_ARGUMENT, SKYARM_NON_FINITE_MEASUREMENT, SKYARM_OK};
use skyarm_controller::Kernels;
use skyarm_generated::tilthex_arm2::{Model, NQ, NU};
use skyarm_spec::sample::Rng;

fn state(rng: &mut Rng, case: usize) -> ([f64; NQ], [f64; NQ]) {
    let scale = [1e-6, 1.0, 3.0, 100.0, 1e7][case % 5];
    let mut q: [f64; NQ] = core::array::from_fn(|_| scale * rng.range(-1.0, 1.0));
    let qd: [f64; NQ] = core::array::from_fn(|_| scale * rng.range(-1.0, 1.0));
    if case.is_multiple_of(17) {
        q[case % NQ] = [f64::NAN, f64::INFINITY, -1e300][case % 3];
    }
    (q, qd)
}

fn same<T: PartialEq + Copy + std::fmt::Debug>(got: &[T], want: &[T], what: &str) {
    // NaN compares unequal to itself: compare bit patterns through Debug text.
    assert_eq!(format!("{got:?}"), format!("{want:?}"), "{what}");
}

#[test]
fn kernels_write_what_the_rust_kernels_return() {
    let mut rng = Rng::new(21);
    for case in 0..500 {
        let (q, qd) = state(&mut rng, case);
        let mut out = [0.0f64; 256];
        unsafe {
            c64::mass_matrix(q.as_ptr(), out.as_mut_ptr());
            same(&out[..NQ * NQ], <Model as Kernels<f64, NQ, NU>>::mass_matrix(&q).as_flattened(), "M");
            c64::coriolis(q.as_ptr(), qd.as_ptr(), out.as_mut_ptr());
            same(&out[..NQ], &<Model as Kernels<f64, NQ, NU>>::coriolis(&q, &qd), "c");
            c64::jacobian_dot(q.as_ptr(), qd.as_ptr(), out.as_mut_ptr());
            same(&out[..6 * NQ], <Model as Kernels<f64, NQ, NU>>::jacobian_dot(&q, &qd).as_flattened(), "Jdot");
            c64::allocation(q[3..].as_ptr(), out.as_mut_ptr());
            same(&out[..6 * NU], <Model as Kernels<f64, NQ, NU>>::allocation(&[q[3], q[4], q[5]]).as_flattened(), "Gw");
            let (q32, qd32) = (q.map(|x| x as f32), qd.map(|x| x as f32));
            let mut out32 = [0.0f32; 256];
            c32::gravity(q32.as_ptr(), out32.as_mut_ptr());
            same(&out32[..NQ], &<Model as Kernels<f32, NQ, NU>>::gravity(&q32), "g f32");
            c32::evaluate(q32.as_ptr(), qd32.as_ptr(), out32.as_mut_ptr());
            same(&out32[..NQ * NQ], <Model as Kernels<f32, NQ, NU>>::evaluate(&q32, &qd32).mass_matrix.as_flattened(), "evaluate f32");
        }
    }
}

/// Every f64 kernel, `evaluate` over its whole flat layout (the `repr(C)` `Quantities` it
/// fills in place must be that layout), into an aligned buffer and into one a byte off
/// (served by a copy): bit for bit the Rust kernels' values either way.
#[test]
fn every_kernel_fills_aligned_and_misaligned_buffers() {
    type K = dyn Fn(&[f64; NQ], &[f64; NQ], *mut f64);
    type Rust = dyn Fn(&[f64; NQ], &[f64; NQ]) -> Vec<f64>;
    let rust_flat = |q: &[f64; NQ], qd: &[f64; NQ]| -> Vec<f64> {
        let k = <Model as Kernels<f64, NQ, NU>>::evaluate(q, qd);
        let parts: [&[f64]; 8] = [
            k.mass_matrix.as_flattened(),
            &k.coriolis,
            &k.gravity,
            k.jacobian.as_flattened(),
            k.jacobian_dot.as_flattened(),
            k.allocation.as_flattened(),
            &k.position,
            k.rotation.as_flattened(),
        ];
        parts.concat()
    };
    let kernels: Vec<(&str, Box<K>, Box<Rust>)> = vec![
        (
            "M",
            Box::new(|q, _, o| unsafe { c64::mass_matrix(q.as_ptr(), o) }),
            Box::new(|q, _| <Model as Kernels<f64, NQ, NU>>::mass_matrix(q).as_flattened().to_vec()),
        ),
        (
            "g",
            Box::new(|q, _, o| unsafe { c64::gravity(q.as_ptr(), o) }),
            Box::new(|q, _| <Model as Kernels<f64, NQ, NU>>::gravity(q).to_vec()),
        ),
        (
            "nle",
            Box::new(|q, qd, o| unsafe { c64::nonlinear_effects(q.as_ptr(), qd.as_ptr(), o) }),
            Box::new(|q, qd| <Model as Kernels<f64, NQ, NU>>::nonlinear_effects(q, qd).to_vec()),
        ),
        (
            "J",
            Box::new(|q, _, o| unsafe { c64::jacobian(q.as_ptr(), o) }),
            Box::new(|q, _| <Model as Kernels<f64, NQ, NU>>::jacobian(q).as_flattened().to_vec()),
        ),
        ("evaluate", Box::new(|q, qd, o| unsafe { c64::evaluate(q.as_ptr(), qd.as_ptr(), o) }), Box::new(rust_flat)),
    ];
    let mut rng = Rng::new(5);
    for case in 0..100 {
        let (q, qd) = state(&mut rng, case);
        for (name, c, rust) in &kernels {
            let want = rust(&q, &qd);
            let mut aligned = vec![0.0f64; want.len()];
            c(&q, &qd, aligned.as_mut_ptr());
            same(&aligned, &want, name);
            let mut bytes = vec![0u8; 8 * want.len() + 1];
            c(&q, &qd, bytes[1..].as_mut_ptr() as *mut f64);
            let got: Vec<f64> = bytes[1..].chunks(8).map(|b| f64::from_ne_bytes(b.try_into().unwrap())).collect();
            same(&got, &want, &format!("{name}, misaligned"));
        }
    }
}

#[test]
fn null_pointers_and_bad_measurements_are_refused() {
    let q = [0.0f64; NQ];
    let mut out = [7.0f64; 64];
    unsafe {
        c64::mass_matrix(std::ptr::null(), out.as_mut_ptr());
        c64::evaluate(q.as_ptr(), std::ptr::null(), out.as_mut_ptr());
        c64::gravity(q.as_ptr(), std::ptr::null_mut());
    }
    assert!(out.iter().all(|&x| x == 7.0), "nothing written");
    let mut memory = vec![0u64; (c64::controller_size() as usize).div_ceil(8)];
    assert!(c64::controller_align() <= 8);
    let controller = memory.as_mut_ptr().cast();
    unsafe {
        assert_eq!(c64::controller_init(std::ptr::null_mut()), SKYARM_BAD_ARGUMENT);
        assert_eq!(c64::controller_init(controller), SKYARM_OK);
        let mut q = [0.0; NQ];
        q[2] = 1.5;
        let (p, r) = <Model as Kernels<f64, NQ, NU>>::end_effector(&q);
        let desired = CDesired { position: p, rotation: r.concat().try_into().unwrap(), ..CDesired::default() };
        let (mut rotors, mut tau, mut report) = ([0.0; NU], [0.0; NQ], CReport::default());
        let step = |q: &[f64; NQ], rotors: &mut [f64; NU], tau: &mut [f64; NQ], report: &mut CReport<f64>| {
            c64::controller_step(controller, q.as_ptr(), [0.0; NQ].as_ptr(), &desired, rotors.as_mut_ptr(), tau.as_mut_ptr(), report)
        };
        assert_eq!(step(&q, &mut rotors, &mut tau, &mut report), SKYARM_OK);
        assert!(rotors.iter().all(|u| *u > 0.0), "hover: {rotors:?}");
        let mut bad = q;
        bad[4] = f64::NAN;
        let before = rotors;
        assert_eq!(step(&bad, &mut rotors, &mut tau, &mut report), SKYARM_NON_FINITE_MEASUREMENT);
        assert_eq!(rotors, before, "nothing written on a fault");
        let null =
            c64::controller_step(controller, q.as_ptr(), q.as_ptr(), std::ptr::null(), rotors.as_mut_ptr(), tau.as_mut_ptr(), &mut report);
        assert_eq!(null, SKYARM_BAD_ARGUMENT);
    }
}
