//! Throughput of the VRU batch runner (a `--release` benchmark binary, not a test):
//!
//!     cargo run --release -p vru_pipeline --example bench_vru [-- --skip-100k]
//!
//! Prints cases per second on one core for the default Demo 3 (single-track drift model)
//! and Demo 4 (point mass) studies, the same on all cores, and the wall time of the
//! 10^5-case point-mass study `examples/vru/demo4_100k.toml`. A "case" is one baseline
//! plus one treatment run.

use std::time::Instant;
use vru_pipeline::batch;
use vru_pipeline::config::{default_config_text, StudyConfig};
use vru_pipeline::sim::Study;

/// CPU time of this process (all threads) [s] from /proc/self/stat (utime + stime, in
/// clock ticks of 1/100 s); `None` off Linux. Cases per CPU-second is the per-core
/// throughput even when other processes share the cores.
fn cpu_seconds() -> Option<f64> {
    let s = std::fs::read_to_string("/proc/self/stat").ok()?;
    let rest = &s[s.rfind(')')? + 2..];
    let f: Vec<&str> = rest.split_whitespace().collect();
    let ticks: f64 = f.get(11)?.parse::<f64>().ok()? + f.get(12)?.parse::<f64>().ok()?;
    Some(ticks / 100.0)
}

fn run(label: &str, cfg: StudyConfig, threads: Option<usize>) -> f64 {
    let study = Study::new(cfg).expect("config");
    let cases = batch::build_cases(&study, &[]).expect("cases");
    let steps: f64 =
        cases.iter().map(|c| c.t_end_s / study.cfg.dt_s * study.cfg.vehicle_substeps as f64).sum();
    let mut b = rayon::ThreadPoolBuilder::new();
    if let Some(n) = threads {
        b = b.num_threads(n);
    }
    let pool = b.build().expect("threads");
    let n_threads = pool.current_num_threads();
    // warm-up on a few cases, then the timed run
    let warm = &cases[..cases.len().min(20)];
    pool.install(|| batch::run(&study, warm, &|_, _| {})).expect("run");
    let c0 = cpu_seconds();
    let t0 = Instant::now();
    let res = pool.install(|| batch::run(&study, &cases, &|_, _| {})).expect("run");
    let dt = t0.elapsed().as_secs_f64();
    let cpu = c0.and_then(|c| cpu_seconds().map(|c1| c1 - c));
    let rate = res.len() as f64 / dt;
    println!(
        "{label:<34} {:>7} cases {n_threads} thread(s) wall {dt:>8.3} s {rate:>8.0} cases/s | cpu {:>8.2} s {:>8.0} cases per cpu-s | <= {:.0} model steps/run",
        res.len(),
        cpu.unwrap_or(f64::NAN),
        cpu.map_or(f64::NAN, |c| res.len() as f64 / c),
        steps / cases.len() as f64
    );
    rate
}

fn main() {
    let skip = std::env::args().any(|a| a == "--skip-100k");
    if std::env::args().any(|a| a == "--model-steps") {
        model_step_cost();
        return;
    }
    let d = |n: u8| StudyConfig::from_toml(default_config_text(n).expect("demo"), "demo").expect("parse");
    let point_mass_only = std::env::args().any(|a| a == "--point-mass-only");
    let args: Vec<String> = std::env::args().collect();
    if let Some(i) = args.iter().position(|a| a == "--dump-study") {
        dump_study(args.get(i + 1).expect("--dump-study DIR"));
        return;
    }
    if let Some(i) = args.iter().position(|a| a == "--dump-steps") {
        dump_steps(args.get(i + 1).expect("--dump-steps DIR"));
        return;
    }
    if std::env::args().any(|a| a == "--kernels") {
        kernels();
        return;
    }
    if std::env::args().any(|a| a == "--demo3-only") {
        run("demo 3 (STD model, AEB+S)", d(3), Some(1));
        return;
    }
    if !point_mass_only {
        run("demo 3 (STD model, AEB+S)", d(3), Some(1));
        run("demo 3 (STD model, AEB+S)", d(3), None);
    }
    run("demo 4 (point mass, AEB+V2X)", d(4), Some(1));
    run("demo 4 (point mass, AEB+V2X)", d(4), None);
    run("demo 2 (point mass, weather)", d(2), Some(1));
    if !skip {
        let big =
            StudyConfig::from_toml(include_str!("../../../examples/vru/demo4_100k.toml"), "demo4_100k.toml")
                .expect("parse");
        run("demo 4, 10^5 cases (point mass)", big, None);
    }
}

