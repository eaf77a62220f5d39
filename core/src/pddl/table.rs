//! A fixed-capacity symbol table: names borrowed from the source, each with one item, found by name.

use heapless::Vec;

/// Why a name could not be added.
#[derive(Clone, Copy, PartialEq, Eq, Debug)]
pub enum InsertError {
    /// The table holds `N` names already.
    Full,
    /// The name is already there, at this index.
    Duplicate(usize),
}

/// Up to `N` names, each with an item of type `T`, in insertion order. PDDL names are case-insensitive:
/// lookups ignore ASCII case, and the first spelling is kept for printing.
///
/// Lookup compares a 32-bit hash of each name before the name itself, so finding one of hundreds of
/// objects in a large init section stays cheap without an index to keep.
#[derive(Clone, PartialEq, Debug)]
pub struct Table<'s, T, const N: usize> {
    names: Vec<&'s str, N>,
    hashes: Vec<u32, N>,
    items: Vec<T, N>,
}

impl<'s, T, const N: usize> Default for Table<'s, T, N> {
    fn default() -> Self {
        Self::new()
    }
}

impl<'s, T, const N: usize> Table<'s, T, N> {
    pub const fn new() -> Self {
        Table { names: Vec::new(), hashes: Vec::new(), items: Vec::new() }
    }

    pub fn len(&self) -> usize {
        self.items.len()
    }

    pub fn is_empty(&self) -> bool {
        self.items.is_empty()
    }

    /// The index of `name`, ignoring ASCII case.
    pub fn find(&self, name: &str) -> Option<usize> {
        let h = hash(name);
        self.hashes.iter().zip(self.names.iter()).position(|(&hh, n)| hh == h && n.eq_ignore_ascii_case(name))
    }

    /// Adds `name` with `item` and returns its index.
    ///
    /// # Errors
    /// [`InsertError::Duplicate`] if the name is present (the table is unchanged), [`InsertError::Full`].
    pub fn insert(&mut self, name: &'s str, item: T) -> Result<usize, InsertError> {
        if let Some(i) = self.find(name) {
            return Err(InsertError::Duplicate(i));
        }
        let index = self.items.len();
        self.items.push(item).map_err(|_| InsertError::Full)?;
        // Same capacity as `items`, so these cannot fail once `items` accepted the entry.
        let _ = self.names.push(name);
        let _ = self.hashes.push(hash(name));
        Ok(index)
    }

    pub fn name(&self, index: usize) -> Option<&'s str> {
        self.names.get(index).copied()
    }

    pub fn get(&self, index: usize) -> Option<&T> {
        self.items.get(index)
    }

    pub fn get_mut(&mut self, index: usize) -> Option<&mut T> {
        self.items.get_mut(index)
    }

    /// Names and items in insertion order.
    pub fn iter(&self) -> impl Iterator<Item = (&'s str, &T)> + '_ {
        self.names.iter().copied().zip(self.items.iter())
    }

    /// Items from `start` on, mutable (to give a whole typed list its type at once).
    pub fn items_from_mut(&mut self, start: usize) -> &mut [T] {
        self.items.get_mut(start..).unwrap_or_default()
    }

    pub fn clear(&mut self) {
        self.names.clear();
        self.hashes.clear();
        self.items.clear();
    }

    /// Copies the items into `out`, each named "" (the names borrow their source): a table that keeps its
    /// indexes and items past its source, but finds no name.
    pub fn copy_unnamed(&self, out: &mut Table<'static, T, N>)
    where
        T: Clone,
    {
        copy(&self.items, &mut out.items);
        copy(&self.hashes, &mut out.hashes);
        out.names.clear();
        // As many as `items`, which holds at most N.
        for _ in 0..self.items.len() {
            let _ = out.names.push("");
        }
    }
}

/// Copies `from` into `to` in place (`clone_from` would build the copy on the stack first).
pub(super) fn copy<T: Clone, const N: usize>(from: &Vec<T, N>, to: &mut Vec<T, N>) {
    to.clear();
    // Same capacity: it fits.
    let _ = to.extend_from_slice(from);
}

/// FNV-1a over the lowercased bytes: deterministic on every target.
fn hash(name: &str) -> u32 {
    name.bytes().fold(0x811c_9dc5, |h, b| (h ^ u32::from(b.to_ascii_lowercase())).wrapping_mul(0x0100_0193))
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn finds_ignoring_case_and_refuses_duplicates_and_overflow() {
        let mut t: Table<'_, u8, 2> = Table::new();
        assert_eq!(t.insert("Star0", 1), Ok(0));
        assert_eq!(t.find("star0"), Some(0));
        assert_eq!(t.insert("STAR0", 2), Err(InsertError::Duplicate(0)));
        assert_eq!(t.insert("w1", 3), Ok(1));
        assert_eq!(t.insert("w2", 4), Err(InsertError::Full));
        assert_eq!(t.len(), 2);
        assert_eq!(t.name(0), Some("Star0"));
        assert_eq!(t.find("w2"), None);
    }
}
