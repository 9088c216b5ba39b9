//! The replay page in a real browser: Chromium headless with WebGL on SwiftShader (`.ci/run`
//! installs Debian's `chromium` and runs this test with `--ignored`; `SKYARM_CHROMIUM` names
//! another binary). No golden screenshot (Chromium's rasterisation changes between versions):
//! the checks are geometric. The page reports its camera (`#skyarm-probe`); this test projects
//! the base's position, read from the run's own CSV, through it and finds the base's colour
//! there, at three times set through the page's hook (`#t=`, `window.skyarm.setTime`); it
//! finds the clamped colour at a rotor the CSV marks clamped and nowhere in a frame where none
//! is; with the camera following the base, the base is at the view's centre; and it fails on
//! any console message but the renderer's deprecation notice.
//!
//! The colours are shaded: a surface's pixel is its colour times a light factor in
//! [0.55, 1] (viewer.js's shader), within 12 levels for antialiasing and rounding.

use std::path::{Path, PathBuf};
use std::process::Command;

use serde_json::Value;
use skyarm_spec::linalg::{Mat3, Vec3};

const WINDOW: (u32, u32) = (1280, 800);

fn chromium() -> String {
    if let Ok(path) = std::env::var("SKYARM_CHROMIUM") {
        return path;
    }
    for name in ["chromium", "chromium-browser", "google-chrome"] {
        if Command::new("sh").args(["-c", &format!("command -v {name}")]).output().is_ok_and(|o| o.status.success()) {
            return name.into();
        }
    }
    panic!("no Chromium: apt-get install chromium (or set SKYARM_CHROMIUM)");
}

/// Chromium on `page#hash` with `mode` (`--dump-dom` or `--screenshot=FILE`): stdout, and the
/// console lines of stderr.
fn browse(page: &Path, hash: &str, mode: &str) -> (String, Vec<String>) {
    // The page laid out at the window's size: a headless window's viewport is smaller than the
    // window until a screenshot resizes it.
    let url = format!("file://{}#{hash}&size={}x{}", page.canonicalize().unwrap().display(), WINDOW.0, WINDOW.1);
    let out = Command::new(chromium())
        .args(["--headless", "--no-sandbox", "--use-angle=swiftshader", "--enable-unsafe-swiftshader", "--hide-scrollbars"])
        .args(["--enable-logging=stderr", "--v=0", &format!("--window-size={},{}", WINDOW.0, WINDOW.1), mode, &url])
        .output()
        .expect("Chromium runs");
    assert!(out.status.success(), "chromium {mode} {url}: {}", String::from_utf8_lossy(&out.stderr));
    let console = String::from_utf8_lossy(&out.stderr).lines().filter(|l| l.contains(":CONSOLE")).map(str::to_string).collect();
    (String::from_utf8_lossy(&out.stdout).into_owned(), console)
}

/// The page's probe after it set time `t` (`#t=T` then `extra`).
fn probe(page: &Path, t: f64) -> Value {
    probe_with(page, t, "")
}

fn probe_with(page: &Path, t: f64, extra: &str) -> Value {
    let (dom, console) = browse(page, &format!("t={t}{extra}"), "--dump-dom");
    let unexpected: Vec<&String> =
        console.iter().filter(|l| !(l.contains("deprecated") && (l.contains("WebGL") || l.contains("SwiftShader")))).collect();
    assert!(unexpected.is_empty(), "{}: console messages {unexpected:#?}", page.display());
    let start = dom.find("<pre id=\"skyarm-probe\" hidden=\"\">").expect("the page wrote its probe")
        + "<pre id=\"skyarm-probe\" hidden=\"\">".len();
    let end = start + dom[start..].find("</pre>").unwrap();
    let probe: Value = serde_json::from_str(&dom[start..end].replace("&amp;", "&").replace("&lt;", "<").replace("&gt;", ">")).unwrap();
    assert_eq!(probe["webgl"], true, "no WebGL context");
    assert_eq!(probe["errors"].as_array().unwrap().len(), 0, "script errors: {}", probe["errors"]);
    assert_eq!(probe["gl_error"], 0, "a WebGL error");
    probe
}

/// An RGB screenshot of the page at time `t`: (width, height, pixels).
fn screenshot(page: &Path, t: f64) -> (usize, usize, Vec<u8>) {
    screenshot_with(page, t, "")
}

