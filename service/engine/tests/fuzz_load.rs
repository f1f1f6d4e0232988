//! Property-based fuzzing of robot loading: `cik.toml` and URDF text, mutated at random
//! (bytes deleted, garbage inserted, numbers replaced by NaN, infinities, negatives or huge
//! values), either fails with a typed error or loads a robot the solver can run on, with
//! finite limits and finite, in-limit solutions.

use std::path::{Path, PathBuf};

use cik_engine::{EeGoal, Robot, RobotConfig, Solver, SolverSettings};
use proptest::prelude::*;

const UR5_TOML: &str = include_str!("../../../robots/ur5/cik.toml");
const UR5_URDF: &str = include_str!("../../../robots/ur5/robot.urdf");

/// One edit of a text, at a fraction of its length.
#[derive(Debug, Clone)]
enum Edit {
    Delete {
        at: f64,
        len: usize,
    },
    Insert {
        at: f64,
        text: String,
    },
    /// Replaces the `nth` number in the text.
    Number {
        nth: usize,
        with: &'static str,
    },
}

fn edit() -> impl Strategy<Value = Edit> {
    prop_oneof![
        (0.0..1.0f64, 1..40usize).prop_map(|(at, len)| Edit::Delete { at, len }),
        (0.0..1.0f64, "[\\PC\"<>=\\[\\]{}\n ]{1,12}")
            .prop_map(|(at, text)| Edit::Insert { at, text }),
        (
            0..400usize,
            prop::sample::select(vec![
                "nan", "NaN", "inf", "-inf", "1e309", "-1e309", "-1", "0", "-0.0", "1e300",
                "-1e300", "1e-320", "\"x\"", "", "3.0.1", "[]",
            ])
        )
            .prop_map(|(nth, with)| Edit::Number { nth, with }),
    ]
}

fn apply(text: &str, edits: &[Edit]) -> String {
    let mut s = text.to_string();
    for e in edits {
        let at = |f: f64, s: &str| {
            let mut i = ((s.len() as f64) * f) as usize;
            while !s.is_char_boundary(i) {
                i -= 1;
            }
            i
        };
        match e {
            Edit::Delete { at: f, len } => {
                let a = at(*f, &s);
                let mut b = (a + len).min(s.len());
                while !s.is_char_boundary(b) {
                    b += 1;
                }
                s.replace_range(a..b, "");
            }
            Edit::Insert { at: f, text } => {
                let a = at(*f, &s);
                s.insert_str(a, text);
            }
            Edit::Number { nth, with } => {
                let spans = number_spans(&s);
                if !spans.is_empty() {
                    let (a, b) = spans[nth % spans.len()];
                    s.replace_range(a..b, with);
                }
            }
        }
    }
    s
}

/// Byte ranges of the decimal numbers in `s`.
fn number_spans(s: &str) -> Vec<(usize, usize)> {
    let b = s.as_bytes();
    let mut spans = Vec::new();
    let mut i = 0;
    while i < b.len() {
        if b[i].is_ascii_digit() || (b[i] == b'-' && b.get(i + 1).is_some_and(u8::is_ascii_digit)) {
            let start = i;
            i += 1;
            while i < b.len() && (b[i].is_ascii_digit() || matches!(b[i], b'.' | b'e' | b'-')) {
                i += 1;
            }
            spans.push((start, i));
        } else {
            i += 1;
        }
    }
    spans
}

/// A fresh folder holding the two files.
fn robot_dir(toml: &str, urdf: &str) -> PathBuf {
    use std::sync::atomic::{AtomicUsize, Ordering};
    static N: AtomicUsize = AtomicUsize::new(0);
    let dir = std::env::temp_dir().join(format!(
        "cik-fuzz-load-{}-{}",
        std::process::id(),
        N.fetch_add(1, Ordering::Relaxed)
    ));
    std::fs::create_dir_all(&dir).unwrap();
    std::fs::write(dir.join("cik.toml"), toml).unwrap();
    std::fs::write(dir.join("robot.urdf"), urdf).unwrap();
    dir
}

/// A loaded robot is one the solver can trust: finite, ordered limits, a start inside them,
/// and solutions that stay finite and inside them.
fn check_loaded(robot: &Robot) -> Result<(), TestCaseError> {
    let model = &robot.model;
    for j in model.joints() {
        prop_assert!(j.lower.is_finite() && j.upper.is_finite() && j.lower <= j.upper);
        // +inf stands for a URDF joint without a velocity limit (bare URDF loads only).
        prop_assert!(
            j.velocity_limit > 0.0,
            "velocity limit {}",
            j.velocity_limit
        );
    }
    let mut solver = Solver::for_robot(robot, SolverSettings::default())
        .map_err(|e| TestCaseError::fail(format!("loaded but no solver: {e}")))?;
    let goals = vec![EeGoal::HOLD_START; model.chains().len()];
    let mut q = vec![0.0; model.dof()];
    for _ in 0..3 {
        if solver.solve(&goals, &mut q).is_ok() {
            for (v, j) in q.iter().zip(model.joints()) {
                prop_assert!(v.is_finite() && *v >= j.lower && *v <= j.upper);
            }
        }
    }
    Ok(())
}

proptest! {
    #![proptest_config(ProptestConfig { cases: 256, ..ProptestConfig::default() })]

    #[test]
    fn mutated_cik_toml_is_refused_or_sane(edits in prop::collection::vec(edit(), 1..4)) {
        let text = apply(UR5_TOML, &edits);
        if let Ok(config) = RobotConfig::parse(&text, Path::new("cik.toml")) {
            prop_assert!(config.start.iter().all(|v| v.is_finite()));
            let dir = robot_dir(&text, UR5_URDF);
            let loaded = Robot::from_dir(&dir);
            let _ = std::fs::remove_dir_all(&dir);
            if let Ok(robot) = loaded {
                check_loaded(&robot)?;
            }
        }
    }

    #[test]
    fn mutated_urdf_is_refused_or_sane(edits in prop::collection::vec(edit(), 1..4)) {
        let urdf = apply(UR5_URDF, &edits);
        let dir = robot_dir(UR5_TOML, &urdf);
        let loaded = Robot::from_dir(&dir);
        let bare = Robot::from_urdf(&dir.join("robot.urdf"), None, None);
        let _ = std::fs::remove_dir_all(&dir);
        if let Ok(robot) = loaded {
            check_loaded(&robot)?;
        }
        if let Ok(robot) = bare {
            check_loaded(&robot)?;
        }
    }

    #[test]
    fn arbitrary_text_is_refused_as_cik_toml_or_urdf(text in "\\PC{0,400}") {
        prop_assert!(RobotConfig::parse(&text, Path::new("cik.toml")).is_err());
        let dir = robot_dir(&text, &text);
        prop_assert!(Robot::from_dir(&dir).is_err());
        let _ = std::fs::remove_dir_all(&dir);
    }
}
