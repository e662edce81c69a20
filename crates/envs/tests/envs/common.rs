//! The reference fixture (`fixtures/reference.json`, written by `tools/reference.py` from
//! Gymnasium and numpy themselves) and the decoding of its hex bit patterns.

#![allow(dead_code)] // each test file uses its own part

use std::sync::OnceLock;

use serde_json::Value;

/// The parsed fixture, read once per test binary.
pub fn fixture() -> &'static Value {
    static FIXTURE: OnceLock<Value> = OnceLock::new();
    FIXTURE.get_or_init(|| {
        let path = concat!(env!("CARGO_MANIFEST_DIR"), "/tests/fixtures/reference.json");
        let text = std::fs::read_to_string(path).expect("the reference fixture is readable");
        serde_json::from_str(&text).expect("the reference fixture is JSON")
    })
}

/// A string field.
pub fn text<'a>(value: &'a Value, key: &str) -> &'a str {
    value[key]
        .as_str()
        .unwrap_or_else(|| panic!("fixture field {key:?} is a string"))
}

/// Concatenated 8-digit hex float32 bit patterns.
pub fn f32s(hex: &str) -> Vec<f32> {
    words(hex, 8).map(|w| f32::from_bits(w as u32)).collect()
}

/// Concatenated 16-digit hex float64 bit patterns.
pub fn f64s(hex: &str) -> Vec<f64> {
    words(hex, 16).map(f64::from_bits).collect()
}

fn words(hex: &str, digits: usize) -> impl Iterator<Item = u64> + '_ {
    assert_eq!(hex.len() % digits, 0, "whole {digits}-digit words");
    (0..hex.len() / digits)
        .map(move |i| u64::from_str_radix(&hex[i * digits..(i + 1) * digits], 16).unwrap())
}

/// The fixture's versions, for failure messages.
pub fn versions() -> String {
    fixture()["versions"].to_string()
}
