//! Observation faults: the schedule's text form, what a failed feature reads in each mode, the
//! paper's two protocols on any environment.

use super::{constant_program, small_config, task};
use gnp::Task;
use gnprl_gym::{
    FaultMode, FeatureOrder, FeatureSchedule, FeatureSet, PlayOptions, Protocol, TestMode, play,
    simulation_one, simulation_two, test_seeds,
};

#[test]
fn a_schedule_reads_back_from_its_text_and_accumulates() {
    let s = FeatureSchedule::parse("200:0+3, 100:2", 4).unwrap();
    assert_eq!(s.to_string(), "100:2,200:0+3");
    assert_eq!(FeatureSchedule::parse(&s.to_string(), 4).unwrap(), s);
    assert_eq!(s.failed_at(99), FeatureSet::EMPTY);
    assert_eq!(s.failed_at(100), FeatureSet::of(&[2]));
    assert_eq!(s.failed_at(500), FeatureSet::of(&[0, 2, 3]));
    assert!(FeatureSchedule::parse("none", 4).unwrap().is_empty());
    assert!(FeatureSchedule::parse("", 4).unwrap().is_empty());
}

#[test]
fn a_bad_schedule_or_order_is_an_error_naming_the_entry() {
    for (text, needle) in [
        ("100:4", "\"100:4\""),
        ("100", "STEP:FEATURE"),
        ("x:1", "a step number"),
        ("10:1+y", "\"y\""),
    ] {
        let message = FeatureSchedule::parse(text, 4).unwrap_err().to_string();
        assert!(message.contains(needle), "{text}: {message}");
        assert!(message.contains(text), "{text}: {message}");
    }
    let message = FeatureOrder::parse("2,2", 4).unwrap_err().to_string();
    assert!(message.contains("2 repeats"), "{message}");
    let message = FeatureOrder::parse("sideways", 4).unwrap_err().to_string();
    assert!(message.contains("sideways"), "{message}");
    assert_eq!(
        FeatureOrder::parse("3,0", 4).unwrap(),
        FeatureOrder::Given(vec![3, 0])
    );
    let message = task("CartPole-v1")
        .with_faults(FeatureSchedule::parse("1:7", 8).unwrap(), FaultMode::Zero)
        .unwrap_err()
        .to_string();
    assert!(message.contains("CartPole-v1 has 4 features"), "{message}");
}

/// The observation the program sees after `steps` steps pushing right, and the raw one.
fn seen_after(mode: FaultMode, schedule: &str, steps: u32) -> (Vec<f64>, Vec<f64>) {
    let mut t = task("CartPole-v1")
        .with_faults(FeatureSchedule::parse(schedule, 4).unwrap(), mode)
        .unwrap();
    t.reset(4);
    t.process(0, 0, 1);
    for _ in 0..steps {
        t.end_step(0);
    }
    let raw = t
        .env()
        .observation()
        .iter()
        .map(|&x| f64::from(x))
        .collect();
    (t.seen().to_vec(), raw)
}

#[test]
fn a_failed_feature_reads_zero_its_last_value_or_noise() {
    // Feature 1 (cart velocity) fails from step 3.
    let (before, raw_before) = seen_after(FaultMode::Zero, "3:1", 2);
    assert_eq!(before, raw_before);
    let (zero, raw) = seen_after(FaultMode::Zero, "3:1", 6);
    assert_eq!(zero[1], 0.0);
    assert_ne!(raw[1], 0.0);
    assert_eq!((zero[0], zero[2], zero[3]), (raw[0], raw[2], raw[3]));

    // Frozen: the value of step 2, the last read before the failure.
    let (stuck_at, _) = seen_after(FaultMode::Freeze, "3:1", 2);
    let (frozen, raw) = seen_after(FaultMode::Freeze, "3:1", 6);
    assert_eq!(frozen[1], stuck_at[1]);
    assert_ne!(raw[1], stuck_at[1]);

    let (noise, raw) = seen_after(FaultMode::Noise, "3:1", 6);
    let (noise_later, _) = seen_after(FaultMode::Noise, "3:1", 7);
    let range = task("CartPole-v1").layout().features[1].clone();
    assert!(noise[1] >= range.low && noise[1] <= range.high);
    assert_ne!(noise[1], raw[1]);
    assert_ne!(noise[1], noise_later[1]);
    // Noise is a function of the episode's seed: the same again.
    assert_eq!(seen_after(FaultMode::Noise, "3:1", 6).0, noise);
}

