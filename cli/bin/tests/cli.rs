//! The command line on bad input: a one-line cause naming the culprit and a non-zero exit
//! code, never a panic. (Spec errors are covered in model-spec's corpus; here the files,
//! model names and STATES.json the CLI reads itself.)

use std::path::PathBuf;
use std::process::Command;

fn skyarm(args: &[&str]) -> (i32, String, String) {
    let out = Command::new(env!("CARGO_BIN_EXE_skyarm")).args(args).output().expect("run skyarm");
    (out.status.code().unwrap_or(-1), String::from_utf8_lossy(&out.stdout).into_owned(), String::from_utf8_lossy(&out.stderr).into_owned())
}

fn scratch(name: &str, contents: &[u8]) -> PathBuf {
    let dir = std::env::temp_dir().join(format!("skyarm-cli-{}", std::process::id()));
    std::fs::create_dir_all(&dir).unwrap();
    let path = dir.join(name);
    std::fs::write(&path, contents).unwrap();
    path
}

fn models() -> String {
    concat!(env!("CARGO_MANIFEST_DIR"), "/../../model-spec/models").to_string()
}

/// Every number of a JSON value, depth first (matrices row by row).
fn numbers(v: &serde_json::Value) -> Vec<f64> {
    match v {
        serde_json::Value::Array(items) => items.iter().flat_map(numbers).collect(),
        x => vec![x.as_f64().unwrap()],
    }
}

/// The max-norm difference of two JSON arrays of numbers over `want`'s max norm (`what`
/// names them if their lengths differ).
fn relative(got: &serde_json::Value, want: &serde_json::Value, what: &str) -> f64 {
    let (x, y) = (numbers(got), numbers(want));
    assert_eq!(x.len(), y.len(), "{what}: lengths");
    let scale = y.iter().fold(1e-300f64, |m, v| m.max(v.abs()));
    x.iter().zip(&y).fold(0.0f64, |m, (p, q)| m.max((p - q).abs())) / scale
}

fn refuses(args: &[&str], cause: &str) {
    let (code, _, err) = skyarm(args);
    assert_ne!(code, 0, "{args:?} succeeded");
    assert!(!err.contains("panicked"), "{args:?} panicked: {err}");
    assert_eq!(err.trim_end().lines().count(), 1, "{args:?}: expected one line, got:\n{err}");
    assert!(err.contains(cause), "{args:?}: {err:?} lacks {cause:?}");
}

#[test]
fn missing_directory_and_binary_files_are_refused_in_one_line() {
    refuses(&["check", "/nonexistent/model.yaml"], "/nonexistent/model.yaml");
    let dir = models();
    refuses(&["check", &dir], "directory");
    let binary = scratch("binary.yaml", &[0xff, 0xfe, 0x00, 0x80]);
    refuses(&["check", binary.to_str().unwrap()], "UTF-8");
}