fn screenshot_with(page: &Path, t: f64, extra: &str) -> (usize, usize, Vec<u8>) {
    let file = page.with_file_name(format!("shot_{t}{}.png", extra.replace(['&', '='], "_")));
    browse(page, &format!("t={t}{extra}"), &format!("--screenshot={}", file.display()));
    let decoder = png::Decoder::new(std::fs::File::open(&file).unwrap());
    let mut reader = decoder.read_info().unwrap();
    let mut buf = vec![0; reader.output_buffer_size()];
    let info = reader.next_frame(&mut buf).unwrap();
    let channels = info.color_type.samples();
    let rgb = buf[..info.buffer_size()].chunks(channels).flat_map(|p| [p[0], p[1], p[2]]).collect();
    (info.width as usize, info.height as usize, rgb)
}

/// Whether `pixel` is `colour` times a light factor in [0.5, 1], within 12 levels.
fn shaded(pixel: [u8; 3], colour: [f64; 3]) -> bool {
    let p = pixel.map(f64::from);
    let s = (p.iter().zip(&colour).map(|(a, b)| a * b).sum::<f64>() / colour.iter().map(|c| c * c).sum::<f64>()).clamp(0.5, 1.0);
    p.iter().zip(&colour).all(|(a, b)| (a - s * b).abs() <= 12.0)
}

fn colour(probe: &Value, name: &str) -> [f64; 3] {
    let c = &probe["colours"][name];
    [0, 1, 2].map(|k| c[k].as_f64().unwrap())
}

/// The screen pixel (in the screenshot) of the world point `p` under the probe's camera.
fn project(probe: &Value, p: [f64; 3]) -> (f64, f64) {
    let m: Vec<f64> = probe["view_projection"].as_array().unwrap().iter().map(|v| v.as_f64().unwrap()).collect();
    let clip: Vec<f64> = (0..4).map(|r| m[r] * p[0] + m[4 + r] * p[1] + m[8 + r] * p[2] + m[12 + r]).collect();
    let (x, y) = (clip[0] / clip[3], clip[1] / clip[3]);
    let c = &probe["canvas"];
    let ratio = c["pixel_ratio"].as_f64().unwrap();
    let (w, h) = (c["width"].as_f64().unwrap() / ratio, c["height"].as_f64().unwrap() / ratio);
    ((c["left"].as_f64().unwrap() + (x + 1.0) / 2.0 * w) * ratio, (c["top"].as_f64().unwrap() + (1.0 - y) / 2.0 * h) * ratio)
}

/// The run's CSV as the replay reads it, by column name.
struct Csv(skyarm_replay::Table);

impl Csv {
    fn read(path: &Path) -> Csv {
        Csv(skyarm_replay::Table::read(path).unwrap())
    }
    fn rows(&self) -> usize {
        self.0.rows.len()
    }
    fn get(&self, row: usize, name: &str) -> f64 {
        self.0.rows[row][self.0.column(name).unwrap()]
    }
    /// The row recorded at `t` (the CSV's times have four decimals).
    fn row_at(&self, t: f64) -> usize {
        (0..self.rows()).find(|&r| (self.get(r, "t") - t).abs() < 5e-5).unwrap_or_else(|| panic!("no row at t = {t}"))
    }
    fn clamped(&self, row: usize) -> Vec<usize> {
        (1..)
            .take_while(|k| self.0.column(&format!("rotor{k}_clamped")).is_ok())
            .filter(|k| self.get(row, &format!("rotor{k}_clamped")) != 0.0)
            .collect()
    }
}

/// Whether the segment from `eye` to `p` passes through a sphere of run.json's obstacles.
fn occluded(eye: [f64; 3], p: [f64; 3], obstacles: &[Value]) -> bool {
    obstacles.iter().any(|o| {
        let c: Vec<f64> = o["center"].as_array().unwrap().iter().map(|v| v.as_f64().unwrap()).collect();
        let r = o["radius"].as_f64().unwrap();
        let d: Vec<f64> = (0..3).map(|i| p[i] - eye[i]).collect();
        let len2: f64 = d.iter().map(|x| x * x).sum();
        let s = ((0..3).map(|i| (c[i] - eye[i]) * d[i]).sum::<f64>() / len2).clamp(0.0, 1.0);
        (0..3).map(|i| (eye[i] + s * d[i] - c[i]).powi(2)).sum::<f64>().sqrt() < r * 1.05
    })
}

/// The 3D view's pixels in the screenshot: `(left, top, width, height)`.
fn view(probe: &Value) -> (usize, usize, usize, usize) {
    let c = &probe["canvas"];
    let ratio = c["pixel_ratio"].as_f64().unwrap();
    let at = |k: &str| (c[k].as_f64().unwrap() * ratio).round() as usize;
    (at("left"), at("top"), c["width"].as_u64().unwrap() as usize, c["height"].as_u64().unwrap() as usize)
}

