//! The bytes that cross the link: a message is sent as its `#[repr(C)]` layout, a shape
//! command or a scene view as its header's layout followed by its points, each tagged with the message's
//! versioned type name so that the far end refuses another layout instead of misreading it.
//! Both ends must share a byte order and alignment rules (every 64-bit little-endian host
//! does: x86_64, aarch64).
#![allow(unsafe_code)]

use cik_schemas::{
    CapsuleView, Goal, MAX_CHAINS, MAX_VIEW_CAPSULES, MAX_VIEW_LINKS, MAX_VIEW_PARTS, NameMsg,
    ObstacleTransforms, PartView, PoseMsg, RobotModelView, SceneView, SchemaVersionMsg,
    ShapeCommand, Solution, Status, ViewFrame,
};
use iceoryx2::prelude::ZeroCopySend;

/// A message whose bytes are its value: `#[repr(C)]`, `Copy`, made only of integers and
/// floats (and arrays and structs of them) with no padding between or after them.
///
/// # Safety
/// An implementor must have those properties: then every byte of a value is initialised
/// (reading it as `[u8]` is sound) and every bit pattern of its size is a value (reading one
/// from bytes is sound).
pub unsafe trait Plain: Copy + ZeroCopySend + core::fmt::Debug + 'static {}

// SAFETY: each is `#[repr(C)]` of u32, u64 and f64 fields and arrays and structs of them (the
// names as fixed byte arrays, the flags as a u32); cik-schemas pins every size to the sum of
// its fields at compile time (`const _: () = assert!(size_of::<..>() == ..)`), so there is no
// padding; the decoders of the service refuse values that are out of range.
unsafe impl Plain for SchemaVersionMsg {}
// SAFETY: as above.
unsafe impl Plain for Goal {}
// SAFETY: as above.
unsafe impl Plain for ObstacleTransforms {}
// SAFETY: as above.
unsafe impl Plain for ShapeCommand {}
// SAFETY: as above.
unsafe impl Plain for Solution {}
// SAFETY: as above; its size assertion is below (cik-schemas checks only its alignment).
unsafe impl Plain for Status {}

/// `Status` is its header (two u32, two u64), its robot and its loop statistics, packed.
const _: () = assert!(
    size_of::<Status>()
        == 24 + size_of::<cik_schemas::RobotInfo>() + size_of::<cik_schemas::LoopStats>()
);

// SAFETY: as above (u32, f64 and byte-array fields); the sizes are pinned below.
unsafe impl Plain for RobotModelView {}
// SAFETY: as above.
unsafe impl Plain for ViewFrame {}
// SAFETY: as above.
unsafe impl Plain for SceneView {}

/// The view messages are their fields, packed: four u32 and the names and capsules (a
/// capsule: two u32 and seven f64); two u64, two u32, an f64 and the pose, clearance, tip and
/// goal arrays; two u64, four u32 and the parts (a part: six u32, five f64 and a pose).
const _: () = {
    assert!(size_of::<NameMsg>() == cik_schemas::NAME_LEN);
    assert!(size_of::<CapsuleView>() == 8 + 7 * 8);
    assert!(
        size_of::<RobotModelView>()
            == 16
                + MAX_VIEW_LINKS * size_of::<NameMsg>()
                + MAX_VIEW_CAPSULES * size_of::<CapsuleView>()
    );
    assert!(size_of::<PoseMsg>() == 7 * 8);
    assert!(
        size_of::<ViewFrame>()
            == 32
                + MAX_VIEW_LINKS * (size_of::<PoseMsg>() + 8)
                + 2 * MAX_CHAINS * size_of::<PoseMsg>()
    );
    assert!(size_of::<PartView>() == 24 + 5 * 8 + size_of::<PoseMsg>());
    assert!(size_of::<SceneView>() == 32 + MAX_VIEW_PARTS * size_of::<PartView>());
};

/// The versioned type name of `T` (`cik.Goal.v4`, ...), which tags its frames.
#[must_use]
pub fn type_tag<T: Plain>() -> &'static str {
    // SAFETY: `type_name` only returns the name given by `#[type_name]`; it is unsafe to
    // implement, not to call.
    unsafe { <T as ZeroCopySend>::type_name() }
}

/// The bytes of `value`.
#[must_use]
pub fn bytes_of<T: Plain>(value: &T) -> &[u8] {
    // SAFETY: `T: Plain` has no padding, so all `size_of::<T>()` bytes behind the reference
    // are initialised, and they live as long as the borrow.
    unsafe { core::slice::from_raw_parts(core::ptr::from_ref(value).cast::<u8>(), size_of::<T>()) }
}

