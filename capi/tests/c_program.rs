//! The C interface from C: `capi/examples/check.c`, compiled by the system C compiler
//! against `skyarm header`'s output and the static library, evaluates every kernel of
//! tilthex_arm2 on the golden states and runs 100 controller steps; what it prints must
//! equal `skyarm eval --model tilthex_arm2` (the same function, `evaluate_generated`) and the
//! Rust controller on the same inputs, and its navigation filter the Rust filter's. Both sides run the same code on the same doubles, so
//! the tolerance is round-off of the text round trip, none with %.17g: 1e-12 relative is a
//! margin, not an allowance. The header also compiles as C11 and C++17 with -Wall -Werror.

use std::path::{Path, PathBuf};
use std::process::Command;

use skyarm_controller::navigation::{Fix, FixOutcome, Imu, Navigation, NavigationSettings};
use skyarm_controller::{Controller, Desired, Kernels, Output};
use skyarm_generated::tilthex_arm2::{Model, NQ, NU};

fn target_dir() -> PathBuf {
    // target/<profile>/deps/c_program-... -> target/<profile>
    let exe = std::env::current_exe().unwrap();
    exe.parent().and_then(Path::parent).unwrap().to_path_buf()
}

fn run(cmd: &mut Command) -> String {
    let out = cmd.output().unwrap_or_else(|e| panic!("{cmd:?}: {e} (the tests need a C and a C++ compiler: apt-get install gcc g++)"));
    assert!(out.status.success(), "{cmd:?} failed:\n{}\n{}", String::from_utf8_lossy(&out.stdout), String::from_utf8_lossy(&out.stderr));
    String::from_utf8(out.stdout).unwrap()
}

fn relative_error(got: &[f64], want: &[f64]) -> f64 {
    assert_eq!(got.len(), want.len(), "shapes differ");
    let scale = want.iter().fold(0.0f64, |m, x| m.max(x.abs())).max(f64::MIN_POSITIVE);
    got.iter().zip(want).fold(0.0f64, |m, (a, b)| m.max((a - b).abs())) / scale
}

/// The controller's inputs: a hover that drifts and shakes a little, holding the start pose.
fn steps() -> Vec<([f64; NQ], [f64; NQ], Desired)> {
    let mut q0 = [0.0; NQ];
    q0[2] = 1.5;
    q0[7] = 0.3;
    let (p, r) = <Model as Kernels<f64, NQ, NU>>::end_effector(&q0);
    let hold = Desired::at_rest(p, r);
    (0..100)
        .map(|s| {
            let t = s as f64 * 0.002;
            let q: [f64; NQ] = core::array::from_fn(|k| q0[k] + 0.01 * (7.0 * t + k as f64).sin());
            let qd: [f64; NQ] = core::array::from_fn(|k| 0.07 * (7.0 * t + k as f64).cos());
            (q, qd, hold)
        })
        .collect()
}

