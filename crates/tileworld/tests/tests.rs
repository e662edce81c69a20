//! The tileworld test binary: rules, senses, fitness, layouts and the experiment, in one link.
//!
//! Worlds are hand-drawn ASCII maps (`Layout::from_map`: `#` wall/obstacle, `.` floor, `T` tile,
//! `O` hole, `^ > v <` agents), so every expected result can be checked on paper.

use gnp::{ExecParams, GnpConfig, NodeId, Program, ProgramConfig, StepRecord, Task, run_episode};
use tileworld::task::{self, library, timing};
use tileworld::{
    Cell, EPISODE_STEPS, Error, ExperimentSize, Grid, Heading, Layout, Move, Relative, TileTask,
};

fn layout(map: &str) -> Layout {
    Layout::from_map("test", map).expect("a valid test map")
}

fn grid(map: &str) -> Grid {
    Grid::new(&layout(map))
}

/// Trims every line of a map, so that maps can be indented in the source.
fn normalise(map: &str) -> String {
    map.lines()
        .map(str::trim)
        .filter(|l| !l.is_empty())
        .map(|l| format!("{l}\n"))
        .collect()
}

mod rules {
    use super::*;

    /// Agent 0 moves forward once in `before`: the move is `expected` and the world `after`.
    fn check(before: &str, expected: Move, after: &str) {
        let mut g = grid(before);
        assert_eq!(g.forward(0), expected, "move in\n{before}");
        assert_eq!(
            g.render(),
            normalise(after),
            "world after the move in\n{before}"
        );
    }

    #[test]
    fn an_agent_steps_onto_free_floor() {
        check(
            "######\n#>..O#\n#T...#\n######",
            Move::Moved,
            "######\n#.>.O#\n#T...#\n######",
        );
    }

    #[test]
    fn a_tile_is_pushed_onto_floor_and_the_agent_follows() {
        check(
            "#######\n#>T..O#\n#######",
            Move::Pushed,
            "#######\n#.>T.O#\n#######",
        );
    }

    #[test]
    fn a_tile_pushed_into_a_hole_fills_it_and_both_vanish() {
        check(
            "#######\n#>TO..#\n#######",
            Move::Dropped,
            "#######\n#.>...#\n#######",
        );
    }

    #[test]
    fn a_tile_against_the_wall_does_not_move() {
        check(
            "#######\n#O..>T#\n#######",
            Move::Blocked,
            "#######\n#O..>T#\n#######",
        );
    }

    #[test]
    fn a_tile_against_an_inner_obstacle_does_not_move() {
        check(
            "#######\n#>T#.O#\n#######",
            Move::Blocked,
            "#######\n#>T#.O#\n#######",
        );
    }

    #[test]
    fn a_tile_against_another_tile_does_not_move() {
        check(
            "########\n#>TT.OO#\n########",
            Move::Blocked,
            "########\n#>TT.OO#\n########",
        );
    }

    #[test]
    fn a_tile_against_an_agent_does_not_move() {
        check(
            "#######\n#>T<.O#\n#######",
            Move::Blocked,
            "#######\n#>T<.O#\n#######",
        );
    }

    #[test]
    fn an_agent_cannot_enter_a_hole_an_agent_an_obstacle_or_the_wall() {
        check(
            "######\n#>O.T#\n######",
            Move::Blocked,
            "######\n#>O.T#\n######",
        );
        check(
            "#######\n#><.TO#\n#######",
            Move::Blocked,
            "#######\n#><.TO#\n#######",
        );
        check(
            "#######\n#>#.TO#\n#######",
            Move::Blocked,
            "#######\n#>#.TO#\n#######",
        );
        check(
            "######\n#TO.>#\n######",
            Move::Blocked,
            "######\n#TO.>#\n######",
        );
    }

    #[test]
    fn pushing_works_in_every_heading() {
        check(
            "#####\n#.O.#\n#.T.#\n#.^.#\n#####",
            Move::Dropped,
            "#####\n#...#\n#.^.#\n#...#\n#####",
        );
        check(
            "#####\n#.v.#\n#.T.#\n#.O.#\n#####",
            Move::Dropped,
            "#####\n#...#\n#.v.#\n#...#\n#####",
        );
        check(
            "#######\n#..OT<#\n#######",
            Move::Dropped,
            "#######\n#...<.#\n#######",
        );
    }

