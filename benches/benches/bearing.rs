//! Criterion benchmarks of the Jones bearing: one warm-started evaluation (per-ball
//! equilibrium, ring forces and 5x5 tangent) of the paper's B7010C (21 balls) and
//! B7007C (17 balls), a cold evaluation, one with a ball in a defect, and a
//! stiffness-vs-speed sweep run sequentially (cold, and in `evaluate_batch`'s warm
//! blocks) and with `evaluate_batch` (rayon over blocks of operating points, the
//! `parallel` feature). The `state/` benchmarks are the time-stepping case: the bearing
//! state (per-ball loads, ring forces, 5x5 tangent) of the B7010C (21 balls) at the
//! paper-range speed of 12 000 rpm (centrifugal force and gyroscopic moment on),
//! warm-started from the previous step of a 10 us time step: the cage advances by
//! `w_c dt` and the ring whirls on a 1 um orbit at the shaft speed, with and without a
//! 1 mm outer-race defect.
//!
//! The single-evaluation benchmarks (`state`, `evaluate`) measure the benchmark
//! thread's CPU time (`CLOCK_THREAD_CPUTIME_ID`), not wall time: on a development
//! machine shared with other builds, the wall time of a few microseconds mostly
//! measures the scheduler. The sweep, which compares one thread with several, is
//! measured in wall time.
#![allow(missing_docs)]
// clock_gettime is a libc call; the one unsafe block only reads a clock.
#![allow(unsafe_code)]
use std::f64::consts::PI;
use std::hint::black_box;

use bearing_jones::testing::{b7007c, b7010c};
use bearing_jones::{Bearing, BearingOutput, Defect, OperatingPoint, Race, RaceControl};
use criterion::measurement::{Measurement, ValueFormatter};
use criterion::{Criterion, Throughput, criterion_group, criterion_main};

/// CPU time of the calling thread (ns).
struct CpuTime;

fn thread_cpu_ns() -> u64 {
    let mut ts = libc::timespec { tv_sec: 0, tv_nsec: 0 };
    // SAFETY: `ts` is a valid, writable timespec; the clock id is a constant.
    let rc = unsafe { libc::clock_gettime(libc::CLOCK_THREAD_CPUTIME_ID, &mut ts) };
    assert_eq!(rc, 0, "clock_gettime(CLOCK_THREAD_CPUTIME_ID)");
    ts.tv_sec as u64 * 1_000_000_000 + ts.tv_nsec as u64
}

impl Measurement for CpuTime {
    type Intermediate = u64;
    type Value = u64;
    fn start(&self) -> u64 {
        thread_cpu_ns()
    }
    fn end(&self, i: u64) -> u64 {
        thread_cpu_ns() - i
    }
    fn add(&self, a: &u64, b: &u64) -> u64 {
        a + b
    }
    fn zero(&self) -> u64 {
        0
    }
    fn to_f64(&self, v: &u64) -> f64 {
        *v as f64
    }
    fn formatter(&self) -> &dyn ValueFormatter {
        &CpuFormatter
    }
}

struct CpuFormatter;

impl ValueFormatter for CpuFormatter {
    fn scale_values(&self, ns: f64, values: &mut [f64]) -> &'static str {
        let (factor, unit) = if ns < 1e3 {
            (1.0, "ns (cpu)")
        } else if ns < 1e6 {
            (1e-3, "us (cpu)")
        } else {
            (1e-6, "ms (cpu)")
        };
        values.iter_mut().for_each(|v| *v *= factor);
        unit
    }
    fn scale_throughputs(&self, _typical: f64, throughput: &Throughput, values: &mut [f64]) -> &'static str {
        let n = match *throughput {
            Throughput::Elements(n) | Throughput::ElementsAndBytes { elements: n, .. } => n,
            Throughput::Bytes(n) | Throughput::BytesDecimal(n) | Throughput::Bits(n) => n,
        } as f64;
        values.iter_mut().for_each(|v| *v = n * 1e9 / *v);
        "/s (cpu)"
    }
    fn scale_for_machines(&self, _values: &mut [f64]) -> &'static str {
        "ns"
    }
}

fn evaluate(c: &mut Criterion<CpuTime>) {
    for t in [b7010c(), b7007c()] {
        let b = Bearing::new(&t, 1.0, RaceControl::Both).unwrap();
        let mut st = b.new_state();
        let mut out = BearingOutput::new(&b);
        let op = OperatingPoint { shaft_speed: 1000.0 * PI / 30.0, cage_angle: 0.1, shaft_angle: 0.0 };
        let mut d = [10e-6, 1e-6, -0.5e-6, 1e-5, 0.0];
        b.evaluate(&d, &op, &[], &mut st, &mut out).unwrap();
        // warm start: a time step moves the ring by ~1e-3 of the deflection
        let mut k = 0u64;
        c.bench_function(&format!("{} warm evaluate (forces + tangent)", t.name), |bch| {
            bch.iter(|| {
                k += 1;
                d[1] = 1e-6 + 1e-9 * ((k % 16) as f64);
                b.evaluate(black_box(&d), &op, &[], &mut st, &mut out).unwrap();
                black_box(out.stiffness[1][1])
            })
        });
        c.bench_function(&format!("{} cold evaluate", t.name), |bch| {
            bch.iter(|| {
                st.reset();
                b.evaluate(black_box(&d), &op, &[], &mut st, &mut out).unwrap();
                black_box(out.stiffness[1][1])
            })
        });
    }
    let b = Bearing::new(&b7010c(), 1.0, RaceControl::Both).unwrap();
    let r = b.race_radius(Race::Outer);
    let defects = [Defect { race: Race::Outer, position: -0.5e-3 / r, length: 1e-3, depth: 0.5e-3 }];
    let mut st = b.new_state();
    let mut out = BearingOutput::new(&b);
    let d = [10e-6, 1e-6, 0.0, 0.0, 0.0];
    let mut k = 0u64;
    c.bench_function("B7010C warm evaluate, cage moving over a 1 mm outer defect", |bch| {
        bch.iter(|| {
            k += 1;
            // the cage sweeps the defect in 64 steps of 0.5e-3 rad
            let op = OperatingPoint {
                shaft_speed: 1000.0 * PI / 30.0,
                cage_angle: -0.016 + 0.5e-3 * ((k % 64) as f64),
                shaft_angle: 0.0,
            };
            b.evaluate(black_box(&d), &op, &defects, &mut st, &mut out).unwrap();
            black_box(out.stiffness[1][1])
        })
    });
}

