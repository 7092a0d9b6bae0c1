//! Property test over random valid guns across wide ranges (seeded): every
//! shot ends in a defined outcome, the energy budget closes to the integrator
//! tolerance, and the events come in a physically possible order.

use airgun::{fire, Outcome, Setup, ShotSettings};
use proptest::prelude::*;
use proptest::test_runner::{Config, RngAlgorithm, TestRng, TestRunner};

#[derive(Debug, Clone)]
struct Gun {
    rate: f64,
    spring_mass_g: f64,
    free_mm: f64,
    pre_frac: f64,
    stroke_mm: f64,
    piston_g: f64,
    seal_kgf: f64,
    chamber_mm: f64,
    port_frac: f64,
    channel_mm: f64,
    bore_mm: f64,
    barrel_m: f64,
    gap_mm: f64,
    pellet_g: f64,
    break_kgf: f64,
    elastic_kgf: f64,
    skirt: f64,
    elements: usize,
    twist: bool,
}

fn guns() -> impl Strategy<Value = Gun> {
    (
        (
            500.0..20_000.0f64,
            5.0..200.0f64,
            150.0..400.0f64,
            0.0..0.3f64,
            20.0..150.0f64,
        ),
        (
            20.0..800.0f64,
            0.0..5.0f64,
            15.0..40.0f64,
            0.05..0.5f64,
            0.0..40.0f64,
        ),
        (
            4.0..13.0f64,
            0.1..0.8f64,
            0.1..5.0f64,
            0.3..3.0f64,
            0.1..5.0f64,
        ),
        (0.0..1.0f64, 0.0..0.4f64, 1usize..20, any::<bool>()),
    )
        .prop_map(|(a, b, c, d)| Gun {
            rate: a.0,
            spring_mass_g: a.1,
            free_mm: a.2,
            pre_frac: a.3,
            stroke_mm: a.4.min(0.6 * a.2),
            piston_g: b.0,
            seal_kgf: b.1,
            chamber_mm: b.2,
            port_frac: b.3,
            channel_mm: b.4,
            bore_mm: c.0,
            barrel_m: c.1,
            gap_mm: c.2,
            pellet_g: c.3,
            break_kgf: c.4,
            elastic_kgf: d.0,
            skirt: d.1,
            elements: d.2,
            twist: d.3,
        })
}

fn setup(g: &Gun) -> Setup {
    let mut s = Setup::benchmark();
    let pre = g.pre_frac * (g.free_mm - g.stroke_mm);
    let sets = [
        "spring.total_coils=none".to_string(),
        "spring.outside_diameter_mm=none".into(),
        "spring.wire_diameter_mm=none".into(),
        "spring.shear_modulus_gpa=none".into(),
        "spring.density_kg_m3=none".into(),
        format!("spring.rate_n_per_m={}", g.rate),
        format!("spring.mass_kg={}", g.spring_mass_g * 1e-3),
        format!("spring.free_length_mm={}", g.free_mm),
        format!("spring.precompression_mm={pre}"),
        format!("chamber.stroke_mm={}", g.stroke_mm),
        format!("piston.mass_kg={}", g.piston_g * 1e-3),
        format!("piston.seal_friction_kgf={}", g.seal_kgf),
        format!("chamber.diameter_mm={}", g.chamber_mm),
        format!("chamber.port_diameter_mm={}", g.port_frac * g.chamber_mm),
        format!("chamber.port_length_mm={}", g.channel_mm),
        format!("barrel.bore_mm={}", g.bore_mm),
        format!("barrel.length_m={}", g.barrel_m),
        format!("barrel.breech_gap_mm={}", g.gap_mm),
        format!("pellet.mass_g={}", g.pellet_g),
        format!("pellet.breaking_force_kgf={}", g.break_kgf),
        format!("pellet.elastic_friction_kgf={}", g.elastic_kgf),
        format!("pellet.skirt_friction={}", g.skirt),
        format!("model.elements={}", g.elements),
        if g.twist {
            "barrel.twist_m_per_turn=0.4".into()
        } else {
            "barrel.twist_m_per_turn=none".into()
        },
    ];
    for a in &sets {
        s.set(a).unwrap();
    }
    s
}