    #[test]
    fn turns_change_only_the_heading() {
        let mut g = grid("#####\n#.^.#\n#.TO#\n#####");
        g.turn_left(0);
        assert_eq!(g.agents()[0].heading, Heading::West);
        g.turn_left(0);
        g.turn_left(0);
        g.turn_left(0);
        assert_eq!(g.agents()[0].heading, Heading::North);
        g.turn_right(0);
        assert_eq!(g.agents()[0].heading, Heading::East);
        assert_eq!((g.agents()[0].x, g.agents()[0].y), (2, 1));
    }

    #[test]
    fn a_dropped_tile_and_its_hole_disappear_from_world_and_senses() {
        let mut g = grid(
            "#########
             #>TO...T#
             #......O#
             #########",
        );
        assert_eq!(g.forward(0), Move::Dropped);
        assert_eq!(g.tiles()[0], None);
        assert_eq!(g.holes()[0], None);
        assert_eq!(g.dropped(), 1);
        assert_eq!(g.tiles_left(), 1);
        assert_eq!(g.cell(3, 1), Cell::Floor, "the filled hole is floor");
        // The senses skip what vanished: the nearest tile is the far one, no second tile.
        assert_eq!(g.nearest_tile(0, 0), Some((7, 1)));
        assert_eq!(g.direction_to(0, g.nearest_tile(0, 1)), Relative::Nothing);
        assert_eq!(g.nearest_hole_from((2, 1)), Some((7, 2)));
        // The agent walks over the former hole.
        assert_eq!(g.forward(0), Move::Moved);
        assert_eq!((g.agents()[0].x, g.agents()[0].y), (3, 1));
    }
}

mod judgments {
    use super::*;

    /// Agent 0 in the centre with a tile north, an agent east, a hole south, an obstacle west.
    fn neighbours(heading: char) -> TileTask {
        let map = format!(
            "#######
             #.....#
             #..T..#
             #.#{heading}v.#
             #..O..#
             #.....#
             #######"
        );
        TileTask::new(vec![layout(&map)]).unwrap()
    }

    #[test]
    fn the_four_cell_judgments_in_all_four_headings() {
        use Cell::*;
        // [front (J0), behind (J1), left (J2), right (J3)]
        let cases = [
            ('^', [Tile, Hole, Obstacle, Agent]),
            ('>', [Agent, Obstacle, Tile, Hole]),
            ('v', [Hole, Tile, Agent, Obstacle]),
            ('<', [Obstacle, Agent, Hole, Tile]),
        ];
        for (heading, expected) in cases {
            let mut task = neighbours(heading);
            let got: Vec<usize> = (0..4).map(|j| task.judge(0, j, 0)).collect();
            let want: Vec<usize> = expected.iter().map(|&c| c as usize).collect();
            assert_eq!(got, want, "heading {heading}");
        }
        // Agent 1 (heading south at (4, 3)): floor ahead, agent 0 to its right.
        let mut task = neighbours('^');
        assert_eq!(task.judge(1, 0, 0), Floor as usize);
        assert_eq!(task.judge(1, 3, 0), Agent as usize);
    }

    #[test]
    fn the_branch_numbers_are_the_documented_order() {
        assert_eq!(
            [
                Cell::Floor,
                Cell::Obstacle,
                Cell::Tile,
                Cell::Hole,
                Cell::Agent
            ]
            .map(|c| c as usize),
            [0, 1, 2, 3, 4]
        );
        assert_eq!(
            [
                Relative::Forward,
                Relative::Backward,
                Relative::Left,
                Relative::Right,
                Relative::Nothing
            ]
            .map(|r| r as usize),
            [0, 1, 2, 3, 4]
        );
        assert_eq!(task::branch_label(2, 3), "hole");
        assert_eq!(task::branch_label(5, 3), "right");
    }

    /// Agent 0 at (4, 4); nearest tile north (distance 2), second-nearest east (3); nearest hole
    /// west (2); from the nearest tile (4, 2) the holes (1, 1) and (2, 4) tie at distance 4 and
    /// the lower index, (1, 1), wins: west of the tile.
    fn directions(heading: char) -> TileTask {
        let map = format!(
            "#########
             #O......#
             #...T...#
             #.......#
             #.O.{heading}..T#
             #.......#
             #.......#
             #T.....O#
             #########"
        );
        TileTask::new(vec![layout(&map)]).unwrap()
    }

