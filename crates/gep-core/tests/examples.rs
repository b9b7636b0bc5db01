//! The two embedding examples solve their problems within a modest budget for a fixed seed.

#[path = "../examples/multiplexer.rs"]
mod multiplexer;
#[path = "../examples/symbolic_regression.rs"]
mod symbolic_regression;

#[test]
fn sextic_polynomial_is_found_exactly() {
    // about half of all runs solve it within 400 generations (9-12 of 20 seeds measured,
    // with and without inversion and either pairing)
    let mut solved = 0;
    for seed in 1..=10 {
        let mut engine = symbolic_regression::engine(seed, 400);
        let last = engine.run(|_| {}).unwrap();
        if last.best < 2000.0 {
            continue;
        }
        solved += 1;
        assert!(last.generation < 399, "stopped at the target");
        // the expression is exact away from the fitness cases too
        let ph = engine.express(&last.best_chromosome);
        for x in [-0.9, -0.31, 0.0, 0.47, 0.999] {
            let want = f64::powi(x, 6) - 2.0 * f64::powi(x, 4) + x * x;
            let got = ph.eval(&symbolic_regression::Arith, &x);
            assert!((got - want).abs() < 1e-9, "{x}: {got} vs {want}");
        }
    }
    assert!(
        solved >= 3,
        "{solved} of 10 seeds solved the sextic in 400 generations"
    );
}

#[test]
fn six_multiplexer_is_solved() {
    let mut engine = multiplexer::engine(1, 200);
    let last = engine.run(|_| {}).unwrap();
    assert_eq!(last.best, 64.0, "{}", last.best_expression);
    assert_eq!(multiplexer::target().count_ones(), 32);
}

#[path = "../examples/homeotic.rs"]
mod homeotic;

#[test]
fn homeotic_genes_reuse_their_adfs_and_solve_the_factor_problem() {
    let mut solved = 0;
    for seed in 1..=10 {
        let mut engine = homeotic::engine(true, seed, 300);
        let last = engine.run(|_| {}).unwrap();
        if last.best < 2000.0 {
            continue;
        }
        solved += 1;
        let ph = engine.express(&last.best_chromosome);
        for x in [-1.7, -0.4, 0.3, 1.9] {
            let got = ph.eval(&engine.problem().0, &x);
            assert!((got - homeotic::target(x)).abs() < 1e-9, "{x}: {got}");
        }
    }
    assert!(solved >= 5, "{solved} of 10 seeds solved it");
}