#[test]
fn random_guns_end_cleanly_close_their_budget_and_order_their_events() {
    let config = Config {
        cases: 300,
        failure_persistence: None,
        ..Config::default()
    };
    let rng = TestRng::from_seed(RngAlgorithm::ChaCha, &[7u8; 32]);
    let mut runner = TestRunner::new_with_rng(config, rng);
    let outcomes = std::sync::Mutex::new(Vec::new());
    runner
        .run(&guns(), |g| {
            let model = setup(&g)
                .model()
                .map_err(|e| TestCaseError::fail(format!("invalid gun {g:?}: {e}")))?;
            let shot = fire(&model, &ShotSettings::default())
                .map_err(|e| TestCaseError::fail(format!("{g:?}: {e}")))?;
            outcomes.lock().unwrap().push(shot.outcome.clone());
            let e0 = shot.energy.start_total;
            prop_assert!(
                shot.energy.closure.abs() <= 1e-4 * e0,
                "closure {} of {e0} J",
                shot.energy.closure
            );
            prop_assert!(shot.muzzle_velocity.is_finite() && shot.muzzle_velocity >= 0.0);
            let kinds: Vec<&str> = shot.events.iter().map(|e| e.kind.as_str()).collect();
            prop_assert!(shot.events.windows(2).all(|w| w[0].time <= w[1].time));
            let start = kinds.iter().position(|k| *k == "pellet_start");
            match shot.outcome {
                Outcome::MuzzleExit | Outcome::PelletStopped => {
                    let last = *kinds.last().unwrap();
                    prop_assert!(last == "muzzle_exit" || last == "pellet_stop", "{kinds:?}");
                    prop_assert!(
                        start.is_some() && start.unwrap() < kinds.len() - 1,
                        "{kinds:?}"
                    );
                }
                Outcome::PelletNeverStarted => prop_assert!(start.is_none(), "{kinds:?}"),
                Outcome::TimeLimit => prop_assert!(start.is_some(), "{kinds:?}"),
            }
            // The piston can only be released after it was stopped.
            if let Some(r) = kinds.iter().position(|k| *k == "piston_release") {
                prop_assert!(
                    kinds[..r]
                        .iter()
                        .any(|k| matches!(*k, "piston_impact" | "piston_stick")),
                    "{kinds:?}"
                );
            }
            Ok(())
        })
        .unwrap();
    // The ranges must exercise real shots, not only guns too weak to fire.
    let o = outcomes.into_inner().unwrap();
    let exits = o.iter().filter(|x| **x == Outcome::MuzzleExit).count();
    eprintln!("{} cases: {exits} muzzle exits, outcomes {o:?}", o.len());
    assert!(
        exits * 4 >= o.len(),
        "only {exits} of {} cases left the muzzle",
        o.len()
    );
}

/// Found by the property test above (seed 7): a light pellet whose sliding
/// friction exceeds its breaking force used to start and then accelerate
/// backwards into the breech, emptying the breech gas. It must stop cleanly.
#[test]
fn regression_pellet_with_sliding_friction_above_its_breaking_force() {
    let g = Gun {
        rate: 14830.578528772983,
        spring_mass_g: 115.15276767369576,
        free_mm: 150.0,
        pre_frac: 0.0,
        stroke_mm: 20.0,
        piston_g: 20.0,
        seal_kgf: 0.0,
        chamber_mm: 15.0,
        port_frac: 0.05,
        channel_mm: 0.0,
        bore_mm: 4.0,
        barrel_m: 0.1,
        gap_mm: 0.1,
        pellet_g: 0.3,
        break_kgf: 0.1,
        elastic_kgf: 0.9553849843376977,
        skirt: 0.0,
        elements: 1,
        twist: false,
    };
    let shot = fire(&setup(&g).model().unwrap(), &ShotSettings::default()).unwrap();
    assert!(
        shot.pellet_travel >= 0.0,
        "the pellet moved backwards: {}",
        shot.pellet_travel
    );
    assert!(shot.energy.closure.abs() < 1e-4 * shot.energy.start_total);
}

/// Found by the input fuzzer: a stroke far below the resolution of the node
/// positions (`x_s0 + stroke == x_s0` in floating point) left the piston
/// "moving" at the wall, bouncing at every step without time passing. The
/// piston starts at the wall, the pellet never starts, and it takes a few steps.
#[test]
fn regression_a_stroke_below_position_resolution_is_a_piston_at_the_wall() {
    // The input files now refuse such a stroke as implausible (issue 15)...
    let mut s = airgun::Setup::benchmark();
    let m = s.model().unwrap();
    s.set("chamber.stroke_mm=5.7178550306677e-309").unwrap();
    let err = s.model().unwrap_err();
    assert!(err.to_string().contains("plausible range"), "{err}");
    // ... and the model, built directly, still fires it.
    let mut gun = m.gun().clone();
    gun.chamber.stroke = 5.7178550306677e-312;
    let m = airgun::model::Model::new(
        gun,
        m.pellet().clone(),
        m.air().clone(),
        m.options().clone(),
    )
    .unwrap();
    let shot = fire(&m, &ShotSettings::default()).unwrap();
    assert_eq!(shot.outcome, airgun::Outcome::PelletNeverStarted);
    assert!(shot.events.is_empty(), "{:?}", shot.events);
    assert!(shot.stats.steps < 1000, "{} steps", shot.stats.steps);
}
