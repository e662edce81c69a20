//! Fuzzing the loaders: arbitrary bytes and mutated valid files never panic; they load or they
//! fail with an error. (A bounded proptest run, so CI runs it on every commit.)

use gnprl::{Checkpoint, ExperimentConfig};
use proptest::prelude::*;

fn valid_config() -> String {
    ExperimentConfig::default().to_toml()
}

fn valid_arena() -> String {
    khepera::Arena::builtin("default").unwrap().to_toml_string()
}

fn valid_program() -> String {
    let config = gnp::ProgramConfig {
        judgment_nodes: 8,
        processing_nodes: 6,
        subnodes: gnp::Subnodes::Fixed(3),
    };
    gnp::Program::random(&config, gnprl::wall_library(), &mut gnp::seed::rng(4)).to_json_string()
}

fn valid_checkpoint() -> String {
    let program: serde_json::Value = serde_json::from_str(&valid_program()).unwrap();
    serde_json::json!({
        "format": "gnprl-checkpoint", "version": 1, "config": valid_config(), "generation": 0,
        "history": [], "last_best": null, "population": [program],
    })
    .to_string()
}

/// Applies byte edits (position, new byte or deletion) to `text`.
fn mutate(text: &str, edits: &[(usize, Option<u8>)]) -> String {
    let mut bytes = text.as_bytes().to_vec();
    for &(at, byte) in edits {
        if bytes.is_empty() {
            break;
        }
        let i = at % bytes.len();
        match byte {
            Some(b) => bytes[i] = b,
            None => {
                bytes.remove(i);
            }
        }
    }
    String::from_utf8_lossy(&bytes).into_owned()
}

fn load_all(text: &str) {
    let _ = ExperimentConfig::from_toml_str(text, "fuzz.toml");
    let _ = khepera::Arena::from_toml_str(text);
    let _ = gnp::Program::from_json_str(text, gnprl::wall_library());
    let _ = Checkpoint::parse(text, "fuzz.json");
    let _ = text.parse::<gnprl::FaultSchedule>();
}

#[test]
fn the_valid_files_load() {
    ExperimentConfig::from_toml_str(&valid_config(), "c").unwrap();
    khepera::Arena::from_toml_str(&valid_arena()).unwrap();
    gnp::Program::from_json_str(&valid_program(), gnprl::wall_library()).unwrap();
    Checkpoint::parse(&valid_checkpoint(), "c").unwrap();
}

proptest! {
    #![proptest_config(ProptestConfig { cases: 300, ..ProptestConfig::default() })]

    #[test]
    fn arbitrary_bytes_never_panic(bytes in proptest::collection::vec(any::<u8>(), 0..400)) {
        load_all(&String::from_utf8_lossy(&bytes));
    }

    #[test]
    fn mutated_valid_files_never_panic(
        which in 0usize..4,
        edits in proptest::collection::vec((any::<usize>(), proptest::option::of(any::<u8>())), 1..8),
    ) {
        let base = match which {
            0 => valid_config(),
            1 => valid_arena(),
            2 => valid_program(),
            _ => valid_checkpoint(),
        };
        load_all(&mutate(&base, &edits));
    }

    #[test]
    fn mutated_numbers_in_programs_are_rejected_or_valid(node in 0usize..14, sub in 0usize..3, value in any::<i64>()) {
        let mut v: serde_json::Value = serde_json::from_str(&valid_program()).unwrap();
        v["nodes"][node]["subnodes"][sub]["next"][0] = value.into();
        if let Ok(p) = gnp::Program::from_json_str(&v.to_string(), gnprl::wall_library()) {
            prop_assert!(p.validate(gnprl::wall_library()).is_ok());
        }
    }
}