/// `--dump-steps DIR`: for one Demo 3 case of each (road user, treatment manoeuvre)
/// combination, writes every STD step both runs of the case made (main runs and the AEB+S
/// predictions) to `DIR/<case_id>.csv` (`x0[9], u[2], h, x1[9]`, round-trip exact) and the
/// CPU time crashkit needs for the whole case (baseline + treatment, best of 5 timed blocks
/// of repeated runs) to `DIR/index.json`. `tests/fixtures/commonroad/bench_case.py`
/// integrates the same steps with the Python package and prints the ratio per case.
fn dump_steps(dir: &str) {
    use std::fmt::Write as _;
    use vru_pipeline::vehicle::integrate::{record_std_steps, rk4_std_forward};
    use vru_pipeline::vehicle::StdParams;
    let cfg = StudyConfig::from_toml(default_config_text(3).expect("demo"), "demo").expect("parse");
    let study = Study::new(cfg).expect("config");
    let p = StdParams::commonroad(2).expect("set 2");
    let cases = batch::build_cases(&study, &[]).expect("cases");
    let res = batch::run(&study, &cases, &|_, _| {}).expect("run");
    std::fs::create_dir_all(dir).expect("out dir");
    let mut seen = Vec::new();
    let mut index = Vec::new();
    for (i, (c, r)) in cases.iter().zip(&res).enumerate() {
        let key = (
            r.road_user.as_str(),
            r.treatment.maneuver.as_str(),
            r.baseline.collision,
            r.treatment.collision,
        );
        if seen.contains(&key) {
            continue;
        }
        seen.push(key);
        let (_, log) = record_std_steps(|| batch::run_case(&study, c, i).expect("case"));
        let mut text = String::new();
        for s in &log {
            let mut x1 = s.x0;
            rk4_std_forward(&mut x1, s.u, s.h, &p);
            let nums = s.x0.iter().chain(&s.u).chain(std::iter::once(&s.h)).chain(&x1);
            let line: Vec<String> = nums.map(|v| format!("{v:?}")).collect();
            writeln!(text, "{}", line.join(",")).unwrap();
        }
        std::fs::write(format!("{dir}/{}.csv", c.id), text).expect("write");
        // CPU time per case: blocks of repeated runs (>= 0.5 s CPU each, the clock has
        // 10 ms ticks), best of 5
        let mut best = f64::INFINITY;
        for _ in 0..5 {
            let c0 = cpu_seconds().expect("cpu time");
            let mut n = 0usize;
            loop {
                std::hint::black_box(batch::run_case(&study, c, i).expect("case"));
                n += 1;
                let used = cpu_seconds().expect("cpu time") - c0;
                if used >= 0.5 {
                    best = best.min(used / n as f64);
                    break;
                }
            }
        }
        println!(
            "{:<16} {:<10} treatment {:<12} collisions {}/{}: {:>6} STD steps, {:.3} ms CPU per case",
            c.id,
            key.0,
            key.1,
            key.2 as u8,
            key.3 as u8,
            log.len(),
            best * 1e3
        );
        index.push(serde_json::json!({
            "case_id": c.id, "road_user": key.0, "treatment_maneuver": key.1,
            "baseline_collision": key.2, "treatment_collision": key.3,
            "std_steps": log.len(), "rust_cpu_s_per_case": best, "steps_file": format!("{}.csv", c.id),
        }));
    }
    std::fs::write(format!("{dir}/index.json"), serde_json::to_string_pretty(&index).unwrap())
        .expect("write");
}

/// Every `SAMPLE`-th STD step of the whole Demo 3 study goes to `study_steps.csv`.
const SAMPLE: usize = 20;

/// `--dump-study DIR`: the whole default Demo 3 study on one thread, as `crashkit vru
/// simulate` runs it (lockstep slots included): its CPU time (best of 3 runs), the number
/// of STD steps it makes (all runs and AEB+S predictions) and every [`SAMPLE`]-th of those
/// steps (`x0[9], u[2], h, x1[9]`) to `DIR/study_steps.csv`, the figures to
/// `DIR/study.json`. `tests/fixtures/commonroad/bench_case.py DIR --study` times the Python
/// package on the sampled steps and prints the study's speed ratio.
fn dump_study(dir: &str) {
    use std::fmt::Write as _;
    use vru_pipeline::vehicle::integrate::record_std_steps;
    let cfg = StudyConfig::from_toml(default_config_text(3).expect("demo"), "demo").expect("parse");
    let study = Study::new(cfg).expect("config");
    let cases = batch::build_cases(&study, &[]).expect("cases");
    let pool = rayon::ThreadPoolBuilder::new().num_threads(1).build().expect("threads");
    // one thread: the steps are recorded on the pool's thread
    let (res, log) = pool.install(|| record_std_steps(|| batch::run(&study, &cases, &|_, _| {})));
    res.expect("run");
    let mut best = f64::INFINITY;
    for _ in 0..3 {
        let c0 = cpu_seconds().expect("cpu time");
        std::hint::black_box(pool.install(|| batch::run(&study, &cases, &|_, _| {})).expect("run"));
        best = best.min(cpu_seconds().expect("cpu time") - c0);
    }
    let p = vru_pipeline::vehicle::StdParams::commonroad(2).expect("set 2");
    // the same steps integrated again, each from its recorded start state, four at a time
    // (what the Python side does with them, one at a time): the model integration alone
    let mut replay = f64::INFINITY;
    for _ in 0..3 {
        let c0 = cpu_seconds().expect("cpu time");
        std::hint::black_box(replay_steps(&log, &p));
        replay = replay.min(cpu_seconds().expect("cpu time") - c0);
    }
    std::fs::create_dir_all(dir).expect("out dir");
    let mut text = String::new();
    for s in log.iter().step_by(SAMPLE) {
        let mut x1 = s.x0;
        vru_pipeline::vehicle::integrate::rk4_std_forward(&mut x1, s.u, s.h, &p);
        let nums = s.x0.iter().chain(&s.u).chain(std::iter::once(&s.h)).chain(&x1);
        let line: Vec<String> = nums.map(|v| format!("{v:?}")).collect();
        writeln!(text, "{}", line.join(",")).unwrap();
    }
    std::fs::write(format!("{dir}/study_steps.csv"), text).expect("write");
    let info = serde_json::json!({
        "cases": cases.len(), "std_steps": log.len(), "sample_every": SAMPLE,
        "rust_cpu_s": best, "rust_replay_cpu_s": replay,
    });
    std::fs::write(format!("{dir}/study.json"), serde_json::to_string_pretty(&info).unwrap()).expect("write");
    println!(
        "demo 3 study: {} cases, {} STD steps, {:.2} s CPU on one thread ({:.3} us per step, all included); \
         the same steps replayed from their start states: {:.2} s ({:.3} us per step)",
        cases.len(),
        log.len(),
        best,
        best / log.len() as f64 * 1e6,
        replay,
        replay / log.len() as f64 * 1e6
    );
}

