//! The page's data against the reference on random specs: every frame's base pose, arm points
//! and end-effector pose are the forward kinematics of that row's `q` (to the page's rounding,
//! 1e-5), the clamped flags are the CSV's, a long run keeps every `stride`-th row, a diverged
//! run ends at its last finite row, and a model whose spec is not the run's is refused. The
//! URDF written for other viewers has the model's kinematics.

use std::fmt::Write as _;
use std::path::{Path, PathBuf};

use serde_json::Value;
use skyarm_replay::Recording;
use skyarm_spec::reference::Reference;
use skyarm_spec::sample::{Rng, random_spec_text, random_state};

fn dir(name: &str) -> PathBuf {
    let d = std::env::temp_dir().join(format!("skyarm-replay-page-{}-{name}", std::process::id()));
    let _ = std::fs::remove_dir_all(&d);
    std::fs::create_dir_all(&d).unwrap();
    d
}

fn run_json(model: &skyarm_spec::Model) -> String {
    format!(
        "{{\"label\":\"a test\",\"model\":\"{}\",\"spec_hash\":\"{:016x}\",\"seed\":7,\"k\":2.0,\"duration_s\":1.0,\"stop\":null,\"obstacles\":[{{\"center\":[1,0,1],\"radius\":0.25}}],\"scenario\":{{}}}}",
        model.name, model.hash
    )
}

/// A run of `rows` random states of `model` into `d`: returns each row's q and clamped flags.
fn write_run(d: &Path, model: &skyarm_spec::Model, rows: usize, rng: &mut Rng) -> (Vec<Vec<f64>>, Vec<Vec<bool>>) {
    let (nq, nu) = (model.nq(), model.nu());
    let mut csv = String::from("t,position_error,pd_x,pd_y,pd_z,pd_roll,pd_pitch,pd_yaw");
    (0..nq).for_each(|k| write!(csv, ",q{k}").unwrap());
    for k in 1..=nu {
        write!(csv, ",rotor{k}_rad_s,rotor{k}_cmd_rad_s,rotor{k}_clamped").unwrap();
    }
    csv.push('\n');
    let (mut qs, mut flags) = (Vec::new(), Vec::new());
    for r in 0..rows {
        let (q, _) = random_state(model, rng, 0.5, 1.0);
        write!(csv, "{:.4},0.001,0.1,0.2,1.3,0.1,-0.2,0.3", r as f64 * 0.002).unwrap();
        q.iter().for_each(|x| write!(csv, ",{x:e}").unwrap());
        let clamped: Vec<bool> = (0..nu).map(|_| rng.uniform() < 0.2).collect();
        clamped.iter().for_each(|&c| write!(csv, ",400,410.5,{}", u8::from(c)).unwrap());
        csv.push('\n');
        qs.push(q);
        flags.push(clamped);
    }
    std::fs::write(d.join("timeseries.csv"), csv).unwrap();
    std::fs::write(d.join("run.json"), run_json(model)).unwrap();
    (qs, flags)
}

/// The page's JSON data.
fn data_of(page: &str) -> Value {
    let start = page.find("id=\"skyarm-data\">").unwrap() + "id=\"skyarm-data\">".len();
    let end = start + page[start..].find("</script>").unwrap();
    serde_json::from_str(&page[start..end].replace("<\\/", "</")).unwrap()
}

fn numbers(v: &Value) -> Vec<f64> {
    v.as_array().unwrap().iter().map(|x| x.as_f64().unwrap()).collect()
}