/// Pixels of the clamped colour in the 3D view (the legend's swatch and the traces' cursor are
/// outside it), within `near = (centre, radius)` when given.
fn clamped_pixels(shot: &(usize, usize, Vec<u8>), probe: &Value, near: Option<((f64, f64), f64)>) -> usize {
    let (w, _, px) = shot;
    let red = colour(probe, "clamped");
    let (left, top, cw, ch) = view(probe);
    let mut count = 0;
    for y in top..top + ch {
        for x in left..left + cw {
            if let Some(((cx, cy), r)) = near
                && ((x as f64 - cx).powi(2) + (y as f64 - cy).powi(2)).sqrt() > r
            {
                continue;
            }
            let i = 3 * (y * w + x);
            count += usize::from(shaded([px[i], px[i + 1], px[i + 2]], red));
        }
    }
    count
}

fn fresh_dir(name: &str) -> PathBuf {
    let dir = std::env::temp_dir().join(format!("skyarm-replay-browser-{}-{name}", std::process::id()));
    let _ = std::fs::remove_dir_all(&dir);
    std::fs::create_dir_all(&dir).unwrap();
    dir
}

/// Experiment II's replay at 10 %, 50 % and 90 % of the run (later where the ball stands
/// between the camera and the base): the canvas is not blank, the base's colour is at its
/// projected position, and with no rotor clamped there is no clamped colour.
fn experiment_two(model: &str) {
    let dir = fresh_dir("experiment2");
    skyarm_sim::experiments::paper::experiment2(&dir, &skyarm_sim::Scenario::default(), model).unwrap();
    let page = skyarm_cli::replay::replay(&dir, None, None).unwrap().remove(0);
    let csv = Csv::read(&dir.join("timeseries.csv"));
    let run: Value = serde_json::from_str(&std::fs::read_to_string(dir.join("run.json")).unwrap()).unwrap();
    let obstacles = run["obstacles"].as_array().unwrap().clone();
    assert!(!obstacles.is_empty(), "experiment II has its ball");
    let end = csv.get(csv.rows() - 1, "t");
    for fraction in [0.1, 0.5, 0.9] {
        let mut t = (fraction * end * 100.0).round() / 100.0;
        let (probe, row) = loop {
            let probe = probe(&page, t);
            let shown = probe["time"].as_f64().unwrap();
            let row = csv.row_at(shown);
            let base = [csv.get(row, "q0"), csv.get(row, "q1"), csv.get(row, "q2")];
            let eye: Vec<f64> = probe["eye"].as_array().unwrap().iter().map(|v| v.as_f64().unwrap()).collect();
            if !occluded([eye[0], eye[1], eye[2]], base, &obstacles) {
                break (probe, row);
            }
            t += 0.25;
            assert!(t < end, "the ball hides the base for the rest of the run");
        };
        let shot = screenshot(&page, t);
        let (w, h, px) = &shot;
        assert_eq!((*w, *h), (WINDOW.0 as usize, WINDOW.1 as usize));
        let at = |x: usize, y: usize| {
            let i = 3 * (y * w + x);
            [px[i], px[i + 1], px[i + 2]]
        };
        // Not blank: the canvas has many colours, not just its white.
        let (left, top, cw, ch) = view(&probe);
        let mut colours = std::collections::HashSet::new();
        for y in (top..top + ch).step_by(4) {
            for x in (left..left + cw).step_by(4) {
                colours.insert(at(x, y));
            }
        }
        assert!(colours.len() > 50, "t = {t}: the canvas has {} colours", colours.len());
        let base = [csv.get(row, "q0"), csv.get(row, "q1"), csv.get(row, "q2")];
        let (x, y) = project(&probe, base);
        let pixel = at(x.round() as usize, y.round() as usize);
        assert!(shaded(pixel, colour(&probe, "base")), "t = {t}: the base at ({x:.1}, {y:.1}) px is {pixel:?}, not the base's colour");
        assert!(csv.clamped(row).is_empty(), "experiment II clamps no rotor");
        assert_eq!(clamped_pixels(&shot, &probe, None), 0, "t = {t}: the clamped colour with no rotor clamped");
        if fraction == 0.5 {
            following(&page, t, base);
        }
    }
}

/// With the camera following the base (`&follow=1`), the base projects to the view's centre
/// and has its colour there.
fn following(page: &Path, t: f64, base: [f64; 3]) {
    let probe = probe_with(page, t, "&follow=1");
    let (x, y) = project(&probe, base);
    let (left, top, cw, ch) = view(&probe);
    assert!(
        (x - (left as f64 + cw as f64 / 2.0)).abs() < 1.0 && (y - (top as f64 + ch as f64 / 2.0)).abs() < 1.0,
        "following: the base at ({x:.1}, {y:.1})"
    );
    let (w, _, px) = screenshot_with(page, t, "&follow=1");
    let i = 3 * (y.round() as usize * w + x.round() as usize);
    let pixel = [px[i], px[i + 1], px[i + 2]];
    assert!(shaded(pixel, colour(&probe, "base")), "following, t = {t}: {pixel:?} at the base");
}