/// Integrates every recorded step from its recorded start state (`rk4_std_forward`'s
/// logic: the standstill hold, else RK4), the RK4 steps four at a time in the SIMD lanes
/// as the batch runner integrates them; returns a checksum of the end states.
fn replay_steps(
    log: &[vru_pipeline::vehicle::integrate::StdStepRecord],
    p: &vru_pipeline::vehicle::StdParams,
) -> f64 {
    use vru_pipeline::vehicle::{integrate, x4};
    let mut sum = 0.0;
    let moving: Vec<_> = log.iter().filter(|s| !(s.x0[3] <= 0.0 && s.u[1] <= 0.0)).collect();
    for s in log.iter().filter(|s| s.x0[3] <= 0.0 && s.u[1] <= 0.0) {
        let mut x = s.x0;
        integrate::rk4_std_forward(&mut x, s.u, s.h, p);
        sum += x[0];
    }
    for g in moving.chunks(4) {
        let mut x = [[0.0; 9]; 4];
        let mut u = [[0.0; 2]; 4];
        let mut h = [0.0; 4];
        let mut active = [false; 4];
        for (l, s) in g.iter().enumerate() {
            (x[l], u[l], h[l], active[l]) = (s.x0, s.u, s.h, true);
        }
        x4::rk4_std_x4(&mut x, &u, &h, active, p);
        for l in 0..g.len() {
            integrate::stop_at_rest(&mut x[l], u[l]);
            sum += x[l][0];
        }
    }
    sum
}

#[allow(dead_code)]
fn model_step_cost() {
    use vru_pipeline::vehicle::{Demand, PointMassParams, Vehicle, VehicleModel};
    for (name, m) in [
        ("std", VehicleModel::single_track(2)),
        ("point_mass", VehicleModel::PointMass(PointMassParams::default())),
    ] {
        let mut v = Vehicle::new(&m, 0.0, 0.0, 0.0, 13.9).unwrap();
        let n = 200_000;
        let t0 = Instant::now();
        for k in 0..n {
            v.step(&Demand { accel_m_s2: 0.0, steer_angle_rad: 0.01 * ((k % 100) as f64 / 100.0) }, 0.005);
        }
        println!("{name}: {:.3} us per step", t0.elapsed().as_secs_f64() / n as f64 * 1e6);
    }
}

/// `--kernels`: ns per call of libm's atan/sin/cos vs `vehicle::fastmath` on batches of 16
/// independent arguments in the tyre model's range.
fn kernels() {
    use std::hint::black_box;
    use vru_pipeline::vehicle::fastmath;
    let xs: Vec<[f64; 16]> =
        (0..4096).map(|i| std::array::from_fn(|j| ((i * 16 + j) as f64 * 0.618_034).sin() * 2.5)).collect();
    let reps = 200;
    let n = (reps * xs.len() * 16) as f64;
    let time = |name: &str, f: &dyn Fn(&[f64; 16]) -> f64| {
        let t0 = Instant::now();
        let mut acc = 0.0;
        for _ in 0..reps {
            for x in &xs {
                acc += f(black_box(x));
            }
        }
        println!("{name:<16} {:6.2} ns per value ({acc:.3})", t0.elapsed().as_secs_f64() / n * 1e9);
    };
    time("libm atan", &|x| x.map(f64::atan).iter().sum());
    time("fastmath atan", &|x| fastmath::atan_n(*x).iter().sum());
    time("libm sin", &|x| x.map(f64::sin).iter().sum());
    time("fastmath sin", &|x| fastmath::trig_n(*x, [0.0; 16]).iter().sum());
    time("libm cos", &|x| x.map(f64::cos).iter().sum());
    time("fastmath cos", &|x| fastmath::trig_n(*x, [1.0; 16]).iter().sum());
}
