//! [`Fnv1a`]: the 64-bit FNV-1a fingerprint rover-sim writes as 16 hex digits, of a task (its
//! grid, start and goal), of a policy file's bytes, and of a long set label. It tells apart
//! things that differ by accident (another world's policy copied into a run folder, two sets
//! that differ past the label's cut); it is no defence against a forger, who could as well
//! rewrite the report that records it.

/// A running FNV-1a hash.
#[derive(Clone, Copy, Debug)]
pub struct Fnv1a(u64);

impl Default for Fnv1a {
    fn default() -> Self {
        Fnv1a(0xcbf2_9ce4_8422_2325)
    }
}

impl Fnv1a {
    /// Adds `bytes`.
    pub fn eat(&mut self, bytes: &[u8]) {
        for &b in bytes {
            self.0 ^= u64::from(b);
            self.0 = self.0.wrapping_mul(0x0100_0000_01b3);
        }
    }

    /// The hash as 16 hex digits.
    pub fn hex(&self) -> String {
        format!("{:016x}", self.0)
    }

    /// The digest of `bytes` as 16 hex digits.
    pub fn of(bytes: &[u8]) -> String {
        let mut h = Fnv1a::default();
        h.eat(bytes);
        h.hex()
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn matches_the_published_fnv1a_values() {
        // The FNV-1a 64-bit test vectors of its authors: "" and "a".
        assert_eq!(Fnv1a::of(b""), "cbf29ce484222325");
        assert_eq!(Fnv1a::of(b"a"), "af63dc4c8601ec8c");
    }
}
