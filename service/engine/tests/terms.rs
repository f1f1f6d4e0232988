//! The term table: every row complete and consistent, and every term a `cik.toml` key.

use std::collections::BTreeSet;
use std::path::Path;

use cik_engine::{RobotConfig, RobotLoadError, Term, Weights};

#[test]
fn terms_are_indexed_in_table_order() {
    assert_eq!(Term::ALL.len(), Term::COUNT);
    for (i, term) in Term::ALL.into_iter().enumerate() {
        assert_eq!(term as usize, i, "{term:?}");
    }
}

#[test]
fn names_are_unique_kebab_case_and_round_trip() {
    let mut seen = BTreeSet::new();
    for term in Term::ALL {
        let name = term.name();
        assert!(seen.insert(name), "`{name}` names two terms");
        let kebab = !name.is_empty()
            && name
                .chars()
                .all(|c| c.is_ascii_lowercase() || c.is_ascii_digit() || c == '-')
            && name.split('-').all(|word| !word.is_empty());
        assert!(kebab, "`{name}` ({term:?}) is not kebab-case");
        assert_eq!(Term::from_name(name), Some(term));
    }
    assert_eq!(Term::from_name("EePosition"), None);
    assert_eq!(Term::from_name(""), None);
}

#[test]
fn default_weights_are_finite_and_non_negative() {
    let defaults = Weights::default();
    assert!(defaults.is_valid());
    for term in Term::ALL {
        let w = Term::DEFAULT_WEIGHTS[term as usize];
        assert!(w.is_finite() && w >= 0.0, "{term:?}: default weight {w}");
        assert_eq!(defaults.get(term).to_bits(), w.to_bits(), "{term:?}");
    }
}

/// A minimal `cik.toml` with `weights` as its `[weights]` table.
fn config_with(weights: &str) -> Result<RobotConfig, RobotLoadError> {
    let text = format!(
        "name = \"t\"\nurdf = \"robot.urdf\"\njoints = [\"j\"]\nstart = [0.0]\n\
         [[chain]]\nbase = \"b\"\ntip = \"t\"\n[weights]\n{weights}"
    );
    RobotConfig::parse(&text, Path::new("cik.toml"))
}

#[test]
fn every_term_name_is_a_weights_key() {
    let lines: String = Term::ALL
        .into_iter()
        .enumerate()
        .map(|(i, t)| format!("{} = {}.5\n", t.name(), i + 1))
        .collect();
    let weights = config_with(&lines).unwrap().weights.to_weights();
    for (i, term) in Term::ALL.into_iter().enumerate() {
        assert_eq!(weights.get(term), i as f64 + 1.5, "{term:?}");
    }
    // A key left out keeps its default; an integer is a weight too.
    let weights = config_with("ee-position = 3").unwrap().weights.to_weights();
    let mut expected = Weights::default();
    expected.set(Term::EePosition, 3.0);
    assert_eq!(weights, expected);
}

#[test]
fn an_unknown_weights_key_is_refused_naming_every_term() {
    let e = config_with("ee-positon = 1.0").unwrap_err();
    let RobotLoadError::UnknownTerm { key, valid, .. } = &e else {
        panic!("expected UnknownTerm, got {e}");
    };
    assert_eq!(key, "weights.ee-positon");
    let listed: Vec<&str> = valid.split(", ").collect();
    assert_eq!(listed, Term::ALL.map(Term::name));
}
