//! Arena files: malformed ones each give their own clear error; the built-in arenas load,
//! validate and round-trip through TOML.

use khepera::{Arena, ArenaError, Pose, World};

use crate::config;

const START: &str = "[start]\nx = 0.5\ny = 0.5\ntheta_deg = 0.0\n";
const WALL: &str = "[[walls]]\na = [0.0, 0.0]\nb = [1.0, 0.0]\nthickness = 0.01\n";

/// `text` must fail to load with a message containing `expected`.
fn check(text: &str, expected: &str) {
    match Arena::from_toml_str(text) {
        Ok(_) => panic!("accepted:\n{text}"),
        Err(e) => {
            let msg = e.to_string();
            assert!(
                msg.contains(expected),
                "message {msg:?} lacks {expected:?} for:\n{text}"
            );
        }
    }
}

#[test]
fn malformed_arena_files_give_their_own_clear_errors() {
    // TOML syntax, with the line.
    check("name = \"x\"\n[start\nx = 1", "line 2");
    // Unknown keys, at the top and in an entry.
    check(
        &format!("name = \"x\"\ncolour = \"red\"\n{START}{WALL}"),
        "unknown field `colour`",
    );
    check(
        &format!("name = \"x\"\n{START}[[walls]]\na = [0.0, 0.0]\nb = [1.0, 0.0]\nthick = 0.01\n"),
        "unknown field `thick`",
    );
    // Missing keys and wrong types.
    check(&format!("name = \"x\"\n{WALL}"), "missing field `start`");
    check(
        &format!("name = \"x\"\n{START}[[walls]]\na = [0.0, 0.0]\nb = [1.0, 0.0]\n"),
        "missing field `thickness`",
    );
    check(
        &format!("name = \"x\"\n{START}[[walls]]\na = [0.0]\nb = [1.0, 0.0]\nthickness = 0.01\n"),
        "line 7",
    );
    check(
        &format!("name = \"x\"\n{START}[[obstacles]]\ncenter = [0.1, 0.1]\nradius = \"big\"\n"),
        "line 8",
    );
    // Semantic errors name the entry and the value.
    check(
        &format!(
            "name = \"x\"\n{START}{WALL}[[walls]]\na = [0.2, 0.5]\nb = [0.2, 0.5]\nthickness = 0.01\n"
        ),
        "wall 1: zero length (a = b = [0.2, 0.5])",
    );
    check(
        &format!(
            "name = \"x\"\n{START}[[walls]]\na = [0.0, nan]\nb = [1.0, 0.0]\nthickness = 0.01\n"
        ),
        "wall 0: a[1] is not finite (NaN)",
    );
    check(
        &format!(
            "name = \"x\"\n{START}[[walls]]\na = [0.0, 0.0]\nb = [inf, 0.0]\nthickness = 0.01\n"
        ),
        "wall 0: b[0] is not finite (inf)",
    );
    check(
        &format!(
            "name = \"x\"\n{START}[[walls]]\na = [0.0, 0.0]\nb = [1.0, 0.0]\nthickness = 0.0\n"
        ),
        "wall 0: thickness must be > 0, got 0",
    );
    check(
        &format!(
            "name = \"x\"\n{START}[[obstacles]]\ncenter = [0.1, 0.1]\nradius = 0.02\n[[obstacles]]\ncenter = [0.9, 0.9]\nradius = -0.1\n"
        ),
        "obstacle 1: radius must be > 0, got -0.1",
    );
    check(
        &format!("name = \"x\"\n{START}"),
        "arena has no walls or obstacles",
    );
    check(
        &format!("name = \"  \"\n{START}{WALL}"),
        "arena name must not be empty",
    );
    check(
        &format!("name = \"x\"\n[start]\nx = 0.5\ny = nan\ntheta_deg = 0.0\n{WALL}"),
        "start: y is not finite (NaN)",
    );
    check(
        &format!(
            "name = \"x\"\n[start]\nx = 0.5\ny = 0.51\ntheta_deg = 0.0\n{WALL}{WALL}[[walls]]\na = [0.0, 0.5]\nb = [1.0, 0.5]\nthickness = 0.01\n"
        ),
        "start pose overlaps wall 2 (distance 0.010 m < 0.0285 m + half thickness 0.005 m)",
    );
    check(
        &format!("name = \"x\"\n{START}{WALL}[[obstacles]]\ncenter = [0.55, 0.5]\nradius = 0.03\n"),
        "start pose overlaps obstacle 0 (distance 0.050 m < 0.0285 m + radius 0.03 m)",
    );
}

