use skyarm_sim::Scenario;
use skyarm_sim::experiments::setup::{RunOptions, bent_arm, configured, model, start_state};
use skyarm_sim::margins::Hover;
fn main() {
    skyarm_sim::install_compiled_models!(skyarm_generated);
    let name = std::env::args().nth(1).unwrap_or("tilthex_arm2".into());
    let p = model(&name).unwrap();
    let q0 = start_state(&p.model, 1.5, &bent_arm(&p.model));
    let scenario =
        Scenario { sensor_noise: false, actuation_noise: false, quantization: false, parameter_errors: false, ..Scenario::default() };
    let (law, _) = configured(&p, &RunOptions::new(scenario.clone()));
    let hover = Hover { nominal: &p.model, law, scenario, plant: p.model.clone(), com: [0.0; 3], rotor_time_constants: None, q0 };
    let t = std::time::Instant::now();
    let lin = hover.linearize().unwrap();
    println!(
        "rho {} states {} residual {:e} newton {} in {:?}",
        lin.spectral_radius,
        lin.states,
        lin.residual,
        lin.newton_steps,
        t.elapsed()
    );
    for m in &lin.modes {
        println!("  {:?}", m);
    }
    if let Ok(v) = std::env::var("FLY") {
        let m: f64 = v.parse().unwrap();
        let h = skyarm_sim::margins::ErrorKind::CenterOfMass(0, 1).apply(&hover, m);
        let (qs, stop) = h.fly(20.0);
        for (i, q) in qs.iter().enumerate().step_by(50) {
            println!("{:.2} {:?}", i as f64 * 0.002, q.iter().map(|x| (x * 1e4).round() / 1e4).collect::<Vec<_>>());
        }
        println!("{stop:?}");
        return;
    }
    if let Ok(list) = std::env::var("PROBE") {
        for v in list.split(',') {
            let m: f64 = v.parse().unwrap();
            let h = skyarm_sim::margins::ErrorKind::CenterOfMass(0, 1).apply(&hover, m);
            match h.linearize() {
                Ok(l) => println!(
                    "com x {m}: rho {} newton {} residual {:e} {:?}",
                    l.spectral_radius,
                    l.newton_steps,
                    l.residual,
                    l.modes.first().map(|m| m.describe())
                ),
                Err(e) => println!("com x {m}: {e}"),
            }
        }
        return;
    }
    let t = std::time::Instant::now();
    let kinds = skyarm_sim::margins::ErrorKind::all(p.model.joints.len(), 0);
    for m in skyarm_sim::margins::margins(&hover, &kinds, std::env::var("THREADS").map_or(2, |t| t.parse().unwrap())) {
        println!("{} {:?} from rest {:?} {} ({})", m.kind, m.value, m.from_rest, m.unit, m.limited_by);
    }
    println!("margins in {:?}", t.elapsed());
}
#[allow(dead_code)]
fn unused() {}
