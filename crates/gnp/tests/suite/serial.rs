//! JSON round trip and the errors of loading.

use super::Ring;
use gnp::evolution::Run;
use gnp::{GnpConfig, LoadError, Program};

fn learned_program() -> (Program, gnp::Library) {
    let ring = Ring::new();
    let mut config = GnpConfig::paper(3);
    config.evolution.population = 5;
    config.evolution.elite = 1;
    config.evolution.crossover = 2;
    config.evolution.mutation = 2;
    config.evolution.tournament = 2;
    config.episode.steps = 100;
    let mut run = Run::new(config, ring.library.clone(), 9);
    let best = run.advance(&ring).best;
    (best, ring.library)
}

#[test]
fn serialise_then_load_gives_the_identical_individual() {
    let (program, library) = learned_program();
    assert!(
        program
            .q_values()
            .iter()
            .any(|&q| q != 0.0 && q.fract() != 0.0)
    );
    let text = program.to_json_string();
    let loaded = Program::from_json_str(&text, &library).unwrap();
    assert_eq!(loaded, program);
    let bits = |p: &Program| p.q_values().iter().map(|q| q.to_bits()).collect::<Vec<_>>();
    assert_eq!(bits(&loaded), bits(&program));
}

fn load_error(edit: impl Fn(&mut serde_json::Value), expected: &str) {
    let (program, library) = learned_program();
    let mut value: serde_json::Value = serde_json::from_str(&program.to_json_string()).unwrap();
    edit(&mut value);
    let err = Program::from_json_str(&value.to_string(), &library).unwrap_err();
    assert!(
        err.to_string().contains(expected),
        "{err} (expected {expected:?})"
    );
}

#[test]
fn wrong_version_is_rejected() {
    load_error(
        |v| v["version"] = 2.into(),
        "format version 2 is not supported",
    );
}

#[test]
fn wrong_format_is_rejected() {
    load_error(
        |v| v["format"] = "something".into(),
        "format is \"something\"",
    );
}

#[test]
fn connection_to_the_start_node_is_rejected() {
    load_error(
        |v| v["nodes"][0]["subnodes"][1]["next"][0] = 0.into(),
        "node 1 subnode 1 branch 0: connection to 0 points to the start node",
    );
}

#[test]
fn self_loop_is_rejected() {
    load_error(
        |v| v["nodes"][2]["subnodes"][0]["next"][1] = 3.into(),
        "points to its own node",
    );
}

#[test]
fn parameter_out_of_range_is_rejected() {
    load_error(
        |v| v["nodes"][0]["subnodes"][0]["param"] = 99.into(),
        "parameter 99 outside",
    );
}

#[test]
fn unknown_function_is_rejected() {
    load_error(
        |v| v["nodes"][0]["subnodes"][0]["function"] = 7.into(),
        "function 7 does not exist",
    );
}

#[test]
fn wrong_subnode_count_is_rejected() {
    load_error(
        |v| {
            v["nodes"][4]["subnodes"].as_array_mut().unwrap().pop();
        },
        "node 5 has 2 subnodes, expected 3",
    );
}

#[test]
fn truncated_json_is_rejected() {
    let (program, library) = learned_program();
    let text = program.to_json_string();
    let err = Program::from_json_str(&text[..text.len() / 2], &library).unwrap_err();
    assert!(matches!(err, LoadError::Json(_)), "{err}");
    assert!(err.to_string().contains("line"), "{err}");
}