#[test]
fn coordinates_and_sizes_beyond_the_limits_are_errors_that_name_them() {
    // Today's 2 km square and 1 km sizes load.
    let far = "[[walls]]\na = [-1000.0, -1000.0]\nb = [1000.0, 1000.0]\nthickness = 1000.0\n";
    let text = format!("name = \"x\"\n[start]\nx = 1000.0\ny = -1000.0\ntheta_deg = 0.0\n{far}");
    assert!(Arena::from_toml_str(&text).is_ok());
    check(
        &format!(
            "name = \"x\"\n{START}[[walls]]\na = [-1e300, 0.0]\nb = [1e300, 0.0]\nthickness = 0.01\n"
        ),
        "wall 0: a[0] = -1e300 m lies beyond the arena limit of ±1000 m",
    );
    check(
        &format!(
            "name = \"x\"\n{START}{WALL}[[walls]]\na = [0.0, 0.0]\nb = [0.0, 1000.5]\nthickness = 0.01\n"
        ),
        "wall 1: b[1] = 1000.5 m lies beyond the arena limit of ±1000 m",
    );
    check(
        &format!(
            "name = \"x\"\n{START}[[walls]]\na = [0.0, 0.0]\nb = [1.0, 0.0]\nthickness = 2000.0\n"
        ),
        "wall 0: thickness = 2000.0 m exceeds the arena limit of 1000 m",
    );
    check(
        &format!("name = \"x\"\n{START}[[obstacles]]\ncenter = [0.1, -1001.0]\nradius = 0.02\n"),
        "obstacle 0: center[1] = -1001.0 m lies beyond the arena limit of ±1000 m",
    );
    check(
        &format!("name = \"x\"\n{START}[[obstacles]]\ncenter = [0.1, 0.1]\nradius = 1e9\n"),
        "obstacle 0: radius = 1000000000.0 m exceeds the arena limit of 1000 m",
    );
    check(
        &format!("name = \"x\"\n[start]\nx = 5000.0\ny = 0.5\ntheta_deg = 0.0\n{WALL}"),
        "start: x = 5000.0 m lies beyond the arena limit of ±1000 m",
    );
}

#[test]
fn touching_at_the_start_is_allowed() {
    let text = format!("name = \"x\"\n[start]\nx = 0.5\ny = 0.0335\ntheta_deg = 0.0\n{WALL}");
    assert!(Arena::from_toml_str(&text).is_ok());
}

#[test]
fn the_built_in_arenas_load_validate_and_round_trip() {
    assert_eq!(Arena::builtin_names(), &["default", "square", "maze"]);
    for name in Arena::builtin_names() {
        let arena = Arena::builtin(name).unwrap();
        assert_eq!(arena.name(), *name);
        assert!(!arena.description().is_empty(), "{name} has no description");
        let text = arena.to_toml_string();
        let again = Arena::from_toml_str(&text)
            .unwrap_or_else(|e| panic!("{name} does not round-trip: {e}\n{text}"));
        assert_eq!(again, arena);
        assert_eq!(again.walls(), arena.walls());
        assert_eq!(again.obstacles(), arena.obstacles());
        assert_eq!(again.start(), arena.start());
        // Everything lies inside the bounds.
        let (lo, hi) = arena.bounds();
        for w in arena.walls() {
            for p in [w.a, w.b] {
                assert!(p[0] >= lo[0] && p[0] <= hi[0] && p[1] >= lo[1] && p[1] <= hi[1]);
            }
        }
        // A world starts at the start pose.
        let world = World::new(&arena, &config(true), 1);
        assert_eq!(world.pose().x, arena.start().x);
        assert!(Arena::by_name_or_path(name).is_ok());
    }
    assert!(Arena::builtin("nope").is_none());
}