#[test]
fn the_c_program_agrees_with_the_rust_side() {
    skyarm_sim::install_compiled_models!(skyarm_generated);
    let root = Path::new(env!("CARGO_MANIFEST_DIR")).parent().unwrap().to_path_buf();
    let dir = std::env::temp_dir().join(format!("skyarm-capi-{}", std::process::id()));
    std::fs::create_dir_all(&dir).unwrap();
    let infos: Vec<_> = skyarm_sim::registry::all().iter().map(|m| m.info()).collect();
    std::fs::write(dir.join("skyarm.h"), skyarm_cli::header::render(&infos)).unwrap();
    for (compiler, standard, language) in [("cc", "-std=c11", "c"), ("c++", "-std=c++17", "c++")] {
        run(Command::new(compiler).args([standard, "-Wall", "-Werror", "-fsyntax-only", "-x", language]).arg(dir.join("skyarm.h")));
    }

    // The README's C example compiles against the same header (as a function body).
    let readme = std::fs::read_to_string(root.join("README.md")).unwrap();
    let start = readme.find("```c\n#include <stdlib.h>").expect("README's C example") + 5;
    let example = &readme[start..start + readme[start..].find("```").unwrap()];
    let (includes, body): (Vec<&str>, Vec<&str>) = example.lines().partition(|l| l.starts_with("#include"));
    std::fs::write(dir.join("readme.c"), format!("{}\nint main(void) {{\n{}\nreturn 0;\n}}\n", includes.join("\n"), body.join("\n")))
        .unwrap();
    run(Command::new("cc").args(["-std=c11", "-Wall", "-Werror", "-fsyntax-only", "-I"]).arg(&dir).arg(dir.join("readme.c")));

    let states = skyarm_cli::states::read_states(root.join("tests/golden/states.json").to_str().unwrap(), NQ).unwrap();
    let steps = steps();
    let mut input = format!("{}\n", states.len());
    for s in &states {
        input += &s.q.iter().chain(&s.qd).map(|x| format!("{x:e}")).collect::<Vec<_>>().join(" ");
        input.push('\n');
    }
    input += &format!("{}\n", steps.len());
    for (q, qd, d) in &steps {
        input += &q.iter().chain(qd).copied().chain(d.to_array()).map(|x| format!("{x:e}")).collect::<Vec<_>>().join(" ");
        input.push('\n');
    }
    std::fs::write(dir.join("input.txt"), &input).unwrap();
    // Built with this test's crate: in deps/ when it was built as this test's dependency, in
    // the profile directory after `cargo build -p skyarm-capi`; the newer is this build's.
    let library = ["deps/libskyarm_capi.a", "libskyarm_capi.a"]
        .iter()
        .map(|p| target_dir().join(p))
        .filter_map(|p| std::fs::metadata(&p).and_then(|m| m.modified()).ok().map(|t| (t, p)))
        .max()
        .map(|(_, p)| p)
        .unwrap_or_else(|| panic!("no libskyarm_capi.a under {}", target_dir().display()));
    let exe = dir.join("check");
    run(Command::new("cc")
        .args(["-std=c11", "-Wall", "-Werror", "-O2", "-I"])
        .arg(&dir)
        .arg(root.join("capi/examples/check.c"))
        .arg(&library)
        .args(["-lpthread", "-ldl", "-lm", "-o"])
        .arg(&exe));
    let output = run(Command::new(&exe).arg(dir.join("input.txt")));

    let info = skyarm_sim::registry::find("tilthex_arm2").unwrap().info();
    let expected = skyarm_cli::eval::evaluate_generated(info, &states, false);
    let mut lines = output.lines();
    let mut next = |name: &str| -> Vec<f64> {
        let line = lines.next().unwrap_or_else(|| panic!("the C program stopped before {name}"));
        let mut words = line.split_whitespace();
        let tag = if name.starts_with("step") || name.starts_with("navigation") {
            format!("{} {}", words.next().unwrap(), words.next().unwrap())
        } else {
            words.next().unwrap().to_string()
        };
        assert_eq!(tag, name, "line {line:?}");
        words.map(|w| w.parse().unwrap()).collect()
    };
    let flat = |rows: &[Vec<f64>]| rows.concat();
    for (s, e) in expected.iter().enumerate() {
        let parts =
            [flat(&e.M), e.c.clone(), e.g.clone(), flat(&e.J), flat(&e.Jdot), flat(&e.Gw), e.pe.clone(), flat(&e.Re), e.nle.clone()];
        let all = parts[..8].concat();
        assert!(relative_error(&next("evaluate"), &all) <= 1e-12, "state {s}: evaluate");
        for (name, want) in [
            ("mass_matrix", &parts[0]),
            ("coriolis", &parts[1]),
            ("gravity", &parts[2]),
            ("nonlinear_effects", &parts[8]),
            ("jacobian", &parts[3]),
            ("jacobian_dot", &parts[4]),
            ("allocation", &parts[5]),
        ] {
            assert!(relative_error(&next(name), want) <= 1e-12, "state {s}: {name}");
        }
        assert!(relative_error(&next("end_effector"), &[parts[6].clone(), parts[7].clone()].concat()) <= 1e-12, "state {s}: end_effector");
    }
    let mut controller = Controller::<Model, f64, NQ, NU>::default();
    let mut out = Output::default();
    for (s, (q, qd, d)) in steps.iter().enumerate() {
        controller.set_landed(s < 20);
        controller.step(q, qd, d, &mut out).unwrap();
        let want: Vec<f64> = out.rotors.iter().chain(&out.tau).copied().collect();
        let got = next("step 0");
        assert!(relative_error(&got, &want) <= 1e-12, "step {s}: {got:?} vs {want:?}");
    }
    // The navigation filter: the same readings through the Rust filter of the C interface's size.
    let mut filter = Box::new(Navigation::<f64, { skyarm_capi::navigation::HISTORY }>::new(NavigationSettings::default()));
    for k in 0..=300i64 {
        if k % 10 == 3 {
            let taken = k - 3;
            let position = [0.001 * (taken % 5 - 2) as f64, -0.0005 * (taken % 3 - 1) as f64, 1.5];
            let outcome = filter.fix(&Fix { stamp_us: taken as u64 * 1000, position, attitude: [1.0, 0.0, 0.0, 0.0] });
            let status = if matches!(outcome, FixOutcome::Accepted(_)) { 0 } else { -1 };
            let (q, qd) = filter.base_state();
            let want: Vec<f64> = q.iter().chain(&qd).copied().collect();
            let got = next(&format!("navigation {status}"));
            assert!(relative_error(&got, &want) <= 1e-12, "fix at {k}: {got:?} vs {want:?}");
        }
        let gyro = [0.002 * (k % 7 - 3) as f64, -0.001 * (k % 5 - 2) as f64, 0.0005 * (k % 3 - 1) as f64];
        let accel = [0.01 * ((k % 4) as f64 - 1.5), -0.02 * (k % 3 - 1) as f64, 9.81 + 0.01 * ((k % 6) as f64 - 2.5)];
        filter.propagate(&Imu { stamp_us: (k as u64 + 1) * 1000, gyro, accel });
    }
    assert!(lines.next().is_none(), "the C program printed more than expected");
    let _ = std::fs::remove_dir_all(dir);
}