/// The first trial of the every-error study at k = 5 with a rotor clamped at a frame the page
/// keeps: the clamped colour at that rotor's disc (within a third of the base's reach of its
/// projected centre), none far from every clamped rotor.
fn clamped_rotor(model: &str) {
    let dir = fresh_dir("montecarlo");
    let scenario =
        skyarm_cli::scenario::load(Some(skyarm_tests::workspace_root().join("scenarios/full_uncertainty.yaml").to_str().unwrap())).unwrap();
    let study = skyarm_cli::run::study(model.into(), 40, vec![5.0], vec![1001], 1, scenario).unwrap();
    for index in 0..study.trials {
        let (run_dir, _, _) = skyarm_sim::experiments::montecarlo::replay(&study, index, &dir).unwrap().remove(0);
        let csv = Csv::read(&run_dir.join("timeseries.csv"));
        let stride = skyarm_replay::stride(csv.rows());
        let Some(row) = (0..csv.rows()).step_by(stride).find(|&r| !csv.clamped(r).is_empty()) else { continue };
        let page = skyarm_cli::replay::replay(&run_dir, None, None).unwrap().remove(0);
        let t = csv.get(row, "t");
        let probe = probe(&page, t);
        assert!((probe["time"].as_f64().unwrap() - t).abs() < 5e-5, "the page shows the row's frame");
        let shot = screenshot(&page, t);
        let model = skyarm_sim::experiments::setup::model(model).unwrap().model;
        let q: Vec<f64> = (0..6).map(|k| csv.get(row, &format!("q{k}"))).collect();
        let rot = Mat3::from_rpy([q[3], q[4], q[5]]);
        let pos = Vec3([q[0], q[1], q[2]]);
        let reach_px = {
            let (a, b) = (project(&probe, pos.0), project(&probe, (pos + Vec3([model.rotor_reach(), 0.0, 0.0])).0));
            ((a.0 - b.0).powi(2) + (a.1 - b.1).powi(2)).sqrt()
        };
        let mut near_any = 0;
        for k in csv.clamped(row) {
            let centre = project(&probe, (pos + rot.mul_vec(model.rotors[k - 1].position)).0);
            let near = clamped_pixels(&shot, &probe, Some((centre, reach_px / 3.0)));
            assert!(near > 0, "trial {index}, t = {t}: rotor {k} is clamped, no clamped colour near ({:.0}, {:.0}) px", centre.0, centre.1);
            near_any += near;
        }
        let all = clamped_pixels(&shot, &probe, None);
        assert!(all <= near_any + all / 10, "trial {index}, t = {t}: {all} clamped pixels, {near_any} of them at the clamped rotors");
        return;
    }
    panic!("no trial of {} at k = 5 clamps a rotor at a kept frame", model);
}

/// Experiment I's page: its size, and its load time (navigation start to the first frame
/// drawn, `performance.now()` as the page takes it) with the part of it spent creating the
/// WebGL context, printed as JSON for the README.
fn experiment_one(model: &str) {
    let dir = fresh_dir("experiment1");
    skyarm_sim::experiments::paper::experiment1(&dir, &skyarm_sim::Scenario::default(), model).unwrap();
    let page = skyarm_cli::replay::replay(&dir, None, None).unwrap().remove(0);
    let bytes = std::fs::metadata(&page).unwrap().len();
    assert!(bytes < 5_000_000, "experiment I's page is {bytes} bytes (at most 5 MB)");
    let p = probe(&page, 0.0);
    let (load_ms, context_ms) = (p["load_ms"].as_f64().unwrap(), p["context_ms"].as_f64().unwrap());
    println!(
        "{{\"replay_experiment1_bytes\": {bytes}, \"replay_experiment1_load_ms\": {load_ms:.0}, \"webgl_context_ms\": {context_ms:.0}}}"
    );
    assert!(load_ms < 10_000.0, "experiment I's page took {load_ms:.0} ms to its first frame (at most 10 s)");
}

#[test]
#[ignore = "needs Chromium: .ci/run installs it and runs `cargo test --release -p skyarm-tests --test replay_browser -- --ignored`"]
fn the_replay_draws_the_run_in_a_browser() {
    skyarm_sim::install_compiled_models!(skyarm_generated);
    // The models `skyarm run` replays: experiments I and II on the paper's, the study on its own.
    let paper = "tilthex_arm2";
    let study = skyarm_sim::experiments::montecarlo::Study::default().model;
    experiment_two(paper);
    clamped_rotor(&study);
    experiment_one(paper);
}
