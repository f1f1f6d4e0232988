//! SRDF import (MoveIt's semantic robot description): the `<disable_collisions>` pairs, the
//! `<end_effector parent_link>` links and the `<group_state>` joint values, read with
//! roxmltree; every other element is ignored.

use std::collections::HashSet;
use std::path::{Path, PathBuf};

/// One `<disable_collisions link1 link2 reason>`: a pair of links never checked.
#[derive(Debug, Clone, PartialEq, Eq)]
pub struct DisabledPair {
    /// First link.
    pub link1: String,
    /// Second link.
    pub link2: String,
    /// The SRDF's `reason` (e.g. `Adjacent`, `Never`), empty if none.
    pub reason: String,
}

/// One `<end_effector name parent_link group>`.
#[derive(Debug, Clone, PartialEq, Eq)]
pub struct EndEffector {
    /// End-effector name.
    pub name: String,
    /// The link it hangs from: the arm's tip.
    pub parent_link: String,
    /// The group of the end effector's own links.
    pub group: String,
}

/// One `<group_state name group>` with its `<joint name value>` children.
#[derive(Debug, Clone, PartialEq)]
pub struct GroupState {
    /// State name, e.g. `home`, `ready`.
    pub name: String,
    /// Group it is a state of.
    pub group: String,
    /// Joint values (rad or m), in document order.
    pub joints: Vec<(String, f64)>,
}

/// The parts of an SRDF the service uses.
#[derive(Debug, Clone, Default, PartialEq)]
pub struct Srdf {
    /// `<disable_collisions>` pairs, in document order.
    pub disabled: Vec<DisabledPair>,
    /// `<end_effector>` elements, in document order.
    pub end_effectors: Vec<EndEffector>,
    /// `<group_state>` elements, in document order.
    pub group_states: Vec<GroupState>,
}

/// Why an SRDF could not be read.
#[derive(Debug, Clone, PartialEq, thiserror::Error)]
pub enum SrdfLoadError {
    /// The file does not exist or cannot be read.
    #[error("cannot read SRDF file {path}: {reason}")]
    Unreadable {
        /// The file.
        path: PathBuf,
        /// What the OS said.
        reason: String,
    },
    /// The file is not well-formed XML, or its root is not `<robot>`.
    #[error("SRDF {path} is not valid: {message}")]
    Parse {
        /// The file.
        path: PathBuf,
        /// The parser's message (with line and column).
        message: String,
    },
    /// An element lacks an attribute it needs.
    #[error("SRDF {path}: <{element}> on line {line} has no `{attribute}` attribute")]
    MissingAttribute {
        /// The file.
        path: PathBuf,
        /// The element, e.g. `disable_collisions`.
        element: &'static str,
        /// The missing attribute.
        attribute: &'static str,
        /// Line of the element.
        line: u32,
    },
    /// A `<joint value>` of a group state is not a finite number.
    #[error(
        "SRDF {path}: group state `{state}` joint `{joint}` value `{value}` is not a finite number"
    )]
    BadValue {
        /// The file.
        path: PathBuf,
        /// The group state.
        state: String,
        /// The joint.
        joint: String,
        /// The value as written.
        value: String,
    },
    /// An element names a link that the URDF does not have (an SRDF of another robot, or a
    /// typo). Links of the URDF that the model leaves out are not an error: they are ignored.
    #[error("SRDF {path}: <{element}> names link `{link}`, which is not in the URDF")]
    UnknownLink {
        /// The file.
        path: PathBuf,
        /// The element naming it.
        element: &'static str,
        /// The link.
        link: String,
    },
}

impl Srdf {
    /// Reads an SRDF file.
    ///
    /// # Errors
    /// [`SrdfLoadError`] naming the file, and the element and line at fault.
    pub fn from_file(path: &Path) -> Result<Self, SrdfLoadError> {
        let text = std::fs::read_to_string(path).map_err(|e| SrdfLoadError::Unreadable {
            path: path.to_path_buf(),
            reason: e.to_string(),
        })?;
        Self::from_str(&text, path)
    }

