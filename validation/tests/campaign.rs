//! The robustness campaign's CI version: a few random guns, the default
//! integrator at two tolerances; no shot may panic or give a non-finite
//! result (integrator failures are counted by `just campaign`, not here:
//! issue 15 is not finished).

use airgun_validation::campaign::{draw, run, Class, Plan};

#[test]
fn random_guns_are_drawn_reproducibly_and_never_panic() {
    let (a, _) = draw(7, 3, 40);
    let (b, _) = draw(7, 3, 40);
    assert_eq!(
        a.iter().map(|d| d.sets.clone()).collect::<Vec<_>>(),
        b.iter().map(|d| d.sets.clone()).collect::<Vec<_>>()
    );
    let plan = Plan {
        seed: 15,
        integrators: vec![("ndf", 3)],
        tolerances: vec![1e-5, 1e-7],
        elements: vec![40],
    };
    let c = run(&plan).unwrap();
    assert_eq!(c.trials.len(), 6);
    for (_, t) in &c.trials {
        assert!(
            !matches!(t.class, Class::Panic | Class::NonFinite),
            "gun {} at {}: {:?}",
            t.gun,
            t.tol,
            t.class
        );
    }
    let md = airgun_validation::campaign_markdown(&c);
    assert!(md.contains("| 40 | ndf | 1e-5 | 3 |"), "{md}");
}
