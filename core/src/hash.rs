//! A fixed-size open-addressing index from a 32-bit hash to dense `u16` ids. The keys live elsewhere (in
//! the pools of the structure that owns the index); lookups confirm a candidate with a caller's test.

/// Maps keys to ids `0..SLOTS - 1`; `SLOTS` must be a power of two, larger than the number of ids
/// stored, so that a probe always meets an empty slot. A slot holds `id + 1`, so that all-zero memory is
/// an empty index (see [`crate::Zeroable`]).
#[derive(Clone, PartialEq, Debug)]
pub struct HashIndex<const SLOTS: usize> {
    slots: [u16; SLOTS],
}

const EMPTY: u16 = 0;

/// A [`HashIndex`] has no free slot.
#[derive(Clone, Copy, PartialEq, Eq, Debug)]
pub struct Full;

impl<const SLOTS: usize> Default for HashIndex<SLOTS> {
    fn default() -> Self {
        Self::new()
    }
}

impl<const SLOTS: usize> HashIndex<SLOTS> {
    pub const fn new() -> Self {
        const { assert!(SLOTS.is_power_of_two()) };
        HashIndex { slots: [EMPTY; SLOTS] }
    }

    pub fn clear(&mut self) {
        self.slots = [EMPTY; SLOTS];
    }

    /// The id stored under `hash` for which `is_key(id)` holds, or the free slot where it would go.
    fn probe(&self, hash: u32, is_key: impl Fn(u16) -> bool) -> Result<u16, usize> {
        let mask = SLOTS - 1;
        let mut i = hash as usize & mask;
        for _ in 0..SLOTS {
            match self.slots.get(i).copied() {
                Some(EMPTY) | None => return Err(i),
                Some(stored) if is_key(stored - 1) => return Ok(stored - 1),
                Some(_) => i = (i + 1) & mask,
            }
        }
        Err(SLOTS)
    }

    /// The id whose key hashes to `hash` and passes `is_key`.
    pub fn find(&self, hash: u32, is_key: impl Fn(u16) -> bool) -> Option<u16> {
        self.probe(hash, is_key).ok()
    }

    /// Records `id` under `hash`; the caller has checked that its key is absent.
    ///
    /// # Errors
    /// [`Full`] when no slot is free (more ids than the index was sized for).
    pub fn insert(&mut self, hash: u32, id: u16) -> Result<(), Full> {
        match self.probe(hash, |_| false) {
            Err(i) if id < u16::MAX => self.slots.get_mut(i).map(|s| *s = id + 1).ok_or(Full),
            Err(_) => Err(Full),
            Ok(_) => Err(Full),
        }
    }
}

/// FNV-1a over 16-bit words: deterministic on every target.
pub fn hash_words(words: impl IntoIterator<Item = u16>) -> u32 {
    words.into_iter().fold(FNV_OFFSET, fnv_word)
}

/// [`hash_words`] of `head` followed by `rest`, without chaining them: the flight profile keeps a chain's
/// fold as a call, and atoms are hashed on every lookup of a fact, variable or `:init` atom.
pub fn hash_head(head: u16, rest: impl IntoIterator<Item = u16>) -> u32 {
    rest.into_iter().fold(fnv_word(FNV_OFFSET, head), fnv_word)
}

const FNV_OFFSET: u32 = 0x811c_9dc5;

fn fnv_word(h: u32, w: u16) -> u32 {
    let h = (h ^ u32::from(w & 0xff)).wrapping_mul(0x0100_0193);
    (h ^ u32::from(w >> 8)).wrapping_mul(0x0100_0193)
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn a_head_and_its_rest_hash_as_the_words_in_a_row() {
        assert_eq!(hash_head(7, [1, 0x1234, 65535]), hash_words([7, 1, 0x1234, 65535]));
        assert_eq!(hash_head(7, []), hash_words([7]));
        assert_ne!(hash_head(7, [1]), hash_head(1, [7]));
    }

    #[test]
    fn finds_what_was_inserted_and_fills_up_cleanly() {
        let keys = [10u16, 20, 30, 40];
        let mut idx: HashIndex<4> = HashIndex::new();
        for (id, k) in keys.iter().enumerate() {
            let h = hash_words([*k]) & 1; // force collisions
            assert_eq!(idx.find(h, |i| keys[usize::from(i)] == *k), None);
            idx.insert(h, id as u16).unwrap();
        }
        for (id, k) in keys.iter().enumerate() {
            assert_eq!(idx.find(hash_words([*k]) & 1, |i| keys[usize::from(i)] == *k), Some(id as u16));
        }
        assert_eq!(idx.insert(7, 9), Err(Full));
        assert_eq!(idx.find(3, |_| false), None);
    }
}