    /// Reads SRDF text; `path` is only for the errors.
    ///
    /// # Errors
    /// [`SrdfLoadError`] naming the element and line at fault.
    pub fn from_str(text: &str, path: &Path) -> Result<Self, SrdfLoadError> {
        let parse = |message: String| SrdfLoadError::Parse {
            path: path.to_path_buf(),
            message,
        };
        let doc = roxmltree::Document::parse(text).map_err(|e| parse(e.to_string()))?;
        let root = doc.root_element();
        if root.tag_name().name() != "robot" {
            return Err(parse(format!(
                "the root element is <{}>, not <robot>",
                root.tag_name().name()
            )));
        }
        let attr = |node: roxmltree::Node<'_, '_>, element, attribute| {
            node.attribute(attribute)
                .map(str::to_string)
                .ok_or_else(|| SrdfLoadError::MissingAttribute {
                    path: path.to_path_buf(),
                    element,
                    attribute,
                    line: doc.text_pos_at(node.range().start).row,
                })
        };
        let mut srdf = Self::default();
        for node in root.children().filter(roxmltree::Node::is_element) {
            match node.tag_name().name() {
                "disable_collisions" => srdf.disabled.push(DisabledPair {
                    link1: attr(node, "disable_collisions", "link1")?,
                    link2: attr(node, "disable_collisions", "link2")?,
                    reason: node.attribute("reason").unwrap_or_default().to_string(),
                }),
                "end_effector" => srdf.end_effectors.push(EndEffector {
                    name: attr(node, "end_effector", "name")?,
                    parent_link: attr(node, "end_effector", "parent_link")?,
                    group: node.attribute("group").unwrap_or_default().to_string(),
                }),
                "group_state" => {
                    let name = attr(node, "group_state", "name")?;
                    let mut joints = Vec::new();
                    for j in node.children().filter(|c| c.has_tag_name("joint")) {
                        let joint = attr(j, "joint", "name")?;
                        let text = attr(j, "joint", "value")?;
                        let value = text.trim().parse::<f64>().ok().filter(|v| v.is_finite());
                        let Some(value) = value else {
                            return Err(SrdfLoadError::BadValue {
                                path: path.to_path_buf(),
                                state: name,
                                joint,
                                value: text,
                            });
                        };
                        joints.push((joint, value));
                    }
                    srdf.group_states.push(GroupState {
                        group: node.attribute("group").unwrap_or_default().to_string(),
                        name,
                        joints,
                    });
                }
                _ => {}
            }
        }
        Ok(srdf)
    }

    /// Checks that every link the SRDF names is a link of the URDF.
    ///
    /// # Errors
    /// [`SrdfLoadError::UnknownLink`] for the first link that is not.
    pub fn check_links(
        &self,
        urdf_links: &HashSet<&str>,
        path: &Path,
    ) -> Result<(), SrdfLoadError> {
        let named = self
            .disabled
            .iter()
            .flat_map(|p| {
                [
                    ("disable_collisions", &p.link1),
                    ("disable_collisions", &p.link2),
                ]
            })
            .chain(
                self.end_effectors
                    .iter()
                    .map(|e| ("end_effector", &e.parent_link)),
            );
        for (element, link) in named {
            if !urdf_links.contains(link.as_str()) {
                return Err(SrdfLoadError::UnknownLink {
                    path: path.to_path_buf(),
                    element,
                    link: link.clone(),
                });
            }
        }
        Ok(())
    }

    /// The start state for a bare URDF: the first group state named `home`, then `ready`,
    /// then `default`, if any.
    #[must_use]
    pub fn start_state(&self) -> Option<&GroupState> {
        ["home", "ready", "default"]
            .iter()
            .find_map(|n| self.group_states.iter().find(|s| s.name == *n))
    }
}
