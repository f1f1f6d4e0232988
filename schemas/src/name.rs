//! A fixed-capacity, zero-padded UTF-8 name for the wire.

use iceoryx2::prelude::*;

use crate::capacity::NAME_LEN;

/// A name of at most [`NAME_LEN`] bytes, zero padded. Longer names are cut at a character
/// boundary.
#[derive(Clone, Copy, PartialEq, Eq, ZeroCopySend)]
#[type_name("cik.Name.v1")]
#[repr(C)]
pub struct NameMsg {
    /// UTF-8 bytes, zero padded.
    pub bytes: [u8; NAME_LEN],
}

impl Default for NameMsg {
    fn default() -> Self {
        Self {
            bytes: [0; NAME_LEN],
        }
    }
}

impl NameMsg {
    /// Encodes `s`, cut to fit.
    #[must_use]
    pub fn new(s: &str) -> Self {
        let mut end = s.len().min(NAME_LEN);
        while !s.is_char_boundary(end) {
            end -= 1;
        }
        let mut bytes = [0; NAME_LEN];
        bytes[..end].copy_from_slice(&s.as_bytes()[..end]);
        Self { bytes }
    }

    /// The name; invalid UTF-8 (which a conforming writer never sends) reads as empty.
    #[must_use]
    pub fn as_str(&self) -> &str {
        let end = self.bytes.iter().position(|b| *b == 0).unwrap_or(NAME_LEN);
        core::str::from_utf8(&self.bytes[..end]).unwrap_or("")
    }
}

impl core::fmt::Debug for NameMsg {
    fn fmt(&self, f: &mut core::fmt::Formatter<'_>) -> core::fmt::Result {
        write!(f, "{:?}", self.as_str())
    }
}

const _: () = assert!(size_of::<NameMsg>() == NAME_LEN);

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn names_round_trip_and_are_cut_at_char_boundaries() {
        assert_eq!(
            NameMsg::new("shoulder_pan_joint").as_str(),
            "shoulder_pan_joint"
        );
        let long = "é".repeat(40); // 80 bytes
        let cut = NameMsg::new(&long);
        assert_eq!(cut.as_str().len(), 64);
        assert!(cut.as_str().chars().all(|c| c == 'é'));
    }
}
