//! IFC `GlobalId`s: 128 bits in IFC's 22-character base-64 form, derived from a seed
//! (the project name) and a counter so that the same input gives the same file.

/// IFC's base-64 alphabet (not RFC 4648's).
const ALPHABET: &[u8; 64] = b"0123456789ABCDEFGHIJKLMNOPQRSTUVWXYZabcdefghijklmnopqrstuvwxyz_$";

/// A deterministic sequence of GlobalIds.
#[derive(Debug, Clone)]
pub(crate) struct Guids {
    seed: u64,
    counter: u64,
}

/// SplitMix64 finaliser: a well-mixed 64-bit value from any input.
fn mix(mut z: u64) -> u64 {
    z = z.wrapping_add(0x9E37_79B9_7F4A_7C15);
    z = (z ^ (z >> 30)).wrapping_mul(0xBF58_476D_1CE4_E5B9);
    z = (z ^ (z >> 27)).wrapping_mul(0x94D0_49BB_1331_11EB);
    z ^ (z >> 31)
}

impl Guids {
    /// A sequence seeded by a text (FNV-1a of its bytes).
    pub(crate) fn new(seed: &str) -> Self {
        let mut h: u64 = 0xcbf2_9ce4_8422_2325;
        for b in seed.bytes() {
            h = (h ^ u64::from(b)).wrapping_mul(0x0000_0100_0000_01b3);
        }
        Guids { seed: h, counter: 0 }
    }

    /// The next GlobalId.
    pub(crate) fn next(&mut self) -> String {
        self.counter += 1;
        let hi = mix(self.seed ^ mix(self.counter));
        let lo = mix(hi ^ self.counter.rotate_left(32));
        encode(((hi as u128) << 64) | lo as u128)
    }
}

/// 128 bits as 22 characters: the first carries the top 2 bits, each further one 6.
fn encode(v: u128) -> String {
    let mut out = String::with_capacity(22);
    out.push(ALPHABET[(v >> 126) as usize] as char);
    for k in (0..21).rev() {
        out.push(ALPHABET[((v >> (6 * k)) & 63) as usize] as char);
    }
    out
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn guids_are_22_ifc_characters_unique_and_reproducible() {
        let mut a = Guids::new("drive");
        let ids: Vec<String> = (0..1000).map(|_| a.next()).collect();
        assert!(ids.iter().all(|g| g.len() == 22 && g.bytes().all(|b| ALPHABET.contains(&b))));
        assert!(ids.iter().all(|g| matches!(g.as_bytes()[0], b'0'..=b'3')));
        let set: std::collections::HashSet<_> = ids.iter().collect();
        assert_eq!(set.len(), ids.len());
        assert_eq!(Guids::new("drive").next(), ids[0]);
        assert_ne!(Guids::new("other").next(), ids[0]);
        assert_eq!(encode(0), "0000000000000000000000");
        assert_eq!(encode(u128::MAX), "3$$$$$$$$$$$$$$$$$$$$$");
    }
}