/// The value whose bytes are `bytes`; `None` unless there are exactly `size_of::<T>()`.
#[must_use]
pub fn from_bytes<T: Plain>(bytes: &[u8]) -> Option<T> {
    (bytes.len() == size_of::<T>()).then(|| {
        // SAFETY: the length is checked; every bit pattern is a `T` (`Plain`); the read is
        // unaligned because the link's buffer need not be aligned.
        unsafe { core::ptr::read_unaligned(bytes.as_ptr().cast::<T>()) }
    })
}

/// Bytes of one point: three f64.
const POINT_BYTES: usize = 24;

/// The frame of a message of points (a shape command, a scene view): the header's bytes, then
/// every point's three coordinates.
#[must_use]
pub fn slice_frame<H: Plain>(header: &H, points: &[[f64; 3]]) -> Vec<u8> {
    let mut out = Vec::with_capacity(size_of::<H>() + points.len() * POINT_BYTES);
    out.extend_from_slice(bytes_of(header));
    for c in points.iter().flatten() {
        out.extend_from_slice(&c.to_ne_bytes());
    }
    out
}

/// The header and points of a [`slice_frame`]; `None` if it is shorter than a header or its
/// tail is not whole points.
#[must_use]
pub fn parse_slice_frame<H: Plain>(bytes: &[u8]) -> Option<(H, Vec<[f64; 3]>)> {
    let (head, tail) = bytes.split_at_checked(size_of::<H>())?;
    if !tail.len().is_multiple_of(POINT_BYTES) {
        return None;
    }
    let coordinate = |b: &[u8]| f64::from_ne_bytes(b.try_into().unwrap_or_default());
    let points = tail
        .chunks_exact(POINT_BYTES)
        .map(|p| {
            [
                coordinate(&p[0..8]),
                coordinate(&p[8..16]),
                coordinate(&p[16..24]),
            ]
        })
        .collect();
    Some((from_bytes(head)?, points))
}

#[cfg(test)]
mod tests {
    use super::*;
    use cik_schemas::{PoseMsg, ShapeKind, ShapeOp};

    #[test]
    fn messages_survive_their_bytes_and_other_lengths_are_refused() {
        let mut q = [0.0; cik_schemas::MAX_DOF];
        q[3] = -1.25;
        let s = Solution {
            goal_seq: 41,
            q,
            min_distance_m: f64::INFINITY,
            ..Solution::default()
        };
        let b = bytes_of(&s).to_vec();
        assert_eq!(b.len(), size_of::<Solution>());
        let back: Solution = from_bytes(&b).unwrap();
        assert_eq!(
            (back.goal_seq, back.q, back.min_distance_m),
            (41, s.q, s.min_distance_m)
        );
        assert!(from_bytes::<Solution>(&b[1..]).is_none());
        assert!(from_bytes::<Goal>(&b).is_none());
        // Unaligned input reads the same.
        let mut shifted = vec![0u8];
        shifted.extend_from_slice(&b);
        assert_eq!(from_bytes::<Solution>(&shifted[1..]).unwrap().q, s.q);
        assert!(type_tag::<Goal>().starts_with("cik.Goal.v"));
        assert_ne!(type_tag::<Goal>(), type_tag::<Solution>());
    }

    #[test]
    fn shape_frames_carry_header_and_points() {
        let header = ShapeCommand {
            op: ShapeOp::Add as u32,
            kind: ShapeKind::PointCloud as u32,
            id: 7,
            seq: 3,
            pose: PoseMsg::default(),
            ..ShapeCommand::default()
        };
        let points = [[0.1, -2.0, 3.5], [f64::MAX, 0.0, -0.0]];
        let frame = slice_frame(&header, &points);
        assert_eq!(frame.len(), size_of::<ShapeCommand>() + 48);
        let (h, p) = parse_slice_frame::<ShapeCommand>(&frame).unwrap();
        assert_eq!((h.id, h.seq, h.kind), (7, 3, header.kind));
        assert_eq!(p, points);
        assert!(parse_slice_frame::<ShapeCommand>(&frame[..frame.len() - 1]).is_none());
        assert!(parse_slice_frame::<ShapeCommand>(&frame[..10]).is_none());
        // A scene view's frame is not a shape command's.
        assert!(parse_slice_frame::<SceneView>(&frame).is_none());
        assert_eq!(
            parse_slice_frame::<ShapeCommand>(&frame[..size_of::<ShapeCommand>()])
                .unwrap()
                .1
                .len(),
            0
        );
    }
}
