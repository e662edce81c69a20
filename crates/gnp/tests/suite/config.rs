//! Configuration: defaults are the paper's, TOML loading, validation messages.

use gnp::GnpConfig;

#[test]
fn defaults_are_the_papers_table_2() {
    let c = GnpConfig::default();
    assert_eq!(
        (c.program.judgment_nodes, c.program.processing_nodes),
        (8, 6)
    );
    assert_eq!(
        (
            c.evolution.population,
            c.evolution.elite,
            c.evolution.crossover,
            c.evolution.mutation
        ),
        (600, 1, 240, 359)
    );
    assert_eq!(
        (c.evolution.crossover_rate, c.evolution.mutation_rate),
        (0.1, 0.01)
    );
    assert_eq!(
        (c.learning.alpha, c.learning.gamma, c.learning.epsilon),
        (0.9, 0.3, 0.1)
    );
    assert_eq!(
        (
            c.timing.judgment_delay,
            c.timing.processing_delay,
            c.timing.step_threshold
        ),
        (1, 5, 10)
    );
    assert_eq!(c.episode.steps, 1000);
    c.validate().unwrap();
}

fn check(toml_text: &str, expected: &str) {
    let result = toml::from_str::<GnpConfig>(toml_text)
        .map_err(|e| e.to_string())
        .and_then(|c| c.validate().map_err(|e| e.to_string()));
    let err = result.expect_err("should be rejected");
    assert!(
        err.contains(expected),
        "{err:?} does not contain {expected:?}"
    );
}

#[test]
fn bad_values_are_rejected_naming_the_key() {
    check("[evolution]\npopulation = 0\n", "evolution.population = 0");
    check(
        "[evolution]\nmutation = 358\n",
        "evolution.elite + evolution.crossover + evolution.mutation = 1 + 240 + 358 = 599",
    );
    check("[learning]\nalpha = 1.5\n", "learning.alpha = 1.5");
    check("[learning]\nalpha = 0.0\n", "learning.alpha = 0");
    check("[learning]\nepsilon = -0.1\n", "learning.epsilon = -0.1");
    check("[learning]\ngamma = 1.0\n", "learning.gamma = 1");
    check("[learning]\ngamma = nan\n", "learning.gamma = NaN");
    check(
        "[evolution]\nmutation_rate = inf\n",
        "evolution.mutation_rate = inf",
    );
    check(
        "[evolution]\ntournament = 601\n",
        "evolution.tournament = 601",
    );
    check(
        "[program]\nsubnodes = 0\n",
        "subnodes = 0\n  |            ^\n0 is not a number of subnodes",
    );
    check(
        "[program]\nsubnodes = \"many\"\n",
        "\"many\" is not a number of subnodes (1..=64) or \"adaptive\"",
    );
    // An adaptive program's base must leave alternatives to open.
    check(
        "[program]\nsubnodes = \"adaptive\"\n[adaptive]\nbase_subnodes = 4\n",
        "adaptive.base_subnodes = 4",
    );
    check(
        "[timing]\njudgment_delay = 0\n",
        "timing.judgment_delay = 0",
    );
    check("[episode]\nsteps = 0\n", "episode.steps = 0");
    check("[learning]\nalhpa = 0.5\n", "unknown field `alhpa`");
    check("[learnin]\nalpha = 0.5\n", "unknown field `learnin`");
}

#[test]
fn partial_files_keep_the_other_defaults() {
    let c: GnpConfig = toml::from_str("[program]\nsubnodes = 4\n").unwrap();
    assert_eq!(c.program.subnodes, gnp::Subnodes::Fixed(4));
    assert_eq!(c.program.judgment_nodes, 8);
    assert_eq!(c.learning.alpha, 0.9);
    let text = toml::to_string(&c).unwrap();
    assert_eq!(toml::from_str::<GnpConfig>(&text).unwrap(), c);
}