#[test]
fn the_default_arena_is_a_one_metre_room_with_inner_walls_and_obstacles() {
    let arena = Arena::builtin("default").unwrap();
    let (lo, hi) = arena.bounds();
    assert!(
        (hi[0] - lo[0] - 1.01).abs() < 1e-9 && (hi[1] - lo[1] - 1.01).abs() < 1e-9,
        "{lo:?} {hi:?}"
    );
    assert!(arena.walls().len() > 4, "no inner walls");
    assert!((2..=4).contains(&arena.obstacles().len()));
}

#[test]
fn with_start_validates_the_new_pose() {
    let arena = Arena::builtin("square").unwrap();
    let moved = arena
        .with_start(Pose::from_degrees(0.5, 0.5, 90.0))
        .unwrap();
    assert_eq!(moved.start(), Pose::from_degrees(0.5, 0.5, 90.0));
    assert_eq!(moved.walls(), arena.walls());
    let e = arena
        .with_start(Pose::from_degrees(0.01, 0.5, 0.0))
        .unwrap_err()
        .to_string();
    assert!(e.contains("start pose overlaps wall 3"), "{e}");
    let e = arena
        .with_start(Pose {
            x: f64::INFINITY,
            y: 0.5,
            theta: 0.0,
        })
        .unwrap_err()
        .to_string();
    assert!(e.contains("start: x is not finite (inf)"), "{e}");
}

#[test]
fn loading_by_path_reports_a_missing_file() {
    let e = Arena::by_name_or_path("/nonexistent/arena.toml").unwrap_err();
    assert!(
        matches!(&e, ArenaError::NotFound { spec } if spec == "/nonexistent/arena.toml"),
        "{e:?}"
    );
    assert_eq!(
        e.to_string(),
        "arena \"/nonexistent/arena.toml\": not a built-in arena (default, square, maze) and no \
         file of that name"
    );
    let dir = std::env::temp_dir().join(format!("khepera-arena-test-{}", std::process::id()));
    std::fs::create_dir_all(&dir).unwrap();
    let path = dir.join("square.toml");
    std::fs::write(&path, Arena::builtin("square").unwrap().to_toml_string()).unwrap();
    let loaded = Arena::by_name_or_path(path.to_str().unwrap()).unwrap();
    assert_eq!(loaded, Arena::builtin("square").unwrap());
    std::fs::remove_dir_all(&dir).unwrap();
}

#[test]
fn an_unknown_arena_name_lists_the_built_in_ones() {
    let e = Arena::by_name_or_path("nope").unwrap_err();
    assert!(
        matches!(&e, ArenaError::NotFound { spec } if spec == "nope"),
        "{e:?}"
    );
    let message = e.to_string();
    assert_eq!(
        message,
        "arena \"nope\": not a built-in arena (default, square, maze) and no file of that name"
    );
    for name in Arena::builtin_names() {
        assert!(message.contains(name), "{message}");
    }
    // A path through a file, as if it were a directory, names no file either.
    let file = std::env::temp_dir().join(format!("khepera-not-a-dir-{}", std::process::id()));
    std::fs::write(&file, "").unwrap();
    let spec = file.join("arena.toml");
    let e = Arena::by_name_or_path(spec.to_str().unwrap()).unwrap_err();
    std::fs::remove_file(&file).unwrap();
    assert!(matches!(e, ArenaError::NotFound { .. }), "{e:?}");
}

#[test]
fn an_existing_file_that_cannot_be_read_is_still_an_io_error() {
    // A directory exists but cannot be read as a file.
    let dir = std::env::temp_dir().join(format!("khepera-arena-dir-{}", std::process::id()));
    std::fs::create_dir_all(&dir).unwrap();
    let e = Arena::by_name_or_path(dir.to_str().unwrap()).unwrap_err();
    std::fs::remove_dir_all(&dir).unwrap();
    assert!(
        matches!(&e, ArenaError::Io { path, .. } if *path == dir),
        "{e:?}"
    );
    assert!(
        e.to_string()
            .starts_with(&format!("cannot read arena file {}: ", dir.display())),
        "{e}"
    );
}
