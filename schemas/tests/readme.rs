//! The wire document (`schemas/README.md`) agrees with the code: the schema version it states
//! and the type name of every message it documents.

#![allow(unsafe_code)]

use cik_schemas::{Goal, ObstacleTransforms, SCHEMA_VERSION, ShapeCommand, Solution, Status};
use iceoryx2::prelude::ZeroCopySend;

const README: &str = include_str!("../README.md");

/// The type name iceoryx2 matches publishers and subscribers by.
fn type_name<T: ZeroCopySend>() -> &'static str {
    // SAFETY: `type_name` is unsafe only for implementors, who promise a unique name; calling
    // it has no precondition.
    unsafe { <T as ZeroCopySend>::type_name() }
}

#[test]
fn the_document_states_the_schema_version_of_the_code() {
    let stated: Vec<u32> = README
        .match_indices("(now ")
        .filter_map(|(at, _)| {
            let rest = &README[at + 5..];
            rest[..rest.find(')')?].parse().ok()
        })
        .collect();
    assert_eq!(
        stated,
        [SCHEMA_VERSION],
        "schemas/README.md must state `SCHEMA_VERSION` (now {SCHEMA_VERSION}) exactly once"
    );
}

#[test]
fn every_documented_message_heading_names_its_type() {
    let documented = [
        ("Goal", type_name::<Goal>()),
        ("ObstacleTransforms", type_name::<ObstacleTransforms>()),
        ("ShapeCommand", type_name::<ShapeCommand>()),
        ("Solution", type_name::<Solution>()),
        ("Status", type_name::<Status>()),
    ];
    for (message, name) in documented {
        let heading = format!("## `{message}` (`{name}`)");
        assert!(
            README.lines().any(|l| l.starts_with(&heading)),
            "schemas/README.md has no heading `{heading}`: document the layout change"
        );
    }
}