#[test]
fn simulation_one_fails_one_more_feature_every_segment() {
    let order = [2, 0, 3];
    let schedule = Protocol::sim1(&order, 500);
    assert_eq!(schedule.to_string(), "125:2,250:0,375:3");
    assert_eq!(Protocol::sim2(&order, 2, 500).to_string(), "250:0+2");
    assert!(Protocol::sim2(&order, 0, 500).is_empty());
}

#[test]
fn the_protocols_report_a_segment_per_fault_level_and_an_episode_set_per_k() {
    let template = task("CartPole-v1");
    let program = constant_program(&template, 1);
    let config = small_config("CartPole-v1", 10, 1).gnp;
    let seeds = test_seeds(5);
    let segments = simulation_one(
        &program,
        &template,
        &config,
        &seeds,
        &[0, 1],
        FaultMode::Zero,
        TestMode::Adapting,
    )
    .unwrap();
    assert_eq!(segments.len(), 3);
    let plain = play(
        &program,
        &template,
        &config,
        &seeds,
        &PlayOptions::default(),
    )
    .unwrap();
    let mean: f64 = plain.iter().map(|e| e.total).sum::<f64>() / 5.0;
    // A constant push ignores every feature: faults change nothing, and its pole falls in the
    // first segment.
    assert_eq!(segments[0], mean);
    assert_eq!(&segments[1..], &[0.0, 0.0]);
    let per_k = simulation_two(
        &program,
        &template,
        &config,
        &seeds,
        &[0, 1],
        FaultMode::Zero,
        TestMode::Adapting,
    )
    .unwrap();
    assert_eq!(per_k.len(), 3);
    for returns in &per_k {
        assert_eq!(returns, &plain.iter().map(|e| e.total).collect::<Vec<_>>());
    }
}

#[test]
fn the_fault_model_is_one_view_for_any_caller() {
    use gnprl_gym::{FaultedView, NoiseStream};
    let schedule = FeatureSchedule::parse("0:2,2:0+1", 3).unwrap();
    let ranges = vec![(-1.0, 1.0), (0.0, 10.0), (5.0, 6.0)];
    // Freeze: feature 2 fails at once and reads its first value; features 0 and 1 fail at step
    // 2 and read what they read at step 1.
    let mut freeze = FaultedView::new(schedule.clone(), FaultMode::Freeze, ranges.clone());
    assert_eq!(freeze.reset(Some(7), [0.5, 3.0, 5.5]), [0.5, 3.0, 5.5]);
    assert_eq!(freeze.observe(1, [0.25, 4.0, 5.9]), [0.25, 4.0, 5.5]);
    assert_eq!(freeze.observe(2, [0.0, 9.0, 5.1]), [0.25, 4.0, 5.5]);
    assert_eq!(freeze.failed(), FeatureSet::of(&[0, 1, 2]));
    // Noise: the episode seed's stream, each reading inside its range at f32 precision, and
    // the same readings again for the same seed; a reset without a seed goes on with it.
    let mut noise = FaultedView::new(schedule, FaultMode::Noise, ranges);
    let first = noise.reset(Some(7), [0.5, 3.0, 5.5]).to_vec();
    let mut stream = NoiseStream::new(7);
    assert_eq!(first, [0.5, 3.0, stream.reading(5.0, 6.0)]);
    assert!(first[2] == f64::from(first[2] as f32) && (5.0..=6.0).contains(&first[2]));
    assert_eq!(noise.reset(Some(7), [0.5, 3.0, 5.5]), first.as_slice());
    let next = noise.reset(None, [0.5, 3.0, 5.5]).to_vec();
    assert_eq!(next[2], {
        let mut s = NoiseStream::new(7);
        s.reading(5.0, 6.0);
        s.reading(5.0, 6.0)
    });
}
