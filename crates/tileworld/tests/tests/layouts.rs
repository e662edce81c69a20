//! Layouts: the fixed ones from their files, bad files and maps refused naming the entry or cell, random ones a function of their seed.

use super::*;
use std::path::Path;

#[test]
fn the_fixed_layouts_load_from_their_files_and_round_trip() {
    let fixed = Layout::fixed();
    assert_eq!(fixed.len(), 3);
    for (layout, name) in fixed.iter().zip(tileworld::layout::FIXED_NAMES) {
        let path = Path::new(env!("CARGO_MANIFEST_DIR"))
            .join("layouts")
            .join(format!("{name}.toml"));
        assert_eq!(&Layout::load(&path).unwrap(), layout);
        assert_eq!((layout.width(), layout.height()), (12, 12));
        assert_eq!(
            (
                layout.tiles().len(),
                layout.holes().len(),
                layout.agents().len()
            ),
            (3, 3, 3)
        );
        assert_eq!(&Layout::parse(&layout.to_toml(), "again").unwrap(), layout);
    }
}

/// Parsing `text` fails with a message containing every one of `expected`.
fn check_error(text: &str, expected: &[&str]) {
    let err = Layout::parse(text, "bad.toml").unwrap_err().to_string();
    assert!(err.starts_with("layout bad.toml: "), "{err}");
    for part in expected {
        assert!(err.contains(part), "{err:?} lacks {part:?}");
    }
}

const HEAD: &str = "name = \"x\"\nwidth = 6\nheight = 5\n";
const AGENTS: &str = "agents = [{ x = 1, y = 1, heading = \"east\" }]\n";

#[test]
fn bad_layout_files_name_the_entry_at_fault() {
    check_error(
        &format!("{HEAD}tiles = [[2, 2], [5, 2]]\nholes = [[3, 3], [4, 3]]\n{AGENTS}"),
        &[
            "tiles[1]",
            "(5, 2) is not inside the outer wall",
            "x in 1..=4",
        ],
    );
    check_error(
        &format!("{HEAD}tiles = [[2, 2]]\nholes = [[2, 2]]\n{AGENTS}"),
        &["holes[0]", "(2, 2) is already taken by tiles[0]"],
    );
    check_error(
        &format!("{HEAD}obstacles = [[1, 1]]\ntiles = []\nholes = []\n{AGENTS}"),
        &["agents[0]", "already taken by obstacles[0]"],
    );
    check_error(
        &format!("{HEAD}tiles = [[2, 2]]\nholes = []\n{AGENTS}"),
        &["holes", "0 holes for 1 tiles"],
    );
    check_error(
        "name = \"x\"\nwidth = 2\nheight = 5\ntiles = []\nholes = []\nagents = []\n",
        &["width", "2: expected 3..=64"],
    );
    check_error(
        &format!("{HEAD}tiles = []\nholes = []\nagents = []\n"),
        &["agents", "0 agents"],
    );
    check_error(
        &format!("{HEAD}tiles = []\nholes = []\n{AGENTS}colour = 3\n"),
        &["toml", "unknown field", "colour"],
    );
    check_error(
        &format!("{HEAD}tiles = []\nholes = []\nagents = [{{ x = 1, y = 1, heading = \"up\" }}]\n"),
        &["toml", "up"],
    );
}

#[test]
fn a_missing_file_is_named() {
    let err = Layout::load(Path::new("/nonexistent/l.toml")).unwrap_err();
    assert_eq!(err.entry, "file");
    assert!(err.to_string().contains("/nonexistent/l.toml"));
}

#[test]
fn bad_maps_name_the_cell() {
    let err = Layout::from_map("m", "#####\n#>?O#\n#####").unwrap_err();
    assert!(
        err.to_string().contains("map (2, 1): unknown cell '?'"),
        "{err}"
    );
    let err = Layout::from_map("m", "#####\n#>TO#\n####").unwrap_err();
    assert!(err.to_string().contains("map row 2"), "{err}");
    let err = Layout::from_map("m", "#####\n>.TO#\n#####").unwrap_err();
    assert!(err.to_string().contains("on the outer wall"), "{err}");
}

#[test]
fn random_layouts_are_valid_and_a_pure_function_of_the_seed() {
    for seed in 0..200u64 {
        let a = Layout::random(seed, 12, 12, 10).unwrap();
        assert_eq!(a, Layout::random(seed, 12, 12, 10).unwrap(), "seed {seed}");
        // Valid by the same checks as a file.
        assert_eq!(Layout::parse(&a.to_toml(), "again").unwrap(), a);
        assert_eq!(a.obstacles().len(), 10);
        assert_eq!(
            (a.tiles().len(), a.holes().len(), a.agents().len()),
            (3, 3, 3)
        );
        for &[x, y] in a.tiles() {
            assert!(
                (2..=9).contains(&x) && (2..=9).contains(&y),
                "tile ({x}, {y}) touches the wall"
            );
        }
    }
    assert_ne!(
        Layout::random(1, 12, 12, 10).unwrap(),
        Layout::random(2, 12, 12, 10).unwrap()
    );
    assert!(
        Layout::random(1, 6, 6, 10).is_err(),
        "16 inner cells cannot hold 19 entries"
    );
    assert!(Layout::random(1, 4, 12, 0).is_err());
}
