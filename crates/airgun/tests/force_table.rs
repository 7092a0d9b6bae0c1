//! The spring from a force table: a table sampled from a linear spring
//! fires the constant-rate spring's shot; the interpolant is monotone with
//! its exact integral as energy; a progressive table closes its budget;
//! tables that are not monotone or too short are refused, naming the row.

mod common;

use airgun::model::ForceTable;
use airgun::{fire, Integrator, Setup, ShotSettings};
use approx::assert_relative_eq;
use common::{simpson, NO_WIRE_SPRING};

/// The benchmark with its wire spring replaced by catalogue values or by a
/// table of `points` at compressions 0, 20, ..., 200 mm.
fn rs2_with(spring: &[String]) -> Setup {
    let mut s = Setup::benchmark();
    for kv in NO_WIRE_SPRING {
        s.set(kv).unwrap();
    }
    for kv in spring {
        s.set(kv).unwrap();
    }
    s
}

fn table(f: impl Fn(f64) -> f64) -> Vec<String> {
    let c: Vec<f64> = (0..=10).map(|i| 20.0 * i as f64).collect();
    let fs: Vec<String> = c.iter().map(|&x| format!("{:?}", f(x))).collect();
    let cs: Vec<String> = c.iter().map(|x| format!("{x:?}")).collect();
    vec![
        format!("spring.table_compression_mm=[{}]", cs.join(", ")),
        format!("spring.table_force_n=[{}]", fs.join(", ")),
    ]
}

#[test]
fn a_table_sampled_from_a_linear_spring_fires_the_constant_rate_shot() {
    let wire = Setup::benchmark().model().unwrap();
    let (k, m) = (wire.gun().spring.rate(), wire.gun().spring.mass());
    let mut catalogue = vec![
        format!("spring.rate_n_per_m={k:?}"),
        format!("spring.mass_kg={m:?}"),
    ];
    let linear = rs2_with(&catalogue);
    let mut tab = table(|x| k * x * 1e-3);
    tab.push(format!("spring.mass_kg={m:?}"));
    let tabled = rs2_with(&tab);
    for spring_model in ["fe", "mass-corrected"] {
        let set = format!("model.spring_model=\"{spring_model}\"");
        let (mut a, mut b) = (linear.clone(), tabled.clone());
        a.set(&set).unwrap();
        b.set(&set).unwrap();
        let s = ShotSettings {
            integrator: Integrator::ndf(1e-9),
            ..ShotSettings::default()
        };
        let sa = fire(&a.model().unwrap(), &s).unwrap();
        let sb = fire(&b.model().unwrap(), &s).unwrap();
        assert_relative_eq!(sa.muzzle_velocity, sb.muzzle_velocity, max_relative = 1e-7);
        assert_relative_eq!(
            sa.energy.rows[0].start,
            sb.energy.rows[0].start,
            max_relative = 1e-12
        );
    }
    catalogue.clear();
}

#[test]
fn the_interpolant_is_monotone_and_its_energy_its_integral() {
    // A progressive spring: a soft first stage, then stiff.
    let c = vec![0.0, 0.02, 0.05, 0.08, 0.1, 0.16];
    let f = vec![0.0, 60.0, 150.0, 400.0, 700.0, 1500.0];
    let t = ForceTable::new(c.clone(), f.clone()).unwrap();
    let mut last = f64::NEG_INFINITY;
    for i in 0..=1600 {
        let x = 1e-4 * i as f64;
        let v: f64 = t.force(x);
        assert!(v >= last - 1e-9, "not monotone at {x}");
        last = v;
        // The slope is the derivative of the force.
        let h = 1e-7;
        let fd = (t.force(x + h) - t.force(x - h)) / (2.0 * h);
        if c.iter().all(|&ck| (x - ck).abs() > 2.0 * h) {
            assert_relative_eq!(t.stiffness(x), fd, max_relative = 1e-5, epsilon = 1e-3);
        }
    }
    for (&ck, &fk) in c.iter().zip(&f) {
        assert_relative_eq!(t.force(ck), fk, epsilon = 1e-9);
    }
    // Energy: Simpson on the force, 16,000 panels.
    let simpson = simpson(|x| t.force(x), (0.0, 0.16), 16_000);
    assert_relative_eq!(t.energy(0.16), simpson, max_relative = 1e-8);
    // Beyond the table: the straight continuation and its integral.
    let beyond = t.energy(0.17) - t.energy(0.16);
    assert_relative_eq!(
        beyond,
        0.01 * (t.force(0.16) + t.force(0.17)) / 2.0,
        max_relative = 1e-12
    );
}

#[test]
fn a_progressive_table_closes_its_budget() {
    let wire = Setup::benchmark().model().unwrap();
    let (k, m) = (wire.gun().spring.rate(), wire.gun().spring.mass());
    // 30% stiffer at full cock than at rest, about the same energy.
    let mut tab = table(|x| k * x * 1e-3 * (0.85 + 0.3 * x / 200.0));
    tab.push(format!("spring.mass_kg={m:?}"));
    let s = rs2_with(&tab);
    let model = s.model().unwrap();
    let shot = fire(
        &model,
        &ShotSettings {
            integrator: Integrator::ndf(1e-10),
            ..ShotSettings::default()
        },
    )
    .unwrap();
    assert_eq!(shot.outcome, airgun::Outcome::MuzzleExit);
    let e0 = shot.energy.rows[0].start;
    assert!(
        shot.energy.closure.abs() < 1e-7 * e0,
        "closure {} of {e0}",
        shot.energy.closure
    );
}

#[test]
fn bad_tables_are_refused_naming_the_row() {
    let mut tab = vec![
        "spring.table_compression_mm=[0, 50, 100, 150, 160]".to_string(),
        "spring.table_force_n=[0, 310, 300, 990, 1065]".to_string(),
        "spring.mass_kg=0.107".to_string(),
    ];
    let e = rs2_with(&tab).model().unwrap_err().to_string();
    assert!(
        e.contains("row 3") && e.contains("below the row before"),
        "{e}"
    );
    tab[1] = "spring.table_force_n=[0, 310, 640, 990, 1065]".into();
    tab[0] = "spring.table_compression_mm=[0, 50, 100, 150, 150]".into();
    let e = rs2_with(&tab).model().unwrap_err().to_string();
    assert!(e.contains("row 5") && e.contains("not above"), "{e}");
    tab[0] = "spring.table_compression_mm=[0, 30, 60, 90, 120]".into();
    let e = rs2_with(&tab).model().unwrap_err().to_string();
    assert!(e.contains("short of full cock"), "{e}");
    tab[0] = "spring.table_compression_mm=[0, 50, 100]".into();
    let e = rs2_with(&tab).model().unwrap_err().to_string();
    assert!(e.contains("3 compressions and 5 forces"), "{e}");
}
