//! The goal message (client -> service): one end-effector pose per chain, optional mode and
//! weights, or the robot's measured configuration. Latest pose goal wins; a configuration is
//! never dropped by the goals that follow it.

use iceoryx2::prelude::*;

use crate::capacity::{MAX_CHAINS, MAX_DOF, MAX_TERMS};
use crate::pose::PoseMsg;

/// Frame a chain goal is expressed in (`ChainGoal::frame` on the wire).
#[derive(Debug, Clone, Copy, PartialEq, Eq, Default)]
#[repr(u32)]
pub enum GoalFrame {
    /// Absolute pose in the robot's base frame.
    #[default]
    Base = 0,
    /// Offset from the end-effector pose at the starting configuration: position added in the
    /// base frame, rotation applied on the left (`R = dR * R0`).
    RelativeToStart = 1,
}

impl GoalFrame {
    /// Reads the wire value; `None` for an unknown frame.
    #[must_use]
    pub const fn from_wire(v: u32) -> Option<Self> {
        match v {
            0 => Some(Self::Base),
            1 => Some(Self::RelativeToStart),
            _ => None,
        }
    }
}

/// What a goal sample carries (`Goal::kind` on the wire).
#[derive(Debug, Clone, Copy, PartialEq, Eq, Default)]
#[repr(u32)]
pub enum GoalKind {
    /// Tip poses (`chains`), optional mode and weights.
    #[default]
    Pose = 0,
    /// The robot's measured configuration (`q[..dof]`): the solver continues from it with
    /// its motion history forgotten and holds it until the next pose goal; `chains`, `mode`
    /// and `weights` are not read.
    Configuration = 1,
}

impl GoalKind {
    /// Reads the wire value; `None` for an unknown kind.
    #[must_use]
    pub const fn from_wire(v: u32) -> Option<Self> {
        match v {
            0 => Some(Self::Pose),
            1 => Some(Self::Configuration),
            _ => None,
        }
    }
}

/// Objective mode requested by a goal (`Goal::mode` on the wire).
#[derive(Debug, Clone, Copy, PartialEq, Eq, Default)]
#[repr(u32)]
pub enum ModeMsg {
    /// Keep the service's current mode.
    #[default]
    Keep = 0,
    /// CollisionIK: every term.
    Cik = 1,
    /// Position only.
    Cik3 = 2,
    /// Orientation weight lowered near collision.
    CikA = 3,
    /// No environment term (RelaxedIK).
    Rik = 4,
}

/// A mode name is none of `cik`, `cik3`, `cika`, `rik` (nor `keep`).
#[derive(Debug, Clone, PartialEq, Eq, thiserror::Error)]
#[error("unknown mode {0:?} (keep, cik, cik3, cika, rik)")]
pub struct ModeNameError(pub String);

impl ModeMsg {
    /// Every mode with its name, as clients and command lines spell it.
    pub const NAMED: [(Self, &'static str); 5] = [
        (Self::Keep, "keep"),
        (Self::Cik, "cik"),
        (Self::Cik3, "cik3"),
        (Self::CikA, "cika"),
        (Self::Rik, "rik"),
    ];

    /// The mode's name (`cik`, `cik3`, `cika`, `rik`, or `keep`).
    #[must_use]
    pub fn name(self) -> &'static str {
        Self::NAMED
            .iter()
            .find(|(m, _)| *m == self)
            .map_or("keep", |(_, n)| n)
    }

    /// Reads the wire value; `None` for an unknown mode.
    #[must_use]
    pub const fn from_wire(v: u32) -> Option<Self> {
        match v {
            0 => Some(Self::Keep),
            1 => Some(Self::Cik),
            2 => Some(Self::Cik3),
            3 => Some(Self::CikA),
            4 => Some(Self::Rik),
            _ => None,
        }
    }
}

impl core::str::FromStr for ModeMsg {
    type Err = ModeNameError;

    /// Reads a mode name, case-insensitive; the paper's spellings `cik-3` and `cik-a` too.
    fn from_str(s: &str) -> Result<Self, Self::Err> {
        let lower = s.to_ascii_lowercase();
        let name = match lower.as_str() {
            "cik-3" => "cik3",
            "cik-a" => "cika",
            other => other,
        };
        Self::NAMED
            .iter()
            .find(|(_, n)| *n == name)
            .map(|(m, _)| *m)
            .ok_or_else(|| ModeNameError(s.into()))
    }
}

/// Whether a goal may be escaped to through a planned way out (`Goal::escape` on the wire).
#[derive(Debug, Clone, Copy, PartialEq, Eq, Default)]
#[repr(u32)]
pub enum GoalEscape {
    /// The service's default (`cik-service --escape on|off`, on unless switched off).
    #[default]
    ServiceDefault = 0,
    /// Escape dead ends for this goal.
    On = 1,
    /// Do not escape: the per-instant solver alone, as CollisionIK.
    Off = 2,
}

impl GoalEscape {
    /// Reads the wire value; `None` for an unknown value.
    #[must_use]
    pub const fn from_wire(v: u32) -> Option<Self> {
        match v {
            0 => Some(Self::ServiceDefault),
            1 => Some(Self::On),
            2 => Some(Self::Off),
            _ => None,
        }
    }
}

