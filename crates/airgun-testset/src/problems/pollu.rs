//! POLLU: the air-pollution model of the Dutch National Institute of
//! Public Health (Verwer), 20 species in 25 reactions.

use crate::Problem;

/// One reaction: rate constant, reactants (species indices, the rate is
/// `k` times their product) and the species it changes with their
/// stoichiometric coefficients.
struct Reaction {
    k: f64,
    reactants: &'static [usize],
    changes: &'static [(usize, f64)],
}

const fn r(k: f64, reactants: &'static [usize], changes: &'static [(usize, f64)]) -> Reaction {
    Reaction {
        k,
        reactants,
        changes,
    }
}

/// The 25 reactions of the test set's `pollu.f` (species 0-based).
const REACTIONS: [Reaction; 25] = [
    r(0.35, &[0], &[(0, -1.0), (1, 1.0), (2, 1.0)]),
    r(26.6, &[1, 3], &[(0, 1.0), (1, -1.0), (3, -1.0)]),
    r(1.23e4, &[4, 1], &[(0, 1.0), (1, -1.0), (4, -1.0), (5, 1.0)]),
    r(8.6e-4, &[6], &[(4, 2.0), (6, -1.0), (7, 1.0)]),
    r(8.2e-4, &[6], &[(6, -1.0), (7, 1.0)]),
    r(1.5e4, &[6, 5], &[(4, 1.0), (5, -1.0), (6, -1.0), (7, 1.0)]),
    r(1.3e-4, &[8], &[(4, 1.0), (7, 1.0), (8, -1.0), (9, 1.0)]),
    r(2.4e4, &[8, 5], &[(5, -1.0), (8, -1.0), (10, 1.0)]),
    r(
        1.65e4,
        &[10, 1],
        &[(0, 1.0), (1, -1.0), (9, 1.0), (10, -1.0), (11, 1.0)],
    ),
    r(9.0e3, &[10, 0], &[(0, -1.0), (10, -1.0), (12, 1.0)]),
    r(0.022, &[12], &[(0, 1.0), (10, 1.0), (12, -1.0)]),
    r(1.2e4, &[9, 1], &[(0, 1.0), (1, -1.0), (9, -1.0), (13, 1.0)]),
    r(1.88, &[13], &[(4, 1.0), (6, 1.0), (13, -1.0)]),
    r(1.63e4, &[0, 5], &[(0, -1.0), (5, -1.0), (14, 1.0)]),
    r(4.8e6, &[2], &[(2, -1.0), (3, 1.0)]),
    r(3.5e-4, &[3], &[(3, -1.0), (15, 1.0)]),
    r(0.0175, &[3], &[(2, 1.0), (3, -1.0)]),
    r(1.0e8, &[15], &[(5, 2.0), (15, -1.0)]),
    r(4.44e11, &[15], &[(2, 1.0), (15, -1.0)]),
    r(
        1240.0,
        &[16, 5],
        &[(4, 1.0), (5, -1.0), (16, -1.0), (17, 1.0)],
    ),
    r(2.1, &[18], &[(1, 1.0), (18, -1.0)]),
    r(5.78, &[18], &[(0, 1.0), (2, 1.0), (18, -1.0)]),
    r(0.0474, &[0, 3], &[(0, -1.0), (3, -1.0), (18, 1.0)]),
    r(1780.0, &[18, 0], &[(0, -1.0), (18, -1.0), (19, 1.0)]),
    r(3.12, &[19], &[(0, 1.0), (18, 1.0), (19, -1.0)]),
];

/// Number of species.
const N: usize = 20;

/// The structural pattern: species `s` depends on `a` where a reaction
/// with reactant `a` changes `s`; each entry once, and the diagonal.
fn pattern() -> Vec<(usize, usize)> {
    let mut on = [[false; N]; N];
    for re in &REACTIONS {
        for &a in re.reactants {
            for &(s, _) in re.changes {
                on[s][a] = true;
            }
        }
    }
    (0..N)
        .flat_map(|r| (0..N).map(move |c| (r, c)))
        .filter(|&(r, c)| on[r][c] || r == c)
        .collect()
}

/// POLLU: `y' = S r(y)`, mass-action rates `r_k = k_k prod(reactants)`,
/// `t` in `[0, 60]`.
pub fn pollu() -> Problem {
    fn f(_t: f64, y: &[f64], d: &mut [f64]) {
        d.fill(0.0);
        for re in &REACTIONS {
            let rate = re.reactants.iter().fold(re.k, |p, &s| p * y[s]);
            for &(s, c) in re.changes {
                d[s] += c * rate;
            }
        }
    }
    /// `J = S dr/dy`, `dr_k/dy_a = k_k prod(reactants other than a)` (no
    /// reaction has a repeated reactant).
    fn jac(_t: f64, y: &[f64], j: &mut [f64]) {
        j.fill(0.0);
        for re in &REACTIONS {
            for (ia, &a) in re.reactants.iter().enumerate() {
                let dr = re
                    .reactants
                    .iter()
                    .enumerate()
                    .filter(|&(ib, _)| ib != ia)
                    .fold(re.k, |p, (_, &s)| p * y[s]);
                for &(s, c) in re.changes {
                    j[N * s + a] += c * dr;
                }
            }
        }
    }
    let mut y0 = vec![0.0; N];
    for (i, v) in [
        (1, 0.2),
        (3, 0.04),
        (6, 0.1),
        (7, 0.3),
        (8, 0.01),
        (16, 0.007),
    ] {
        y0[i] = v;
    }
    Problem {
        name: "POLLU",
        summary: "Air pollution (Verwer), 20 species, 25 reactions, t in [0, 60]",
        t0: 0.0,
        t_end: 60.0,
        y0,
        reference: vec![
            0.5646255480022769e-1,
            0.1342484130422339,
            0.4139734331099427e-8,
            0.5523140207484359e-2,
            0.2018977262302196e-6,
            0.1464541863493966e-6,
            0.7784249118997964e-1,
            0.3245075353396018,
            0.7494013383880406e-2,
            0.1622293157301561e-7,
            0.1135863833257075e-7,
            0.2230505975721359e-2,
            0.208_716_288_279_863e-3,
            0.1396921016840158e-4,
            0.8964884856898295e-2,
            0.4352846369330103e-17,
            0.6899219696263405e-2,
            0.1007803037365946e-3,
            0.1772146513969984e-5,
            0.5682943292316392e-4,
        ],
        reference_source: "pollu.f: RADAU5, Cray C90, uround 1.01e-19",
        atol_per_rtol: 1e-4,
        sparsity: Some(pattern()),
        f,
        jac,
    }
}
