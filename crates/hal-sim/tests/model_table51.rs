//! Acceptance: impact velocity (within 15 %) and first bounce T1 (within 20 %) of Table 5.1, for all
//! five films' settings, with each film's surface history (thesis 5.2.1, 5.2.2).

use hal_sim::calibration::{mean, Harness, OpKind};
use hal_sim::{ContactKind, RigConfig, SupplyConfig};

struct Film {
    name: &'static str,
    current_a: f64,
    h_mm: f64,
    f_n: f64,
    u: f64,
    t1_ms: f64,
    /// Operations before the filmed one: (kind, count).
    history: &'static [(OpKind, usize)],
}

const FILMS: [Film; 5] = [
    Film {
        name: "1",
        current_a: 20.0,
        h_mm: 3.0,
        f_n: 2.7,
        u: 0.59,
        t1_ms: 3.488,
        history: &[(OpKind::Electrical, 5)],
    },
    // Film 2: preceded by a number of 20 A d.c. cycles.
    Film {
        name: "2",
        current_a: 20.0,
        h_mm: 3.0,
        f_n: 1.4,
        u: 0.46,
        t1_ms: 4.87,
        history: &[(OpKind::Electrical, 5)],
    },
    // Film 3: preceded by 3 purely mechanical closures.
    Film {
        name: "3",
        current_a: 20.0,
        h_mm: 3.0,
        f_n: 1.4,
        u: 0.475,
        t1_ms: 5.376,
        history: &[(OpKind::Electrical, 5), (OpKind::Mechanical, 3)],
    },
    Film {
        name: "5",
        current_a: 0.0,
        h_mm: 3.5,
        f_n: 1.4,
        u: 0.571,
        t1_ms: 5.429,
        history: &[(OpKind::Mechanical, 5)],
    },
    Film {
        name: "6",
        current_a: 30.0,
        h_mm: 2.0,
        f_n: 1.4,
        u: 0.306,
        t1_ms: 4.326,
        history: &[(OpKind::Electrical, 5)],
    },
];

#[test]
fn table_5_1_impact_velocity_and_first_bounce() {
    let mut failures = Vec::new();
    println!("film  u_thesis u_model   err   T1_thesis T1_model  err");
    for film in &FILMS {
        let mut us = Vec::new();
        let mut t1s = Vec::new();
        let mut z1s = Vec::new();
        let mut i1s = Vec::new();
        for rep in 0..12u64 {
            let cfg = RigConfig {
                contacts: ContactKind::Rivet,
                stop_mm: film.h_mm,
                force_n: film.f_n,
                supply: SupplyConfig::dc(120.0, film.current_a.max(1.0)),
                ..RigConfig::default()
            };
            let mut h = Harness::new(cfg, 5100 + rep);
            // Worked-in contacts (the films were taken on contacts in use).
            for _ in 0..40 {
                h.op(OpKind::Mechanical);
            }
            for (kind, n) in film.history {
                for _ in 0..*n {
                    h.op(*kind);
                }
            }
            let kind = if film.current_a > 0.0 {
                OpKind::Electrical
            } else {
                OpKind::Mechanical
            };
            let t = h.op(kind);
            us.push(t.impact_velocity_m_s);
            t1s.push(t.true_first_bounce_ms);
            z1s.push(t.first_bounce_height_mm);
            i1s.push(t.first_impact_ms);
        }
        let (u, t1) = (mean(&us), mean(&t1s));
        let (eu, et) = (u / film.u - 1.0, t1 / film.t1_ms - 1.0);
        println!(
            "{:>4}  {:>7.3} {:>7.3} {:>+6.1}%  {:>8.3} {:>8.3} {:>+6.1}%",
            film.name,
            film.u,
            u,
            eu * 100.0,
            film.t1_ms,
            t1,
            et * 100.0
        );
        println!(
            "      (model Z1 {:.3} mm, first impact I1 {:.3} ms)",
            mean(&z1s),
            mean(&i1s)
        );
        if eu.abs() > 0.15 {
            failures.push(format!(
                "film {} impact velocity {u:.3} vs {}",
                film.name, film.u
            ));
        }
        if et.abs() > 0.20 {
            failures.push(format!(
                "film {} T1 {t1:.3} ms vs {}",
                film.name, film.t1_ms
            ));
        }
    }
    assert!(failures.is_empty(), "{failures:#?}");
}

#[test]
fn impact_velocity_linear_in_stop_and_rising_with_force() {
    // Fig 5.3: linear in h at fixed F; film 1: more force, faster.
    let arm = hal_sim::params::ArmParams::default();
    let u = |h: f64, f: f64| {
        hal_sim::mechanics::fall(&arm, h * 1e-3 * arm.gap_factor, f).impact_velocity_m_s
    };
    let (a, b, c) = (u(2.0, 1.4), u(2.75, 1.4), u(3.5, 1.4));
    let curvature = (c - b) - (b - a);
    assert!(
        curvature.abs() < 0.1 * (c - a),
        "u(h) not close to linear: {a} {b} {c}"
    );
    assert!(u(3.0, 2.7) > u(3.0, 1.4) * 1.15);
}