/// The goal of one chain.
#[derive(Debug, Clone, Copy, PartialEq, Default, ZeroCopySend)]
#[type_name("cik.ChainGoal.v1")]
#[repr(C)]
pub struct ChainGoal {
    /// Target pose of the chain's tip link.
    pub pose: PoseMsg,
    /// How to read `pose`: a [`GoalFrame`] as `u32`.
    pub frame: u32,
    /// Padding, always zero.
    pub reserved: u32,
}

/// A goal for every chain, or the robot's measured configuration, sampled at one instant.
#[derive(Debug, Clone, Copy, PartialEq, Default, ZeroCopySend)]
#[type_name("cik.Goal.v5")]
#[repr(C)]
pub struct Goal {
    /// Sequence number chosen by the client, increasing; the solution answering it repeats it.
    pub seq: u64,
    /// When the goal was sampled (ns, `CLOCK_MONOTONIC`).
    pub stamp_ns: u64,
    /// Identifier the client chose for itself (unique per client); the answering solution
    /// repeats it, so that clients sharing a service can tell their answers apart.
    pub client_id: u64,
    /// Number of valid entries in `chains`; must equal the robot's chain count.
    pub chain_count: u32,
    /// Requested mode, a [`ModeMsg`] as `u32`.
    pub mode: u32,
    /// Non-zero: `weights` replaces the service's weights from this goal on.
    pub has_weights: u32,
    /// What this sample carries, a [`GoalKind`] as `u32`.
    pub kind: u32,
    /// Weight per objective term, in the order of the service's
    /// [`RobotInfo::term_names`](crate::RobotInfo::term_names); read only when `has_weights`
    /// is set, and then only the first [`RobotInfo::term_count`](crate::RobotInfo::term_count)
    /// (the rest are ignored).
    pub weights: [f64; MAX_TERMS],
    /// Per-chain goals; only the first `chain_count` are read.
    pub chains: [ChainGoal; MAX_CHAINS],
    /// [`GoalKind::Configuration`]: valid entries of `q`; must equal the robot's dof.
    pub dof: u32,
    /// [`GoalKind::Pose`]: whether dead ends toward this goal are escaped, a [`GoalEscape`]
    /// as `u32` (0, the service's default, unless set).
    pub escape: u32,
    /// [`GoalKind::Configuration`]: joint positions (rad or m) in the robot's joint order;
    /// only the first `dof` are read.
    pub q: [f64; MAX_DOF],
}

impl Goal {
    /// The valid chain goals; a `chain_count` beyond capacity is clamped, never trusted.
    #[must_use]
    pub fn chains(&self) -> &[ChainGoal] {
        let n = (self.chain_count as usize).min(MAX_CHAINS);
        &self.chains[..n]
    }

    /// The configuration entries; a `dof` beyond capacity is clamped, never trusted.
    #[must_use]
    pub fn q(&self) -> &[f64] {
        &self.q[..(self.dof as usize).min(MAX_DOF)]
    }
}

const _: () = assert!(size_of::<ChainGoal>() == 64);
const _: () = assert!(size_of::<Goal>() == 40 + 8 * MAX_TERMS + 64 * MAX_CHAINS + 8 + 8 * MAX_DOF);
const _: () = assert!(align_of::<Goal>() == 8);

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn chain_count_beyond_capacity_is_clamped() {
        let goal = Goal {
            chain_count: u32::MAX,
            ..Goal::default()
        };
        assert_eq!(goal.chains().len(), MAX_CHAINS);
        let goal = Goal {
            chain_count: 1,
            ..Goal::default()
        };
        assert_eq!(goal.chains().len(), 1);
        let goal = Goal {
            dof: u32::MAX,
            ..Goal::default()
        };
        assert_eq!(goal.q().len(), MAX_DOF);
        assert_eq!(GoalKind::from_wire(1), Some(GoalKind::Configuration));
        assert_eq!(GoalKind::from_wire(2), None);
        assert_eq!(ModeMsg::from_wire(9), None);
        assert_eq!(GoalFrame::from_wire(1), Some(GoalFrame::RelativeToStart));
        assert_eq!(GoalEscape::from_wire(0), Some(GoalEscape::ServiceDefault));
        assert_eq!(GoalEscape::from_wire(2), Some(GoalEscape::Off));
        assert_eq!(GoalEscape::from_wire(3), None);
    }

    #[test]
    fn mode_names_read_back_and_unknown_ones_are_refused() {
        for (mode, name) in ModeMsg::NAMED {
            assert_eq!(name.parse(), Ok(mode));
            assert_eq!(mode.name(), name);
            assert_eq!(ModeMsg::from_wire(mode as u32), Some(mode));
        }
        assert_eq!("CIK-3".parse(), Ok(ModeMsg::Cik3));
        assert_eq!("cik-a".parse(), Ok(ModeMsg::CikA));
        assert_eq!("fast".parse::<ModeMsg>(), Err(ModeNameError("fast".into())));
    }

    #[test]
    #[allow(unsafe_code)]
    fn type_names_are_versioned() {
        // SAFETY: `type_name` is unsafe only for implementors, who promise a unique name;
        // calling it has no precondition.
        let name = unsafe { <Goal as ZeroCopySend>::type_name() };
        assert_eq!(name, "cik.Goal.v5");
    }
}