    #[test]
    fn the_four_direction_judgments_in_all_four_headings() {
        use Relative::*;
        // [nearest tile (J4), nearest hole (J5), hole from nearest tile (J6), second tile (J7)]
        let cases = [
            ('^', [Forward, Left, Left, Right]),
            ('>', [Left, Backward, Backward, Forward]),
            ('v', [Backward, Right, Right, Left]),
            ('<', [Right, Forward, Forward, Backward]),
        ];
        for (heading, expected) in cases {
            let mut task = directions(heading);
            let got: Vec<usize> = (4..8).map(|j| task.judge(0, j, 0)).collect();
            let want: Vec<usize> = expected.iter().map(|&r| r as usize).collect();
            assert_eq!(got, want, "heading {heading}");
        }
    }

    #[test]
    fn offsets_map_to_relative_directions_by_the_larger_component() {
        use Heading::*;
        use Relative::*;
        let cases = [
            (North, (1, -2), Forward),
            (North, (2, -1), Right),
            (North, (-3, 1), Left),
            (North, (0, 5), Backward),
            // Exact diagonals: the heading's axis wins.
            (North, (-1, -1), Forward),
            (North, (1, 1), Backward),
            (East, (1, 1), Forward),
            (East, (-2, 2), Backward),
            (South, (2, 1), Left),
            (West, (-1, -3), Right),
            (West, (0, 0), Nothing),
        ];
        for (heading, offset, expected) in cases {
            assert_eq!(
                Grid::relative(heading, offset),
                expected,
                "{heading:?} {offset:?}"
            );
        }
    }

    #[test]
    fn with_no_tile_left_the_direction_judgments_answer_nothing() {
        let mut task = TileTask::new(vec![layout("######\n#>TO.#\n######")]).unwrap();
        task.process(0, 0, 0);
        assert_eq!(task.dropped(), 1);
        for j in 4..8 {
            assert_eq!(task.judge(0, j, 0), Relative::Nothing as usize, "J{j}");
        }
    }
}

mod fitness {
    use super::*;

    /// Three agents in three rows; A and B push their tiles east into holes (A at step 3, B at
    /// step 5); C faces west into the wall (`<`) or east after its own tile (`>`).
    fn rows(c: char) -> Layout {
        layout(&format!(
            "##########
             #>.T..O..#
             #>T.....O#
             #{c}.T....O#
             ##########"
        ))
    }

    /// Two processing nodes, both "move forward": every agent moves forward every step.
    fn always_forward() -> (Program, GnpConfig) {
        let mut config = GnpConfig::paper(1);
        config.program = ProgramConfig {
            judgment_nodes: 0,
            processing_nodes: 2,
            subnodes: gnp::Subnodes::Fixed(1),
        };
        config.timing = timing();
        config.episode.steps = EPISODE_STEPS;
        config.validate().unwrap();
        let program = Program::blank(&config.program, &library());
        program.validate(&library()).unwrap();
        (program, config)
    }

    fn play(layout: Layout) -> (f64, Vec<StepRecord>, TileTask) {
        let (mut program, config) = always_forward();
        let mut task = TileTask::new(vec![layout]).unwrap();
        task.reset_episode(0, 0);
        let mut rng = gnp::seed::rng(1);
        let mut records = Vec::new();
        let outcome = run_episode(
            &mut program,
            &mut task,
            &ExecParams::from_config(&config),
            &mut rng,
            &mut |r: &StepRecord| records.push(*r),
        );
        assert_eq!(outcome.fitness, task.score(EPISODE_STEPS));
        (outcome.fitness, records, task)
    }

    fn rewarded(records: &[StepRecord]) -> Vec<(u32, u32)> {
        records
            .iter()
            .filter(|r| r.reward > 0.0)
            .map(|r| (r.step, r.agent))
            .collect()
    }