fn sweep(c: &mut Criterion) {
    let b = Bearing::new(&b7010c(), 1.0, RaceControl::Both).unwrap();
    let speeds: Vec<f64> = (0..64).map(|i| i as f64 * 20000.0 / 63.0 * PI / 30.0).collect();
    let one = |w: f64| {
        let mut st = b.new_state();
        let mut out = BearingOutput::new(&b);
        let op = OperatingPoint { shaft_speed: w, cage_angle: 0.0, shaft_angle: 0.0 };
        b.evaluate(&[10e-6, 0.0, 0.0, 0.0, 0.0], &op, &[], &mut st, &mut out).unwrap();
        out.stiffness[1][1]
    };
    c.bench_function("B7010C K_yy at 64 speeds, sequential (cold)", |bch| {
        bch.iter(|| black_box(speeds.iter().map(|&w| one(w)).sum::<f64>()))
    });
    let cases: Vec<_> = speeds
        .iter()
        .map(|&w| ([10e-6, 0.0, 0.0, 0.0, 0.0], OperatingPoint { shaft_speed: w, cage_angle: 0.0, shaft_angle: 0.0 }))
        .collect();
    // what evaluate_batch computes, on this thread: blocks of BATCH_BLOCK warm cases
    c.bench_function("B7010C K_yy at 64 speeds, sequential blocks (evaluate_batch's arithmetic)", |bch| {
        bch.iter(|| {
            let mut sum = 0.0;
            for block in cases.chunks(bearing_jones::BATCH_BLOCK) {
                let mut st = b.new_state();
                for (d, o) in block {
                    let mut out = BearingOutput::new(&b);
                    b.evaluate(d, o, &[], &mut st, &mut out).unwrap();
                    sum += out.stiffness[1][1];
                }
            }
            black_box(sum)
        })
    });
    c.bench_function("B7010C K_yy at 64 speeds, evaluate_batch (rayon over speeds)", |bch| {
        bch.iter(|| black_box(b.evaluate_batch(&cases, &[]).unwrap().iter().map(|o| o.stiffness[1][1]).sum::<f64>()))
    });
}

/// One time step of a run: cage angle and ring displacement at step `k`.
fn step_state(b: &Bearing, n_rpm: f64, k: u64) -> ([f64; 5], OperatingPoint) {
    let dt = 10e-6;
    let w = n_rpm * PI / 30.0;
    let wc = b.kinematics().cage_speed(w, 0.0);
    let t = k as f64 * dt;
    let cage = (0.1 + wc * t).rem_euclid(2.0 * PI);
    let shaft = (w * t).rem_euclid(2.0 * PI);
    let d = [10e-6, 1e-6 * shaft.cos(), 1e-6 * shaft.sin(), 2e-6 * shaft.sin(), -2e-6 * shaft.cos()];
    (d, OperatingPoint { shaft_speed: w, cage_angle: cage, shaft_angle: shaft })
}

fn state(c: &mut Criterion<CpuTime>) {
    let b = Bearing::new(&b7010c(), 1.0, RaceControl::Both).unwrap();
    let outer = [Defect { race: Race::Outer, position: 0.3, length: 1e-3, depth: 0.5e-3 }];
    let inner = [Defect { race: Race::Inner, position: 0.3, length: 1e-3, depth: 0.5e-3 }];
    for (label, defects) in [("healthy", &[][..]), ("1 mm outer defect", &outer[..]), ("1 mm inner defect", &inner[..])]
    {
        let mut st = b.new_state();
        let mut out = BearingOutput::new(&b);
        let (d, op) = step_state(&b, 12000.0, 0);
        b.evaluate(&d, &op, defects, &mut st, &mut out).unwrap();
        let mut k = 0u64;
        c.bench_function(&format!("state/B7010C 12000 rpm warm, {label}"), |bch| {
            bch.iter(|| {
                k += 1;
                let (d, op) = step_state(&b, 12000.0, k);
                b.evaluate(black_box(&d), black_box(&op), defects, &mut st, &mut out).unwrap();
                black_box(out.stiffness[1][1])
            })
        });
    }
}

criterion_group! {
    name = single;
    config = Criterion::default().with_measurement(CpuTime);
    targets = state, evaluate
}
criterion_group!(parallel, sweep);
criterion_main!(single, parallel);