#[test]
fn every_frame_is_the_forward_kinematics_of_its_row() {
    let mut rng = Rng::new(2027);
    for (case, joints) in [1, 3, 6].into_iter().enumerate() {
        let text = random_spec_text(&mut rng, &format!("replay_{case}"), joints);
        let model = skyarm_spec::parse_str(&text, "replay.yaml").unwrap();
        // Past MAX_FRAMES on the last case, so that the page keeps every second row.
        let rows = if case == 2 { skyarm_replay::MAX_FRAMES + 10 } else { 40 };
        let d = dir(&format!("fk{case}"));
        let (qs, flags) = write_run(&d, &model, rows, &mut rng);
        let rec = Recording::load(&d).unwrap();
        let data = data_of(&skyarm_replay::html(&model, &rec).unwrap());
        let stride = skyarm_replay::stride(rows);
        assert_eq!(stride, if case == 2 { 2 } else { 1 });
        let t = numbers(&data["t"]);
        assert_eq!(t.len(), rows.div_ceil(stride));
        let (base, chain, ee, clamped) = (numbers(&data["base"]), numbers(&data["chain"]), numbers(&data["ee"]), numbers(&data["clamped"]));
        let points = joints + 2;
        let mut reference = Reference::new(&model);
        for (f, row) in (0..rows).step_by(stride).enumerate() {
            let poses = reference.link_poses(&qs[row]).to_vec();
            let e = reference.end_effector(&qs[row]);
            let close = |got: &[f64], want: &[f64], what: &str| {
                for (g, w) in got.iter().zip(want) {
                    assert!((g - w).abs() <= 5.01e-6, "case {case}, row {row}: {what} {got:?} against {want:?}");
                }
            };
            close(&base[12 * f..12 * f + 3], &poses[5].pos.0, "base position");
            close(&base[12 * f + 3..12 * f + 12], poses[5].rot.0.as_flattened(), "base rotation");
            close(&chain[3 * (points * f + points - 1)..3 * (points * f + points)], &e.pos.0, "end effector");
            close(&ee[9 * f..9 * f + 9], e.rot.0.as_flattened(), "end-effector rotation");
            for k in 0..joints {
                close(&chain[3 * (points * f + 1 + k)..3 * (points * f + 2 + k)], &poses[6 + k].pos.0, "joint frame");
            }
            let want: Vec<f64> = flags[row].iter().map(|&c| f64::from(u8::from(c))).collect();
            assert_eq!(clamped[model.nu() * f..model.nu() * (f + 1)], want[..], "case {case}, row {row}: clamped flags");
        }
        assert_eq!(data["obstacles"][0]["radius"], 0.25);
        assert_eq!(data["meta"]["seed"], "7");
    }
}

#[test]
fn a_diverged_run_ends_at_its_last_finite_row_and_a_changed_spec_is_refused() {
    let mut rng = Rng::new(11);
    let model = skyarm_spec::parse_str(&random_spec_text(&mut rng, "replay_nan", 2), "replay.yaml").unwrap();
    let d = dir("nan");
    write_run(&d, &model, 30, &mut rng);
    let path = d.join("timeseries.csv");
    let text = std::fs::read_to_string(&path).unwrap();
    let mut lines: Vec<String> = text.lines().map(String::from).collect();
    let q0 = lines[0].split(',').position(|c| c == "q0").unwrap();
    for line in lines.iter_mut().skip(21) {
        let mut cells: Vec<&str> = line.split(',').collect();
        cells[q0] = "NaN";
        *line = cells.join(",");
    }
    std::fs::write(&path, lines.join("\n") + "\n").unwrap();
    let rec = Recording::load(&d).unwrap();
    let data = data_of(&skyarm_replay::html(&model, &rec).unwrap());
    assert_eq!(numbers(&data["t"]).len(), 20, "rows 1-20 are finite");
    assert_eq!(data["meta"]["finite_samples"], 20);

    let other = skyarm_spec::parse_str(&random_spec_text(&mut rng, "replay_nan", 2), "replay.yaml").unwrap();
    let refused = skyarm_replay::html(&other, &rec).err().unwrap();
    assert!(refused.contains("run.json: the run flew `replay_nan` with spec hash"), "{refused}");
}

#[test]
fn the_urdf_has_the_models_kinematics() {
    let mut rng = Rng::new(5);
    let model = skyarm_spec::parse_str(&random_spec_text(&mut rng, "replay_urdf", 4), "replay.yaml").unwrap();
    let d = dir("urdf");
    let (qs, _) = write_run(&d, &model, 5, &mut rng);
    let rec = Recording::load(&d).unwrap();
    let out = d.join("urdf");
    let [urdf, states] = skyarm_replay::write_urdf(&model, &rec, &out).unwrap();
    // Read back through a spec that flies it: the same end effector at every row's q.
    let spec = skyarm_spec::export::spec_with_urdf(&model, "replay_urdf_back", urdf.file_name().unwrap().to_str().unwrap());
    let spec_path = out.join("back.yaml");
    std::fs::write(&spec_path, spec).unwrap();
    let back = skyarm_spec::load(spec_path.to_str().unwrap()).unwrap();
    let (mut a, mut b) = (Reference::new(&model), Reference::new(&back));
    for q in &qs {
        let (pa, pb) = (a.end_effector(q), b.end_effector(q));
        assert!((pa.pos - pb.pos).norm() < 1e-12, "{:?} against {:?}", pa.pos, pb.pos);
    }
    for k in 1..=model.nu() {
        assert!(std::fs::read_to_string(&urdf).unwrap().contains(&format!("<link name=\"rotor{k}\"/>")));
    }
    let csv = std::fs::read_to_string(states).unwrap();
    let header = csv.lines().next().unwrap();
    let names: Vec<&str> = model.joints.iter().map(|j| j.name.as_str()).collect();
    assert_eq!(header, format!("t,base_x,base_y,base_z,base_qw,base_qx,base_qy,base_qz,{}", names.join(",")));
    assert_eq!(csv.lines().count(), 6);
}
