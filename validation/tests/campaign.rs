//! The robustness campaign's CI version: a few random guns, the native NDF
//! and BDF and diffsol's BDF from loose to tight tolerances; no shot may
//! fail, panic or give a non-finite result (`just campaign` counts the
//! outcomes of many more).

use airgun_validation::campaign::{draw, run, Class, Plan};

#[test]
fn random_guns_are_drawn_reproducibly_and_every_shot_finishes() {
    let (a, _) = draw(7, 3, 40);
    let (b, _) = draw(7, 3, 40);
    assert_eq!(
        a.iter().map(|d| d.sets.clone()).collect::<Vec<_>>(),
        b.iter().map(|d| d.sets.clone()).collect::<Vec<_>>()
    );
    let plan = Plan {
        seed: 15,
        integrators: vec![("ndf", vec![6]), ("native-bdf", vec![6]), ("bdf", vec![6])],
        tolerances: vec![1e-2, 1e-3, 1e-5, 1e-7],
        elements: vec![40],
        max_steps: None,
    };
    let c = run(&plan).unwrap();
    assert_eq!(c.trials.len(), 72);
    for (_, t) in &c.trials {
        assert!(
            !matches!(t.class, Class::Panic | Class::NonFinite | Class::Failure(_)),
            "gun {} with {} at {}: {:?}",
            t.gun,
            t.integrator,
            t.tol,
            t.class
        );
    }
    let md = airgun_validation::campaign_markdown(&c);
    assert!(md.contains("| 40 | ndf | 1e-5 | 6 |"), "{md}");
}

/// `--only` keeps the plan's integrators with their guns and in its order,
/// and adds catalogue integrators the plan does not fire with the guns of
/// its fast methods (it used to drop them, and fire nothing).
#[test]
fn only_keeps_the_plans_integrators_and_adds_the_others_with_the_fast_guns() {
    let names: Vec<String> = ["ndf-stald", "tsit45", "ndf", "no-such", "ndf-stald"]
        .iter()
        .map(|s| s.to_string())
        .collect();
    let plan = Plan::full(1000).only(&names);
    assert_eq!(
        plan.integrators,
        vec![
            ("ndf", vec![1000, 100]),
            ("tsit45", vec![100, 10]),
            ("ndf-stald", vec![1000, 100]),
        ]
    );
}

/// Euler at the paper's step leaves the domain on a few guns (the breech's
/// gas mass or energy goes negative); the campaign fires those again at the
/// step the failure names, so every shot of the cell gets an answer "at a
/// step it accepts". Guns 26 and 29 of seed 15 are two such guns.
#[test]
fn euler_shots_that_leave_the_domain_are_fired_again_at_the_step_named() {
    let plan = Plan {
        seed: 15,
        integrators: vec![("euler", vec![30])],
        tolerances: vec![2e-8],
        elements: vec![40],
        max_steps: Some(10_000_000),
    };
    let c = run(&plan).unwrap();
    for (_, t) in &c.trials {
        assert!(
            !matches!(t.class, Class::Panic | Class::NonFinite | Class::Failure(_)),
            "gun {}: {:?}",
            t.gun,
            t.class
        );
        if let Some(h) = t.refired_step {
            assert!(h < 2e-8, "gun {}: refired at {h}", t.gun);
        }
    }
    let refired: Vec<usize> = c
        .trials
        .iter()
        .filter(|(_, t)| t.refired_step.is_some())
        .map(|(_, t)| t.gun)
        .collect();
    assert_eq!(refired, vec![26, 29]);
    let md = airgun_validation::campaign_markdown(&c);
    assert!(md.contains("| 40 | euler | 2e-8 | 2 | 30 |"), "{md}");
}

/// CVODE at its defaults stalls on campaign gun 0 (seed 15, 40 elements) at
/// 1e-3: the gas sits near equal pressures across the port for 18 ms and
/// the breech gas's error estimate is Newton's residue, so the step holds
/// at 1e-8 s (2.09 million steps to the muzzle). With the gun's settings
/// (Newton to 1e-3 of the tolerance, a new matrix every step, the second
/// step at most 100 times the first) it fires in a few hundred; and gun 1
/// at 1e-2, whose piston restarts from rest with its net force just above
/// the seal friction, no longer chatters.
#[cfg(feature = "cvode")]
#[test]
fn cvode_on_a_gun_fires_where_its_defaults_stall_or_chatter() {
    use airgun::{fire, Integrator, ShotSettings};
    let (guns, _) = draw(15 ^ 40, 2, 40);
    let shoot = |gun: usize, tol: f64, defaults: bool, max_steps: u64| {
        let model = guns[gun].setup.model().unwrap();
        let settings = ShotSettings {
            integrator: Integrator::Cvode {
                rtol: tol,
                atol: tol,
                defaults,
            },
            max_steps: Some(max_steps),
            ..ShotSettings::default()
        };
        fire(&model, &settings)
    };
    let strict = shoot(0, 1e-3, false, 100_000).unwrap();
    assert!(strict.stats.steps < 5_000, "{} steps", strict.stats.steps);
    assert!(shoot(0, 1e-3, true, 100_000).is_err());
    assert!(shoot(1, 1e-2, false, 100_000).is_ok());
}