    #[test]
    fn a_scripted_episode_with_a_tile_left_scores_the_hand_computed_fitness() {
        // D0 = 3 (tile (3,1) to (6,1)) + 5 (tile (2,2) to (6,1)) + 5 (tile (3,3) to (8,3)) = 13.
        // Two drops; the third tile stays at distance 5; no steps-left bonus.
        // 100·2 + 20·(13 − 5) + 0 = 360.
        let (fitness, records, task) = play(rows('<'));
        assert_eq!(task.initial_distance(), 13);
        assert_eq!(task.dropped(), 2);
        assert_eq!(task.grid().tile_hole_distance(), 5);
        assert_eq!(fitness, 360.0);
        assert_eq!(rewarded(&records), [(3, 0), (5, 1)]);
        assert_eq!(
            records.len(),
            3 * EPISODE_STEPS as usize,
            "one record per agent per step"
        );
    }

    #[test]
    fn a_scripted_episode_dropping_every_tile_earns_the_steps_left() {
        // All three drop; the last in step 5 (0-based), so 60 − 6 = 54 steps are left.
        // 100·3 + 20·(13 − 0) + 54 = 614.
        let (fitness, records, task) = play(rows('>'));
        assert_eq!(task.dropped(), 3);
        assert_eq!(fitness, 614.0);
        assert_eq!(rewarded(&records), [(3, 0), (5, 1), (5, 2)]);
    }

    /// The generic gnp executor (the one the Khepera task runs on) drives TileTask: a hand-built
    /// program "J4: nearest tile forward → move, left → turn left, right/backward → turn right,
    /// nothing → stay" gives exactly the world of the same policy written out by hand.
    #[test]
    fn a_hand_built_program_runs_through_gnps_generic_executor() {
        let mut config = GnpConfig::paper(1);
        config.program = ProgramConfig {
            judgment_nodes: 1,
            processing_nodes: 4,
            subnodes: gnp::Subnodes::Fixed(1),
        };
        config.timing = timing();
        config.episode.steps = EPISODE_STEPS;
        config.validate().unwrap();
        let lib = library();
        let mut program = Program::blank(&config.program, &lib);
        let n = NodeId;
        program.set_start_next(n(1));
        // Branches: forward, backward, left, right, nothing.
        program.set_subnode(n(1), 0, 4, 0, &[n(2), n(4), n(3), n(4), n(5)]);
        for (node, function) in [(2, 0), (3, 1), (4, 2), (5, 3)] {
            program.set_subnode(n(node), 0, function, 0, &[n(1)]);
        }
        program.validate(&lib).unwrap();

        let fixed = Layout::fixed();
        let mut task = TileTask::new(vec![fixed[0].clone()]).unwrap();
        task.reset_episode(0, 0);
        let mut rng = gnp::seed::rng(3);
        let outcome = run_episode(
            &mut program,
            &mut task,
            &ExecParams::from_config(&config),
            &mut rng,
            &mut (),
        );

        let mut by_hand = TileTask::new(vec![fixed[0].clone()]).unwrap();
        by_hand.reset_episode(0, 0);
        for _ in 0..EPISODE_STEPS {
            for agent in 0..3 {
                let action = match by_hand.judge(agent, 4, 0) {
                    0 => 0,
                    2 => 1,
                    1 | 3 => 2,
                    _ => 3,
                };
                by_hand.process(agent, action, 0);
                by_hand.end_step(agent);
            }
        }
        assert_eq!(task.grid(), by_hand.grid());
        assert_eq!(outcome.fitness, by_hand.score(EPISODE_STEPS));
        assert_eq!(outcome.transitions, 2 * 3 * u64::from(EPISODE_STEPS));
        assert_eq!(task.step(), EPISODE_STEPS);
    }

    #[test]
    fn episodes_cycle_through_the_training_layouts() {
        let fixed = Layout::fixed();
        let mut task = TileTask::new(fixed.clone()).unwrap();
        for episode in 0..6u32 {
            task.reset_episode(99, episode);
            assert_eq!(task.grid(), &Grid::new(&fixed[episode as usize % 3]));
        }
        task.reset(5);
        assert_eq!(task.grid(), &Grid::new(&fixed[0]));
    }

    #[test]
    fn a_task_needs_layouts_with_one_agent_count() {
        assert!(matches!(TileTask::new(vec![]), Err(Error::NoLayouts)));
        let one = layout("#####\n#>TO#\n#####");
        let err = TileTask::new(vec![Layout::fixed()[0].clone(), one]).unwrap_err();
        assert!(
            err.to_string()
                .contains("1 agents, but the first layout has 3"),
            "{err}"
        );
    }
}

#[path = "tests/layouts.rs"]
mod layouts;

#[path = "tests/experiment.rs"]
mod experiment;