#[test]
fn unknown_model_names_list_the_known_ones() {
    let states = scratch("one.json", br#"[{"q": [0,0,0,0,0,0,0,0], "qd": [0,0,0,0,0,0,0,0]}]"#);
    refuses(&["eval", "--model", "nosuch", "--states", states.to_str().unwrap()], "tilthex_arm2");
    refuses(&["bench", "--model", "nosuch"], "unknown model");
}

#[test]
fn malformed_states_are_refused_with_the_cause() {
    let spec = format!("{}/tilthex_arm2.yaml", models());
    let cases: [(&str, &[u8], &str); 5] = [
        ("short.json", br#"[{"q": [0,0,0], "qd": [0,0,0,0,0,0,0,0]}]"#, "`q` has 3 entries"),
        ("text.json", br#"[{"q": ["a",0,0,0,0,0,0,0], "qd": [0,0,0,0,0,0,0,0]}]"#, "not a list"),
        ("object.json", br#"{"q": []}"#, "not a list"),
        ("broken.json", b"[{", "not a list"),
        ("extra.json", br#"[{"q": [0,0,0,0,0,0,0,0], "qd": [0,0,0,0,0,0,0,0], "qddd": []}]"#, "not a list"),
    ];
    for (name, body, cause) in cases {
        let path = scratch(name, body);
        refuses(&["eval", "--spec", &spec, "--states", path.to_str().unwrap()], cause);
        refuses(&["eval", "--model", "tilthex_arm2", "--states", path.to_str().unwrap()], cause);
    }
    refuses(&["eval", "--spec", &spec, "--states", "/nonexistent/states.json"], "/nonexistent/states.json");
}

#[test]
fn bad_scenarios_and_arguments_are_refused() {
    let scenario = scratch("bad.yaml", b"sim_dt: -1.0\n");
    refuses(&["experiment", "1", "--scenario", scenario.to_str().unwrap()], "sim_dt");
    let unknown = scratch("unknown.yaml", b"colour: red\n");
    refuses(&["experiment", "1", "--scenario", unknown.to_str().unwrap()], "unknown field");
    refuses(&["montecarlo", "--trials", "0"], "--trials");
    refuses(&["montecarlo", "--k", "1,nan"], "--k");
    refuses(&["montecarlo", "--trials", "5", "--replay", "5"], "--replay 5");
    // Magnitudes outside their physical range, in the simulation and in the controller.
    for (body, field) in [
        ("errors: {rotor_placement: 1.0e9}\n", "errors.rotor_placement"),
        ("motion_capture_latency: 2.0\n", "motion_capture_latency"),
        ("velocity_filter_cutoff: 1000.0\n", "velocity_filter_cutoff"),
        ("controller: {gains: {position: -3.0}}\n", "controller.gains.position"),
        ("controller: {observer: {bandwidth: 1.0e6}}\n", "controller.observer.bandwidth"),
        ("velocity_filter_cutoff: 20.0\nimu: {rate: 50.0}\n", "imu.rate"),
        ("velocity_filter_cutoff: 20.0\nimu: {rate: 300.0}\n", "whole number of integration steps"),
        ("velocity_filter_cutoff: 20.0\nimu: {gyro_noise_density: -1.0}\n", "imu.gyro_noise_density"),
        ("velocity_filter_cutoff: 20.0\nimu: {position: [0.0, 2.0, 0.0]}\n", "imu.position[1]"),
        ("imu: {}\n", "velocity_filter_cutoff must be above 0"),
        ("velocity_filter_cutoff: 20.0\nmotion_capture_latency: 0.09\nimu: {}\n", "history covers"),
        ("motion_capture_rate: 5000.0\n", "motion_capture_rate"),
    ] {
        let path = scratch("range.yaml", body.as_bytes());
        refuses(&["montecarlo", "--trials", "1", "--scenario", path.to_str().unwrap()], field);
    }
    let typo = scratch("typo.yaml", b"controller: {rotor_lead: {time_constnat: 0.02}}\n");
    refuses(&["montecarlo", "--trials", "1", "--scenario", typo.to_str().unwrap()], "unknown field");
    refuses(&["montecarlo", "--k", "25"], "--k");
}

/// Every study model (specs nobody tuned on, some without an upper rotor bound) holds two
/// trials at k = 1 with the shipped controller: a law that breaks on a model it was not
/// tuned on (a non-finite first step, a loss at hover) fails here.
#[test]
fn every_study_model_flies_at_k_1() {
    let out = std::env::temp_dir().join(format!("skyarm-cli-study-models-{}", std::process::id()));
    let models = skyarm_cli::study_models();
    assert!(!models.is_empty());
    for name in models.iter().map(|m| m.info().name) {
        let (code, stdout, err) = skyarm(&["montecarlo", "--model", name, "--trials", "2", "--k", "1", "--out", out.to_str().unwrap()]);
        assert_eq!(code, 0, "{name}: {err}");
        let line = stdout.lines().find(|l| l.contains("unstable of")).unwrap_or_else(|| panic!("{name}: {stdout}"));
        let after = line.split(':').nth(1).unwrap_or("").trim_start();
        assert!(after.starts_with("0 unstable of"), "{name}: {line}");
    }
}

/// The shipped scenarios load and fly (one trial each), the ablations write their summary
/// with every documented key, and the experiments fly another model.
#[test]
fn shipped_scenarios_ablations_and_experiments_on_any_model_run() {
    let root = concat!(env!("CARGO_MANIFEST_DIR"), "/../..");
    let out = std::env::temp_dir().join(format!("skyarm-cli-runs-{}", std::process::id()));
    let out = out.to_str().unwrap();
    for scenario in ["full_uncertainty.yaml", "full_uncertainty_differentiated.yaml", "paper_controller.yaml", "rotors_misplaced.yaml"] {
        let path = format!("{root}/scenarios/{scenario}");
        let (code, stdout, err) = skyarm(&["montecarlo", "--trials", "1", "--k", "1", "--scenario", &path, "--out", out]);
        assert_eq!(code, 0, "{scenario}: {err}");
        assert!(stdout.contains("unstable of   1"), "{scenario}: {stdout}");
    }
    let (code, _, err) = skyarm(&["ablate", "--trials", "1", "--out", out]);
    assert_eq!(code, 0, "{err}");
    let text = std::fs::read_to_string(format!("{out}/ablations/summary.json")).unwrap();
    let summary: serde_json::Value = serde_json::from_str(&text).unwrap();
    let rows = summary["studies"].as_array().unwrap();
    assert_eq!(rows.len(), 2 * skyarm_sim::experiments::ablate::VARIANTS.len(), "two studies of every variant");
    for key in ["study", "variant", "trials", "unstable", "median_rms_m"] {
        assert!(rows.iter().all(|r| r.get(key).is_some()), "key {key}");
    }
    for number in ["1", "2"] {
        let (code, stdout, err) = skyarm(&["experiment", number, "--model", "tilthex_arm4", "--out", out]);
        assert_eq!(code, 0, "experiment {number}: {err}");
        assert!(stdout.contains("max_position_error_m"), "{stdout}");
        assert!(std::path::Path::new(&format!("{out}/experiment{number}/replay.html")).is_file(), "experiment {number} writes its replay");
    }
    replays_and_refusals(&format!("{out}/experiment2"));
    let _ = std::fs::remove_dir_all(out);
}

/// `skyarm replay` on an experiment's directory (a page, a URDF and joint states), and its
/// refusals: no directory, no run.json, a malformed run.json (by line and column), a time
/// series with a bad cell (by line and column name), a model the binary does not have.
fn replays_and_refusals(run: &str) {
    let page = format!("{run}/page.html");
    let urdf = format!("{run}/urdf");
    let (code, stdout, err) = skyarm(&["replay", run, "-o", &page, "--urdf-out", &urdf]);
    assert_eq!(code, 0, "{err}");
    assert_eq!(stdout.lines().count(), 3, "{stdout}");
    let html = std::fs::read_to_string(&page).unwrap();
    assert!(html.starts_with("<!doctype html>") && html.contains("id=\"skyarm-data\""));
    assert!(std::fs::read_to_string(format!("{urdf}/tilthex_arm4.urdf")).unwrap().contains("<link name=\"rotor6\"/>"));
    refuses(&["replay", "/nonexistent/run"], "/nonexistent/run: not a directory");
    let copy = |name: &str, edit: &dyn Fn(String) -> String| {
        let dir = scratch("replays", b"").with_extension("d").join(name);
        std::fs::create_dir_all(&dir).unwrap();
        for file in ["run.json", "timeseries.csv"] {
            std::fs::write(dir.join(file), std::fs::read_to_string(format!("{run}/{file}")).unwrap()).unwrap();
        }
        let json = dir.join("run.json");
        std::fs::write(&json, edit(std::fs::read_to_string(&json).unwrap())).unwrap();
        dir.to_str().unwrap().to_string()
    };
    let none = copy("no_run_json", &|s| s);
    std::fs::remove_file(format!("{none}/run.json")).unwrap();
    refuses(&["replay", &none], "run.json");
    refuses(&["replay", &copy("bad_run_json", &|s| s.replacen("\"seed\"", "\"seed\" 1,", 1))], "run.json:");
    refuses(&["replay", &copy("other_model", &|s| s.replace("\"tilthex_arm4\"", "\"no_such_model\""))], "no_such_model");
    let bad_cell = copy("bad_cell", &|s| s);
    let csv = format!("{bad_cell}/timeseries.csv");
    let text = std::fs::read_to_string(&csv).unwrap();
    let mut lines: Vec<String> = text.lines().map(String::from).collect();
    let mut cells: Vec<&str> = lines[3].split(',').collect();
    cells[1] = "oops";
    lines[3] = cells.join(",");
    std::fs::write(&csv, lines.join("\n")).unwrap();
    refuses(&["replay", &bad_cell], "timeseries.csv:4: column `pe_x`: `oops` is not a number");
}

/// `eval --spec` (the reference) and `eval --model` (the kernels) agree, for a DH model and
/// for the model from a URDF (its file read by `--spec`, its compiled-in text by `--model`).
#[test]
fn eval_by_spec_and_by_model_agree() {
    for name in ["tilthex_arm4", "tilthex_arm7_urdf"] {
        let spec = format!("{}/{name}.yaml", models());
        let nq = skyarm_spec::load(&spec).unwrap().nq();
        let q: Vec<String> = (0..nq).map(|k| format!("{}", 0.1 + 0.13 * k as f64 - 0.5 * (k % 3) as f64)).collect();
        let qd: Vec<String> = (0..nq).map(|k| format!("{}", 0.4 - 0.21 * k as f64 + 0.3 * (k % 2) as f64)).collect();
        let text = format!("[{{\"q\": [{}], \"qd\": [{}]}}]", q.join(","), qd.join(","));
        let states = scratch(&format!("{name}.json"), text.as_bytes());
        let (c1, a, _) = skyarm(&["eval", "--spec", &spec, "--states", states.to_str().unwrap()]);
        let (c2, b, _) = skyarm(&["eval", "--model", name, "--states", states.to_str().unwrap()]);
        assert_eq!((c1, c2), (0, 0), "{name}");
        let (a, b): (serde_json::Value, serde_json::Value) = (serde_json::from_str(&a).unwrap(), serde_json::from_str(&b).unwrap());
        for key in ["M", "c", "g", "J", "Jdot", "Gw", "pe", "Re"] {
            let err = relative(&b[0][key], &a[0][key], &format!("{name} {key}"));
            assert!(err < 1e-12, "{name} {key}: {err:e}");
        }
    }
}

/// `eval --derivatives --model` (the generated kernels) equals `--spec` (the reference's dual
/// numbers) to 1e-9, as issue #17 asks (round-off through M^-1; tests/tests/derivatives.rs
/// has 1,000 states per model).
#[test]
fn eval_derivatives_by_spec_and_by_model_agree() {
    let name = "tilthex_arm4";
    let spec = format!("{}/{name}.yaml", models());
    let model = skyarm_spec::load(&spec).unwrap();
    let (nq, nw) = (model.nq(), model.nu() + model.joints.len());
    let list = |n: usize, f: &dyn Fn(usize) -> f64| (0..n).map(|k| format!("{}", f(k))).collect::<Vec<_>>().join(",");
    let hover = model.total_mass() * model.gravity.norm() / (model.k_f * model.nu() as f64);
    let text = format!(
        "[{{\"q\": [{}], \"qd\": [{}], \"qdd\": [{}], \"w\": [{}]}}]",
        list(nq, &|k| 0.1 + 0.13 * k as f64 - 0.5 * (k % 3) as f64),
        list(nq, &|k| 0.4 - 0.21 * k as f64 + 0.3 * (k % 2) as f64),
        list(nq, &|k| 1.5 - 0.4 * k as f64),
        list(nw, &|k| if k < model.nu() { hover * (0.7 + 0.1 * k as f64) } else { 0.2 - 0.1 * k as f64 }),
    );
    let states = scratch("derivative_state.json", text.as_bytes());
    let (c1, a, e1) = skyarm(&["eval", "--derivatives", "--spec", &spec, "--states", states.to_str().unwrap()]);
    let (c2, b, e2) = skyarm(&["eval", "--derivatives", "--model", name, "--states", states.to_str().unwrap()]);
    assert_eq!((c1, c2), (0, 0), "{e1}{e2}");
    let (a, b): (serde_json::Value, serde_json::Value) = (serde_json::from_str(&a).unwrap(), serde_json::from_str(&b).unwrap());
    for key in ["M", "nle", "dtau_dq", "dtau_dqd", "qdd_fd", "dqdd_dq", "dqdd_dqd", "dqdd_dw"] {
        let err = relative(&b[0][key], &a[0][key], key);
        assert!(err < 1e-9, "{key}: {err:e}");
    }
}

#[test]
fn bench_json_has_the_documented_keys() {
    let (code, out, err) = skyarm(&["bench", "--model", "tilthex_arm2", "--json", "--states", "20", "--rounds", "1"]);
    assert_eq!(code, 0, "{err}");
    let v: serde_json::Value = serde_json::from_str(&out).unwrap();
    for key in
        ["model", "nq", "nu", "states", "generated_f64", "generated_f32", "numeric", "controller_step", "sim_step", "codegen_ms", "ops"]
    {
        assert!(v.get(key).is_some(), "missing {key}");
    }
    for group in ["generated_f64", "generated_f32", "numeric"] {
        for q in ["M", "c", "g", "J", "Jdot", "Gw", "all"] {
            let t = v[group][q].as_f64().unwrap();
            assert!(t.is_finite() && t > 0.0, "{group}.{q} = {t}");
        }
    }
    assert!(v["ops"]["mass_matrix"]["after"]["mul"].as_f64().unwrap() > 0.0);
    // The closed-loop flight is flown on a shipped model and stays within the rotor bounds.
    assert!(v["controller_step_flight_error"].is_null(), "{}", v["controller_step_flight_error"]);
    let flight = v["controller_step_flight"].as_f64().unwrap();
    assert!(flight.is_finite() && flight > 0.0, "controller_step_flight = {flight}");
    assert_eq!(v["controller_step_flight_bounded_fraction"].as_f64(), Some(0.0));
    // tilthex_arm2 has no derivative kernels: their figures are null.
    assert!(v["generated_f64"]["rnea_derivatives"].is_null());
    // The batched figures (a binary with `--features batched`, as `cargo test --workspace`
    // builds it), or the note saying why there are none.
    if v["batched_f64"].is_null() {
        assert!(v["batched_note"].as_str().unwrap().contains("--features batched"));
    } else {
        for (group, lanes) in [("batched_f64", [4, 8]), ("batched_f32", [8, 16])] {
            assert!(lanes.contains(&v[group]["lanes"].as_u64().unwrap()), "{group}.lanes");
            for q in ["all", "M", "nle", "J"] {
                let t = v[group][q].as_f64().unwrap();
                assert!(t.is_finite() && t > 0.0, "{group}.{q} = {t}");
            }
        }
    }
    // The fused figures: null in a binary without `--features fused` (or on a CPU without
    // FMA), every time and speedup positive in one with them.
    if !v["fused"].is_null() {
        for group in ["fused_f64", "fused_f32", "speedup_f64", "speedup_f32"] {
            for q in ["M", "c", "g", "nle", "J", "Jdot", "Gw", "all"] {
                let t = v["fused"][group][q].as_f64().unwrap();
                assert!(t.is_finite() && t > 0.0, "fused.{group}.{q} = {t}");
            }
        }
    }
}

/// A model with derivative kernels times them against the reference's and counts them.
#[test]
fn bench_json_has_the_derivative_kernels() {
    let (code, out, err) = skyarm(&["bench", "--model", "tilthex_arm4", "--json", "--states", "20", "--rounds", "1"]);
    assert_eq!(code, 0, "{err}");
    let v: serde_json::Value = serde_json::from_str(&out).unwrap();
    for group in ["generated_f64", "generated_f32", "numeric"] {
        for q in ["rnea_derivatives", "forward_dynamics_derivatives", "linearize"] {
            let t = v[group][q].as_f64().unwrap();
            assert!(t.is_finite() && t > 0.0, "{group}.{q} = {t}");
        }
    }
    for q in ["rnea_derivatives", "forward_dynamics_derivatives", "linearize"] {
        assert!(v["ops"][q]["after"]["mul"].as_f64().unwrap() > 0.0, "ops.{q}");
    }
}

#[test]
fn bad_shards_and_merges_are_refused_in_one_line() {
    refuses(&["montecarlo", "--trials", "1", "--k", "1", "--shard", "0/3"], "1 <= I <= N");
    refuses(&["montecarlo", "--trials", "1", "--k", "1", "--shard", "4/3"], "1 <= I <= N");
    refuses(&["merge", "/nonexistent/shard"], "not a shard of a study");
    let bad = scratch("config.json", b"{\"hash\": 1}");
    refuses(&["merge", bad.parent().unwrap().to_str().unwrap()], "config.json");
}

/// `eval --derivatives --spec` keeps every key of `eval` and adds the derivatives, equal to
/// Pinocchio's on the golden states (the reference's own test is in
/// model-spec/tests/derivatives.rs); `--model` of a model without derivative kernels says
/// how to get them.
#[test]
fn eval_derivatives_by_spec_match_the_golden_values() {
    let golden = concat!(env!("CARGO_MANIFEST_DIR"), "/../../tests/golden");
    let states = format!("{golden}/derivative_states.json");
    let (code, out, err) = skyarm(&["eval", "--derivatives", "--spec", &format!("{golden}/golden_arm2.yaml"), "--states", &states]);
    assert_eq!(code, 0, "{err}");
    let got: serde_json::Value = serde_json::from_str(&out).unwrap();
    let want: serde_json::Value =
        serde_json::from_str(&std::fs::read_to_string(format!("{golden}/derivative_expected.json")).unwrap()).unwrap();
    for (i, expected) in want.as_array().unwrap().iter().enumerate() {
        for key in ["M", "c", "g", "J", "Jdot", "Gw", "pe", "Re", "nle"] {
            assert!(got[i].get(key).is_some(), "state {i}: {key} missing");
        }
        for (key, value) in expected.as_object().unwrap() {
            let e = relative(&got[i][key], value, &format!("state {i}, {key}"));
            assert!(e <= 1e-11, "state {i}, {key}: {e:e}");
        }
    }
    refuses(&["eval", "--derivatives", "--model", "tilthex_arm2", "--states", &states], "kernels: {derivatives: true}");
    let plain = scratch("plain.json", br#"[{"q": [0,0,0,0,0,0,0,0], "qd": [0,0,0,0,0,0,0,0]}]"#);
    refuses(
        &["eval", "--derivatives", "--spec", &format!("{golden}/golden_arm2.yaml"), "--states", plain.to_str().unwrap()],
        "`qdd` has 0 entries",
    );
}

/// `skyarm margins --json` has the documented keys, every margin below its range or absent
/// with a reason; a scenario the linearisation cannot take and an unknown variant are refused.
#[test]
fn margins_json_has_the_documented_keys() {
    let (code, out, err) = skyarm(&["margins", "--model", "tilthex_arm2", "--json"]);
    assert_eq!(code, 0, "{err}");
    let v: serde_json::Value = serde_json::from_str(&out).unwrap();
    let rho = v["spectral_radius"].as_f64().unwrap();
    assert!(rho > 0.9 && rho < 1.0, "the shipped controller hovers: {rho}");
    assert!(!v["modes"].as_array().unwrap().is_empty());
    let margins = v["margins"].as_array().unwrap();
    assert!(margins.len() >= 12);
    for m in margins {
        let (kind, limited_by) = (m["kind"].as_str().unwrap(), m["limited_by"].as_str().unwrap());
        assert!(m["unit"].is_string() && !limited_by.is_empty(), "{m}");
        match m["value"].as_f64() {
            // A time constant and a delay are reported as reached (the nominal 25 ms and 4 ms on).
            Some(value) => assert!(value > 0.0 && value <= m["range"].as_f64().unwrap() + 0.03, "{kind}: {value}"),
            None => assert!(limited_by.starts_with("stable over the whole range"), "{kind}: {limited_by}"),
        }
    }
    refuses(&["margins", "--model", "tilthex_arm2", "--variant", "nosuch"], "not one of all, shipped");
    refuses(&["margins", "--model", "tilthex_arm2", "--variant", "take_off"], "not the loop at hover");
}

#[test]
fn control_steps_the_law_and_refuses_bad_steps() {
    // At rest at the state's own end effector: the law holds hover, every rotor within bounds.
    let (_, pose, _) = skyarm(&[
        "eval",
        "--model",
        "tilthex_arm2",
        "--states",
        scratch("rest.json", b"[{\"q\": [0,0,1,0,0,0,0.2,-0.4], \"qd\": [0,0,0,0,0,0,0,0]}]").to_str().unwrap(),
    ]);
    let pose: serde_json::Value = serde_json::from_str(&pose).expect("eval's JSON");
    let desired = serde_json::json!({"position": pose[0]["pe"], "rotation": pose[0]["Re"]});
    let step = serde_json::json!({"q": [0, 0, 1, 0, 0, 0, 0.2, -0.4], "qd": [0, 0, 0, 0, 0, 0, 0, 0], "desired": desired});
    let file = serde_json::json!({"settings": {"null_damping": 20.0}, "steps": [step, step]});
    let path = scratch("steps.json", file.to_string().as_bytes());
    let (code, out, err) = skyarm(&["control", "--model", "tilthex_arm2", "--steps", path.to_str().unwrap()]);
    assert_eq!(code, 0, "{err}");
    let steps: serde_json::Value = serde_json::from_str(&out).expect("control's JSON");
    assert_eq!(steps.as_array().map(Vec::len), Some(2));
    let rotors = numbers(&steps[0]["rotors"]);
    assert!(rotors.len() == 6 && rotors.iter().all(|&u| u > 1.0e4 && u < 4.77e5), "{rotors:?}");
    assert_eq!(steps[0]["clearance"], "inf", "no obstacle: an infinite clearance, named");
    let short = serde_json::json!({"steps": [{"q": [0, 0, 1], "qd": [0, 0, 0], "desired": desired}]});
    refuses(
        &["control", "--model", "tilthex_arm2", "--steps", scratch("short.json", short.to_string().as_bytes()).to_str().unwrap()],
        "q and qd need 8 entries",
    );
    let unknown = serde_json::json!({"settings": {"gainz": 1}, "steps": []});
    refuses(
        &["control", "--model", "tilthex_arm2", "--steps", scratch("unknown.json", unknown.to_string().as_bytes()).to_str().unwrap()],
        "unknown field",
    );
}

/// A reader that closes the pipe early (`skyarm gen SPEC | head`) ends the program without a
/// panic. The generated module (hundreds of KB) outgrows the pipe's buffer, so the write
/// still under way meets the closed pipe.
#[test]
fn a_pipe_closed_early_is_not_a_panic() {
    use std::io::Read;
    use std::process::Stdio;
    let spec = concat!(env!("CARGO_MANIFEST_DIR"), "/../../model-spec/models/tilthex_arm4.yaml");
    let mut child = Command::new(env!("CARGO_BIN_EXE_skyarm"))
        .args(["gen", spec])
        .stdout(Stdio::piped())
        .stderr(Stdio::piped())
        .spawn()
        .expect("run skyarm");
    let mut first = [0u8; 16];
    child.stdout.take().expect("its stdout").read_exact(&mut first).expect("the module's first bytes");
    let out = child.wait_with_output().expect("skyarm ends");
    let stderr = String::from_utf8_lossy(&out.stderr);
    assert!(!stderr.contains("panicked") && out.status.code() != Some(101), "{:?}: {stderr}", out.status);
}
