//! What the functions mean for an environment: thresholds over each feature's range, the
//! actions, the names a picture of a program shows.

use gnp_graph::Labels;
use gnprl_gym::{Actions, Layout, LayoutOptions, RangeSource, short};

fn layout(id: &str) -> Layout {
    Layout::of(
        gnprl_envs::make(id).unwrap().as_ref(),
        &LayoutOptions::default(),
    )
    .unwrap()
}

#[test]
fn a_bounded_feature_s_thresholds_run_from_its_low_to_its_high_bound_inclusive() {
    let cartpole = layout("CartPole-v1");
    let x = &cartpole.features[0];
    // The space's float32 bounds, widened.
    let bound = f64::from(4.8f32);
    assert_eq!(
        (x.low, x.high, x.source),
        (-bound, bound, RangeSource::Space)
    );
    assert_eq!(x.levels, 1024);
    assert_eq!(x.threshold(0), -bound);
    assert_eq!(x.threshold(1023), bound);
    let middle = x.threshold(511);
    assert!(middle < 0.0 && middle > -0.01, "{middle}");
    let library = cartpole.library();
    assert_eq!(library.judgments().len(), 4);
    assert!(
        library
            .judgments()
            .iter()
            .all(|r| (r.min, r.max) == (0, 1023))
    );
    assert_eq!(library.branches(), 2);
}

#[test]
fn an_unbounded_feature_takes_the_range_random_rollouts_reach() {
    let cartpole = layout("CartPole-v1");
    for k in [1, 3] {
        let f = &cartpole.features[k];
        assert_eq!(f.source, RangeSource::Rollouts, "{}", f.name);
        assert!(
            f.low < 0.0 && f.high > 0.0 && f.high - f.low < 20.0,
            "{f:?}"
        );
    }
    // The same numbers every time: they are part of what a saved program means.
    assert_eq!(cartpole, layout("CartPole-v1"));
    let measured =
        gnprl_gym::measure_ranges(gnprl_envs::make("CartPole-v1").unwrap().as_ref(), 100).unwrap();
    assert_eq!(
        measured[1],
        (cartpole.features[1].low, cartpole.features[1].high)
    );
    // Bounded features are measured too, and stay inside their bounds.
    assert!(measured[0].0 >= -4.8 && measured[0].1 <= 4.8);
}

#[test]
fn a_discrete_action_is_one_processing_over_its_values_and_a_box_action_a_grid() {
    let mountain = layout("MountainCar-v0");
    let library = mountain.library();
    assert_eq!(library.processings().len(), 1);
    assert_eq!(
        (library.processings()[0].min, library.processings()[0].max),
        (0, 2)
    );
    assert_eq!(mountain.actions.initial(), vec![0]);

    let pendulum = layout("Pendulum-v1");
    let Actions::Grid { grid, .. } = &pendulum.actions else {
        panic!("Pendulum's torque is a Box: {:?}", pendulum.actions)
    };
    assert_eq!(grid.len(), 1);
    assert_eq!(grid[0].len(), 21);
    assert_eq!((grid[0][0], grid[0][20]), (-2.0, 2.0));
    assert!((grid[0][11] - 0.2).abs() < 1e-12, "{}", grid[0][11]);
    // The first action, before any processing, is the value nearest to 0.
    assert_eq!(pendulum.actions.initial(), vec![10]);
    assert_eq!(grid[0][10], 0.0);
}

#[test]
fn a_picture_of_a_program_names_features_and_actions() {
    let cartpole = layout("CartPole-v1");
    let text = cartpole.judgment(2, 1023);
    assert_eq!(text, "pole angle ≥ 0.4189");
    assert_eq!(cartpole.processing(0, 0), "push left");
    assert_eq!(cartpole.processing(0, 1), "push right");
    let pendulum = layout("Pendulum-v1");
    assert_eq!(pendulum.processing(0, 15), "torque = 1");
    assert_eq!(short(0.031_234), "0.03123");
    assert_eq!(short(-1.2), "-1.2");
}

#[test]
fn a_bad_option_is_an_error_naming_it() {
    let env = gnprl_envs::make("CartPole-v1").unwrap();
    let options = LayoutOptions {
        thresholds: 1,
        ..LayoutOptions::default()
    };
    let message = Layout::of(env.as_ref(), &options).unwrap_err().to_string();
    assert!(message.contains("task.thresholds = 1"), "{message}");
}

/// The one measurement of an unbounded feature's range (native rollouts and Python's alike):
/// the smallest and largest finite value seen, NaN and infinities ignored, `(0, 1)` for a
/// feature never finite; and the one rule for which bounds are no bounds.
#[test]
fn a_range_meter_keeps_the_finite_extremes_it_saw() {
    let mut meter = gnprl_gym::RangeMeter::new(3);
    meter.see([1.0, f64::NAN, f64::INFINITY]);
    meter.see([-2.5, 4.0, f64::NAN]);
    meter.see([0.5, f64::NEG_INFINITY, f64::NAN]);
    assert_eq!(meter.ranges(), vec![(-2.5, 1.0), (4.0, 4.0), (0.0, 1.0)]);
    assert!(gnprl_gym::is_unbounded(f64::NEG_INFINITY, 1.0));
    assert!(gnprl_gym::is_unbounded(-3.4e38, 3.4e38));
    assert!(gnprl_gym::is_unbounded(f64::NAN, 1.0));
    assert!(!gnprl_gym::is_unbounded(-4.8, 4.8));
}
